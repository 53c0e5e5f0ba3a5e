#include "cut_open.hpp"

#include <gtest/gtest.h>

#include <set>

#include "chart_test_util.hpp"

namespace giv::enc {
namespace {

using namespace charttest;

int euler(const CutMesh& m) {
  std::set<std::pair<int, int>> edges;
  std::set<int> verts;
  for (const auto& f : m.F)
    for (int c = 0; c < 3; ++c) {
      edges.insert(std::minmax(f[c], f[(c + 1) % 3]));
      verts.insert(f[c]);
    }
  return int(verts.size()) - int(edges.size()) + int(m.F.size());
}

// Vertices whose one-ring is open (they lie on the disk boundary).
std::set<int> boundary_vertices(const CutMesh& m) {
  std::map<std::pair<int, int>, int> he;
  for (const auto& f : m.F)
    for (int c = 0; c < 3; ++c) ++he[{f[c], f[(c + 1) % 3]}];
  std::set<int> out;
  for (const auto& [e, n] : he)
    if (!he.count({e.second, e.first})) out.insert(e.first), out.insert(e.second);
  return out;
}

CutGraph sphere_cut(const TriMesh& m) {
  return tree_cut(m, extreme_vertex(m, {0, -1, 0}),
                  {extreme_vertex(m, {0, 1, 0}), extreme_vertex(m, {1, 0.2, 0}),
                   extreme_vertex(m, {-1, 0.2, 0}), extreme_vertex(m, {0, 0.3, 1})});
}

TEST(CutOpen, TreeCountsOnIcosphere) {
  const TriMesh m = icosphere(3);
  const CutGraph g = sphere_cut(m);
  ASSERT_GE(g.paths.size(), 4u);
  CutOpenResult r;
  ASSERT_TRUE(cut_open(m, g, &r).is_ok());
  int ec = 0;
  std::set<int> vc;
  for (const auto& p : g.paths) {
    ec += int(p.vertices.size()) - 1;
    vc.insert(p.vertices.begin(), p.vertices.end());
  }
  EXPECT_EQ(r.cut_edges, ec);
  EXPECT_EQ(int(r.mesh.V.size()), int(m.V.size()) + 2 * ec - int(vc.size()));
  EXPECT_EQ(int(r.mesh.V.size()), int(m.V.size()) + ec - 1);  // a tree: |V_C| = |E_C| + 1
  EXPECT_EQ(r.added_vertices, ec - 1);
  EXPECT_EQ(euler(r.mesh), 1);
  const std::set<int> bnd = boundary_vertices(r.mesh);
  EXPECT_EQ(int(bnd.size()), 2 * ec);

  // The walk: every path twice in opposite directions, starting with path 0 forward at a centre
  // copy; consecutive segments share their node vertex; segments cover exactly the boundary.
  ASSERT_EQ(r.segments.size(), 2 * g.paths.size());
  EXPECT_EQ(r.segments[0].path, 0);
  EXPECT_FALSE(r.segments[0].reversed);
  EXPECT_EQ(r.mesh.orig[r.segments[0].verts[0]], g.nodes[0].vertex);
  std::map<int, int> fwd, rev;
  std::set<int> walked;
  for (size_t i = 0; i < r.segments.size(); ++i) {
    const auto& s = r.segments[i];
    const auto& pv = g.paths[s.path].vertices;
    ++(s.reversed ? rev : fwd)[s.path];
    ASSERT_EQ(s.verts.size(), pv.size());
    for (size_t k = 0; k < pv.size(); ++k) {
      EXPECT_EQ(r.mesh.orig[s.verts[k]], s.reversed ? pv[pv.size() - 1 - k] : pv[k]);
      walked.insert(s.verts[k]);
    }
    EXPECT_DOUBLE_EQ(s.frac.front(), s.reversed ? 1.0 : 0.0);
    EXPECT_DOUBLE_EQ(s.frac.back(), s.reversed ? 0.0 : 1.0);
    EXPECT_EQ(s.verts.back(), r.segments[(i + 1) % r.segments.size()].verts.front());
  }
  for (size_t p = 0; p < g.paths.size(); ++p) {
    EXPECT_EQ(fwd[int(p)], 1);
    EXPECT_EQ(rev[int(p)], 1);
  }
  EXPECT_EQ(walked, bnd);
  // Faces keep their original vertices and orientation.
  for (size_t f = 0; f < m.F.size(); ++f)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(r.mesh.orig[r.mesh.F[f][c]], m.F[f][c]);
}

TEST(CutOpen, ShortSlits) {
  const TriMesh m = icosphere(1);
  const int a = m.F[0][0], b = m.F[0][1], c = m.F[0][2];
  CutGraph g;
  g.nodes = {{a, 0, 0}, {b, 1, 1}};
  g.paths = {CutGraph::Path{0, 1, {a, b}, false}};
  CutOpenResult r;
  // One edge between two tips: rejected (the corner table could not tell its sides apart).
  EXPECT_EQ(cut_open(m, g, &r).code(), StatusCode::kInvalidArgument);
  // Two edges: the middle vertex is duplicated, the tips are not.
  g.nodes = {{a, 0, 0}, {c, 1, 1}};
  g.paths = {CutGraph::Path{0, 1, {a, b, c}, false}};
  ASSERT_TRUE(cut_open(m, g, &r).is_ok());
  EXPECT_EQ(r.mesh.V.size(), m.V.size() + 1);
  EXPECT_EQ(euler(r.mesh), 1);
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_FALSE(r.segments[0].reversed);
  EXPECT_TRUE(r.segments[1].reversed);
  EXPECT_EQ(boundary_vertices(r.mesh).size(), 4u);
}

TEST(CutOpen, HoleBoundaryGetsNoMate) {
  std::vector<int> ring;
  int attach = -1;
  const TriMesh m = holed_sphere(3, {0, 0, 1}, &ring);
  CutGraph g = holed_sphere_cut(m, ring, &attach);

  CutOpenResult r;
  const Status s = cut_open(m, g, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(euler(r.mesh), 1);
  int hole_segments = 0;
  for (const auto& seg : r.segments) hole_segments += seg.path == int(g.paths.size()) - 1;
  EXPECT_EQ(hole_segments, 1);
  EXPECT_EQ(r.segments.size(), 2 * (g.paths.size() - 1) + 1);
  // Tree vertices off the hole get d-1 copies, the attachment vertex (already open) gets d.
  std::map<int, int> tree_degree;
  for (size_t p = 0; p + 1 < g.paths.size(); ++p) {
    const auto& pv = g.paths[p].vertices;
    for (size_t k = 0; k + 1 < pv.size(); ++k) ++tree_degree[pv[k]], ++tree_degree[pv[k + 1]];
  }
  int added = 0;
  for (auto [v, d] : tree_degree) added += v == attach ? d : d - 1;
  EXPECT_EQ(r.added_vertices, added);

  // Without the hole path the cut graph does not cover the open boundary.
  g.paths.pop_back();
  EXPECT_EQ(cut_open(m, g, &r).code(), StatusCode::kInvalidArgument);
}

TEST(CutOpen, RejectsInconsistentCutGraphs) {
  const TriMesh m = icosphere(2);
  CutGraph g = sphere_cut(m);
  CutOpenResult r;
  CutGraph bad = g;
  bad.paths[0].vertices.back() = bad.paths[0].vertices.front();  // does not end at its node
  EXPECT_EQ(cut_open(m, bad, &r).code(), StatusCode::kInvalidArgument);
  bad = g;
  // Two non-adjacent vertices: not an edge of the mesh.
  const int far = extreme_vertex(m, {0, 1, 0}), near = extreme_vertex(m, {0, -1, 0});
  bad.nodes = {{near, 0, 0}, {far, 1, 1}};
  bad.paths.resize(1);
  bad.paths[0] = CutGraph::Path{0, 1, {near, far}, false};
  EXPECT_EQ(cut_open(m, bad, &r).code(), StatusCode::kInvalidArgument);
  // A closed loop on a sphere cuts it in two: not a disk.
  bad = g;
  const auto& f = m.F[0];
  bad.nodes = {{f[0], 0, 0}};
  bad.paths.resize(1);
  bad.paths[0] = CutGraph::Path{0, 0, {f[0], f[1], f[2], f[0]}, false};
  EXPECT_EQ(cut_open(m, bad, &r).code(), StatusCode::kInvalidArgument);
}

TEST(CutOpen, EditorSplitsKeepOrientationAndChordsGo) {
  const TriMesh m = icosphere(2);
  CutOpenResult r;
  ASSERT_TRUE(cut_open(m, sphere_cut(m), &r).is_ok());
  CutMesh cm = r.mesh;
  std::vector<char> on_boundary(cm.V.size(), 0);
  for (const auto& s : r.segments)
    for (int v : s.verts) on_boundary[v] = 1;
  auto vector_area = [](const CutMesh& c) {
    Eigen::Vector3d a = Eigen::Vector3d::Zero();
    for (const auto& f : c.F) a += (c.V[f[1]] - c.V[f[0]]).cross(c.V[f[2]] - c.V[f[0]]);
    return a;
  };
  const Eigen::Vector3d before = vector_area(cm);
  const size_t faces_before = cm.F.size();
  const int splits = split_boundary_chords(&cm, on_boundary);
  EXPECT_EQ(cm.F.size(), faces_before + 2 * size_t(splits));
  EXPECT_LT((vector_area(cm) - before).norm(), 1e-12);  // midpoint splits: same surface
  EXPECT_EQ(euler(cm), 1);
  int ears = 0;
  for (const auto& f : cm.F) {
    auto bnd = [&](int v) { return v < int(on_boundary.size()) && on_boundary[v]; };
    ears += bnd(f[0]) && bnd(f[1]) && bnd(f[2]);
  }
  EXPECT_EQ(ears, 0);
  // A boundary edge split touches one face.
  CutMeshEditor ed(&cm);
  const int a = r.segments[0].verts[0], b = r.segments[0].verts[1];
  EXPECT_EQ(ed.edge_face_count(a, b), 1);
  const size_t nf = cm.F.size();
  EXPECT_GE(ed.split_edge(a, b, 0.5 * (cm.V[a] + cm.V[b])), 0);
  EXPECT_EQ(cm.F.size(), nf + 1);
  EXPECT_EQ(ed.split_edge(a, b, cm.V[a]), -1);  // no longer an edge
}

}  // namespace
}  // namespace giv::enc
