#include "resample.hpp"

#include <algorithm>
#include <cmath>

#include "boundary_layout.hpp"

namespace giv::enc {

Eigen::Vector3d sample_path_at(const TriMesh& mesh, const CutGraph::Path& path, double f,
                               uint32_t j, uint32_t n) {
  const auto& pv = path.vertices;
  if (j == 0) return mesh.V[pv.front()];
  if (j >= n) return mesh.V[pv.back()];
  double len = 0;
  for (size_t k = 1; k < pv.size(); ++k) len += (mesh.V[pv[k]] - mesh.V[pv[k - 1]]).norm();
  if (!(len > 0)) {  // degenerate polyline: fractions by vertex index
    const double pos = f * double(pv.size() - 1);
    const size_t k = std::min(pv.size() - 2, size_t(pos));
    return mesh.V[pv[k]] + (pos - double(k)) * (mesh.V[pv[k + 1]] - mesh.V[pv[k]]);
  }
  // Same arithmetic as the cut's vertex fractions (cumulative length / total length).
  double cum = 0;
  for (size_t k = 1; k < pv.size(); ++k) {
    const double e = (mesh.V[pv[k]] - mesh.V[pv[k - 1]]).norm();
    const double next = cum + e;
    if (next / len >= f || k + 1 == pv.size()) {
      const double fa = cum / len, fb = next / len;
      const double t = fb > fa ? std::clamp((f - fa) / (fb - fa), 0.0, 1.0) : 0.0;
      return mesh.V[pv[k - 1]] + t * (mesh.V[pv[k]] - mesh.V[pv[k - 1]]);
    }
    cum = next;
  }
  return mesh.V[pv.back()];
}

void resample_tier(const TriMesh& mesh, const CutGraph& cut, const CutMesh& cm,
                   const std::vector<Eigen::Vector2d>& uv, const fmt::TierLayout& tier,
                   std::vector<float>* xyz, int* unfilled) {
  const int n = tier.grid_size;
  xyz->assign(size_t(n) * n * 3, 0.f);
  std::vector<char> filled(size_t(n) * n, 0);
  auto put = [&](int x, int y, const Eigen::Vector3d& p) {
    const size_t i = size_t(y) * n + x;
    for (int c = 0; c < 3; ++c) (*xyz)[3 * i + c] = float(p[c]);
    filled[i] = 1;
  };

  // Interior: barycentric interpolation over each parameter triangle's bounding box.
  for (const auto& f : cm.F) {
    const Eigen::Vector2d &a = uv[f[0]], &b = uv[f[1]], &c = uv[f[2]];
    const double det = (b.x() - a.x()) * (c.y() - a.y()) - (c.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-14) continue;
    const int x0 = std::max(0, int(std::ceil(std::min({a.x(), b.x(), c.x()}) - 1e-9)));
    const int x1 = std::min(n - 1, int(std::floor(std::max({a.x(), b.x(), c.x()}) + 1e-9)));
    const int y0 = std::max(0, int(std::ceil(std::min({a.y(), b.y(), c.y()}) - 1e-9)));
    const int y1 = std::min(n - 1, int(std::floor(std::max({a.y(), b.y(), c.y()}) + 1e-9)));
    const double inv = 1.0 / det;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double l0 = ((b.x() - x) * (c.y() - y) - (c.x() - x) * (b.y() - y)) * inv;
        const double l1 = ((c.x() - x) * (a.y() - y) - (a.x() - x) * (c.y() - y)) * inv;
        const double l2 = 1.0 - l0 - l1;
        if (l0 < -1e-9 || l1 < -1e-9 || l2 < -1e-9) continue;
        put(x, y, l0 * cm.V[f[0]] + l1 * cm.V[f[1]] + l2 * cm.V[f[2]]);
      }
  }

  // Boundary: every sample computed once per path and written to each of its segments.
  const uint32_t perimeter = 4u * uint32_t(n - 1);
  std::vector<std::vector<Eigen::Vector3d>> samples(cut.paths.size());
  for (size_t si = 0; si < tier.segments.size(); ++si) {
    const auto& seg = tier.segments[si];
    auto& s = samples[seg.path];
    if (s.empty())
      for (uint32_t j = 0; j <= seg.length; ++j)
        s.push_back(sample_path_at(mesh, cut.paths[seg.path],
                                   tip_warp(tier, si, double(j) / seg.length), j, seg.length));
    for (uint32_t j = 0; j <= seg.length; ++j) {
      uint32_t gx, gy;
      fmt::perimeter_to_grid((seg.start + j) % perimeter, uint32_t(n), &gx, &gy);
      put(int(gx), int(gy), s[seg.reversed ? seg.length - j : j]);
    }
  }

  // Last resort: nearest filled neighbour (breadth-first from the filled samples).
  *unfilled = int(std::count(filled.begin(), filled.end(), 0));
  if (*unfilled == 0) return;
  std::vector<int> queue;
  for (int i = 0; i < n * n; ++i)
    if (filled[i]) queue.push_back(i);
  for (size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q], x = i % n, y = i / n;
    const int nb[4][2] = {{x - 1, y}, {x + 1, y}, {x, y - 1}, {x, y + 1}};
    for (const auto& p : nb) {
      if (p[0] < 0 || p[1] < 0 || p[0] >= n || p[1] >= n) continue;
      const int k = p[1] * n + p[0];
      if (filled[k]) continue;
      filled[k] = 1;
      for (int c = 0; c < 3; ++c) (*xyz)[3 * size_t(k) + c] = (*xyz)[3 * size_t(i) + c];
      queue.push_back(k);
    }
  }
}

}  // namespace giv::enc
