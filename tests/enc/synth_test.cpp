// The synthetic performer must look like a clean multi-view reconstruction: every frame closed,
// 2-manifold, one component, of the requested genus, outward-oriented, with its own connectivity.
#include "synth.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <numeric>
#include <set>
#include <utility>
#include <vector>

namespace giv::enc {
namespace {

struct Topology {
  int boundary_edges = 0;
  int nonmanifold_edges = 0;  // used by more than two faces
  int misoriented_edges = 0;  // two faces traverse the edge in the same direction
  int nonmanifold_vertices = 0;
  int degenerate_faces = 0;  // repeated index or zero area
  int components = 0;
  long euler = 0;
  double volume = 0;  // signed; positive when faces are counter-clockwise seen from outside
};

int find(std::vector<int>& parent, int x) {
  while (parent[x] != x) x = parent[x] = parent[parent[x]];
  return x;
}

Topology analyse(const TriMesh& m) {
  Topology t;
  std::map<std::pair<int, int>, std::pair<int, int>> edges;  // undirected -> (uses, forward uses)
  std::vector<int> parent(m.V.size());
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<std::pair<int, int>>> link(m.V.size());  // opposite edges per vertex
  for (const auto& f : m.F) {
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] ||
        (m.V[f[1]] - m.V[f[0]]).cross(m.V[f[2]] - m.V[f[0]]).norm() == 0.0)
      ++t.degenerate_faces;
    t.volume += m.V[f[0]].dot(m.V[f[1]].cross(m.V[f[2]])) / 6.0;
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      auto& e = edges[{std::min(a, b), std::max(a, b)}];
      ++e.first;
      if (a < b) ++e.second;
      parent[find(parent, a)] = find(parent, b);
      link[f[k]].push_back({f[(k + 1) % 3], f[(k + 2) % 3]});
    }
  }
  for (const auto& [key, use] : edges) {
    if (use.first == 1) ++t.boundary_edges;
    if (use.first > 2) ++t.nonmanifold_edges;
    if (use.first == 2 && use.second != 1) ++t.misoriented_edges;
  }
  // A vertex is manifold when its link (the opposite edges of its faces) is one cycle.
  for (size_t v = 0; v < m.V.size(); ++v) {
    const auto& l = link[v];
    if (l.empty()) continue;
    std::map<int, int> next;
    for (const auto& [a, b] : l) next[a] = b;
    int steps = 0, cur = l[0].first;
    do {
      auto it = next.find(cur);
      if (it == next.end()) break;
      cur = it->second;
      ++steps;
    } while (cur != l[0].first && steps <= int(l.size()));
    if (steps != int(l.size()) || cur != l[0].first || next.size() != l.size())
      ++t.nonmanifold_vertices;
  }
  std::set<int> roots;
  for (size_t v = 0; v < m.V.size(); ++v)
    if (!link[v].empty()) roots.insert(find(parent, int(v)));
  t.components = int(roots.size());
  t.euler = long(m.V.size()) - long(edges.size()) + long(m.F.size());
  return t;
}

void expect_clean(const TriMesh& m, int genus, const std::string& what) {
  const Topology t = analyse(m);
  EXPECT_EQ(t.boundary_edges, 0) << what;
  EXPECT_EQ(t.nonmanifold_edges, 0) << what;
  EXPECT_EQ(t.misoriented_edges, 0) << what;
  EXPECT_EQ(t.nonmanifold_vertices, 0) << what;
  EXPECT_EQ(t.degenerate_faces, 0) << what;
  EXPECT_EQ(t.components, 1) << what;
  EXPECT_EQ(t.euler, 2 - 2 * genus) << what;
  EXPECT_GT(t.volume, 0.0) << what << ": faces must be counter-clockwise about outward normals";
}

TEST(Synth, EveryFrameIsClosedManifoldOfRequestedGenus) {
  for (int genus = 0; genus <= 2; ++genus) {
    SynthOptions o;
    o.genus = genus;
    o.seed = 7;
    for (int f = 0; f < o.frames; f += (genus == 1 ? 1 : 3)) {
      expect_clean(synth_frame(o, f), genus,
                   "genus " + std::to_string(genus) + " frame " + std::to_string(f));
      if (HasFailure()) return;  // one report is enough
    }
  }
}

