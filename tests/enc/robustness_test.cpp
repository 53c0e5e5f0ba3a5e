// Input defects seen in the real data sets, each reproduced on a small synthetic mesh: zero-length
// edges (tvmc-pent frames 0-1), strips of faces whose vertices all lie on an open boundary
// (tvmc-dancer), and what the whole pipeline makes of them.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "chart.hpp"
#include "cut_graph_builder.hpp"
#include "feature_test_meshes.hpp"
#include "giv/encoder.hpp"
#include "mesh_io.hpp"
#include "mesh_topology.hpp"
#include "mesh_validate.hpp"
#include "test_data.hpp"
#include "writer/container_writer.hpp"

#ifdef GIV_HAVE_AVCODEC_ADAPTER
#include "giv_dec_avcodec.h"
#endif

namespace giv::enc {
namespace {

bool mentions(const Status& s, const std::string& what) {
  return s.message().find(what) != std::string::npos;
}

// Splits edge (a, b) at a point coincident with a: the two faces on the edge become four, two of
// them with zero area (what tvmc-pent frame 0 has 308 of).
TriMesh split_at_endpoint(const TriMesh& in, int a, int b) {
  TriMesh m = in;
  const int s = static_cast<int>(m.V.size());
  m.V.push_back(m.V[a]);
  std::vector<std::array<int, 3>> F;
  for (const auto& f : m.F) {
    int i = 0;
    for (; i < 3; ++i) {
      const int x = f[i], y = f[(i + 1) % 3];
      if ((x == a && y == b) || (x == b && y == a)) break;
    }
    if (i == 3) {
      F.push_back(f);
      continue;
    }
    const int x = f[i], y = f[(i + 1) % 3], o = f[(i + 2) % 3];
    F.push_back({x, s, o});
    F.push_back({s, y, o});
  }
  m.F = std::move(F);
  return m;
}

// Charts one frame the way the encoder does (validation, cut graph, square map).
Status chart_one(const TriMesh& raw, const std::string& name, ChartResult* out,
                 bool largest_component = false, int grid = 33) {
  TriMesh m;
  ValidationOptions vo;
  vo.keep_largest_component = largest_component;
  GIV_RETURN_IF_ERROR(validate_mesh(raw, name, vo, &m));
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  GIV_RETURN_IF_ERROR(b.build(m, &cg, &st));
  ChartOptions co;
  co.grid_sizes = {grid};
  co.stretch_iterations = 2;
  return chart_frame(m, cg, co, nullptr, out);
}

TEST(Robustness, ZeroLengthEdgesAreCollapsed) {
  const TriMesh ico = testmesh::icosphere(3);
  TriMesh m = ico;
  // Three separate zero-length edges (faces of the level-3 icosphere are far apart).
  for (const auto& f : {ico.F[0], ico.F[200], ico.F[700]}) m = split_at_endpoint(m, f[0], f[1]);
  ASSERT_EQ(m.V.size(), ico.V.size() + 3);
  TriMesh out;
  ValidationReport r;
  const Status s = validate_mesh(m, "zero.ply", {}, &out, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.zero_edges, 3);
  EXPECT_EQ(r.merged_vertices, 3);
  EXPECT_EQ(r.collapsed_faces, 6);
  EXPECT_EQ(r.zero_area_faces, 0);
  EXPECT_EQ(out.V.size(), ico.V.size());
  EXPECT_EQ(out.F.size(), ico.F.size());
  EXPECT_EQ(r.genus, 0);
  EXPECT_NE(r.summary("zero.ply").find("zero-length edges collapsed"), std::string::npos);
  // The square map of the repaired mesh is finite and without flips; unrepaired, the mean value
  // weights of the zero-length edges are infinite.
  ChartResult c;
  const Status cs = chart_one(m, "zero.ply", &c);
  ASSERT_TRUE(cs.is_ok()) << cs.message();
  EXPECT_EQ(c.stats.flipped, 0);
  ValidationOptions keep;
  keep.zero_edge_tolerance = -1;  // collapse nothing
  TriMesh raw;
  ASSERT_TRUE(validate_mesh(m, "zero.ply", keep, &raw).is_ok());
  EXPECT_EQ(raw.V.size(), m.V.size());
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  Status rs = b.build(raw, &cg, &st);
  if (rs.is_ok()) {
    ChartOptions co;
    co.grid_sizes = {33};
    rs = chart_frame(raw, cg, co, nullptr, &c);
  }
  EXPECT_FALSE(rs.is_ok());
}

TEST(Robustness, ZeroLengthEdgeThatWouldChangeTopologyIsAnError) {
  // A tetrahedron with two coincident vertices: collapsing their edge leaves two faces on the same
  // three vertices (not a surface any more).
  TriMesh m;
  m.V = {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  m.F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  ValidationReport r;
  const Status s = validate_mesh(m, "pinch.ply", {}, nullptr, &r);
  EXPECT_FALSE(s.is_ok());
  EXPECT_TRUE(mentions(s, "pinch.ply")) << s.message();
  EXPECT_TRUE(mentions(s, "zero-length")) << s.message();
}

// Two planar w x h grids side by side, each with a one-quad hole in its middle, joined by one quad
// between their facing boundary columns. Every vertex of the bridge is on the open boundary, so no
// cut path can cross it to link the far lobe's hole.
TriMesh dumbbell(int w, int h) {
  TriMesh m;
  auto grid = [&](double x0) {
    const int base = static_cast<int>(m.V.size());
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) m.V.push_back({x0 + i, double(j), 0.0});
    auto id = [&](int i, int j) { return base + j * w + i; };
    for (int j = 0; j + 1 < h; ++j)
      for (int i = 0; i + 1 < w; ++i) {
        if (i == w / 2 && j == h / 2) continue;  // the hole
        m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
      }
    return base;
  };
  const int a = grid(0), b = grid(w);  // b's column 0 sits one unit right of a's last column
  const int j = h / 2;
  const int a0 = a + j * w + (w - 1), a1 = a + (j + 1) * w + (w - 1);
  const int b0 = b + j * w, b1 = b + (j + 1) * w;
  m.F.push_back({a0, b0, b1});
  m.F.push_back({a0, b1, a1});
  return m;
}

TEST(Robustness, BoundaryStripDoesNotDisconnectTheCutGraph) {
  const TriMesh m = dumbbell(12, 7);
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  ASSERT_EQ(t.components.size(), 1u);
  ASSERT_EQ(t.boundary_loops.size(), 3u);
  TriMesh out;
  ValidationReport r;
  ASSERT_TRUE(validate_mesh(m, "dumbbell.ply", {}, &out, &r).is_ok());
  // The bridge's three edges and one diagonal at two corners of each grid.
  EXPECT_EQ(r.split_chords, 7);
  // Each split chord adds a vertex and splits its two faces.
  EXPECT_EQ(out.V.size(), m.V.size() + 7);
  EXPECT_EQ(out.F.size(), m.F.size() + 14);
  EXPECT_EQ(r.genus, 0);
  EXPECT_EQ(r.boundary_loops, 3);
  // Without the splits the far lobe's hole is unreachable through interior vertices.
  ValidationOptions nosplit;
  nosplit.split_open_chords = false;
  TriMesh raw;
  ASSERT_TRUE(validate_mesh(m, "dumbbell.ply", nosplit, &raw).is_ok());
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  EXPECT_FALSE(b.build(raw, &cg, &st).is_ok());
  ChartResult c;
  const Status cs = chart_one(m, "dumbbell.ply", &c);
  ASSERT_TRUE(cs.is_ok()) << cs.message();
  EXPECT_EQ(c.stats.flipped, 0);
}

// Closed genus-0 shapes without a persistent maximum apart from the centre: the icosahedron (mu is
// constant by symmetry, so the global maximum is the centre) and the tetrahedron (every cut path is
// a single edge). Both used to fail ("no extremity found", "a single-edge cut cannot open the
// mesh").
TEST(Robustness, SymmetricAndTinyClosedMeshesAreCut) {
  TriMesh tetra;
  tetra.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const TriMesh& m : {testmesh::icosphere(0), tetra}) {
    CutGraphBuilder b;
    CutGraph cg;
    CutGraphStats st;
    for (int frame = 0; frame < 2; ++frame) {  // the second frame follows the first one's prior
      const Status s = b.build(m, &cg, &st);
      ASSERT_TRUE(s.is_ok()) << m.V.size() << " vertices: " << s.message();
      EXPECT_EQ(st.extremities, 1);
      EXPECT_EQ(st.structure_changed, frame == 0);
      MeshTopology t;
      ASSERT_TRUE(build_topology(m, &t).is_ok());
      const Status vs = validate_cut_graph(m, t, cg);
      EXPECT_TRUE(vs.is_ok()) << vs.message();
      int edges = 0;
      for (const auto& p : cg.paths) edges += static_cast<int>(p.vertices.size()) - 1;
      EXPECT_GE(edges, 2);
    }
    ChartResult c;
    const Status cs = chart_one(m, "shape.ply", &c);
    ASSERT_TRUE(cs.is_ok()) << m.V.size() << " vertices: " << cs.message();
    EXPECT_EQ(c.stats.flipped, 0);
  }
}

// A torus with `holes` round holes on its tube (centres at tube angles spread around). Hole
// boundaries near the handle loops are what the moat penalty is for.
TriMesh holed_torus(int holes, double phase) {
  const TriMesh t = testmesh::torus(48, 16);
  std::vector<Eigen::Vector3d> centres;
  for (int k = 0; k < holes; ++k) {
    const double u = 2 * M_PI * k / holes + phase, v = phase * 3 + 1.7 * k;
    centres.emplace_back((1 + 0.35 * std::cos(v)) * std::cos(u),
                         (1 + 0.35 * std::cos(v)) * std::sin(u), 0.35 * std::sin(v));
  }
  return testmesh::remove_faces(t, [&](const Eigen::Vector3d& c) {
    for (const auto& h : centres)
      if ((c - h).norm() < 0.16) return true;
    return false;
  });
}

// Charts `m` with the given moat penalty; returns the number of flipped triangles (-1 on error).
int flips_with_moat(const TriMesh& raw, double penalty, double* stretch = nullptr) {
  TriMesh m;
  if (!validate_mesh(raw, "holed", {}, &m).is_ok()) return -1;
  CutGraphOptions o;
  o.moat_penalty = penalty;
  CutGraphBuilder b(o);
  CutGraph cg;
  CutGraphStats st;
  if (!b.build(m, &cg, &st).is_ok()) return -1;
  ChartOptions co;
  co.grid_sizes = {65};
  co.stretch_iterations = 3;  // the encoder default
  ChartResult c;
  if (!chart_frame(m, cg, co, nullptr, &c).is_ok()) return -1;
  if (stretch) *stretch = c.stats.stretch_l2;
  return c.stats.flipped;
}

// Measured (12 tori, 1-4 holes, 3 reweightings): without the moat the stretch reaches 11.0 (3
// holes, a handle loop along a hole) and 8.0; with it at most 2.6.
TEST(Robustness, MoatKeepsCutPathsOffHoles) {
  double worst_with = 0, worst_without = 0;
  for (int holes = 1; holes <= 4; ++holes) {
    for (double phase : {0.1, 0.45, 0.8}) {
      const TriMesh m = holed_torus(holes, phase);
      double sa = 0, sb = 0;
      const int a = flips_with_moat(m, CutGraphOptions().moat_penalty, &sa);
      const int b = flips_with_moat(m, 1.0, &sb);
      std::printf("[   info   ] %d holes, phase %.2f: flipped %d / %d, stretch %g / %g\n", holes,
                  phase, a, b, sa, sb);
      ASSERT_GE(a, 0);
      ASSERT_GE(b, 0);
      EXPECT_EQ(a, 0);
      EXPECT_LT(sa, 3.0) << holes << " holes, phase " << phase;
      worst_with = std::max(worst_with, sa);
      worst_without = std::max(worst_without, sb);
    }
  }
  EXPECT_LT(worst_with, worst_without);
}

using testdata::data_dir;

// Real data that used to fail: tvmc-pent frames 0-1 (zero-length edges: "heat method: no valid
// source", "solve diverged") and tvmc-dancer's largest components (frames 0 and 2 "solve
// diverged", frame 1 "a feature or hole is unreachable").
TEST(Robustness, RealFramesThatUsedToFail) {
  const std::string dir = data_dir();
  const std::vector<std::pair<std::string, bool>> frames = {{"tvmc-pent/frame_0000.ply", false},
                                                            {"tvmc-pent/frame_0001.ply", false},
                                                            {"tvmc-dancer/frame_0000.ply", true},
                                                            {"tvmc-dancer/frame_0001.ply", true},
                                                            {"tvmc-dancer/frame_0002.ply", true}};
  if (!std::filesystem::exists(dir + "/" + frames[0].first)) GTEST_SKIP() << "no data in " << dir;
  for (const auto& [name, largest] : frames) {
    TriMesh m;
    ASSERT_TRUE(read_mesh(dir + "/" + name, &m).is_ok()) << name;
    ChartResult c;
    const Status s = chart_one(m, name, &c, largest, 65);
    EXPECT_TRUE(s.is_ok()) << s.message();
  }
}

#ifdef GIV_HAVE_AVCODEC_ADAPTER

std::vector<TriMesh> decode_all(const std::vector<uint8_t>& bytes) {
  std::vector<TriMesh> out;
  giv_avc_file* f = nullptr;
  if (giv_avc_file_open_memory(bytes.data(), bytes.size(), 0, nullptr, &f) != GIV_OK) return out;
  giv_avc_mesh m;
  while (giv_avc_file_next(f, &m) == GIV_OK) {
    TriMesh t;
    for (uint32_t i = 0; i < m.vertex_count; ++i)
      t.V.emplace_back(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
    for (uint32_t i = 0; i < m.triangle_count; ++i)
      t.F.push_back({int(m.indices[3 * i]), int(m.indices[3 * i + 1]), int(m.indices[3 * i + 2])});
    out.push_back(std::move(t));
  }
  giv_avc_file_close(&f);
  return out;
}

// One sequence whose genus, feature count and defects change from frame to frame: every change
// starts a new layout, and every decoded frame is watertight with the input's genus, lossless and
// lossy, as given and refined (a refined tetrahedron has four extremities, not one).
TEST(Robustness, GenusAndFeatureChangesDecodeWatertight) {
  TriMesh tetra;
  tetra.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  tetra.F = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  const TriMesh body = testmesh::protruding_sphere(3);
  const TriMesh sphere = testmesh::icosphere(3);
  const std::vector<std::pair<TriMesh, int>> frames = {
      {body, 0},
      {split_at_endpoint(body, body.F[10][0], body.F[10][1]), 0},  // zero-length edge
      {testmesh::torus(32, 12), 1},
      {testmesh::torus(32, 12), 1},
      {testmesh::icosphere(0), 0},
      {tetra, 0},
      {sphere, 0}};
  for (const int refine : {0, EncoderOptions().refine_vertices}) {
    for (const bool lossless : {true, false}) {
      EncoderOptions o;
      o.refine_vertices = refine;
      o.tiers = {33};
      o.gop = 30;
      o.lossless = lossless;
      o.qp = 40;
      o.preset = "fast";
      o.stretch_iterations = 2;
      std::vector<FrameStats> stats;
      o.progress = [&](const FrameStats& st) { stats.push_back(st); };
      std::vector<uint8_t> bytes;
      auto e = Encoder::create(o, writer::vector_sink(&bytes), writer::vector_patch(&bytes));
      ASSERT_TRUE(e.is_ok()) << e.status().message();
      for (size_t t = 0; t < frames.size(); ++t) {
        const Status s = e.value()->add_frame(frames[t].first, "frame" + std::to_string(t));
        ASSERT_TRUE(s.is_ok()) << s.message();
      }
      ASSERT_TRUE(e.value()->finish().is_ok());
      ASSERT_EQ(stats.size(), frames.size());
      // Genus or feature count change at frames 2 and 4; frames 4-6 all have the centre and one
      // extremity (one path), so they share a layout.
      for (size_t t = 0; t < frames.size() && refine == 0; ++t) {
        EXPECT_EQ(stats[t].new_layout, t == 0 || t == 2 || t == 4) << "frame " << t;
      }
      const std::vector<TriMesh> dec = decode_all(bytes);
      ASSERT_EQ(dec.size(), frames.size());
      for (size_t t = 0; t < frames.size(); ++t) {
        MeshTopology topo;
        ASSERT_TRUE(build_topology(dec[t], &topo).is_ok());
        EXPECT_TRUE(topo.boundary_edges.empty()) << "frame " << t << " lossless " << lossless;
        EXPECT_TRUE(topo.is_manifold()) << "frame " << t << " lossless " << lossless;
        EXPECT_EQ(topo.components.size(), 1u) << "frame " << t;
        EXPECT_EQ(topo.euler(), 2 - 2 * frames[t].second)
            << "frame " << t << " lossless " << lossless;
      }
    }
  }
}

#endif  // GIV_HAVE_AVCODEC_ADAPTER

}  // namespace
}  // namespace giv::enc
