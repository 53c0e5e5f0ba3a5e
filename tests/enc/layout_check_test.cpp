// check_tier_topology (layout_check.hpp) against the decoder itself: layouts it accepts decode to a
// closed, oriented, connected surface of the layout's genus on random pictures (random diagonals
// everywhere); the layouts it refuses include the fuzz finding
// roundtrip_performer_g1_n16_8_euler1, where libdec really pinches a vertex.
#include "layout_check.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <numeric>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "boundary_layout.hpp"
#include "chart.hpp"
#include "cut_graph_builder.hpp"
#include "mesh_validate.hpp"
#include "reconstruct.h"
#include "synth.hpp"

namespace giv::enc {
namespace {

using Walk = std::vector<std::pair<int, bool>>;

// Cut graph and boundary walk of the genus-1 synthetic performer (seed 7, 2 frames, resolution 48)
// as the encoder charts them: frame 0 and frame 1 (13 nodes, 14 paths each).
fmt::Layout performer_layout(int frame, const std::vector<uint32_t>& intervals, int n) {
  fmt::Layout l;
  l.genus = 1;
  l.node_count = 13;
  l.paths = {{0, 7}, {7, 10}, {10, 11}, {11, 12}, {12, 10}, {12, 6}, {6, 11},
             {6, 3}, {7, 8},  {8, 5},   {8, 4},   {0, 9},   {9, 1},  {9, 2}};
  Walk walk;
  if (frame == 0) {
    walk = {{0, false}, {8, false},  {10, false}, {10, true}, {9, false},  {9, true},  {8, true},
            {1, false}, {4, true},   {5, false},  {7, false}, {7, true},   {6, false}, {3, false},
            {4, false}, {2, false},  {6, true},   {5, true},  {3, true},   {2, true},  {1, true},
            {0, true},  {11, false}, {13, false}, {13, true}, {12, false}, {12, true}, {11, true}};
  } else {
    l.paths[4] = {12, 11};
    l.paths[6] = {6, 10};
    walk = {{0, false}, {1, false},  {2, false},  {3, false}, {4, false},  {2, true},  {6, true},
            {5, true},  {3, true},   {4, true},   {5, false}, {7, false},  {7, true},  {6, false},
            {1, true},  {8, false},  {10, false}, {10, true}, {9, false},  {9, true},  {8, true},
            {0, true},  {11, false}, {12, false}, {12, true}, {13, false}, {13, true}, {11, true}};
  }
  l.tiers.push_back(make_tier_layout(n, walk, intervals));
  return l;
}

struct Topology {
  bool closed_oriented = true;  // every directed edge once, its opposite once
  long euler = 0;
  int components = 0;
};

Topology topology(const dec::MeshOut& m) {
  Topology t;
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  std::vector<uint32_t> parent(m.vertex_count);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  for (uint32_t f = 0; f < m.triangle_count; ++f)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = m.indices[3 * f + e], b = m.indices[3 * f + (e + 1) % 3];
      if (++directed[{a, b}] > 1) t.closed_oriented = false;
      parent[find(a)] = find(b);
    }
  for (const auto& [e, c] : directed)
    if (!directed.count({e.second, e.first})) t.closed_oriented = false;
  t.euler = long(m.vertex_count) - long(directed.size() / 2) + long(m.triangle_count);
  for (uint32_t v = 0; v < m.vertex_count; ++v) t.components += find(v) == v;
  return t;
}

// Decodes `pictures` random 10-bit pictures (random diagonal in every quad) with libdec and
// returns how many are not a closed, oriented, connected surface of the layout's genus.
int bad_random_decodes(const fmt::Layout& layout, int pictures, std::mt19937* rng) {
  const uint32_t n = layout.tiers[0].grid_size;
  fmt::TierInfo tier;
  tier.grid_size = uint16_t(n);
  tier.bit_depth = 10;
  dec::Reconstructor rec;
  std::string message;
  EXPECT_EQ(rec.prepare(layout, 0, tier, &message), GIV_OK) << message;
  std::vector<uint16_t> planes[3];
  std::vector<float> positions(3 * dec::Reconstructor::max_vertices(n));
  std::vector<uint32_t> indices(3 * dec::Reconstructor::max_triangles(n));
  fmt::FrameRecord record;
  record.layout_id = layout.id;
  record.extent = 1;
  int bad = 0;
  for (int i = 0; i < pictures; ++i) {
    dec::Picture pic;
    pic.width = pic.height = n;
    pic.bit_depth = 10;
    for (int c = 0; c < 3; ++c) {
      planes[c].resize(size_t(n) * n);
      for (auto& q : planes[c]) q = uint16_t((*rng)() % 1024);
      pic.planes[c] = planes[c].data();
      pic.stride_bytes[c] = 2 * n;
    }
    dec::MeshOut out;
    out.positions = positions.data();
    out.vertex_capacity = dec::Reconstructor::max_vertices(n);
    out.indices = indices.data();
    out.triangle_capacity = dec::Reconstructor::max_triangles(n);
    EXPECT_EQ(rec.run(pic, record, &out, &message), GIV_OK) << message;
    const Topology t = topology(out);
    bad += !(t.closed_oriented && t.components == 1 && t.euler == 2 - 2 * long(layout.genus));
  }
  return bad;
}

// The fuzz finding: at N = 8 the 28 boundary segments get 1 interval each; libdec then pinches a
// vertex (V - E + F = 1) or loses the handle (V - E + F = 2) depending on the samples.
TEST(LayoutCheck, RefusesThePerformerAtOneIntervalPerPath) {
  std::mt19937 rng(5);
  for (int frame : {0, 1}) {
    const fmt::Layout l = performer_layout(frame, std::vector<uint32_t>(14, 1), 8);
    const Status s = check_tier_topology(l, 0);
    EXPECT_EQ(s.code(), StatusCode::kInvalidArgument) << frame;
    EXPECT_NE(s.message().find("layout tier 0 (8x8)"), std::string::npos) << s.message();
    EXPECT_GT(bad_random_decodes(l, 200, &rng), 0) << "frame " << frame << ": " << s.message();
  }
}

TEST(LayoutCheck, AcceptsThePerformerAtTwoIntervalsPerPath) {
  std::mt19937 rng(6);
  for (int frame : {0, 1}) {
    std::vector<uint32_t> iv(14, 2);
    iv[10] = iv[13] = 3;  // the encoder's N = 16 allocation: 2 * (12 * 2 + 2 * 3) = 60
    const fmt::Layout l = performer_layout(frame, iv, 16);
    const Status s = check_tier_topology(l, 0);
    EXPECT_TRUE(s.is_ok()) << s.message();
    EXPECT_EQ(bad_random_decodes(l, 300, &rng), 0) << frame;
  }
}

// Random allocations (1 to 4 intervals per path) of both walks on N = 8 ... 20: whatever the check
// accepts must decode closed on every random picture, whatever it refuses must fail on some; it
// must accept some layouts with 1-interval paths (110 of 111 here) and refuse others (49).
TEST(LayoutCheck, AcceptedRandomAllocationsDecodeClosed) {
  std::mt19937 rng(7);
  int accepted = 0, refused = 0, accepted_with_1 = 0;
  for (int i = 0; i < 160; ++i) {
    const int n = 8 + int(rng() % 13);
    const uint32_t half = 2u * uint32_t(n - 1);  // sum of the 14 path lengths
    std::vector<uint32_t> iv(14, 1);
    for (uint32_t left = half - 14; left > 0;) {
      const size_t p = rng() % 14;
      if (iv[p] < 4 || rng() % 8 == 0) ++iv[p], --left;
    }
    const fmt::Layout l = performer_layout(i & 1, iv, n);
    const Status s = check_tier_topology(l, 0);
    if (!s.is_ok()) {
      ASSERT_EQ(s.code(), StatusCode::kInvalidArgument) << s.message();
      ++refused;
      // Not over-cautious: libdec really fails on some pictures of every refused layout.
      EXPECT_GT(bad_random_decodes(l, 100, &rng), 0) << "case " << i << ": " << s.message();
      continue;
    }
    ++accepted;
    accepted_with_1 += std::count(iv.begin(), iv.end(), 1u) > 0;
    EXPECT_EQ(bad_random_decodes(l, 40, &rng), 0) << "case " << i << " n=" << n;
  }
  EXPECT_GT(accepted, 20);
  EXPECT_GT(accepted_with_1, 5);
  EXPECT_GT(refused, 5);
}

// A genus-0 tree (centre, branch, three tips) with every path >= 2 intervals on N = 5 ... 33 is
// accepted, tips on square corners included; the same tree at N = 3 folds away and is refused.
TEST(LayoutCheck, TreesWithTwoIntervalPaths) {
  std::mt19937 rng(8);
  const Walk tour = {{0, false}, {1, false}, {1, true},  {2, false},
                     {2, true},  {0, true},  {3, false}, {3, true}};
  for (int n = 5; n <= 33; n += 2) {
    fmt::Layout l;
    l.node_count = 5;
    l.paths = {{0, 1}, {1, 2}, {1, 3}, {0, 4}};
    const uint32_t half = 2u * uint32_t(n - 1);
    std::vector<uint32_t> iv(4, 2);
    for (uint32_t left = half - 8; left > 0; --left) ++iv[rng() % 4];
    l.tiers.push_back(make_tier_layout(n, tour, iv));
    const Status s = check_tier_topology(l, 0);
    EXPECT_TRUE(s.is_ok()) << "n=" << n << ": " << s.message();
    EXPECT_EQ(bad_random_decodes(l, 50, &rng), 0) << n;
  }
  fmt::Layout slit;
  slit.node_count = 2;
  slit.paths = {{0, 1}};
  slit.tiers.push_back(make_tier_layout(3, {{0, false}, {0, true}}, {4}));
  EXPECT_EQ(check_tier_topology(slit, 0).code(), StatusCode::kInvalidArgument);
}

// fit_tier_topology repairs an allocation the check refuses (frame 1's parallel paths 3 and 4,
// 11 -> 12 and 12 -> 11, both at 1 interval on N = 12) and keeps the perimeter tiled; with every
// path at 1 interval (N = 8) there is nothing to move and the tier is refused by name.
TEST(LayoutCheck, FitMovesIntervalsUntilTheTierIsSafe) {
  std::mt19937 rng(9);
  std::vector<std::vector<uint32_t>> iv = {{2, 2, 2, 1, 1, 2, 2, 2, 1, 1, 1, 2, 1, 2}};
  fmt::Layout l = performer_layout(1, iv[0], 12);
  ASSERT_FALSE(check_tier_topology(l, 0).is_ok());
  EXPECT_GT(bad_random_decodes(l, 100, &rng), 0);
  Walk walk;
  for (const auto& sg : l.tiers[0].segments) walk.emplace_back(sg.path, sg.reversed);
  const Status s = fit_tier_topology(&l, walk, &iv);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_TRUE(check_layout(l).is_ok());
  EXPECT_EQ(2 * std::accumulate(iv[0].begin(), iv[0].end(), 0u), 44u);
  EXPECT_GT(iv[0][3] + iv[0][4], 2u);  // one of the parallel paths got a middle sample
  EXPECT_EQ(bad_random_decodes(l, 200, &rng), 0);

  iv = {std::vector<uint32_t>(14, 1)};
  l = performer_layout(0, iv[0], 8);
  walk.clear();
  for (const auto& sg : l.tiers[0].segments) walk.emplace_back(sg.path, sg.reversed);
  const Status refused = fit_tier_topology(&l, walk, &iv);
  EXPECT_EQ(refused.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.message().find("layout tier 0 (8x8)"), std::string::npos);
}

// End to end on the charting of the fuzz input: the N = 8 tier is refused by name, N = 16 alone is
// fine. Before the check, chart_frame returned the N = 8 layout and libdec pinched a vertex.
TEST(LayoutCheck, ChartRefusesTheTierItCannotWeld) {
  SynthOptions so;
  so.frames = 2;
  so.seed = 7;
  so.genus = 1;
  so.resolution = 48;
  TriMesh mesh;
  ValidationReport report;
  ASSERT_TRUE(
      validate_mesh(synth_frame(so, 0), "performer", ValidationOptions(), &mesh, &report).is_ok());
  CutGraphBuilder builder;
  CutGraph cut;
  CutGraphStats stats;
  ASSERT_TRUE(builder.build(mesh, &cut, &stats).is_ok());
  ChartOptions o;
  ChartResult r;
  o.grid_sizes = {16, 8};
  const Status s = chart_frame(mesh, cut, o, nullptr, &r);
  EXPECT_EQ(s.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("layout tier 1 (8x8)"), std::string::npos) << s.message();
  o.grid_sizes = {16};
  const Status ok = chart_frame(mesh, cut, o, nullptr, &r);
  ASSERT_TRUE(ok.is_ok()) << ok.message();
  EXPECT_TRUE(check_tier_topology(r.layout, 0).is_ok());
  // N = 12 needs 1-interval paths (22 intervals for 14 paths); fit_tier_topology finds a safe
  // allocation.
  o.grid_sizes = {24, 12};
  const Status small = chart_frame(mesh, cut, o, nullptr, &r);
  ASSERT_TRUE(small.is_ok()) << small.message();
  EXPECT_TRUE(check_tier_topology(r.layout, 1).is_ok());
  EXPECT_GT(std::count(r.allocation.intervals[1].begin(), r.allocation.intervals[1].end(), 1u), 0);
}

// Fuzz finding roundtrip_performer_g1_n32_16_short_loop: genus-1 performer (seed 6), frame 2, tier
// 16: every path has >= 2 intervals, but the loop of paths 3 and 4 (nodes 9, 10) gets 2 + 2
// intervals and libdec breaks it on ~25% of random pictures. The check refuses that allocation and
// fit_tier_topology lengthens the loop until the tier is safe.
TEST(LayoutCheck, ShortHandleLoopIsLengthened) {
  SynthOptions so;
  so.frames = 3;
  so.seed = 6;
  so.genus = 1;
  so.resolution = 48;
  CutGraphBuilder builder;
  ChartOptions o;
  o.grid_sizes = {32, 16};
  for (int f = 0; f < 3; ++f) {
    TriMesh mesh;
    ValidationReport report;
    ASSERT_TRUE(validate_mesh(synth_frame(so, f), "performer", ValidationOptions(), &mesh, &report)
                    .is_ok());
    CutGraph cut;
    CutGraphStats stats;
    ASSERT_TRUE(builder.build(mesh, &cut, &stats).is_ok());
    ChartResult r;
    const Status s = chart_frame(mesh, cut, o, nullptr, &r);
    ASSERT_TRUE(s.is_ok()) << "frame " << f << ": " << s.message();
    std::mt19937 rng(10 + f);
    fmt::Layout tier1 = r.layout;
    tier1.tiers.erase(tier1.tiers.begin());
    EXPECT_EQ(bad_random_decodes(tier1, 200, &rng), 0) << f;
  }
}

}  // namespace
}  // namespace giv::enc
