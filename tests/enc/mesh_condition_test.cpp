#include "mesh_condition.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "mesh_topology.hpp"
#include "mesh_validate.hpp"
#include "test_data.hpp"

namespace giv::enc {
namespace {

// An octahedron: closed, genus 0, consistently oriented (outward).
TriMesh octahedron() {
  TriMesh m;
  m.V = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  m.F = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4}, {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  return m;
}

// The octahedron as an atlas would store it: every face its own island with its own three
// vertices, so that every edge is a seam of duplicated vertices.
TriMesh soup(const TriMesh& m) {
  TriMesh s;
  for (const auto& f : m.F) {
    const int b = static_cast<int>(s.V.size());
    for (int v : f) s.V.push_back(m.V[v]);
    s.F.push_back({b, b + 1, b + 2});
  }
  return s;
}

MeshTopology topo_of(const TriMesh& m) {
  MeshTopology t;
  EXPECT_TRUE(build_topology(m, &t).is_ok());
  return t;
}

TEST(MeshCondition, CleanMeshPassesUnchanged) {
  const TriMesh m = octahedron();
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "oct", ConditionOptions(), &out, &r).is_ok());
  EXPECT_FALSE(r.changed()) << r.summary();
  EXPECT_EQ(out.V, m.V);
  EXPECT_EQ(out.F, m.F);
}

TEST(MeshCondition, AtlasIslandsAreWeldedIntoOnePiece) {
  const TriMesh s = soup(octahedron());
  ASSERT_EQ(topo_of(s).components.size(), 8u);
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(s, "soup", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.welded_vertices, 24 - 6);
  const MeshTopology t = topo_of(out);
  EXPECT_EQ(t.components.size(), 1u);
  EXPECT_TRUE(t.is_manifold());
  EXPECT_TRUE(t.is_closed());
  EXPECT_EQ(t.genus(), 0);
  // Without conditioning the islands stay apart and validation refuses them.
  ConditionOptions off;
  off.weld = false;
  ASSERT_TRUE(condition_mesh(s, "soup", off, &out, &r).is_ok());
  EXPECT_EQ(topo_of(out).components.size(), 8u);
}

TEST(MeshCondition, NearCoincidentVerticesNeedTheTolerance) {
  TriMesh s = soup(octahedron());
  for (size_t v = 0; v < s.V.size(); ++v) s.V[v] += Eigen::Vector3d(1e-6 * double(v % 3), 0, 0);
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(s, "soup", ConditionOptions(), &out, &r).is_ok());
  EXPECT_GT(topo_of(out).components.size(), 1u);
  ConditionOptions o;
  o.weld_tolerance = 1e-5;  // of the diagonal (2 * sqrt(2))
  ASSERT_TRUE(condition_mesh(s, "soup", o, &out, &r).is_ok());
  EXPECT_EQ(topo_of(out).components.size(), 1u);
  EXPECT_TRUE(topo_of(out).is_closed());
}

TEST(MeshCondition, InteriorCoincidentVerticesAreNotWelded) {
  // Two octahedra touching at one vertex, each closed: their coincident vertices are interior, so
  // welding them would pinch the two into a non-manifold vertex.
  TriMesh m = octahedron();
  TriMesh b = octahedron();
  const int n = static_cast<int>(m.V.size());
  for (auto& p : b.V) m.V.push_back(p + Eigen::Vector3d(2, 0, 0));
  for (const auto& f : b.F) m.F.push_back({f[0] + n, f[1] + n, f[2] + n});
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "two", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.welded_vertices, 0);
  EXPECT_EQ(out.F, m.F);
}

TEST(MeshCondition, BowtieVertexIsSplit) {
  // Two triangles sharing only vertex 0.
  TriMesh m;
  m.V = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {-1, 0, 0}, {-1, -1, 0}};
  m.F = {{0, 1, 2}, {0, 3, 4}};
  ASSERT_FALSE(topo_of(m).is_manifold());
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "bowtie", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.split_vertices, 1);
  ASSERT_EQ(out.V.size(), 6u);
  EXPECT_EQ(out.V[5], m.V[0]);
  EXPECT_TRUE(topo_of(out).is_manifold());
}

TEST(MeshCondition, NonManifoldEdgeKeepsTwoFaces) {
  // Three fins on the edge (0, 1).
  TriMesh m;
  m.V = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.F = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  ASSERT_EQ(topo_of(m).nonmanifold_edges.size(), 1u);
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "fins", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.nonmanifold_edges, 1);
  const MeshTopology t = topo_of(out);
  EXPECT_TRUE(t.is_manifold());
  EXPECT_EQ(out.F.size(), 3u);
  // The first two faces stay glued along the edge; the third is its own piece.
  EXPECT_EQ(t.components.size(), 2u);
  ValidationOptions vo;
  vo.keep_largest_component = true;
  EXPECT_TRUE(validate_mesh(out, "fins", vo, nullptr).is_ok());
}

