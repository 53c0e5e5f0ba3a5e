#include "chart.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

#include "boundary_layout.hpp"
#include "chart_test_util.hpp"
#include "cut_graph_builder.hpp"
#include "mesh_io.hpp"
#include "mesh_validate.hpp"
#include "test_data.hpp"

namespace giv::enc {
namespace {

using namespace charttest;

CutGraph five_leaf_cut(const TriMesh& m) {
  std::vector<int> leaves;
  for (const auto& d : protrusion_dirs()) leaves.push_back(extreme_vertex(m, d));
  return tree_cut(m, extreme_vertex(m, Eigen::Vector3d(0, -0.3, 1).normalized()), leaves);
}

const float* sample(const GeometryImage& img, uint32_t s) {
  uint32_t x, y;
  fmt::perimeter_to_grid(s % (4u * uint32_t(img.n - 1)), uint32_t(img.n), &x, &y);
  return &img.xyz[(size_t(y) * img.n + x) * 3];
}

// Everything a decoder relies on, for one charted frame.
void check_chart(const TriMesh& mesh, const CutGraph& cut, const ChartResult& r,
                 double max_input_gap, int expected_euler = 2) {
  ASSERT_TRUE(check_layout(r.layout).is_ok()) << check_layout(r.layout).message();
  EXPECT_EQ(r.layout.node_count, cut.nodes.size());
  EXPECT_EQ(r.layout.paths.size(), cut.paths.size());
  EXPECT_EQ(r.stats.flipped, 0);
  EXPECT_EQ(r.stats.zero_area, 0);
  EXPECT_EQ(r.stats.unfilled, 0);
  EXPECT_GE(r.stats.stretch_l2, 1.0);
  const double diag = bbox_diagonal(mesh);
  for (size_t t = 0; t < r.images.size(); ++t) {
    const GeometryImage& img = r.images[t];
    const auto& segs = r.layout.tiers[t].segments;
    ASSERT_EQ(img.n, r.layout.tiers[t].grid_size);
    ASSERT_EQ(img.xyz.size(), size_t(img.n) * img.n * 3);
    for (float v : img.xyz) ASSERT_TRUE(std::isfinite(v));
    // Corner 0 is where path 0 leaves the centre.
    EXPECT_EQ(segs[0].path, 0);
    EXPECT_FALSE(segs[0].reversed);
    const Eigen::Vector3d c = mesh.V[cut.nodes[0].vertex];
    for (int k = 0; k < 3; ++k) EXPECT_EQ(img.xyz[k], float(c[k]));
    // Mates bit-identical; every node occurrence is the node position.
    for (size_t i = 0; i < segs.size(); ++i)
      for (size_t k = i + 1; k < segs.size(); ++k) {
        if (segs[i].path != segs[k].path) continue;
        ASSERT_EQ(segs[i].length, segs[k].length);
        for (uint32_t j = 0; j <= segs[i].length; ++j)
          EXPECT_EQ(std::memcmp(sample(img, segs[i].start + j),
                                sample(img, segs[k].start + segs[k].length - j), 12),
                    0);
      }
    for (const auto& s : segs) {
      const auto& p = cut.paths[s.path];
      const int first = s.reversed ? p.vertices.back() : p.vertices.front();
      for (int k = 0; k < 3; ++k) EXPECT_EQ(sample(img, s.start)[k], float(mesh.V[first][k]));
    }
    // Welded like the decoder: closed, genus 0, outward, on the input surface.
    const TriMesh w = weld_grid(img, r.layout, int(t));
    const Closure cl = closure(w);
    EXPECT_EQ(cl.boundary_edges, 0);
    EXPECT_EQ(cl.nonmanifold_edges, 0);
    EXPECT_EQ(cl.euler, expected_euler);
    EXPECT_GT(cl.volume, 0) << "grid triangles must face outward";
    EXPECT_LT(max_distance(w.V, mesh), 1e-5 * diag);
    EXPECT_LT(max_distance(mesh.V, w), max_input_gap * diag) << "tier " << t;
  }
}

TEST(Chart, IcosphereTwoTiers) {
  const TriMesh m = icosphere(3);
  std::vector<int> leaves;
  for (const auto& d : protrusion_dirs()) leaves.push_back(extreme_vertex(m, d));
  const CutGraph cut = tree_cut(m, extreme_vertex(m, {0, 0, 1}), leaves);
  ChartOptions o;
  o.grid_sizes = {33, 65};
  ChartResult r;
  const Status s = chart_frame(m, cut, o, nullptr, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.images.size(), 2u);
  EXPECT_FALSE(r.stats.allocation_reused);
  check_chart(m, cut, r, 0.05);
}

TEST(Chart, ProtrusionsMeanValueAndTutte) {
  TriMesh m = icosphere(4);
  add_protrusions(&m);
  const CutGraph cut = five_leaf_cut(m);
  for (auto w : {ChartOptions::Weights::kMeanValue, ChartOptions::Weights::kTutte}) {
    ChartOptions o;
    o.grid_sizes = {65};
    o.weights = w;
    ChartResult r;
    const Status s = chart_frame(m, cut, o, nullptr, &r);
    ASSERT_TRUE(s.is_ok()) << s.message();
    check_chart(m, cut, r, 0.05);
    std::cout << (w == ChartOptions::Weights::kTutte ? "tutte" : "mvc") << ": stretch "
              << r.stats.stretch_l2 << " corner splits " << r.stats.corner_splits << " ear splits "
              << r.stats.ear_splits << "\n";
  }
}

TEST(Chart, CapsuleWithStretchReweighting) {
  const TriMesh m = capsule(32, 8, 16);
  const CutGraph cut = tree_cut(m, extreme_vertex(m, {1, 0, 0}),
                                {extreme_vertex(m, {0, 1, 0}), extreme_vertex(m, {0, -1, 0})});
  ChartOptions o;
  o.grid_sizes = {65};
  ChartResult plain, reweighted;
  ASSERT_TRUE(chart_frame(m, cut, o, nullptr, &plain).is_ok());
  check_chart(m, cut, plain, 0.05);
  o.stretch_iterations = 4;
  ASSERT_TRUE(chart_frame(m, cut, o, nullptr, &reweighted).is_ok());
  check_chart(m, cut, reweighted, 0.05);
  EXPECT_LE(reweighted.stats.stretch_l2, plain.stats.stretch_l2);
  std::cout << "capsule stretch " << plain.stats.stretch_l2 << " -> " << reweighted.stats.stretch_l2
            << "\n";
}

TEST(Chart, AllocationReuseKeepsLayout) {
  TriMesh a = icosphere(4);
  add_protrusions(&a);
  const CutGraph cut = five_leaf_cut(a);
  TriMesh b = a;  // next frame: same connectivity, moved vertices
  for (auto& p : b.V)
    p = Eigen::Vector3d(1.1 * p.x(), p.y() + 0.05 * std::sin(3 * p.x()), 0.9 * p.z());
  ChartOptions o;
  o.grid_sizes = {65, 129};
  ChartResult ra, rb, rc;
  ASSERT_TRUE(chart_frame(a, cut, o, nullptr, &ra).is_ok());
  ASSERT_TRUE(chart_frame(b, cut, o, &ra.allocation, &rb).is_ok());
  EXPECT_TRUE(rb.stats.allocation_reused);
  EXPECT_EQ(rb.allocation.intervals, ra.allocation.intervals);
  ASSERT_EQ(ra.layout.tiers.size(), rb.layout.tiers.size());
  for (size_t t = 0; t < ra.layout.tiers.size(); ++t) {
    const auto& sa = ra.layout.tiers[t].segments;
    const auto& sb = rb.layout.tiers[t].segments;
    ASSERT_EQ(sa.size(), sb.size());
    for (size_t i = 0; i < sa.size(); ++i) {
      EXPECT_EQ(sa[i].start, sb[i].start);
      EXPECT_EQ(sa[i].length, sb[i].length);
      EXPECT_EQ(sa[i].path, sb[i].path);
      EXPECT_EQ(sa[i].reversed, sb[i].reversed);
    }
  }
  check_chart(b, cut, rb, 0.05);
  // A different structure key does not reuse.
  CutGraph other = cut;
  other.structure_key = cut.structure_key + 1;
  ASSERT_TRUE(chart_frame(b, other, o, &ra.allocation, &rc).is_ok());
  EXPECT_FALSE(rc.stats.allocation_reused);
}

double mean_image_difference(const GeometryImage& a, const GeometryImage& b) {
  double sum = 0;
  for (size_t i = 0; i < a.xyz.size(); i += 3)
    sum += Eigen::Vector3d(a.xyz[i] - b.xyz[i], a.xyz[i + 1] - b.xyz[i + 1],
                           a.xyz[i + 2] - b.xyz[i + 2])
               .norm();
  return sum / double(a.xyz.size() / 3);
}

// A map made on one frame and applied to a moved copy (same faces) by a similarity transform: each
// sample must be the transformed sample (the map is linear in the vertices and arclength
// fractions are similarity-invariant), the layout and allocation the map's, the stretch the same.
TEST(Chart, HeldMapFollowsASimilarity) {
  TriMesh a = icosphere(4);
  add_protrusions(&a);
  const CutGraph cut = five_leaf_cut(a);
  ChartOptions o;
  o.grid_sizes = {65, 33};
  o.stretch_iterations = 2;
  ChartResult ra;
  ASSERT_TRUE(chart_frame(a, cut, o, nullptr, &ra).is_ok());
  ASSERT_TRUE(ra.map);
  EXPECT_GT(ra.stats.corner_splits + ra.stats.ear_splits, 0);  // inserted vertices are followed
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 0.5).normalized()).toRotationMatrix();
  const double scale = 1.75;
  const Eigen::Vector3d shift(0.3, -2, 5);
  TriMesh b = a;
  for (auto& p : b.V) p = scale * (R * p) + shift;
  ChartResult rb;
  ASSERT_TRUE(chart_with_map(ra.map, b, &rb).is_ok());
  EXPECT_TRUE(rb.stats.allocation_reused);
  EXPECT_EQ(rb.stats.flipped, 0);
  EXPECT_EQ(rb.allocation.intervals, ra.allocation.intervals);
  EXPECT_EQ(rb.layout.tiers.size(), ra.layout.tiers.size());
  EXPECT_NEAR(rb.stats.stretch_l2, ra.stats.stretch_l2, 1e-6 * ra.stats.stretch_l2);
  ASSERT_EQ(rb.images.size(), ra.images.size());
  for (size_t t = 0; t < ra.images.size(); ++t) {
    ASSERT_EQ(rb.images[t].xyz.size(), ra.images[t].xyz.size());
    double worst = 0;
    for (size_t i = 0; i < ra.images[t].xyz.size(); i += 3) {
      const Eigen::Vector3d pa(ra.images[t].xyz[i], ra.images[t].xyz[i + 1],
                               ra.images[t].xyz[i + 2]);
      const Eigen::Vector3d pb(rb.images[t].xyz[i], rb.images[t].xyz[i + 1],
                               rb.images[t].xyz[i + 2]);
      worst = std::max(worst, (scale * (R * pa) + shift - pb).norm());
    }
    EXPECT_LT(worst, 1e-5) << "tier " << t;  // float samples of coordinates up to ~10
  }
  check_chart(b, cut, rb, 0.05);
  // A fresh chart of the moved frame would not be the same: the map itself is what is held.
  TriMesh bent = a;
  for (auto& p : bent.V) p.x() += 0.3 * p.y() * p.y();
  ChartResult held, fresh;
  ASSERT_TRUE(chart_with_map(ra.map, bent, &held).is_ok());
  ASSERT_TRUE(chart_frame(bent, cut, o, &ra.allocation, &fresh).is_ok());
  EXPECT_GT(mean_image_difference(held.images[0], fresh.images[0]), 1e-4);
  check_chart(bent, cut, held, 0.05);
  // Another vertex count is refused.
  TriMesh fewer = a;
  fewer.V.pop_back();
  ChartResult bad;
  EXPECT_EQ(chart_with_map(ra.map, fewer, &bad).code(), StatusCode::kInvalidArgument);
}

