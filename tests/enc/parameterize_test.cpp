#include "parameterize.hpp"

#include <gtest/gtest.h>
#include <time.h>

#include <chrono>
#include <cmath>
#include <iostream>
#include <limits>
#include <numeric>

#include "boundary_layout.hpp"
#include "chart_test_util.hpp"

namespace giv::enc {
namespace {

using namespace charttest;

// Cut disk with corners inserted and chords split, plus its square boundary for grid size n.
struct Disk {
  CutOpenResult cut;
  fmt::Layout layout;
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> boundary;
};

Disk make_disk(const TriMesh& m, int n) {
  std::vector<int> leaves;
  for (const auto& d : protrusion_dirs()) leaves.push_back(extreme_vertex(m, d));
  const CutGraph g = tree_cut(m, extreme_vertex(m, {0, -0.3, 1}), leaves);
  Disk d;
  EXPECT_TRUE(cut_open(m, g, &d.cut).is_ok());
  std::vector<int> mult(g.paths.size(), 0);
  std::vector<std::pair<int, bool>> walk;
  for (const auto& s : d.cut.segments) walk.push_back({s.path, s.reversed}), ++mult[s.path];
  std::vector<uint32_t> iv;
  EXPECT_TRUE(allocate_intervals(d.cut.path_length, mult, 4 * (n - 1), &iv).is_ok());
  d.layout.node_count = uint16_t(g.nodes.size());
  for (const auto& p : g.paths)
    d.layout.paths.push_back({uint16_t(p.start_node), uint16_t(p.end_node)});
  d.layout.tiers.push_back(make_tier_layout(n, walk, iv));
  EXPECT_TRUE(check_layout(d.layout).is_ok());
  insert_corner_vertices(&d.cut, d.layout.tiers);
  std::vector<char> on_b(d.cut.mesh.V.size(), 0);
  for (const auto& s : d.cut.segments)
    for (int v : s.verts) on_b[v] = 1;
  split_boundary_chords(&d.cut.mesh, on_b);
  d.boundary.resize(1);
  boundary_positions(d.cut, d.layout.tiers[0], &d.boundary[0]);
  return d;
}

TEST(Intervals, LargestRemainderSumsExactly) {
  const std::vector<double> len = {1.0, 2.5, 0.01, 7.3, 3.3};
  for (uint32_t perimeter : {8u, 20u, 124u, 508u, 1020u}) {
    for (const std::vector<int>& mult :
         {std::vector<int>{2, 2, 2, 2, 2}, std::vector<int>{2, 1, 2, 2, 2},
          std::vector<int>{1, 1, 1, 1, 2}}) {
      std::vector<uint32_t> n;
      if (std::accumulate(mult.begin(), mult.end(), 0u) > perimeter) {
        EXPECT_FALSE(allocate_intervals(len, mult, perimeter, &n).is_ok());
        continue;
      }
      ASSERT_TRUE(allocate_intervals(len, mult, perimeter, &n).is_ok());
      uint32_t sum = 0;
      double total = 0;
      for (size_t p = 0; p < len.size(); ++p) sum += mult[p] * n[p], total += mult[p] * len[p];
      EXPECT_EQ(sum, perimeter);
      // Two intervals per path whenever the perimeter has room (1-interval paths can make the
      // decoder's clean-up leave a non-manifold edge), else one.
      const uint32_t min_n = 2 * std::accumulate(mult.begin(), mult.end(), 0u) <= perimeter ? 2 : 1;
      for (size_t p = 0; p < len.size(); ++p) {
        EXPECT_GE(n[p], min_n);
        // Within one interval (two if the minimum of 1 took its share) of the ideal share.
        if (perimeter >= 124) {
          EXPECT_NEAR(n[p], perimeter * len[p] / total, 2.0);
        }
      }
    }
  }
  std::vector<uint32_t> n;
  EXPECT_FALSE(allocate_intervals({1, 1, 1, 1, 1}, {2, 2, 2, 2, 2}, 8, &n).is_ok());
}

TEST(Layout, CheckRejectsBrokenLayouts) {
  fmt::Layout l;
  l.node_count = 3;
  l.paths = {{0, 1}, {1, 2}};
  l.tiers.push_back(make_tier_layout(9, {{0, false}, {1, false}, {1, true}, {0, true}}, {10, 6}));
  ASSERT_TRUE(check_layout(l).is_ok());
  fmt::Layout bad = l;
  bad.tiers[0].segments[1].start += 1;  // gap
  EXPECT_FALSE(check_layout(bad).is_ok());
  bad = l;
  bad.tiers[0].segments[2].reversed = false;  // mates in the same direction
  EXPECT_FALSE(check_layout(bad).is_ok());
  bad = l;
  bad.tiers[0] = make_tier_layout(9, {{0, false}, {1, true}, {1, false}, {0, true}}, {10, 6});
  EXPECT_FALSE(check_layout(bad).is_ok());  // node 1 -> segment starting at node 2
  bad = l;
  bad.tiers[0] = make_tier_layout(9, {{0, false}, {1, false}, {1, true}, {0, true}}, {10, 5});
  EXPECT_FALSE(check_layout(bad).is_ok());  // does not cover 4(N-1)
}

TEST(Layout, PerimeterPointMatchesFormat) {
  for (int n : {3, 9, 65})
    for (uint32_t s = 0; s < 4u * (n - 1); ++s) {
      uint32_t x, y;
      fmt::perimeter_to_grid(s, uint32_t(n), &x, &y);
      const Eigen::Vector2d p = perimeter_point(double(s), n);
      EXPECT_EQ(p.x(), double(x));
      EXPECT_EQ(p.y(), double(y));
    }
}

TEST(Parameterize, IdentityMapHasUnitStretch) {
  CutMesh m;
  const int k = 6;
  for (int y = 0; y <= k; ++y)
    for (int x = 0; x <= k; ++x) m.V.push_back(Eigen::Vector3d(0.1 * x, 0.1 * y, 0));
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      const int a = y * (k + 1) + x;
      m.F.push_back({a, a + 1, a + k + 2});
      m.F.push_back({a, a + k + 2, a + k + 1});
    }
  std::vector<Eigen::Vector2d> uv;
  for (const auto& p : m.V) uv.push_back(Eigen::Vector2d(3 * p.x(), 3 * p.y()));
  EXPECT_NEAR(l2_stretch(m, uv), 1.0, 1e-12);
  int fl, z;
  count_flips(m, uv, &fl, &z);
  EXPECT_EQ(fl, 0);
  std::swap(uv[8], uv[9]);
  count_flips(m, uv, &fl, &z);
  EXPECT_GT(fl, 0);
  // A shear has stretch > 1.
  for (size_t i = 0; i < uv.size(); ++i)
    uv[i] = Eigen::Vector2d(m.V[i].x() + m.V[i].y(), m.V[i].y());
  EXPECT_GT(l2_stretch(m, uv), 1.1);
}

TEST(Parameterize, SolversAgreeWithoutFlips) {
  TriMesh m = icosphere(4);
  add_protrusions(&m);
  const Disk d = make_disk(m, 65);
  std::vector<std::vector<Eigen::Vector2d>> ref;
  for (auto weights : {ParamOptions::Weights::kMeanValue, ParamOptions::Weights::kTutte}) {
    for (auto solver : {ParamOptions::Solver::kSparseLU, ParamOptions::Solver::kBiCGSTABILUT,
                        ParamOptions::Solver::kBiCGSTABLDLT, ParamOptions::Solver::kGMRESLDLT,
                        ParamOptions::Solver::kLDLT}) {
      if (solver == ParamOptions::Solver::kLDLT && weights != ParamOptions::Weights::kTutte)
        continue;
      ParamOptions o;
      o.weights = weights;
      o.solver = solver;
      std::vector<std::vector<Eigen::Vector2d>> uv;
      ParamStats st;
      ASSERT_TRUE(parameterize(d.cut.mesh, d.boundary, o, &uv, &st).is_ok());
      EXPECT_EQ(st.flipped, 0);
      EXPECT_EQ(st.zero_area, 0);
      EXPECT_GE(st.stretch_l2, 1.0);
      if (solver == ParamOptions::Solver::kSparseLU) {
        ref = uv;
        continue;
      }
      double err = 0;
      for (size_t v = 0; v < uv[0].size(); ++v) err = std::max(err, (uv[0][v] - ref[0][v]).norm());
      EXPECT_LT(err, 1e-6);
    }
  }
  // The boundary stays where it was put.
  ParamOptions o;
  std::vector<std::vector<Eigen::Vector2d>> uv;
  ParamStats st;
  ASSERT_TRUE(parameterize(d.cut.mesh, d.boundary, o, &uv, &st).is_ok());
  for (const auto& [v, p] : d.boundary[0]) EXPECT_EQ(uv[0][v], p);
}

// The returned map is the last reweighting iterate, not the least-stretch one (choose_iterate):
// the stretch of the returned map is not monotone in the iteration count (with all tolerances
// tight, the K-th iterate of any run is the map returned for K iterations). Picking the minimum
// switched between iterates from frame to frame and made consecutive geometry images jump.
TEST(Parameterize, ReturnsTheLastIterate) {
  TriMesh m = icosphere(4);
  add_protrusions(&m);
  const Disk d = make_disk(m, 65);
  std::vector<double> stretch;
  for (int k = 0; k <= 10; ++k) {
    ParamOptions o;
    o.stretch_iterations = k;
    o.reweighted_tolerance = o.intermediate_tolerance = o.tolerance;
    std::vector<std::vector<Eigen::Vector2d>> uv;
    ParamStats st;
    ASSERT_TRUE(parameterize(d.cut.mesh, d.boundary, o, &uv, &st).is_ok());
    EXPECT_EQ(st.flipped, 0);
    EXPECT_EQ(st.solves, k + 1);
    EXPECT_DOUBLE_EQ(st.stretch_l2, l2_stretch(d.cut.mesh, uv[0]));
    stretch.push_back(st.stretch_l2);
  }
  EXPECT_LT(stretch[1], stretch[0]);
  bool increases = false;
  for (size_t k = 1; k < stretch.size(); ++k) increases |= stretch[k] > stretch[k - 1] * (1 + 1e-9);
  EXPECT_TRUE(increases) << "stretch never grows with more iterations: the test shows nothing";
}

// Tier-0 stretch of iterates 0..3 on Samba frames (128 tier): the last iterate is kept unless the
// reweighting diverged; flipped faces play no part (frames 59 and 126 used to fall back to an
// earlier iterate for 1-6 flipped faces and made the geometry image jump).
TEST(Parameterize, ChooseIterateKeepsTheLastUnlessItDiverged) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(choose_iterate({}), -1);
  EXPECT_EQ(choose_iterate({355.0}), 0);
  EXPECT_EQ(choose_iterate({355.0, 1.869, 1.889, 1.872}), 3);
  EXPECT_EQ(choose_iterate({818.1, 224.0, 2.059, 2.107}), 3);  // frame 59: 6 flips in the last
  EXPECT_EQ(choose_iterate({158.9, 2.33, 2.027, 2.041}), 3);   // frame 126: 1 flip in the last
  EXPECT_EQ(choose_iterate({1087, 4.083, 2.138, 3.714}), 3);   // within 2x of the least
  EXPECT_EQ(choose_iterate({1743, 1.849, 2.028, 34.94}), 2);   // the latest within 2x, not 1
  EXPECT_EQ(choose_iterate({2268, 1.821, 8.157, 48.01}), 1);
  EXPECT_EQ(choose_iterate({3.0, std::nan(""), inf}), 0);
  EXPECT_EQ(choose_iterate({inf, inf}), 1);
}