TEST(MeshCondition, FlippedFacesAreReoriented) {
  TriMesh m = octahedron();
  std::swap(m.F[3][1], m.F[3][2]);
  std::swap(m.F[6][0], m.F[6][1]);
  ASSERT_FALSE(topo_of(m).is_manifold());
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "oct", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.flipped_faces, 2);  // the minority flips, not the other six
  EXPECT_TRUE(topo_of(out).is_manifold());
  for (int f : {0, 1, 2, 4, 5, 7}) EXPECT_EQ(out.F[f], m.F[f]);
  // Off: the defect stays for validation to report.
  ConditionOptions off;
  off.orient = false;
  ASSERT_TRUE(condition_mesh(m, "oct", off, &out, &r).is_ok());
  EXPECT_FALSE(topo_of(out).is_manifold());
  EXPECT_FALSE(validate_mesh(out, "oct", ValidationOptions(), nullptr).is_ok());
}

TEST(MeshCondition, MoebiusStripIsCutWhereOrientationConflicts) {
  // A strip of 2k triangles whose ends are glued with a half twist.
  const int k = 6;
  TriMesh m;
  for (int i = 0; i < k; ++i) {
    const double a = 2 * M_PI * i / k;
    m.V.push_back({std::cos(a), std::sin(a), -0.2});
    m.V.push_back({std::cos(a), std::sin(a), 0.2});
  }
  for (int i = 0; i < k; ++i) {
    const int a0 = 2 * i, a1 = 2 * i + 1;
    int b0 = 2 * ((i + 1) % k), b1 = b0 + 1;
    if (i == k - 1) std::swap(b0, b1);  // the half twist
    m.F.push_back({a0, b0, a1});
    m.F.push_back({a1, b0, b1});
  }
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "moebius", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.orientation_cuts, 1);
  const MeshTopology t = topo_of(out);
  EXPECT_TRUE(t.is_manifold());
  EXPECT_EQ(t.components.size(), 1u);
}

TEST(MeshCondition, DegenerateAndDuplicateFacesAfterWelding) {
  TriMesh m = octahedron();
  m.F.push_back(m.F[0]);       // duplicate
  m.F.push_back({{1, 1, 2}});  // degenerate
  TriMesh out;
  ConditionReport r;
  ASSERT_TRUE(condition_mesh(m, "oct", ConditionOptions(), &out, &r).is_ok());
  EXPECT_EQ(r.duplicate_faces, 1);
  EXPECT_EQ(r.degenerate_faces, 1);
  EXPECT_EQ(out.F, octahedron().F);
}

TEST(MeshCondition, BadInputIsReportedNotConditioned) {
  TriMesh m = octahedron();
  m.F.push_back({0, 1, 17});
  TriMesh out;
  EXPECT_EQ(condition_mesh(m, "bad.ply", ConditionOptions(), &out, nullptr).code(),
            StatusCode::kBadMesh);
  m = octahedron();
  m.V[0][1] = std::nan("");
  EXPECT_EQ(condition_mesh(m, "bad.ply", ConditionOptions(), &out, nullptr).code(),
            StatusCode::kBadMesh);
}

// Real capture: tvmc-dancer as stored is 12-39 atlas islands per frame; conditioned, every frame
// is one piece that validation takes with its default options.
TEST(MeshCondition, RealCaptureBecomesOnePiece) {
  const std::string dir = testdata::data_dir() + "/tvmc-dancer";
  std::vector<TriMesh> in;
  if (!testdata::read_frames(dir, 0, 3, &in)) GTEST_SKIP() << "no data in " << dir;
  for (size_t k = 0; k < in.size(); ++k) {
    ASSERT_GT(topo_of(in[k]).components.size(), 10u) << "frame " << k << " is no longer atlased";
    TriMesh out;
    ConditionReport r;
    ASSERT_TRUE(condition_mesh(in[k], "dancer", ConditionOptions(), &out, &r).is_ok());
    EXPECT_GT(r.welded_vertices, 500) << r.summary();
    ValidationReport vr;
    TriMesh valid;
    EXPECT_TRUE(validate_mesh(out, "dancer", ValidationOptions(), &valid, &vr).is_ok())
        << vr.summary("dancer");
    EXPECT_EQ(vr.component_faces.size(), 1u);
    EXPECT_GT(valid.V.size(), 19000u);
  }
}

}  // namespace
}  // namespace giv::enc
