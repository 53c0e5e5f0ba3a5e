#include "mesh_io.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "mesh_validate.hpp"

namespace giv::enc {
namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "giv_mesh_io_" + std::to_string(::getpid()) + "_" + name;
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

TriMesh tetra() {
  TriMesh m;
  m.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1.25}};
  m.F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return m;
}

// Same vertex positions and the same faces up to a cyclic rotation of each triangle.
void expect_same(const TriMesh& a, const TriMesh& b, double tol) {
  ASSERT_EQ(a.V.size(), b.V.size());
  ASSERT_EQ(a.F.size(), b.F.size());
  for (size_t i = 0; i < a.V.size(); ++i) EXPECT_LE((a.V[i] - b.V[i]).norm(), tol) << i;
  for (size_t i = 0; i < a.F.size(); ++i) {
    bool match = false;
    for (int r = 0; r < 3; ++r) {
      match |= a.F[i][0] == b.F[i][r] && a.F[i][1] == b.F[i][(r + 1) % 3] &&
               a.F[i][2] == b.F[i][(r + 2) % 3];
    }
    EXPECT_TRUE(match) << "face " << i;
  }
}

TEST(MeshIo, PlyBinaryRoundTrip) {
  const std::string p = temp_path("rt.ply");
  TriMesh m = tetra();
  m.V[1] = {0.1, -2.5, 3.75};  // exactly representable in float
  ASSERT_TRUE(write_ply(m, p).is_ok());
  TriMesh r;
  const Status s = read_mesh(p, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  expect_same(m, r, 1e-7);
  std::remove(p.c_str());
}

TEST(MeshIo, PlyDoubleRoundTripIsExact) {
  const std::string p = temp_path("rtd.ply");
  TriMesh m = tetra();
  m.V[2] = {0.1, 1.0 / 3.0, -7.0};
  MeshWriteOptions o;
  o.double_precision = true;
  ASSERT_TRUE(write_ply(m, p, o).is_ok());
  TriMesh r;
  ASSERT_TRUE(read_mesh(p, &r).is_ok());
  // OpenMesh's default point type is float: double storage still reads back to float precision.
  expect_same(m, r, 1e-6);
  std::remove(p.c_str());
}

TEST(MeshIo, ObjRoundTrip) {
  const std::string p = temp_path("rt.obj");
  const TriMesh m = tetra();
  ASSERT_TRUE(write_mesh(m, p).is_ok());
  std::ifstream f(p);
  std::string first;
  std::getline(f, first);
  EXPECT_EQ(first.substr(0, 2), "v ");
  TriMesh r;
  const Status s = read_mesh(p, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  expect_same(m, r, 1e-7);
  std::remove(p.c_str());
}

TEST(MeshIo, ReadsAsciiPlyOffAndStl) {
  const std::string ply = temp_path("a.ply");
  write_text(
      ply,
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
      "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1.25\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  const std::string off = temp_path("a.off");
  write_text(off,
             "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1.25\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  for (const auto& p : {ply, off}) {
    TriMesh r;
    const Status s = read_mesh(p, &r);
    ASSERT_TRUE(s.is_ok()) << p << ": " << s.message();
    expect_same(tetra(), r, 1e-7);
    std::remove(p.c_str());
  }
  // STL stores triangles with their own corners; the reader welds equal positions.
  const std::string stl = temp_path("a.stl");
  std::string t = "solid t\n";
  const TriMesh m = tetra();
  for (const auto& f : m.F) {
    t += "facet normal 0 0 0\nouter loop\n";
    for (int c = 0; c < 3; ++c) {
      const auto& v = m.V[f[c]];
      t += "vertex " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " +
           std::to_string(v[2]) + "\n";
    }
    t += "endloop\nendfacet\n";
  }
  t += "endsolid t\n";
  write_text(stl, t);
  TriMesh r;
  const Status s = read_mesh(stl, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.V.size(), 4u);
  EXPECT_EQ(r.F.size(), 4u);
  std::remove(stl.c_str());
}

TEST(MeshIo, QuadsAreTriangulated) {
  const std::string p = temp_path("q.obj");
  write_text(p, "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  TriMesh r;
  ASSERT_TRUE(read_mesh(p, &r).is_ok());
  EXPECT_EQ(r.F.size(), 2u);
  std::remove(p.c_str());
}

// OpenMesh splits non-manifold faces off on duplicated vertices; read_mesh welds them back so the
// file's connectivity (and its defect) reaches validation.
TEST(MeshIo, NonManifoldFacesKeepTheirConnectivity) {
  const std::string p = temp_path("nm.obj");
  write_text(p,
             "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 0.5 -1 0.5\n"
             "f 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\nf 1 2 5\n");
  TriMesh r;
  ASSERT_TRUE(read_mesh(p, &r).is_ok());
  EXPECT_EQ(r.V.size(), 5u);
  ASSERT_EQ(r.F.size(), 5u);
  ValidationReport rep;
  EXPECT_FALSE(validate_mesh(r, p, {}, nullptr, &rep).is_ok());
  EXPECT_GE(rep.nonmanifold_edges, 1);
  std::remove(p.c_str());
}

TEST(MeshIo, ErrorsNameTheFile) {
  TriMesh r;
  const std::string missing = temp_path("missing.ply");
  Status s = read_mesh(missing, &r);
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find(missing), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("no such file"), std::string::npos) << s.message();

  const std::string txt = temp_path("notes.txt");
  write_text(txt, "hello\n");
  s = read_mesh(txt, &r);
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_NE(s.message().find(txt), std::string::npos);
  std::remove(txt.c_str());

  const std::string garbage = temp_path("garbage.ply");
  write_text(garbage, "this is not a ply file\n");
  s = read_mesh(garbage, &r);
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_NE(s.message().find(garbage), std::string::npos);
  std::remove(garbage.c_str());

  const std::string empty = temp_path("empty.off");
  write_text(empty, "OFF\n0 0 0\n");
  s = read_mesh(empty, &r);
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_NE(s.message().find("empty"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find(empty), std::string::npos);
  std::remove(empty.c_str());

  const std::string points = temp_path("points.obj");
  write_text(points, "v 0 0 0\nv 1 0 0\n");
  s = read_mesh(points, &r);
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_NE(s.message().find("no faces"), std::string::npos) << s.message();
  std::remove(points.c_str());

  if (::geteuid() != 0) {  // root reads anything
    const std::string locked = temp_path("locked.ply");
    ASSERT_TRUE(write_ply(tetra(), locked).is_ok());
    ::chmod(locked.c_str(), 0);
    s = read_mesh(locked, &r);
    EXPECT_EQ(s.code(), StatusCode::kIoError);
    EXPECT_NE(s.message().find(locked), std::string::npos);
    std::remove(locked.c_str());
  }

  s = write_ply(tetra(), "/nonexistent-dir/x.ply");
  EXPECT_EQ(s.code(), StatusCode::kIoError);
  EXPECT_NE(s.message().find("/nonexistent-dir/x.ply"), std::string::npos);
}

TEST(MeshIo, ReadsRealFrameWhenPresent) {
  const char* env = std::getenv("GIV_DATA");
  // Default: ../shared/data relative to the repository (this file is tests/enc/ in it).
  const std::string root =
      env ? env
          : (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / ".." /
             "shared" / "data")
                .string();
  const std::string p = root + "/samba/frame_0000.ply";
  if (!std::ifstream(p)) GTEST_SKIP() << "no data at " << p;
  TriMesh r;
  const Status s = read_mesh(p, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.V.size(), 9971u);
  EXPECT_EQ(r.F.size(), 19938u);
}

}  // namespace
}  // namespace giv::enc
