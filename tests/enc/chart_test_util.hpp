// Test helpers for cut-open / parameterization / charting: synthetic closed meshes, a simple
// extremity-tree cut graph (one Dijkstra from the centre), grid re-triangulation with mate welding
// (what the decoder does), and point-to-mesh distances.
#ifndef GIV_TESTS_ENC_CHART_TEST_UTIL_HPP
#define GIV_TESTS_ENC_CHART_TEST_UTIL_HPP

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <set>
#include <utility>
#include <vector>

#include "chart.hpp"
#include "cut_graph.hpp"
#include "feature_test_meshes.hpp"
#include "mesh.hpp"

namespace giv::enc::charttest {

using testmesh::icosphere;  // unit icosphere, shared with the feature tests

// Unit sphere from a subdivided cube (a triangulation unrelated to the icosphere's).
inline TriMesh cube_sphere(int k) {
  TriMesh m;
  std::map<std::array<int, 3>, int> ids;  // integer lattice point on the cube surface -> vertex
  auto vid = [&](std::array<int, 3> q) {
    auto it = ids.find(q);
    if (it != ids.end()) return it->second;
    m.V.push_back(Eigen::Vector3d(q[0], q[1], q[2]).normalized());
    return ids[q] = int(m.V.size()) - 1;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int sign = -1; sign <= 1; sign += 2) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
          auto pt = [&](int a, int b) {
            std::array<int, 3> q{};
            q[axis] = sign * k;
            q[u] = -k + 2 * a;
            q[v] = -k + 2 * b;
            return vid(q);
          };
          int a = pt(i, j), b = pt(i + 1, j), c = pt(i + 1, j + 1), d = pt(i, j + 1);
          // (u, v, axis) is right-handed, so (a, b, c) is CCW about +axis; flip for -axis.
          if (sign < 0) std::swap(b, d);
          if ((i + j) % 2) {
            m.F.push_back({a, b, c});
            m.F.push_back({a, c, d});
          } else {
            m.F.push_back({a, b, d});
            m.F.push_back({b, c, d});
          }
        }
    }
  return m;
}

// Radial bumps: a "head" and four "limbs" on the sphere.
inline std::vector<Eigen::Vector3d> protrusion_dirs() {
  return {Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(0.8, -0.6, 0.2).normalized(),
          Eigen::Vector3d(-0.8, -0.6, 0.2).normalized(), Eigen::Vector3d(0.9, 0.3, 0).normalized(),
          Eigen::Vector3d(-0.9, 0.3, 0).normalized()};
}
inline void add_protrusions(TriMesh* m, double height = 0.8, double width = 0.25) {
  for (auto& p : m->V) {
    double r = 1;
    for (const auto& d : protrusion_dirs())
      r += height * std::exp(-(p - d).squaredNorm() / (width * width));
    p = p.normalized() * r;
  }
}

// Capsule along y: cylinder of radius r and half-length h with hemispherical caps.
inline TriMesh capsule(int segments, int cap_rings, int body_rings, double r = 0.5,
                       double h = 1.0) {
  TriMesh m;
  std::vector<std::pair<double, double>> rings;  // (y, radius), top to bottom, poles excluded
  for (int i = 1; i <= cap_rings; ++i) {
    const double a = M_PI / 2 * i / cap_rings;
    rings.push_back({h + r * std::cos(a), r * std::sin(a)});
  }
  for (int i = 1; i < body_rings; ++i) rings.push_back({h - 2 * h * i / body_rings, r});
  for (int i = cap_rings; i >= 1; --i) {
    const double a = M_PI / 2 * i / cap_rings;
    rings.push_back({-h - r * std::cos(a), r * std::sin(a)});
  }
  m.V.push_back(Eigen::Vector3d(0, h + r, 0));
  for (auto [y, rad] : rings)
    for (int s = 0; s < segments; ++s) {
      const double a = 2 * M_PI * s / segments;
      m.V.push_back(Eigen::Vector3d(rad * std::cos(a), y, -rad * std::sin(a)));
    }
  m.V.push_back(Eigen::Vector3d(0, -h - r, 0));
  const int nr = int(rings.size()), bottom = int(m.V.size()) - 1;
  auto at = [&](int ring, int s) { return 1 + ring * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) m.F.push_back({0, at(0, s), at(0, s + 1)});
  for (int i = 0; i + 1 < nr; ++i)
    for (int s = 0; s < segments; ++s) {
      m.F.push_back({at(i, s), at(i + 1, s), at(i + 1, s + 1)});
      m.F.push_back({at(i, s), at(i + 1, s + 1), at(i, s + 1)});
    }
  for (int s = 0; s < segments; ++s) m.F.push_back({bottom, at(nr - 1, s + 1), at(nr - 1, s)});
  return m;
}

