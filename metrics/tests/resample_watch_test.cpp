// giv encode's resample-error spike warning (tools/resample_watch.hpp): header-only, tested here
// with the metrics because it needs nothing else.
#include "../../tools/resample_watch.hpp"

#include <gtest/gtest.h>

using giv::cli::ResampleWatch;

TEST(ResampleWatch, WarnsOnAJumpNotOnASteadyLevel) {
  ResampleWatch w;
  // Too few frames before it: never a warning.
  EXPECT_EQ(w.add(0.004), "");
  EXPECT_EQ(w.add(0.030), "");
  EXPECT_EQ(w.add(0.005), "");
  for (int i = 0; i < 8; ++i) EXPECT_EQ(w.add(0.004 + 0.0002 * (i % 3)), "") << i;
  // 0.031 against a median of about 0.0042: more than 3x and 0.004 above it.
  const std::string msg = w.add(0.031);
  EXPECT_NE(msg.find("0.0310"), std::string::npos) << msg;
  // Three times a tiny median but within the margin: no warning.
  ResampleWatch fine;
  for (int i = 0; i < 5; ++i) fine.add(0.0005);
  EXPECT_EQ(fine.add(0.003), "");
  // A sequence that is bad everywhere does not warn on every frame.
  ResampleWatch loud;
  int warnings = 0;
  for (int i = 0; i < 20; ++i) warnings += !loud.add(0.025 + 0.001 * (i % 2)).empty();
  EXPECT_EQ(warnings, 0);
}