TEST(Synth, OtherSeedsAndResolutionsStayClean) {
  for (uint64_t seed : {1ull, 2ull, 12345ull}) {
    for (int res : {48, 56, 100}) {
      for (int genus : {0, 1}) {
        SynthOptions o;
        o.seed = seed;
        o.resolution = res;
        o.genus = genus;
        o.frames = 60;
        for (int f = 0; f < o.frames; f += 7) {
          expect_clean(synth_frame(o, f), genus,
                       "seed " + std::to_string(seed) + " res " + std::to_string(res) + " genus " +
                           std::to_string(genus) + " frame " + std::to_string(f));
          if (HasFailure()) return;
        }
      }
    }
  }
}

TEST(Synth, DefaultSizeLooksLikeAReconstruction) {
  SynthOptions o;
  for (int f = 0; f < o.frames; f += 10) {
    const TriMesh m = synth_frame(o, f);
    EXPECT_GE(m.V.size(), 3000u) << "frame " << f;
    EXPECT_LE(m.V.size(), 10000u) << "frame " << f;
    // A person about 1.8 m tall, standing on y ~ 0.
    Eigen::Vector3d lo = m.V[0], hi = m.V[0];
    for (const auto& v : m.V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    EXPECT_NEAR(hi.y() - lo.y(), 1.8, 0.15);
    EXPECT_LT(hi.x() - lo.x(), 1.5);
  }
}

TEST(Synth, DeterministicForASeedAndVariesPerFrame) {
  SynthOptions o;
  const TriMesh a = synth_frame(o, 5), b = synth_frame(o, 5);
  ASSERT_EQ(a.V.size(), b.V.size());
  ASSERT_EQ(a.F, b.F);
  for (size_t i = 0; i < a.V.size(); ++i) ASSERT_EQ(a.V[i], b.V[i]);

  // Connectivity changes every frame: vertex counts of consecutive frames differ (nearly always).
  std::set<size_t> counts;
  for (int f = 0; f < 10; ++f) counts.insert(synth_frame(o, f).V.size());
  EXPECT_GE(counts.size(), 8u);

  SynthOptions other = o;
  other.seed = o.seed + 1;
  const TriMesh c = synth_frame(other, 5);
  EXPECT_TRUE(c.V.size() != a.V.size() || c.F != a.F);
}

TEST(Synth, MotionLoopsAndMoves) {
  SynthOptions o;
  o.frames = 40;
  auto centroid = [](const TriMesh& m) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const auto& v : m.V) c += v;
    return Eigen::Vector3d(c / double(m.V.size()));
  };
  auto extent = [](const TriMesh& m) {
    Eigen::Vector3d lo = m.V[0], hi = m.V[0];
    for (const auto& v : m.V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
    return Eigen::Vector3d(hi - lo);
  };
  // Frame `frames` is the same pose as frame 0 (seamless loop); the middle differs visibly.
  const TriMesh first = synth_frame(o, 0), wrapped = synth_frame(o, o.frames),
                mid = synth_frame(o, 10);
  EXPECT_LT((extent(first) - extent(wrapped)).norm(), 0.03);
  EXPECT_GT((extent(first) - extent(mid)).norm() + (centroid(first) - centroid(mid)).norm(), 0.03);
}

TEST(Synth, RejectsBadOptions) {
  SynthOptions o;
  EXPECT_EQ(synth_options_error(o), nullptr);
  o.genus = 3;
  EXPECT_NE(synth_options_error(o), nullptr);
  EXPECT_TRUE(synth_frame(o, 0).V.empty());
  o = SynthOptions();
  o.frames = 0;
  EXPECT_NE(synth_options_error(o), nullptr);
  o = SynthOptions();
  o.resolution = 10;
  EXPECT_NE(synth_options_error(o), nullptr);
}

}  // namespace
}  // namespace giv::enc
