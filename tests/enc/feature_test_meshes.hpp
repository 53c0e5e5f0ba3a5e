// Synthetic meshes for the feature-analysis tests: icosphere, a sphere with 5 Gaussian
// protrusions (a "head" and four "limbs"), torus, open meshes, plus jitter/deformation helpers.
#ifndef GIV_TESTS_ENC_FEATURE_TEST_MESHES_HPP
#define GIV_TESTS_ENC_FEATURE_TEST_MESHES_HPP

#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "mesh.hpp"

namespace giv::enc::testmesh {

// Unit icosphere with `level` 1:4 subdivisions (10*4^level + 2 vertices).
inline TriMesh icosphere(int level) {
  TriMesh m;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const double P[12][3] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                           {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                           {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : P) m.V.push_back(Eigen::Vector3d(p[0], p[1], p[2]).normalized());
  m.F = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
         {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.V.push_back((m.V[a] + m.V[b]).normalized());
      return mid[key] = static_cast<int>(m.V.size()) - 1;
    };
    std::vector<std::array<int, 3>> nf;
    for (auto f : m.F) {
      const int a = midpoint(f[0], f[1]), b = midpoint(f[1], f[2]), c = midpoint(f[2], f[0]);
      nf.push_back({f[0], a, c});
      nf.push_back({f[1], b, a});
      nf.push_back({f[2], c, b});
      nf.push_back({a, b, c});
    }
    m.F = std::move(nf);
  }
  return m;
}

// Protrusion directions (unit) and heights: head (+z), two arms (±x, slightly up), two legs
// (down, ±x). Different lengths so the extremities are distinguishable.
inline std::vector<std::pair<Eigen::Vector3d, double>> protrusions() {
  return {{Eigen::Vector3d(0, 0, 1), 0.8},
          {Eigen::Vector3d(1, 0, 0.25).normalized(), 1.3},
          {Eigen::Vector3d(-1, 0, 0.25).normalized(), 1.2},
          {Eigen::Vector3d(0.45, 0.1, -1).normalized(), 1.6},
          {Eigen::Vector3d(-0.45, -0.1, -1).normalized(), 1.5}};
}

// Radial displacement of a unit-sphere point p: 1 + sum h exp(-(angle/sigma)^2).
inline double protrusion_radius(const Eigen::Vector3d& p, double sigma = 0.28) {
  double r = 1.0;
  for (auto& [d, h] : protrusions()) {
    const double ang = std::acos(std::clamp(p.normalized().dot(d), -1.0, 1.0));
    r += h * std::exp(-(ang / sigma) * (ang / sigma));
  }
  return r;
}

// A body-like sphere with 5 protrusions. `jitter` moves the base sphere vertices tangentially by
// up to jitter*(mean edge length) before displacement (a different sampling of the same surface);
// `bend` rotates the arm region about the y axis by `bend` radians (a small articulated motion).
inline TriMesh protruding_sphere(int level, double jitter = 0.0, uint32_t seed = 1,
                                 double bend = 0.0) {
  TriMesh m = icosphere(level);
  const double h = 1.1 / std::pow(2.0, level);  // ~ edge length on the unit sphere
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (auto& p : m.V) {
    if (jitter > 0) {
      Eigen::Vector3d d(U(rng), U(rng), U(rng));
      d -= d.dot(p) * p;
      p = (p + jitter * h * d).normalized();
    }
    Eigen::Vector3d q = p * protrusion_radius(p);
    if (bend != 0.0 && q.x() > 0.3) {
      // Smoothly rotate the +x half (one arm and one leg) about y through (0.3, 0, 0).
      const double w = std::min(1.0, (q.x() - 0.3) / 0.7);
      const double a = bend * w;
      const double x = q.x() - 0.3, z = q.z();
      q.x() = 0.3 + std::cos(a) * x + std::sin(a) * z;
      q.z() = -std::sin(a) * x + std::cos(a) * z;
    }
    p = q;
  }
  return m;
}

// Torus (R, r) with nu x nv quads split into triangles, outward orientation.
inline TriMesh torus(int nu, int nv, double R = 1.0, double r = 0.35) {
  TriMesh m;
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      m.V.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u),
                       r * std::sin(v));
    }
  }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i) {
    for (int j = 0; j < nv; ++j) {
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return m;
}

// Removes all faces whose centroid satisfies pred, then drops unreferenced vertices.
template <typename Pred>
TriMesh remove_faces(const TriMesh& in, Pred pred) {
  TriMesh m;
  std::vector<int> remap(in.V.size(), -1);
  for (const auto& f : in.F) {
    const Eigen::Vector3d c = (in.V[f[0]] + in.V[f[1]] + in.V[f[2]]) / 3.0;
    if (pred(c)) continue;
    std::array<int, 3> g;
    for (int i = 0; i < 3; ++i) {
      if (remap[f[i]] < 0) {
        remap[f[i]] = static_cast<int>(m.V.size());
        m.V.push_back(in.V[f[i]]);
      }
      g[i] = remap[f[i]];
    }
    m.F.push_back(g);
  }
  return m;
}

// Adds radial noise of amplitude `amp` (uniform in [-amp, amp]) along the position direction.
inline void radial_noise(TriMesh* m, double amp, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-amp, amp);
  for (auto& p : m->V) p += U(rng) * p.normalized();
}

}  // namespace giv::enc::testmesh

#endif  // GIV_TESTS_ENC_FEATURE_TEST_MESHES_HPP