// The loose tolerances of the maps that only feed the reweighting leave the result where the
// tight ones put it (well below a grid unit, no flips).
TEST(Parameterize, LooseIntermediateSolvesKeepTheMap) {
  TriMesh m = icosphere(4);
  add_protrusions(&m);
  const Disk d = make_disk(m, 65);
  ParamOptions loose;
  loose.stretch_iterations = 3;
  ParamOptions tight = loose;
  tight.reweighted_tolerance = tight.intermediate_tolerance = 1e-10;
  std::vector<std::vector<Eigen::Vector2d>> a, b;
  ParamStats sa, sb;
  ASSERT_TRUE(parameterize(d.cut.mesh, d.boundary, loose, &a, &sa).is_ok());
  ASSERT_TRUE(parameterize(d.cut.mesh, d.boundary, tight, &b, &sb).is_ok());
  EXPECT_EQ(sa.flipped, 0);
  EXPECT_LT(sa.iterations, sb.iterations);
  double err = 0;
  for (size_t v = 0; v < a[0].size(); ++v) err = std::max(err, (a[0][v] - b[0][v]).norm());
  EXPECT_LT(err, 1e-2);  // 1e-4 for the intermediate maps: 0.12
  EXPECT_NEAR(sa.stretch_l2, sb.stretch_l2, 1e-3 * sb.stretch_l2);
  std::cout << "3 reweightings: " << sa.iterations << " vs " << sb.iterations
            << " GMRES steps, max |duv| " << err << " grid units\n";
}