inline int nearest_vertex(const TriMesh& m, const Eigen::Vector3d& p) {
  int best = 0;
  for (int v = 1; v < int(m.V.size()); ++v)
    if ((m.V[v] - p).squaredNorm() < (m.V[best] - p).squaredNorm()) best = v;
  return best;
}

// Vertex nearest to the ray from the centroid along `dir`, as far out as possible.
inline int extreme_vertex(const TriMesh& m, const Eigen::Vector3d& dir) {
  int best = 0;
  for (int v = 1; v < int(m.V.size()); ++v)
    if (m.V[v].dot(dir) > m.V[best].dot(dir)) best = v;
  return best;
}

// Extremity tree: one Dijkstra from `centre`, the union of the parent chains to `leaves`, split
// into paths at nodes (centre, leaves, branch points). Path 0 starts at the centre.
inline CutGraph tree_cut(const TriMesh& m, int centre, const std::vector<int>& leaves,
                         uint64_t key = 1) {
  const int nv = int(m.V.size());
  std::vector<std::vector<int>> adj(nv);
  for (const auto& f : m.F)
    for (int c = 0; c < 3; ++c) {
      adj[f[c]].push_back(f[(c + 1) % 3]);
      adj[f[(c + 1) % 3]].push_back(f[c]);
    }
  std::vector<double> dist(nv, std::numeric_limits<double>::infinity());
  std::vector<int> parent(nv, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  dist[centre] = 0;
  pq.push({0, centre});
  while (!pq.empty()) {
    auto [d, v] = pq.top();
    pq.pop();
    if (d > dist[v]) continue;
    for (int w : adj[v]) {
      const double nd = d + (m.V[v] - m.V[w]).norm();
      if (nd < dist[w]) dist[w] = nd, parent[w] = v, pq.push({nd, w});
    }
  }
  std::vector<std::set<int>> tree(nv);
  // Subtrees are visited in the order of the first leaf they hold, so path ids follow the leaf
  // order whatever the vertex numbering (as a real builder's stable ids would).
  std::vector<int> first_leaf(nv, int(leaves.size()));
  for (int i = 0; i < int(leaves.size()); ++i)
    for (int v = leaves[i];; v = parent[v]) {
      first_leaf[v] = std::min(first_leaf[v], i);
      if (v == centre) break;
      tree[v].insert(parent[v]), tree[parent[v]].insert(v);
    }
  auto children = [&](int v, int prev) {
    std::vector<int> c;
    for (int w : tree[v])
      if (w != prev) c.push_back(w);
    std::sort(c.begin(), c.end(), [&](int x, int y) { return first_leaf[x] > first_leaf[y]; });
    return c;  // reverse order: pushed on a stack
  };
  CutGraph g;
  g.structure_key = key;
  std::vector<int> node_of(nv, -1);
  auto is_leaf = [&](int v) { return std::find(leaves.begin(), leaves.end(), v) != leaves.end(); };
  auto add_node = [&](int v, int kind) {
    node_of[v] = int(g.nodes.size());
    g.nodes.push_back({v, kind, kind <= 1 ? int(g.nodes.size()) : -1});
  };
  add_node(centre, 0);
  // Depth-first from the centre, in neighbour order; paths point away from the centre.
  std::vector<std::pair<int, int>> stack;  // (node vertex, first vertex of the path)
  for (int w : children(centre, -1)) stack.push_back({centre, w});
  while (!stack.empty()) {
    auto [from, v] = stack.back();
    stack.pop_back();
    CutGraph::Path p;
    p.vertices = {from};
    int prev = from;
    while (true) {
      p.vertices.push_back(v);
      if (tree[v].size() != 2 || is_leaf(v)) break;
      const int next = *tree[v].begin() == prev ? *tree[v].rbegin() : *tree[v].begin();
      prev = v;
      v = next;
    }
    if (node_of[v] < 0) add_node(v, is_leaf(v) ? 1 : 2);
    p.start_node = node_of[from];
    p.end_node = node_of[v];
    g.paths.push_back(p);
    for (int w : children(v, prev)) stack.push_back({v, w});
  }
  return g;
}

// Icosphere with the faces around one vertex removed: one hole, compacted.
inline TriMesh holed_sphere(int level, const Eigen::Vector3d& at, std::vector<int>* ring) {
  TriMesh m = icosphere(level);
  const int h = extreme_vertex(m, at);
  TriMesh out;
  std::vector<int> remap(m.V.size(), -1);
  for (const auto& f : m.F) {
    if (f[0] == h || f[1] == h || f[2] == h) continue;
    std::array<int, 3> nf;
    for (int c = 0; c < 3; ++c) {
      if (remap[f[c]] < 0) remap[f[c]] = int(out.V.size()), out.V.push_back(m.V[f[c]]);
      nf[c] = remap[f[c]];
    }
    out.F.push_back(nf);
  }
  // The hole loop in the order of the removed fan (next of h in each removed face).
  std::map<int, int> next;
  for (const auto& f : m.F)
    for (int c = 0; c < 3; ++c)
      if (f[c] == h) next[remap[f[(c + 1) % 3]]] = remap[f[(c + 2) % 3]];
  ring->clear();
  int v = next.begin()->first;
  do {
    ring->push_back(v);
    v = next[v];
  } while (v != ring->front());
  return out;
}

// Extremity tree attached to the hole at its ring vertex nearest the centre (so the tree path meets
// the hole there first), plus the hole loop as a hole-boundary path from that node.
inline CutGraph holed_sphere_cut(const TriMesh& m, std::vector<int> ring, int* attach_out) {
  const int centre = extreme_vertex(m, {0, -1, 0});
  int attach = ring[0];
  for (int v : ring)
    if ((m.V[v] - m.V[centre]).norm() < (m.V[attach] - m.V[centre]).norm()) attach = v;
  std::rotate(ring.begin(), std::find(ring.begin(), ring.end(), attach), ring.end());
  CutGraph g = tree_cut(m, centre, {attach, extreme_vertex(m, {1, 0.3, -0.5})});
  int attach_node = -1;
  for (size_t i = 0; i < g.nodes.size(); ++i)
    if (g.nodes[i].vertex == attach) attach_node = int(i), g.nodes[i].kind = 3;
  CutGraph::Path hole;
  hole.start_node = hole.end_node = attach_node;
  hole.vertices = ring;
  hole.vertices.push_back(attach);
  hole.is_hole_boundary = true;
  g.paths.push_back(hole);
  *attach_out = attach;
  return g;
}

// The decoder's view of a geometry image: one vertex per sample, mates and node occurrences merged
// by their layout key, two triangles per quad, degenerate faces and coincident pairs dropped.
inline TriMesh weld_grid(const GeometryImage& img, const fmt::Layout& layout, int tier) {
  const int n = img.n;
  const auto& segs = layout.tiers[tier].segments;
  std::vector<int> rep(size_t(n) * n);
  for (int i = 0; i < n * n; ++i) rep[i] = i;
  std::map<std::pair<int, int>, int> key_rep;  // (-1-node, 0) or (path, j)
  const uint32_t perimeter = 4u * uint32_t(n - 1);
  for (const auto& s : segs) {
    for (uint32_t j = 0; j <= s.length; ++j) {
      const uint32_t jj = s.reversed ? s.length - j : j;
      std::pair<int, int> key;
      if (jj == 0)
        key = {-1 - layout.paths[s.path].start_node, 0};
      else if (jj == s.length)
        key = {-1 - layout.paths[s.path].end_node, 0};
      else
        key = {s.path, int(jj)};
      uint32_t x, y;
      fmt::perimeter_to_grid((s.start + j) % perimeter, uint32_t(n), &x, &y);
      const int g = int(y) * n + int(x);
      auto it = key_rep.emplace(key, g).first;
      rep[g] = it->second;
    }
  }
  TriMesh out;
  std::vector<int> vid(size_t(n) * n, -1);
  auto vertex = [&](int x, int y) {
    const int r = rep[y * n + x];
    if (vid[r] < 0) {
      vid[r] = int(out.V.size());
      out.V.push_back(Eigen::Vector3d(img.xyz[3 * r], img.xyz[3 * r + 1], img.xyz[3 * r + 2]));
    }
    return vid[r];
  };
  std::map<std::array<int, 3>, int> seen;  // sorted vertex set -> face count
  std::vector<std::array<int, 3>> faces;
  for (int y = 0; y + 1 < n; ++y)
    for (int x = 0; x + 1 < n; ++x) {
      const int a = vertex(x, y), b = vertex(x + 1, y), c = vertex(x + 1, y + 1),
                d = vertex(x, y + 1);
      for (std::array<int, 3> f : {std::array<int, 3>{a, b, c}, std::array<int, 3>{a, c, d}}) {
        if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) continue;
        faces.push_back(f);
        auto k = f;
        std::sort(k.begin(), k.end());
        ++seen[k];
      }
    }
  for (const auto& f : faces) {
    auto k = f;
    std::sort(k.begin(), k.end());
    if (seen[k] == 1) out.F.push_back(f);  // coincident pairs (fins) are dropped
  }
  // Compact away vertices no face uses (e.g. a tip folded into a corner).
  std::vector<int> remap(out.V.size(), -1);
  TriMesh c;
  for (auto& f : out.F)
    for (int& v : f) {
      if (remap[v] < 0) remap[v] = int(c.V.size()), c.V.push_back(out.V[v]);
      v = remap[v];
    }
  c.F = out.F;
  return c;
}

