#include <gtest/gtest.h>

#include "feature_test_meshes.hpp"
#include "mesh_topology.hpp"

namespace giv::enc {
namespace {

TEST(MeshTopology, IcosphereIsClosedGenus0) {
  const TriMesh m = testmesh::icosphere(2);
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  EXPECT_EQ(t.edges.size(), m.F.size() * 3 / 2);
  EXPECT_EQ(t.euler(), 2);
  EXPECT_EQ(t.genus(), 0);
  EXPECT_TRUE(t.is_closed());
  EXPECT_TRUE(t.is_manifold());
  EXPECT_EQ(t.components.size(), 1u);
  EXPECT_TRUE(t.duplicate_faces.empty());
  EXPECT_TRUE(t.degenerate_faces.empty());
  // Corner table: adjacency is symmetric and face_edge agrees with the vertices.
  for (size_t f = 0; f < m.F.size(); ++f) {
    for (int i = 0; i < 3; ++i) {
      const int g = t.face_adj[f][i];
      ASSERT_GE(g, 0);
      const int e = t.face_edge[f][i];
      EXPECT_EQ(e, t.find_edge(m.F[f][(i + 1) % 3], m.F[f][(i + 2) % 3]));
      int back = 0;
      for (int k = 0; k < 3; ++k) back += t.face_adj[g][k] == static_cast<int>(f);
      EXPECT_EQ(back, 1);
    }
  }
  // One-rings: 12 valence-5 vertices, the rest valence 6, sorted neighbours.
  int val5 = 0;
  for (int v = 0; v < t.num_vertices; ++v) {
    val5 += t.degree(v) == 5;
    for (int k = t.ring_begin[v] + 1; k < t.ring_begin[v + 1]; ++k) {
      EXPECT_LT(t.ring_vertex[k - 1], t.ring_vertex[k]);
    }
  }
  EXPECT_EQ(val5, 12);
}

TEST(MeshTopology, TorusGenus1) {
  MeshTopology t;
  ASSERT_TRUE(build_topology(testmesh::torus(24, 12), &t).is_ok());
  EXPECT_EQ(t.euler(), 0);
  EXPECT_EQ(t.genus(), 1);
}

TEST(MeshTopology, OpenMeshBoundaryLoops) {
  // Sphere with two polar caps removed: an annulus, genus 0 with 2 ordered boundary loops.
  const TriMesh m = testmesh::remove_faces(
      testmesh::icosphere(3), [](const Eigen::Vector3d& c) { return std::abs(c.z()) > 0.8; });
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  EXPECT_EQ(t.components[0].num_boundary_loops, 2);
  EXPECT_EQ(t.genus(), 0);
  EXPECT_EQ(t.euler(), 0);
  size_t total = 0;
  for (size_t k = 0; k < t.boundary_loops.size(); ++k) {
    const auto& loop = t.boundary_loops[k];
    total += loop.size();
    ASSERT_EQ(loop.size(), t.boundary_loop_edges[k].size());
    for (size_t i = 0; i < loop.size(); ++i) {
      const int e = t.find_edge(loop[i], loop[(i + 1) % loop.size()]);
      EXPECT_EQ(e, t.boundary_loop_edges[k][i]);
      EXPECT_EQ(t.edges[e].num_faces, 1);
    }
  }
  EXPECT_EQ(total, t.boundary_edges.size());
}

TEST(MeshTopology, DefectsAreReported) {
  TriMesh m = testmesh::icosphere(1);
  const int n = static_cast<int>(m.V.size());
  m.F.push_back(m.F[0]);                    // duplicate face -> edges with 3 faces
  m.F.push_back({0, 0, 1});                 // degenerate (repeated index)
  m.V.push_back(Eigen::Vector3d(5, 5, 5));  // isolated vertex
  // A second component touching the sphere at vertex 3 only (a "bow-tie" vertex).
  m.V.push_back(Eigen::Vector3d(3, 0, 0));
  m.V.push_back(Eigen::Vector3d(3, 1, 0));
  m.F.push_back({3, n + 1, n + 2});
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  EXPECT_EQ(t.duplicate_faces.size(), 1u);
  EXPECT_EQ(t.degenerate_faces.size(), 1u);
  EXPECT_EQ(t.nonmanifold_edges.size(), 3u);
  EXPECT_EQ(t.isolated_vertices.size(), 1u);
  EXPECT_FALSE(t.is_manifold());
  bool v3 = false;
  for (int v : t.nonmanifold_vertices) v3 |= v == 3;
  EXPECT_TRUE(v3);
  EXPECT_EQ(t.genus(), -1);
}

TEST(MeshTopology, ComponentsAndBadIndices) {
  TriMesh a = testmesh::icosphere(1), b = testmesh::icosphere(1);
  const int n = static_cast<int>(a.V.size());
  for (auto& p : b.V) a.V.push_back(p + Eigen::Vector3d(3, 0, 0));
  for (auto f : b.F) a.F.push_back({f[0] + n, f[1] + n, f[2] + n});
  MeshTopology t;
  ASSERT_TRUE(build_topology(a, &t).is_ok());
  EXPECT_EQ(t.components.size(), 2u);
  EXPECT_EQ(t.euler(), 4);
  EXPECT_EQ(t.genus(), -1);
  EXPECT_EQ(t.components[1].genus, 0);

  a.F.push_back({0, 1, 1000});
  EXPECT_EQ(build_topology(a, &t).code(), StatusCode::kBadMesh);
  TriMesh c = testmesh::icosphere(0);
  c.V[2].x() = NAN;
  EXPECT_EQ(build_topology(c, &t).code(), StatusCode::kBadMesh);
  EXPECT_TRUE(build_topology(TriMesh{}, &t).is_ok());
  EXPECT_EQ(t.euler(), 0);
}

}  // namespace
}  // namespace giv::enc
