#include "mesh_validate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace giv::enc {
namespace {

TriMesh tetra(double dx = 0) {
  TriMesh m;
  m.V = {{dx, 0, 0}, {dx + 1, 0, 0}, {dx, 1, 0}, {dx, 0, 1}};
  m.F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

void append(TriMesh* a, const TriMesh& b) {
  const int off = static_cast<int>(a->V.size());
  a->V.insert(a->V.end(), b.V.begin(), b.V.end());
  for (auto f : b.F) a->F.push_back({f[0] + off, f[1] + off, f[2] + off});
}

TriMesh torus(int n, int m) {
  TriMesh t;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * i / n, v = 2 * M_PI * j / m;
      t.V.push_back(
          {(2 + std::cos(v)) * std::cos(u), (2 + std::cos(v)) * std::sin(u), std::sin(v)});
    }
  }
  auto id = [&](int i, int j) { return ((i + n) % n) * m + (j + m) % m; };
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < m; ++j) {
      t.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      t.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  }
  return t;
}

bool mentions(const Status& s, const std::string& what) {
  return s.message().find(what) != std::string::npos;
}

TEST(MeshValidate, CleanClosedMeshPasses) {
  ValidationReport r;
  TriMesh out;
  const Status s = validate_mesh(tetra(), "t.ply", {}, &out, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.euler, 2);
  EXPECT_EQ(r.boundary_loops, 0);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(out.F.size(), 4u);
}

TEST(MeshValidate, Genus) {
  ValidationReport r;
  ASSERT_TRUE(validate_mesh(torus(8, 6), "torus", {}, nullptr, &r).is_ok());
  EXPECT_EQ(r.genus, 1);
  EXPECT_EQ(r.euler, 0);
}

TEST(MeshValidate, Empty) {
  TriMesh m;
  const Status s = validate_mesh(m, "empty.obj", {}, nullptr);
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_TRUE(mentions(s, "empty.obj"));
  EXPECT_TRUE(mentions(s, "empty"));
  m.V = {{0, 0, 0}};
  EXPECT_TRUE(mentions(validate_mesh(m, "x", {}, nullptr), "no faces"));
}

TEST(MeshValidate, NonFinite) {
  TriMesh m = tetra();
  m.V[2][1] = std::numeric_limits<double>::quiet_NaN();
  m.V[3][0] = std::numeric_limits<double>::infinity();
  ValidationReport r;
  const Status s = validate_mesh(m, "nan.ply", {}, nullptr, &r);
  EXPECT_FALSE(s.is_ok());
  EXPECT_EQ(r.nonfinite_vertices, 2);
  EXPECT_TRUE(mentions(s, "nan.ply"));
  EXPECT_TRUE(mentions(s, "NaN"));
}

TEST(MeshValidate, BadIndex) {
  TriMesh m = tetra();
  m.F[0][1] = 7;
  EXPECT_TRUE(mentions(validate_mesh(m, "x", {}, nullptr), "out-of-range"));
}

TEST(MeshValidate, DegenerateAndDuplicateFaces) {
  TriMesh m = tetra();
  m.F.push_back({1, 1, 2});  // repeated index
  m.F.push_back({3, 2, 1});  // same vertex set as face 3, opposite orientation
  ValidationReport r;
  TriMesh out;
  const Status s = validate_mesh(m, "d.ply", {}, &out, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.degenerate_faces, 1);
  EXPECT_EQ(r.duplicate_faces, 1);
  EXPECT_EQ(out.F.size(), 4u);
  EXPECT_EQ(r.genus, 0);
  ASSERT_FALSE(r.warnings.empty());

  ValidationOptions strict;
  strict.drop_degenerate_faces = false;
  const Status s2 = validate_mesh(m, "d.ply", strict, nullptr, &r);
  EXPECT_FALSE(s2.is_ok());
  EXPECT_TRUE(mentions(s2, "degenerate"));
  EXPECT_TRUE(mentions(s2, "duplicate"));
}