TEST(Chart, InvariantToTriangulation) {
  // The same shape, triangulated twice independently (icosahedral vs cube-based), cut with the same
  // extremity tree structure: the geometry images must nearly coincide.
  TriMesh a = icosphere(4), b = cube_sphere(20);
  add_protrusions(&a);
  add_protrusions(&b);
  const CutGraph ca = five_leaf_cut(a), cb = five_leaf_cut(b);
  ChartOptions o;
  o.grid_sizes = {65};
  ChartResult ra, rb, rr;
  ASSERT_TRUE(chart_frame(a, ca, o, nullptr, &ra).is_ok());
  ASSERT_TRUE(chart_frame(b, cb, o, &ra.allocation, &rb).is_ok());
  ASSERT_EQ(ra.allocation.walk, rb.allocation.walk) << "test cut graphs differ in structure";
  EXPECT_TRUE(rb.stats.allocation_reused);
  check_chart(b, cb, rb, 0.05);
  const double diag = bbox_diagonal(a);
  const double diff = mean_image_difference(ra.images[0], rb.images[0]) / diag;
  // Control: the same mesh with the extremities in another order (a different, valid chart).
  std::vector<int> leaves;
  for (const auto& d : protrusion_dirs()) leaves.push_back(extreme_vertex(a, d));
  std::rotate(leaves.begin(), leaves.begin() + 2, leaves.end());
  const CutGraph permuted =
      tree_cut(a, extreme_vertex(a, Eigen::Vector3d(0, -0.3, 1).normalized()), leaves);
  ASSERT_TRUE(chart_frame(a, permuted, o, nullptr, &rr).is_ok());
  const double control = mean_image_difference(ra.images[0], rr.images[0]) / diag;
  std::cout << "mean image difference / diagonal: retriangulated " << diff << ", permuted cut "
            << control << "\n";
  EXPECT_LT(diff, 0.03);
  EXPECT_GT(control, 3 * diff);
}

