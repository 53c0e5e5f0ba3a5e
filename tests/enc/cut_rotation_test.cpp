// The rotation of the cut paths around their nodes fixes the boundary walk, hence whether the
// previous frame's layout can be kept: it must repeat while the cut structure does.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "cut_graph_builder.hpp"
#include "cut_open.hpp"
#include "synth.hpp"
#include "test_data.hpp"

namespace giv::enc {
namespace {

struct WalkRun {
  int same_key = 0;      // frames whose structure key equals the previous frame's
  int walk_changes = 0;  // ... whose boundary walk nevertheless differs
};

// Boundary-walk changes among frames that keep their cut structure, over frames 0 .. count - 1.
WalkRun count_walk_changes(const CutGraphOptions& o, int count,
                           const std::function<TriMesh(int)>& frame) {
  CutGraphBuilder b(o);
  WalkRun r;
  std::vector<std::pair<int, bool>> prev_walk;
  uint64_t prev_key = 0;
  for (int f = 0; f < count; ++f) {
    const TriMesh m = frame(f);
    CutGraph cg;
    CutGraphStats st;
    CutOpenResult cr;
    Status s = b.build(m, &cg, &st);
    if (s.is_ok()) s = cut_open(m, cg, &cr);
    EXPECT_TRUE(s.is_ok()) << "frame " << f << ": " << s.message();
    if (!s.is_ok()) return r;
    std::vector<std::pair<int, bool>> walk;
    for (const auto& seg : cr.segments) walk.emplace_back(seg.path, seg.reversed);
    if (f > 0 && cg.structure_key == prev_key) {
      ++r.same_key;
      r.walk_changes += walk != prev_walk;
    }
    prev_key = cg.structure_key;
    prev_walk = std::move(walk);
  }
  return r;
}

// The first `frames` frames of the synthetic video, seed 3 at resolution 56 (~7k vertices): with a
// free rotation, two paths leaving a node side by side swap order once in frames 0-64 (and once
// more later), while the cut structure stays the same.
WalkRun run(bool keep_rotation, int frames) {
  SynthOptions so;
  so.frames = 90;
  so.seed = 3;
  so.resolution = 56;
  CutGraphOptions o;
  o.keep_rotation = keep_rotation;
  o.threads = 1;
  return count_walk_changes(o, frames, [&so](int f) { return synth_frame(so, f); });
}

TEST(CutRotation, WalkRepeatsOverSynthFrames) {
  const int frames = 65;
  const WalkRun kept = run(true, frames), free = run(false, frames);
  std::printf("%d frames: walk changes %d in %d same-key frames (free rotation: %d in %d)\n",
              frames, kept.walk_changes, kept.same_key, free.walk_changes, free.same_key);
  EXPECT_GT(free.walk_changes, 0);  // the clip has rotation flips to fix
  EXPECT_EQ(kept.walk_changes, 0);
  EXPECT_GE(kept.same_key, free.same_key);
}

WalkRun run_frames(const std::vector<TriMesh>& frames, double max_clean_detour) {
  CutGraphOptions o;
  o.max_clean_detour = max_clean_detour;
  o.threads = 1;
  return count_walk_changes(o, int(frames.size()), [&frames](int f) { return frames[size_t(f)]; });
}

// Real data: horse-gallop (48 frames). Its legs swing past each other, so some paths can keep
// their sector only by a detour 5-25% longer that does not run alongside the graph; those are
// kept (max_clean_detour), where with the plain 1.05 limit the walk changes.
TEST(CutRotation, CleanDetoursKeepTheWalk) {
  const std::string dir = testdata::data_dir() + "/horse-gallop";
  if (!std::filesystem::exists(dir + "/frame_0047.ply")) GTEST_SKIP() << "no data in " << dir;
  std::vector<TriMesh> frames;
  ASSERT_TRUE(testdata::read_frames(dir, 0, 48, &frames));
  const WalkRun clean = run_frames(frames, CutGraphOptions().max_clean_detour);
  const WalkRun plain = run_frames(frames, 1.05);
  std::printf("horse-gallop: walk changes %d in %d same-key frames (1.05 limit only: %d in %d)\n",
              clean.walk_changes, clean.same_key, plain.walk_changes, plain.same_key);
  EXPECT_GE(plain.walk_changes, 3) << "no longer enough detours in these frames: pick others";
  EXPECT_LT(clean.walk_changes, plain.walk_changes);
}

}  // namespace
}  // namespace giv::enc