TEST(MeshValidate, NonManifoldEdge) {
  TriMesh m = tetra();
  m.V.push_back({0.5, -1, 0.5});
  m.F.push_back({0, 1, 4});  // third face on edge (0,1)
  ValidationReport r;
  const Status s = validate_mesh(m, "nme.off", {}, nullptr, &r);
  EXPECT_FALSE(s.is_ok());
  EXPECT_GE(r.nonmanifold_edges, 1);
  EXPECT_TRUE(mentions(s, "non-manifold edge"));
  EXPECT_TRUE(mentions(s, "nme.off"));
}

TEST(MeshValidate, NonManifoldVertex) {
  // Two closed tetrahedra sharing one vertex: a bow-tie vertex.
  TriMesh m = tetra();
  TriMesh b = tetra(2);
  const int off = 4;
  m.V.insert(m.V.end(), b.V.begin() + 1, b.V.end());
  for (auto f : b.F) {
    std::array<int, 3> g;
    for (int c = 0; c < 3; ++c) g[c] = f[c] == 0 ? 1 : f[c] - 1 + off;  // b's vertex 0 := m's 1
    m.F.push_back(g);
  }
  m.V[1] = {1, 0, 0};
  ValidationReport r;
  ValidationOptions o;
  o.keep_largest_component = false;
  const Status s = validate_mesh(m, "bowtie", o, nullptr, &r);
  EXPECT_FALSE(s.is_ok());
  EXPECT_GE(r.nonmanifold_vertices, 1);
  EXPECT_TRUE(mentions(s, "non-manifold vert")) << s.message();
  EXPECT_TRUE(mentions(s, "2 components")) << s.message();
  // Keeping one of the two pieces removes the bow tie.
  o.keep_largest_component = true;
  TriMesh out;
  ASSERT_TRUE(validate_mesh(m, "bowtie", o, &out, &r).is_ok());
  EXPECT_EQ(out.F.size(), 4u);
  EXPECT_EQ(r.nonmanifold_vertices, 0);
}

TEST(MeshValidate, OpenBoundaries) {
  TriMesh m = torus(8, 6);
  m.F.erase(m.F.begin());       // one hole
  m.F.erase(m.F.begin() + 20);  // a second, separate hole
  ValidationReport r;
  const Status s = validate_mesh(m, "open.ply", {}, nullptr, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.boundary_loops, 2);
  EXPECT_EQ(r.boundary_edges, 6);
  EXPECT_EQ(r.genus, 1);
  EXPECT_NE(r.summary("open.ply").find("2 boundary loops"), std::string::npos);
  ValidationOptions closed;
  closed.allow_open = false;
  const Status s2 = validate_mesh(m, "open.ply", closed, nullptr, &r);
  EXPECT_FALSE(s2.is_ok());
  EXPECT_TRUE(mentions(s2, "2 boundary loops"));
}

TEST(MeshValidate, ComponentsAndKeepLargest) {
  TriMesh m = tetra();
  append(&m, torus(8, 6));
  append(&m, tetra(10));
  ValidationReport r;
  const Status s = validate_mesh(m, "multi.ply", {}, nullptr, &r);
  EXPECT_FALSE(s.is_ok());
  EXPECT_TRUE(mentions(s, "3 components (faces: 96, 4, 4)")) << s.message();
  ASSERT_EQ(r.component_faces.size(), 3u);

  ValidationOptions o;
  o.keep_largest_component = true;
  TriMesh out;
  const Status s2 = validate_mesh(m, "multi.ply", o, &out, &r);
  ASSERT_TRUE(s2.is_ok()) << s2.message();
  EXPECT_EQ(out.F.size(), 96u);
  EXPECT_EQ(out.V.size(), 48u);
  EXPECT_EQ(r.dropped_components, 2);
  EXPECT_EQ(r.dropped_faces, 8);
  EXPECT_EQ(r.dropped_vertices, 8);
  EXPECT_EQ(r.genus, 1);
  // Kept vertices keep their positions.
  EXPECT_NEAR(out.V[0][0], 3.0, 1e-12);
}

}  // namespace
}  // namespace giv::enc