TEST(Chart, TorusCutByTwoLoops) {
  // Genus 1: a meridian and a longitude through one basepoint (what tree-cotree gives on a grid).
  const int nu = 40, nv = 16;
  TriMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      m.V.push_back(Eigen::Vector3d((1 + 0.4 * std::cos(v)) * std::cos(u),
                                    (1 + 0.4 * std::cos(v)) * std::sin(u), 0.4 * std::sin(v)));
    }
  auto id = [&](int i, int j) { return (i % nu) * nv + (j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.F.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.F.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  CutGraph cut;
  cut.genus = 1;
  cut.structure_key = 11;
  cut.nodes = {{id(0, 0), 0, 0}};
  CutGraph::Path a{0, 0, {}, false}, b{0, 0, {}, false};
  for (int i = 0; i <= nu; ++i) a.vertices.push_back(id(i, 0));
  for (int j = 0; j <= nv; ++j) b.vertices.push_back(id(0, j));
  cut.paths = {a, b};
  ChartOptions o;
  o.grid_sizes = {65};
  ChartResult r;
  const Status s = chart_frame(m, cut, o, nullptr, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(r.layout.genus, 1);
  EXPECT_EQ(r.allocation.walk.size(), 4u);  // a b a^-1 b^-1
  check_chart(m, cut, r, 0.05, 0);
}

TEST(Chart, OpenMeshHoleStaysOpen) {
  std::vector<int> ring;
  int attach = -1;
  const TriMesh m = holed_sphere(3, {0, 0, 1}, &ring);
  const CutGraph cut = holed_sphere_cut(m, ring, &attach);
  ChartOptions o;
  o.grid_sizes = {65};
  ChartResult r;
  const Status s = chart_frame(m, cut, o, nullptr, &r);
  ASSERT_TRUE(s.is_ok()) << s.message();
  ASSERT_TRUE(check_layout(r.layout).is_ok());
  EXPECT_EQ(r.stats.flipped, 0);
  EXPECT_EQ(r.stats.zero_area, 0);
  EXPECT_EQ(r.stats.unfilled, 0);
  // Welded, only the hole remains open: its intervals are the boundary edges; a disk (chi = 1).
  const int hole = int(cut.paths.size()) - 1;
  uint32_t hole_intervals = 0;
  for (const auto& seg : r.layout.tiers[0].segments)
    if (seg.path == hole) hole_intervals += seg.length;
  const Closure cl = closure(weld_grid(r.images[0], r.layout, 0));
  EXPECT_EQ(cl.boundary_edges, int(hole_intervals));
  EXPECT_EQ(cl.nonmanifold_edges, 0);
  EXPECT_EQ(cl.euler, 1);
}

TEST(Chart, RejectsBadOptions) {
  const TriMesh m = icosphere(2);
  const CutGraph cut = tree_cut(m, 0, {extreme_vertex(m, -m.V[0])});
  ChartOptions o;
  ChartResult r;
  o.grid_sizes = {};
  EXPECT_FALSE(chart_frame(m, cut, o, nullptr, &r).is_ok());
  o.grid_sizes = {2};
  EXPECT_FALSE(chart_frame(m, cut, o, nullptr, &r).is_ok());
  // Perimeter 8 holds the 2 segments of one slit, but at N = 3 the decoder's clean-up can fold
  // the whole mesh away (spec/reconstruction.md): the layout check refuses the tier.
  o.grid_sizes = {3};
  const Status s = chart_frame(m, cut, o, nullptr, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("layout tier 0 (3x3)"), std::string::npos) << s.message();
  o.grid_sizes = {4};
  EXPECT_TRUE(chart_frame(m, cut, o, nullptr, &r).is_ok());
}

using testdata::data_dir;

TEST(Chart, SambaFrames) {
  const std::string f0 = data_dir() + "/samba/frame_0000.ply",
                    f1 = data_dir() + "/samba/frame_0001.ply";
  if (!std::filesystem::exists(f0) || !std::filesystem::exists(f1))
    GTEST_SKIP() << "samba data not found (set GIV_DATA)";
  TriMesh a, b;
  ASSERT_TRUE(read_mesh(f0, &a).is_ok());
  ASSERT_TRUE(read_mesh(f1, &b).is_ok());
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : a.V) centroid += p;
  centroid /= double(a.V.size());
  // Extremities of a standing person (y up): head, hands, feet.
  std::vector<int> leaves = {extreme_vertex(a, {0, 1, 0}), extreme_vertex(a, {1, 0, 0}),
                             extreme_vertex(a, {-1, 0, 0})};
  int lf = -1, rf = -1;
  for (int v = 0; v < int(a.V.size()); ++v) {
    if (a.V[v].x() < centroid.x() && (lf < 0 || a.V[v].y() < a.V[lf].y())) lf = v;
    if (a.V[v].x() >= centroid.x() && (rf < 0 || a.V[v].y() < a.V[rf].y())) rf = v;
  }
  leaves.push_back(lf);
  leaves.push_back(rf);
  const CutGraph cut = tree_cut(a, nearest_vertex(a, centroid), leaves);
  ChartOptions o;
  o.grid_sizes = {128};
  ChartResult ra, rb;
  Status s = chart_frame(a, cut, o, nullptr, &ra);
  ASSERT_TRUE(s.is_ok()) << s.message();
  s = chart_frame(b, cut, o, &ra.allocation, &rb);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_TRUE(rb.stats.allocation_reused);
  for (const ChartResult* r : {&ra, &rb}) {
    const ChartStats& st = r->stats;
    std::cout << "samba " << a.V.size() << " v, N=128: cut " << 1e3 * st.seconds_cut
              << " ms, param " << 1e3 * st.seconds_param << " ms, resample "
              << 1e3 * st.seconds_resample << " ms; stretch " << st.stretch_l2 << ", flipped "
              << st.flipped << ", zero-area " << st.zero_area << ", corner splits "
              << st.corner_splits << ", ear splits " << st.ear_splits << ", cut vertices "
              << st.cut_vertices << "\n";
    EXPECT_EQ(st.flipped, 0);
    EXPECT_EQ(st.unfilled, 0);
    const Closure cl = closure(weld_grid(r->images[0], r->layout, 0));
    EXPECT_EQ(cl.boundary_edges, 0);
    EXPECT_EQ(cl.nonmanifold_edges, 0);
    EXPECT_EQ(cl.euler, 2);
    EXPECT_GT(cl.volume, 0);
  }
  // This simple 5-leaf cut leaves the torso and dress strongly compressed (a few faces below the
  // zero-area threshold); stretch reweighting removes that.
  o.stretch_iterations = 5;
  ChartResult rs;
  ASSERT_TRUE(chart_frame(a, cut, o, nullptr, &rs).is_ok());
  std::cout << "samba stretch " << ra.stats.stretch_l2 << " -> " << rs.stats.stretch_l2
            << " with 5 reweighting iterations (zero-area " << ra.stats.zero_area << " -> "
            << rs.stats.zero_area << ", param " << 1e3 * rs.stats.seconds_param << " ms)\n";
  EXPECT_EQ(rs.stats.flipped, 0);
  EXPECT_EQ(rs.stats.zero_area, 0);
  EXPECT_EQ(rs.stats.unfilled, 0);
  EXPECT_LT(rs.stats.stretch_l2, ra.stats.stretch_l2);
}

// Real data: horse-gallop (open: two holes) frames 8-12, cut afresh, reweighted 3 times. Mean
// value weights are positive and the boundary convex, so the exact map has no flipped triangle;
// the iterative solve at its working residual left 1-18 on such frames. Polishing must leave none.
TEST(Chart, PolishRemovesSolverFlips) {
  const std::string dir = data_dir() + "/horse-gallop";
  if (!std::filesystem::exists(dir + "/frame_0012.ply")) GTEST_SKIP() << "no data in " << dir;
  int rough_flips = 0;
  for (int f = 8; f <= 12; ++f) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%04d.ply", f);
    TriMesh raw, m;
    ASSERT_TRUE(read_mesh(dir + name, &raw).is_ok());
    ValidationReport report;
    ASSERT_TRUE(validate_mesh(raw, name, ValidationOptions(), &m, &report).is_ok());
    CutGraphBuilder builder;
    CutGraph cut;
    CutGraphStats cs;
    ASSERT_TRUE(builder.build(m, &cut, &cs).is_ok());
    ChartOptions o;
    o.grid_sizes = {128};
    o.stretch_iterations = 3;
    ChartResult polished, rough;
    ASSERT_TRUE(chart_frame(m, cut, o, nullptr, &polished).is_ok());
    o.polish_tolerance = 0;
    ASSERT_TRUE(chart_frame(m, cut, o, nullptr, &rough).is_ok());
    EXPECT_EQ(polished.stats.flipped, 0)
        << "frame " << f << " (" << rough.stats.flipped << " unpolished)";
    rough_flips += rough.stats.flipped;
  }
  EXPECT_GT(rough_flips, 0) << "no flips left to polish on these frames: pick others";
}

}  // namespace
}  // namespace giv::enc
