// Longest-edge refinement: the vertex count reached, the topology, orientation and surface kept.
#include "mesh_refine.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>

#include "feature_test_meshes.hpp"
#include "mesh_topology.hpp"

namespace giv::enc {
namespace {
using namespace testmesh;

double area(const TriMesh& m) {
  double a = 0;
  for (const auto& f : m.F) a += 0.5 * (m.V[f[1]] - m.V[f[0]]).cross(m.V[f[2]] - m.V[f[0]]).norm();
  return a;
}

Eigen::Vector3d area_vector(const TriMesh& m) {  // sum of oriented face areas
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  for (const auto& f : m.F) s += (m.V[f[1]] - m.V[f[0]]).cross(m.V[f[2]] - m.V[f[0]]);
  return s;
}

double max_edge(const TriMesh& m) {
  double l = 0;
  for (const auto& f : m.F)
    for (int k = 0; k < 3; ++k) l = std::max(l, (m.V[f[k]] - m.V[f[(k + 1) % 3]]).norm());
  return l;
}

// Volume enclosed by a closed mesh (divergence theorem): kept only if the new vertices stay on the
// old faces and the orientation is kept.
double volume(const TriMesh& m) {
  double v = 0;
  for (const auto& f : m.F) v += m.V[f[0]].dot(m.V[f[1]].cross(m.V[f[2]])) / 6.0;
  return v;
}

TEST(MeshRefine, ClosedMeshKeepsTopologyAndSurface) {
  const TriMesh in = icosphere(1);  // 42 vertices
  TriMesh m = in;
  const int splits = refine_longest_edges(&m, 1000);
  EXPECT_EQ(splits, 1000 - int(in.V.size()));
  EXPECT_EQ(int(m.V.size()), 1000);  // one vertex per split
  EXPECT_EQ(int(m.F.size()), int(in.F.size()) + 2 * splits);
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  EXPECT_TRUE(t.is_manifold());
  EXPECT_TRUE(t.is_closed());
  EXPECT_TRUE(t.inconsistent_edges.empty());
  EXPECT_EQ(t.genus(), 0);
  EXPECT_NEAR(area(m), area(in), 1e-9 * area(in));
  EXPECT_NEAR(volume(m), volume(in), 1e-9 * volume(in));
  // Longest first: the edges end up about sqrt(1000/42) times shorter.
  EXPECT_LT(max_edge(m), 0.35 * max_edge(in));
}

TEST(MeshRefine, TorusKeepsGenus) {
  TriMesh m = torus(12, 6);
  refine_longest_edges(&m, 600);
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  EXPECT_TRUE(t.is_manifold());
  EXPECT_TRUE(t.is_closed());
  EXPECT_EQ(t.genus(), 1);
}

TEST(MeshRefine, OpenMeshSplitsBoundaryEdges) {
  // A sphere with a cap removed: boundary edges have one face.
  const TriMesh in =
      remove_faces(icosphere(2), [](const Eigen::Vector3d& c) { return c.z() > 0.6; });
  TriMesh m = in;
  refine_longest_edges(&m, 2000);
  MeshTopology t0, t;
  ASSERT_TRUE(build_topology(in, &t0).is_ok());
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  EXPECT_TRUE(t.is_manifold());
  ASSERT_EQ(t.boundary_loops.size(), 1u);
  EXPECT_GT(t.boundary_edges.size(), t0.boundary_edges.size());
  EXPECT_EQ(t.genus(), 0);
  EXPECT_NEAR(area(m), area(in), 1e-9 * area(in));
  EXPECT_LT((area_vector(m) - area_vector(in)).norm(), 1e-9 * area(in));
}

// The reported midpoints rebuild every added vertex from the input, bit for bit: a later frame
// with the same faces is refined the same way from its own positions (the encoder's held map).
TEST(MeshRefine, MidpointsRebuildTheAddedVertices) {
  TriMesh m = icosphere(1);
  const size_t given = m.V.size();
  std::vector<std::array<int, 2>> mid;
  const int splits = refine_longest_edges(&m, 300, &mid);
  ASSERT_EQ(size_t(splits), mid.size());
  ASSERT_EQ(m.V.size(), given + mid.size());
  std::vector<Eigen::Vector3d> rebuilt(m.V.begin(), m.V.begin() + long(given));
  for (const auto& [a, b] : mid) {
    ASSERT_GE(a, 0);
    ASSERT_LT(size_t(a), rebuilt.size());
    ASSERT_LT(size_t(b), rebuilt.size());
    rebuilt.push_back(0.5 * (rebuilt[size_t(a)] + rebuilt[size_t(b)]));
  }
  EXPECT_EQ(rebuilt, m.V);
  TriMesh fine = icosphere(2);
  EXPECT_EQ(refine_longest_edges(&fine, 100, &mid), 0);
  EXPECT_TRUE(mid.empty());
}

TEST(MeshRefine, FineMeshUntouchedAndDeterministic) {
  TriMesh m = icosphere(2);  // 162 vertices
  const TriMesh in = m;
  EXPECT_EQ(refine_longest_edges(&m, 162), 0);
  EXPECT_EQ(m.V, in.V);
  EXPECT_EQ(m.F, in.F);
  TriMesh a = in, b = in;
  refine_longest_edges(&a, 777);
  refine_longest_edges(&b, 777);
  EXPECT_EQ(a.V, b.V);
  EXPECT_EQ(a.F, b.F);
}

}  // namespace
}  // namespace giv::enc
