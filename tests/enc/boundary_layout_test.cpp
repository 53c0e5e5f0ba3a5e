#include "boundary_layout.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace giv::enc {
namespace {

// Tree of two paths 0 -> 1 -> 2 walked as 0, 1, 1', 0': leaves are node 2 (canonical end of
// path 1, between segments 1 and 2) and node 0 (canonical start of path 0, where the walk wraps).
fmt::TierLayout two_path_tier() {
  const std::vector<std::pair<int, bool>> walk = {{0, false}, {1, false}, {1, true}, {0, true}};
  return make_tier_layout(17, walk, {14, 18});
}

TEST(TipWarp, MatesShareOneMonotoneFunctionDenserAtLeaves) {
  const fmt::TierLayout tier = two_path_tier();
  ASSERT_GT(kTipWarp, 0.0);
  for (size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(tip_warp(tier, i, 0.0), 0.0);
    EXPECT_EQ(tip_warp(tier, i, 1.0), 1.0);
    double prev = 0;
    for (int k = 1; k <= 100; ++k) {
      const double t = k / 100.0, f = tip_warp(tier, i, t);
      EXPECT_GT(f, prev);
      prev = f;
      EXPECT_NEAR(tip_unwarp(tier, i, f), t, 1e-12);
    }
  }
  for (int k = 0; k <= 20; ++k) {  // mates: same canonical function
    EXPECT_EQ(tip_warp(tier, 0, k / 20.0), tip_warp(tier, 3, k / 20.0));
    EXPECT_EQ(tip_warp(tier, 1, k / 20.0), tip_warp(tier, 2, k / 20.0));
  }
  const double e = 1e-6;
  // Path 1: leaf at its canonical end, so arclength per grid step shrinks there (1 - kTipWarp).
  EXPECT_NEAR((1 - tip_warp(tier, 1, 1 - e)) / e, 1 - kTipWarp, 1e-4);
  EXPECT_GT(tip_warp(tier, 1, e) / e, 1.0);
  // Path 0: leaf at its canonical start.
  EXPECT_NEAR(tip_warp(tier, 0, e) / e, 1 - kTipWarp, 1e-4);
}

TEST(TipWarp, NoLeafNoWarp) {
  // A loop walked once (open boundary, no mate next to any segment): identity.
  const fmt::TierLayout tier = make_tier_layout(9, {{0, false}, {1, false}}, {16, 16});
  for (int k = 0; k <= 10; ++k) EXPECT_EQ(tip_warp(tier, 0, k / 10.0), k / 10.0);
}

}  // namespace
}  // namespace giv::enc