struct Closure {
  int boundary_edges = 0, nonmanifold_edges = 0, euler = 0;
  double volume = 0;
};
inline Closure closure(const TriMesh& m) {
  std::map<std::pair<int, int>, int> he;
  for (const auto& f : m.F)
    for (int c = 0; c < 3; ++c) ++he[{f[c], f[(c + 1) % 3]}];
  Closure r;
  std::set<std::pair<int, int>> edges;
  for (const auto& [e, count] : he) {
    edges.insert(std::minmax(e.first, e.second));
    auto it = he.find({e.second, e.first});
    if (count > 1 || (it != he.end() && it->second > 1))
      ++r.nonmanifold_edges;
    else if (it == he.end())
      ++r.boundary_edges;
  }
  r.euler = int(m.V.size()) - int(edges.size()) + int(m.F.size());
  for (const auto& f : m.F) r.volume += m.V[f[0]].dot(m.V[f[1]].cross(m.V[f[2]])) / 6;
  return r;
}

inline double point_triangle_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                      const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Closest point by Voronoi regions (Ericson, Real-Time Collision Detection, 5.1.5).
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.norm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + d1 / (d1 - d3) * ab)).norm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).norm();
}

// Max over `points` of the distance to the surface of `m` (brute force; test sizes only).
inline double max_distance(const std::vector<Eigen::Vector3d>& points, const TriMesh& m) {
  double worst = 0;
  for (const auto& p : points) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto& f : m.F)
      best = std::min(best, point_triangle_distance(p, m.V[f[0]], m.V[f[1]], m.V[f[2]]));
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace giv::enc::charttest

#endif  // GIV_TESTS_ENC_CHART_TEST_UTIL_HPP