// Timing of the candidate solvers on a ~10k-vertex disk (printed; the budget is checked by eye
// and reported, not asserted, since the machine is shared).
TEST(Parameterize, SolverTimings10k) {
  TriMesh m = icosphere(5);  // 10242 vertices
  add_protrusions(&m);
  const Disk d = make_disk(m, 128);
  struct Case {
    const char* name;
    ParamOptions::Weights w;
    ParamOptions::Solver s;
  };
  const Case cases[] = {
      {"tutte LDLT", ParamOptions::Weights::kTutte, ParamOptions::Solver::kLDLT},
      {"tutte SparseLU", ParamOptions::Weights::kTutte, ParamOptions::Solver::kSparseLU},
      {"mvc SparseLU", ParamOptions::Weights::kMeanValue, ParamOptions::Solver::kSparseLU},
      {"mvc BiCGSTAB+ILUT", ParamOptions::Weights::kMeanValue, ParamOptions::Solver::kBiCGSTABILUT},
      {"mvc BiCGSTAB+LDLT(sym)", ParamOptions::Weights::kMeanValue,
       ParamOptions::Solver::kBiCGSTABLDLT},
      {"mvc GMRES+LDLT(sym)", ParamOptions::Weights::kMeanValue, ParamOptions::Solver::kGMRESLDLT}};
  for (const Case& c : cases) {
    ParamOptions o;
    o.weights = c.w;
    o.solver = c.s;
    std::vector<std::vector<Eigen::Vector2d>> uv;
    ParamStats st;
    // Thread CPU time: wall time is meaningless on the shared 2-core machine.
    double best = 1e9;
    for (int rep = 0; rep < 3; ++rep) {
      timespec t0, t1;
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t0);
      ASSERT_TRUE(parameterize(d.cut.mesh, d.boundary, o, &uv, &st).is_ok());
      clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t1);
      best = std::min(best, double(t1.tv_sec - t0.tv_sec) + 1e-9 * double(t1.tv_nsec - t0.tv_nsec));
    }
    EXPECT_EQ(st.flipped, 0) << c.name;
    std::cout << c.name << ": " << 1e3 * best << " ms cpu, " << d.cut.mesh.V.size() << " vertices, "
              << st.iterations << " iterations, flips " << st.flipped << ", zero-area "
              << st.zero_area << ", stretch " << st.stretch_l2 << "\n";
  }
}

}  // namespace
}  // namespace giv::enc
