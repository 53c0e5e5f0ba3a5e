// End-to-end: synthetic closed mesh sequence -> giv::Encoder -> GIV bytes -> libdec + adapter ->
// meshes. Needs the libavcodec adapter for decoding.
#include "giv/encoder.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>

#include "feature_test_meshes.hpp"
#include "h264_encoder.hpp"
#include "mesh_io.hpp"
#include "mesh_topology.hpp"
#include "synth.hpp"
#include "test_data.hpp"
#include "writer/container_writer.hpp"

#ifdef GIV_HAVE_AVCODEC_ADAPTER
#include "giv_dec_avcodec.h"
#endif

namespace giv {
namespace {

using enc::TriMesh;

using enc::testmesh::icosphere;

// Frame t: a sphere with four animated protrusions ("head, arms, leg"). `resampled`: its sampling
// is re-oriented by a per-frame random rotation so that the connectivity differs from frame to
// frame; else the same faces every frame (a tracked mesh).
TriMesh animated_frame(int t, bool resampled) {
  static const TriMesh base = icosphere(3);
  std::mt19937 rng(1234u + 31u * t);
  std::normal_distribution<double> g(0, 1);
  Eigen::Quaterniond q(g(rng), g(rng), g(rng), g(rng));
  q.normalize();
  const Eigen::Matrix3d R = resampled ? q.toRotationMatrix() : Eigen::Matrix3d::Identity();
  const double ph = 0.15 * t;
  const Eigen::Vector3d dirs[4] = {Eigen::Vector3d(0, 1, 0),
                                   Eigen::Vector3d(std::cos(ph), -0.2, std::sin(ph)).normalized(),
                                   Eigen::Vector3d(-1, -0.1 + 0.2 * std::sin(ph), 0.1).normalized(),
                                   Eigen::Vector3d(0.2, -1, 0.3 * std::cos(ph)).normalized()};
  const double len[4] = {0.5, 0.8 + 0.2 * std::sin(ph), 0.7, 0.6};
  TriMesh m = base;
  for (auto& v : m.V) {
    const Eigen::Vector3d p = R * v;
    double r = 1;
    for (int k = 0; k < 4; ++k) {
      const double c = p.dot(dirs[k]);
      r += len[k] * std::exp(-(1 - c) * 12.0);
    }
    v = p * r + Eigen::Vector3d(0.02 * t, 0, 0);
  }
  return m;
}

TriMesh synthetic_frame(int t) {
  return animated_frame(t, true);
}
TriMesh tracked_frame(int t) {
  return animated_frame(t, false);
}
// The tracked frame with its face list rotated by t: other faces (as the encoder compares them).
TriMesh reordered_frame(int t) {
  TriMesh m = tracked_frame(t);
  std::rotate(m.F.begin(), m.F.begin() + t % long(m.F.size()), m.F.end());
  return m;
}

struct Encoded {
  std::vector<uint8_t> bytes;
  std::vector<FrameStats> stats;
  EncoderSummary summary;
};

Encoded encode(const EncoderOptions& base, int frames, TriMesh (*frame)(int) = synthetic_frame) {
  Encoded e;
  EncoderOptions o = base;
  o.progress = [&](const FrameStats& s) { e.stats.push_back(s); };
  auto enc = Encoder::create(o, writer::vector_sink(&e.bytes), writer::vector_patch(&e.bytes));
  EXPECT_TRUE(enc.is_ok()) << enc.status().message();
  if (!enc.is_ok()) return e;
  for (int t = 0; t < frames; ++t) {
    const Status s = enc.value()->add_frame(frame(t), "synthetic_" + std::to_string(t));
    EXPECT_TRUE(s.is_ok()) << s.message();
    if (!s.is_ok()) return e;
  }
  const Status s = enc.value()->finish();
  EXPECT_TRUE(s.is_ok()) << s.message();
  e.summary = enc.value()->summary();
  return e;
}

EncoderOptions small_options() {
  EncoderOptions o;
  o.tiers = {64, 32};
  o.gop = 4;
  o.qp = 12;
  o.preset = "fast";
  return o;
}

// Squared distance from p to triangle abc.
double point_triangle_dist2(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).squaredNorm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).squaredNorm();
  }
  const double denom = 1 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).squaredNorm();
}

TEST(Encoder, RejectsBadOptions) {
  std::vector<uint8_t> bytes;
  EncoderOptions o;
  o.tiers = {};
  EXPECT_EQ(Encoder::create(o, writer::vector_sink(&bytes)).status().code(),
            StatusCode::kInvalidArgument);
  o.tiers = {2};
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.tiers = {64};
  o.bit_depth = 12;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.bit_depth = 10;
  o.gop = 0;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.gop = 30;
  o.stretch_iterations = -1;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.stretch_iterations = 65;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.stretch_iterations = 8;
  o.preset = "warp-speed";
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.preset = "veryslow";
  o.mb_qp_offset_strength = -1;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.mb_qp_offset_strength = 20.5;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.mb_qp_offset_strength = 5;
  o.track_radius = -1;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.track_radius = std::nan("");
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.track_radius = 17;
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.track_radius = 4;
  o.tiers = {64, 32};
  o.tier_qp = {20, 30, 40};  // one entry per tier, or none
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.tier_qp = {20, 52};
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.tier_qp = {20, 30};
  EXPECT_TRUE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.tier_crf = {20, std::nan("")};
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
  o.tier_crf = {};
  o.tier_bitrate_kbps = {100, 0};
  EXPECT_FALSE(Encoder::create(o, writer::vector_sink(&bytes)).is_ok());
}

// Per-tier rates reach each tier's x264 and only that tier's: tier streams are independent, so a
// tier at the common value is coded exactly as without the per-tier list.
TEST(Encoder, PerTierRates) {
  EncoderOptions o = small_options();
  o.qp = 20;
  const Encoded common = encode(o, 6);
  o.tier_qp = {20, 20};
  EXPECT_EQ(encode(o, 6).bytes, common.bytes);
  o.tier_qp = {20, 40};
  const Encoded coarse_small = encode(o, 6);
  ASSERT_EQ(coarse_small.summary.tier_bytes.size(), 2u);
  EXPECT_EQ(coarse_small.summary.tier_bytes[0], common.summary.tier_bytes[0]);
  EXPECT_LT(coarse_small.summary.tier_bytes[1], common.summary.tier_bytes[1] * 7 / 10);

  // A bitrate ladder, and the same ladder reversed: each tier follows its own target.
  o.tier_qp = {};
  o.rate = EncoderOptions::Rate::kBitrate;
  o.bitrate_kbps = 1;  // unused: the per-tier list wins
  o.tier_bitrate_kbps = {400, 40};
  const Encoded ladder = encode(o, 6);
  o.tier_bitrate_kbps = {40, 400};
  const Encoded reversed = encode(o, 6);
  ASSERT_EQ(ladder.summary.tier_bytes.size(), 2u);
  ASSERT_EQ(reversed.summary.tier_bytes.size(), 2u);
  EXPECT_GT(ladder.summary.tier_bytes[0], 2 * reversed.summary.tier_bytes[0]);
  EXPECT_LT(ladder.summary.tier_bytes[1], reversed.summary.tier_bytes[1] / 2);
  // The rate is met, not just ordered: 400 kbit/s at 30 frames/s is 1,667 B per frame. Plain ABR
  // in these 4-frame segments spent about a third of it.
  const double per_frame = double(ladder.summary.tier_bytes[0]) / 6;
  EXPECT_GT(per_frame, 0.6 * 400000 / 8 / 30);
  EXPECT_LT(per_frame, 1.5 * 400000 / 8 / 30);
}

// The option reaches x264: offsets change the bitstream, and 0 codes every macroblock at the
// frame's quantizer. Lossless ignores them (qp 0 everywhere).
TEST(Encoder, MacroblockOffsetsOption) {
  EncoderOptions o = small_options();
  o.qp = 30;
  const Encoded with = encode(o, 3);
  o.mb_qp_offset_strength = 0;
  const Encoded without = encode(o, 3);
  ASSERT_FALSE(with.bytes.empty());
  ASSERT_FALSE(without.bytes.empty());
  EXPECT_NE(with.bytes, without.bytes);
  o.lossless = true;
  const Encoded lossless0 = encode(o, 3);
  o.mb_qp_offset_strength = 5;
  EXPECT_EQ(encode(o, 3).bytes, lossless0.bytes);
}

TEST(Encoder, BadFrameNamesTheSource) {
  std::vector<uint8_t> bytes;
  EncoderOptions o = small_options();
  auto enc = Encoder::create(o, writer::vector_sink(&bytes));
  ASSERT_TRUE(enc.is_ok());
  TriMesh m = synthetic_frame(0);
  m.V[3][1] = std::nan("");
  const Status s = enc.value()->add_frame(m, "broken_frame.ply");
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_NE(s.message().find("broken_frame.ply"), std::string::npos) << s.message();
  // Sticky.
  EXPECT_FALSE(enc.value()->add_frame(synthetic_frame(1), "ok.ply").is_ok());
  TriMesh two = synthetic_frame(0);
  TriMesh other = synthetic_frame(1);
  const int off = int(two.V.size());
  for (auto& v : other.V) two.V.push_back(v + Eigen::Vector3d(10, 0, 0));
  for (auto f : other.F) two.F.push_back({f[0] + off, f[1] + off, f[2] + off});
  auto enc2 = Encoder::create(o, writer::vector_sink(&bytes));
  ASSERT_TRUE(enc2.is_ok());
  const Status s2 = enc2.value()->add_frame(two, "two_pieces.ply");
  EXPECT_NE(s2.message().find("2 components"), std::string::npos) << s2.message();
}

TEST(Encoder, Deterministic) {
  EncoderOptions o = small_options();
  const Encoded a = encode(o, 6);
  const Encoded b = encode(o, 6);
  ASSERT_FALSE(a.bytes.empty());
  EXPECT_EQ(a.bytes, b.bytes);
  o.threads = 1;  // the worker thread changes nothing in the output
  const Encoded c = encode(o, 6);
  EXPECT_EQ(a.bytes, c.bytes);
  EXPECT_EQ(a.summary.frames, 6);
  EXPECT_EQ(a.summary.total_bytes, a.bytes.size());
  ASSERT_EQ(a.summary.tier_bytes.size(), 2u);
  EXPECT_GT(a.summary.tier_bytes[0], a.summary.tier_bytes[1]);
  ASSERT_EQ(a.stats.size(), 6u);
  for (int t = 0; t < 6; ++t) EXPECT_EQ(a.stats[t].frame, t);
  EXPECT_TRUE(a.stats[0].new_layout);
  EXPECT_LT(a.stats[0].temporal_mse_8bit, 0);
  EXPECT_GE(a.stats[1].temporal_mse_8bit, 0);
}

// The progress callback of frame 0 (a chart thread, at its commit) holds the commit until frames 1
// and 2 are queued, so the other chart thread charts them ahead; the file must not change.
TEST(Encoder, ChartingAheadKeepsTheBytes) {
  EncoderOptions o = small_options();
  o.threads = 1;
  const Encoded serial = encode(o, 6);
  ASSERT_FALSE(serial.bytes.empty());
  EXPECT_EQ(serial.summary.charts_ahead, 0);

  o.threads = 2;
  std::mutex mu;
  std::condition_variable cv;
  bool queued = false;
  std::vector<FrameStats> stats;
  o.progress = [&](const FrameStats& s) {
    std::unique_lock<std::mutex> l(mu);
    stats.push_back(s);
    if (s.frame == 0) cv.wait(l, [&] { return queued; });
  };
  std::vector<uint8_t> bytes;
  auto enc = Encoder::create(o, writer::vector_sink(&bytes), writer::vector_patch(&bytes));
  ASSERT_TRUE(enc.is_ok()) << enc.status().message();
  for (int t = 0; t < 6; ++t) {
    const Status s = enc.value()->add_frame(synthetic_frame(t), "synthetic_" + std::to_string(t));
    ASSERT_TRUE(s.is_ok()) << s.message();
    if (t == 2) {
      std::lock_guard<std::mutex> l(mu);
      queued = true;
      cv.notify_all();
    }
  }
  ASSERT_TRUE(enc.value()->finish().is_ok());
  EXPECT_EQ(bytes, serial.bytes);
  EXPECT_GE(enc.value()->summary().charts_ahead, 1);
  ASSERT_EQ(stats.size(), 6u);
  for (int t = 0; t < 6; ++t) {
    EXPECT_EQ(stats[t].frame, t);
    EXPECT_EQ(stats[t].temporal_mse_8bit, serial.stats[t].temporal_mse_8bit);
    EXPECT_EQ(stats[t].new_layout, serial.stats[t].new_layout);
  }
}

TEST(Encoder, LargestComponentOptionDropsTheRest) {
  TriMesh two = synthetic_frame(0);
  TriMesh small = icosphere(1);
  const int off = int(two.V.size());
  for (auto& v : small.V) two.V.push_back(v * 0.2 + Eigen::Vector3d(10, 0, 0));
  for (auto f : small.F) two.F.push_back({f[0] + off, f[1] + off, f[2] + off});
  std::vector<uint8_t> bytes;
  EncoderOptions o = small_options();
  o.largest_component = true;
  std::vector<FrameStats> stats;
  o.progress = [&](const FrameStats& s) { stats.push_back(s); };
  auto enc = Encoder::create(o, writer::vector_sink(&bytes), writer::vector_patch(&bytes));
  ASSERT_TRUE(enc.is_ok());
  const Status s = enc.value()->add_frame(two, "two.ply");
  ASSERT_TRUE(s.is_ok()) << s.message();
  ASSERT_TRUE(enc.value()->finish().is_ok());
  ASSERT_EQ(stats.size(), 1u);
  EXPECT_EQ(stats[0].vertices, int(synthetic_frame(0).V.size()));
  EXPECT_NE(stats[0].warnings.find("dropped 1 components"), std::string::npos) << stats[0].warnings;
}

#ifdef GIV_HAVE_AVCODEC_ADAPTER

struct Decoded {
  std::vector<TriMesh> meshes;
  std::vector<uint32_t> frames;
};

Decoded decode(const std::vector<uint8_t>& bytes, uint32_t tier) {
  Decoded d;
  giv_avc_file* f = nullptr;
  const giv_status s = giv_avc_file_open_memory(bytes.data(), bytes.size(), tier, nullptr, &f);
  EXPECT_EQ(s, GIV_OK) << giv_avc_open_error();
  if (s != GIV_OK) return d;
  for (;;) {
    giv_avc_mesh m;
    const giv_status r = giv_avc_file_next(f, &m);
    if (r == GIV_END_OF_STREAM) break;
    EXPECT_EQ(r, GIV_OK) << giv_avc_file_error(f);
    if (r != GIV_OK) break;
    TriMesh t;
    for (uint32_t i = 0; i < m.vertex_count; ++i) {
      t.V.emplace_back(m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]);
    }
    for (uint32_t i = 0; i < m.triangle_count; ++i) {
      t.F.push_back({int(m.indices[3 * i]), int(m.indices[3 * i + 1]), int(m.indices[3 * i + 2])});
    }
    d.meshes.push_back(std::move(t));
    d.frames.push_back(m.frame);
  }
  giv_avc_file_close(&f);
  return d;
}

// Largest and mean distance from the decoded vertices to the input surface, relative to the
// input's bounding-box diagonal.
std::pair<double, double> distance_to_input(const TriMesh& out, const TriMesh& in) {
  Eigen::Vector3d lo = in.V[0], hi = in.V[0];
  for (const auto& v : in.V) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  const double diag = (hi - lo).norm();
  double worst = 0, sum = 0;
  for (const auto& p : out.V) {
    double best = 1e300;
    for (const auto& f : in.F)
      best = std::min(best, point_triangle_dist2(p, in.V[f[0]], in.V[f[1]], in.V[f[2]]));
    worst = std::max(worst, std::sqrt(best));
    sum += std::sqrt(best);
  }
  return {worst / diag, sum / out.V.size() / diag};
}

void expect_watertight(const TriMesh& m, int frame) {
  enc::MeshTopology topo;
  ASSERT_TRUE(enc::build_topology(m, &topo).is_ok());
  EXPECT_EQ(topo.boundary_edges.size(), 0u) << "frame " << frame;
  EXPECT_EQ(topo.euler(), 2) << "frame " << frame;
  EXPECT_EQ(topo.components.size(), 1u) << "frame " << frame;
  EXPECT_TRUE(topo.is_manifold()) << "frame " << frame;
}

// A lossless decoded frame against its input, both ways: the decoded samples lie on the input,
// and the input is covered. Returns the four distances (of the diagonal) for reporting.
std::array<double, 4> expect_close_to_input(const TriMesh& decoded, const TriMesh& input, int t) {
  const auto [worst, mean] = distance_to_input(decoded, input);
  const auto [back_worst, back_mean] = distance_to_input(input, decoded);
  EXPECT_LT(mean, 0.002) << "frame " << t;
  EXPECT_LT(worst, 0.01) << "frame " << t;
  EXPECT_LT(back_mean, 0.005) << "frame " << t;
  EXPECT_LT(back_worst, 0.03) << "frame " << t;
  return {mean, worst, back_mean, back_worst};
}

// Tier 0 of a lossless file: every frame watertight and close to frame(t).
void expect_lossless_frames(const std::vector<uint8_t>& bytes, int frames, TriMesh (*frame)(int)) {
  const Decoded d = decode(bytes, 0);
  ASSERT_EQ(d.meshes.size(), size_t(frames));
  for (int t = 0; t < frames; ++t) {
    expect_watertight(d.meshes[t], t);
    expect_close_to_input(d.meshes[t], frame(t), t);
  }
}

TEST(Encoder, EndToEndWatertightAndClose) {
  EncoderOptions o = small_options();
  o.lossless = true;
  const int frames = 9;
  const Encoded e = encode(o, frames);
  ASSERT_FALSE(e.bytes.empty());
  EXPECT_GE(e.summary.segments, 3);  // gop 4 over 9 frames
  for (uint32_t tier = 0; tier < 2; ++tier) {
    const Decoded d = decode(e.bytes, tier);
    ASSERT_EQ(d.meshes.size(), size_t(frames)) << "tier " << tier;
    for (int t = 0; t < frames; ++t) {
      EXPECT_EQ(d.frames[t], uint32_t(t));
      expect_watertight(d.meshes[t], t);
      if (tier == 0 && (t == 0 || t == frames - 1)) {
        const auto [mean, worst, back_mean, back_worst] =
            expect_close_to_input(d.meshes[t], synthetic_frame(t), t);
        std::printf(
            "[   info   ] frame %d: decoded->input mean %.5f max %.5f, input->decoded "
            "mean %.5f max %.5f (of the diagonal)\n",
            t, mean, worst, back_mean, back_worst);
      }
    }
  }
}

// A tracked mesh (the same faces every frame) is resampled through the map of each segment's
// first frame: the other frames of the segment are held, consecutive geometry images move less
// than when every frame is charted, the pipeline changes nothing, and every frame still decodes
// watertight and close to its own input.
TEST(Encoder, TrackedMeshHoldsTheMap) {
  EncoderOptions o = small_options();  // gop 4
  o.lossless = true;
  const int frames = 8;
  const Encoded held = encode(o, frames, tracked_frame);
  ASSERT_EQ(held.stats.size(), size_t(frames));
  int n_held = 0;
  double mse_held = 0, mse_charted = 0;
  EXPECT_FALSE(held.stats[0].map_held);
  for (int t = 0; t < frames; ++t) n_held += held.stats[t].map_held;
  EXPECT_GE(n_held, 5);  // of frames 1-7 (frame 4 starts a segment: held if its map is as good)
  o.hold_map = false;
  const Encoded charted = encode(o, frames, tracked_frame);
  ASSERT_EQ(charted.stats.size(), size_t(frames));
  for (int t = 0; t < frames; ++t) {
    EXPECT_FALSE(charted.stats[t].map_held);
    if (held.stats[t].map_held) {
      mse_held += held.stats[t].temporal_mse_8bit;
      mse_charted += charted.stats[t].temporal_mse_8bit;
    }
  }
  std::printf("[   info   ] held frames' temporal MSE %.4f held, %.4f charted\n", mse_held / n_held,
              mse_charted / n_held);
  EXPECT_LT(mse_held, mse_charted);
  o.hold_map = true;
  o.threads = 1;
  EXPECT_EQ(encode(o, frames, tracked_frame).bytes, held.bytes);
  // Different faces every frame: nothing to hold.
  o.threads = 2;
  for (const FrameStats& st : encode(o, 5, reordered_frame).stats) EXPECT_FALSE(st.map_held);

  expect_lossless_frames(held.bytes, frames, tracked_frame);
}

// Frames charted afresh: inside a segment each frame's samples are tracked toward the frame
// before's, at segment starts never. (synthetic_frame keeps the icosphere's face list while the
// sphere turns under the shape, so holding is turned off: every frame is charted.)
TEST(Encoder, ChartedFramesAreTracked) {
  EncoderOptions o = small_options();  // gop 4
  o.lossless = true;
  o.hold_map = false;
  const int frames = 8;
  const Encoded tracked = encode(o, frames);
  o.track_radius = 0;
  const Encoded untracked = encode(o, frames);
  ASSERT_EQ(tracked.stats.size(), size_t(frames));
  ASSERT_EQ(untracked.stats.size(), size_t(frames));
  double mse_tracked = 0, mse_untracked = 0;
  int inside = 0;
  for (int t = 0; t < frames; ++t) {
    EXPECT_FALSE(tracked.stats[t].map_held);
    EXPECT_EQ(untracked.stats[t].samples_tracked, 0);
    if (t % 4 == 0 || tracked.stats[t].new_layout) {
      EXPECT_EQ(tracked.stats[t].samples_tracked, 0) << "frame " << t;
      continue;
    }
    EXPECT_GT(tracked.stats[t].samples_tracked, 0) << "frame " << t;
    mse_tracked += tracked.stats[t].temporal_mse_8bit;
    mse_untracked += untracked.stats[t].temporal_mse_8bit;
    ++inside;
  }
  ASSERT_GE(inside, 4);
  std::printf("[   info   ] temporal MSE inside segments %.4f tracked, %.4f untracked\n",
              mse_tracked / inside, mse_untracked / inside);
  EXPECT_LT(mse_tracked, 0.7 * mse_untracked);
  o.track_radius = EncoderOptions().track_radius;
  o.threads = 1;
  EXPECT_EQ(encode(o, frames).bytes, tracked.bytes);
  expect_lossless_frames(tracked.bytes, frames, synthetic_frame);
}

TEST(Encoder, LossyAndBaselineDecode) {
  EncoderOptions o = small_options();
  o.qp = 24;
  o.temporal = false;
  const Encoded e = encode(o, 4);
  ASSERT_EQ(e.stats.size(), 4u);
  const Decoded d = decode(e.bytes, 0);
  ASSERT_EQ(d.meshes.size(), 4u);
  for (int t = 0; t < 4; ++t) {
    expect_watertight(d.meshes[t], t);
    const auto [worst, mean] = distance_to_input(d.meshes[t], synthetic_frame(t));
    EXPECT_LT(mean, 0.01) << "frame " << t;
    (void)worst;
  }
}

// Every segment starts with an IDR in every tier, and segments hold at most gop frames.
TEST(Encoder, IdrAtEverySegmentStart) {
  EncoderOptions o = small_options();
  const Encoded e = encode(o, 10);
  for (uint32_t tier = 0; tier < 2; ++tier) {
    giv_decoder* dec = nullptr;
    ASSERT_EQ(giv_decoder_create(nullptr, &dec), GIV_OK);
    ASSERT_EQ(giv_decoder_push(dec, e.bytes.data(), e.bytes.size(), nullptr), GIV_OK);
    ASSERT_EQ(giv_decoder_end_of_input(dec), GIV_OK);
    ASSERT_EQ(giv_decoder_select_tier(dec, tier), GIV_OK);
    int last_segment = -1, in_segment = 0, count = 0;
    for (;;) {
      giv_access_unit au;
      const giv_status s = giv_decoder_next_access_unit(dec, &au);
      if (s == GIV_END_OF_STREAM) break;
      ASSERT_EQ(s, GIV_OK) << giv_decoder_last_error(dec);
      EXPECT_EQ(au.tier, tier);
      const bool first = int(au.segment) != last_segment;
      in_segment = first ? 1 : in_segment + 1;
      last_segment = int(au.segment);
      EXPECT_LE(in_segment, o.gop);
      EXPECT_EQ(bool(au.is_idr), first) << "frame " << au.frame;
      EXPECT_EQ(enc::annexb_has_idr(au.data, au.size), first) << "frame " << au.frame;
      ++count;
    }
    EXPECT_EQ(count, 10);
    giv_decoder_destroy(&dec);
  }
}

using enc::testdata::data_dir;
using enc::testdata::read_frames;

// Encodes `in` with `o`, collecting every frame's statistics; the file's bytes.
// The fresh-cut tests on real frames: one 128 tier at qp 30, quick x264.
EncoderOptions fresh_cut_test_options() {
  EncoderOptions o;
  o.tiers = {128};
  o.qp = 30;
  o.preset = "ultrafast";
  o.refine_vertices = 0;  // refined, these frames no longer squeeze or fold
  o.hold_map = false;     // pcow is a tracked mesh: held frames are not charted, so never fold
  return o;
}

// Tier 0 of `bytes` decodes to `frames` frames, each watertight.
void expect_decodes_watertight(const std::vector<uint8_t>& bytes, int frames) {
  const Decoded d = decode(bytes, 0);
  ASSERT_EQ(d.meshes.size(), size_t(frames));
  for (int t = 0; t < frames; ++t) expect_watertight(d.meshes[size_t(t)], t);
}

std::vector<uint8_t> encode_collecting(EncoderOptions o, const std::vector<TriMesh>& in,
                                       std::vector<FrameStats>* stats) {
  o.progress = [stats](const FrameStats& s) { stats->push_back(s); };
  std::vector<uint8_t> bytes;
  auto enc = Encoder::create(o, writer::vector_sink(&bytes), writer::vector_patch(&bytes));
  EXPECT_TRUE(enc.is_ok());
  if (!enc.is_ok()) return bytes;
  for (const TriMesh& m : in) EXPECT_TRUE(enc.value()->add_frame(m, "f").is_ok());
  EXPECT_TRUE(enc.value()->finish().is_ok());
  return bytes;
}

// Real data: the first frames of Samba at 8 bits (also covers the 8-bit path end to end).
TEST(Encoder, SambaFramesEndToEnd) {
  const std::string dir = data_dir() + "/samba";
  if (!std::filesystem::exists(dir + "/frame_0000.ply")) GTEST_SKIP() << "no samba data in " << dir;
  const int frames = 6;
  std::vector<TriMesh> in;
  ASSERT_TRUE(read_frames(dir, 0, frames, &in));
  EncoderOptions o;
  o.tiers = {64};
  o.bit_depth = 8;
  o.qp = 10;
  o.preset = "fast";
  std::vector<uint8_t> bytes;
  auto enc = Encoder::create(o, writer::vector_sink(&bytes), writer::vector_patch(&bytes));
  ASSERT_TRUE(enc.is_ok());
  for (int t = 0; t < frames; ++t) {
    const Status s = enc.value()->add_frame(in[t], "samba " + std::to_string(t));
    ASSERT_TRUE(s.is_ok()) << s.message();
  }
  ASSERT_TRUE(enc.value()->finish().is_ok());
  const Decoded d = decode(bytes, 0);
  ASSERT_EQ(d.meshes.size(), size_t(frames));
  for (int t = 0; t < frames; ++t) expect_watertight(d.meshes[t], t);
  // Relative RMS-like check on frame 0 only (brute force distance is slow on 20k faces).
  const auto [worst, mean] = distance_to_input(d.meshes[0], in[0]);
  EXPECT_LT(mean, 0.02);
  (void)worst;
}

// Real data: Samba frames 0-31 at gop 30. The map charted on frame 30 misses the toes of one foot
// (the lossless Hausdorff distance of frames 30-45 was 0.016 against 0.008 before); the map held
// since frame 0 misses less, so at the segment start it is kept instead of the fresh chart.
TEST(Encoder, SegmentStartKeepsTheBetterMap) {
  const std::string dir = data_dir() + "/samba";
  if (!std::filesystem::exists(dir + "/frame_0000.ply")) GTEST_SKIP() << "no samba data in " << dir;
  const int frames = 32;
  std::vector<TriMesh> in;
  ASSERT_TRUE(read_frames(dir, 0, frames, &in));
  EncoderOptions o;
  o.tiers = {128};
  o.qp = 30;
  o.preset = "ultrafast";
  std::vector<FrameStats> held, charted;
  const std::vector<uint8_t> bytes = encode_collecting(o, in, &held);
  o.hold_map = false;
  encode_collecting(o, in, &charted);
  ASSERT_EQ(held.size(), size_t(frames));
  ASSERT_EQ(charted.size(), size_t(frames));
  // The case: frame 30's fresh chart misses more of the surface than the held map does.
  EXPECT_GT(charted[30].resample_error, held[29].resample_error);
  EXPECT_TRUE(held[30].map_held);
  EXPECT_FALSE(held[30].new_layout);  // the same layout in the next segment
  EXPECT_LT(held[30].resample_error, charted[30].resample_error);
  expect_decodes_watertight(bytes, frames);
}

// Real data: pcow frames 140-175. The cut kept from frame 140 on routes paths where the maps of
// frames 154-175 fold (2-150 flipped triangles without fresh cuts, polished); such frames must be
// cut afresh ("fold") and come out with fewer than fresh_cut_flips flipped triangles, every frame
// watertight.
TEST(Encoder, FoldedChartIsCutAfresh) {
  const std::string dir = data_dir() + "/pcow";
  if (!std::filesystem::exists(dir + "/frame_0175.ply")) GTEST_SKIP() << "no data in " << dir;
  const int frames = 36;
  std::vector<TriMesh> in;
  ASSERT_TRUE(read_frames(dir, 140, frames, &in));
  auto run = [&](int fresh_cut_flips, std::vector<FrameStats>* stats) {
    EncoderOptions o = fresh_cut_test_options();
    o.fresh_cut_flips = fresh_cut_flips;
    o.fresh_cut_stretch = 0;  // the fold is also a squeeze: test one rule
    return encode_collecting(o, in, stats);
  };
  std::vector<FrameStats> kept, fresh;
  run(0, &kept);
  const std::vector<uint8_t> bytes = run(EncoderOptions().fresh_cut_flips, &fresh);
  ASSERT_EQ(kept.size(), size_t(frames));
  ASSERT_EQ(fresh.size(), size_t(frames));
  int folded = 0, refolded = 0, folds = 0;
  for (int t = 0; t < frames; ++t) {
    folded += kept[size_t(t)].flipped >= EncoderOptions().fresh_cut_flips;
    refolded += fresh[size_t(t)].flipped >= EncoderOptions().fresh_cut_flips;
    folds += fresh[size_t(t)].layout_change == "fold";
  }
  EXPECT_GE(folded, 1) << "the kept cut no longer folds these frames: pick others";
  EXPECT_EQ(refolded, 0);
  EXPECT_GE(folds, 1);
  expect_decodes_watertight(bytes, frames);
}

// Real data: samba-mixed frames 0-59 (remeshed to 1000/500/250/125 vertices in turn). Under the
// kept cut some frames' maps are squeezed (stretch 4-17 against a median of ~2.2: a strip
// between two paths); cut afresh ("squeeze"), none may stay above twice the median.
TEST(Encoder, SqueezedChartIsCutAfresh) {
  const std::string dir = data_dir() + "/samba-mixed";
  if (!std::filesystem::exists(dir + "/frame_0059.ply")) GTEST_SKIP() << "no data in " << dir;
  const int frames = 60;
  std::vector<TriMesh> in;
  ASSERT_TRUE(read_frames(dir, 0, frames, &in));
  auto run = [&](double fresh_cut_stretch, std::vector<FrameStats>* stats) {
    EncoderOptions o = fresh_cut_test_options();
    o.fresh_cut_stretch = fresh_cut_stretch;
    return encode_collecting(o, in, stats);
  };
  auto median = [](const std::vector<FrameStats>& st) {
    std::vector<double> v;
    for (const auto& s : st) v.push_back(s.stretch);
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
  };
  std::vector<FrameStats> kept, fresh;
  run(0, &kept);
  const std::vector<uint8_t> bytes = run(EncoderOptions().fresh_cut_stretch, &fresh);
  ASSERT_EQ(kept.size(), size_t(frames));
  ASSERT_EQ(fresh.size(), size_t(frames));
  const double mk = median(kept), mf = median(fresh);
  int squeezed = 0, still = 0, squeezes = 0;
  for (int t = 0; t < frames; ++t) {
    squeezed += kept[size_t(t)].stretch > 2 * mk;
    still += fresh[size_t(t)].stretch > 2 * mf;
    squeezes += fresh[size_t(t)].layout_change == "squeeze";
  }
  EXPECT_GE(squeezed, 3) << "the kept cut no longer squeezes these frames: pick others";
  EXPECT_EQ(still, 0);
  EXPECT_GE(squeezes, 3);
  expect_decodes_watertight(bytes, frames);
}

// Real data: samba-mixed frames 0-59 again. A fresh cut that is kept is followed by the next
// frames (one layout jump, not a jump there and back to the squeezing cut), also by frames
// already cut ahead when threads >= 2: the file is the same with 1 and 2 threads. With a GOP
// longer than the run, a new layout no rule names ("gop", "other") is such a way back.
TEST(Encoder, FreshCutIsFollowed) {
  const std::string dir = data_dir() + "/samba-mixed";
  if (!std::filesystem::exists(dir + "/frame_0059.ply")) GTEST_SKIP() << "no data in " << dir;
  const int frames = 60;
  std::vector<TriMesh> in;
  ASSERT_TRUE(read_frames(dir, 0, frames, &in));
  auto run = [&](int threads, std::vector<FrameStats>* stats) {
    EncoderOptions o = fresh_cut_test_options();
    o.gop = 1000;
    o.threads = threads;
    return encode_collecting(o, in, stats);
  };
  std::vector<FrameStats> two, one;
  const std::vector<uint8_t> bytes = run(2, &two);
  EXPECT_TRUE(bytes == run(1, &one)) << "output depends on the thread count";
  ASSERT_EQ(two.size(), size_t(frames));
  int fresh = 0;
  for (int t = 0; t < frames; ++t) {
    const FrameStats& s = two[size_t(t)];
    fresh += s.layout_change == "squeeze" || s.layout_change == "fold";
    EXPECT_FALSE(s.new_layout && (s.layout_change == "gop" || s.layout_change == "other"))
        << "frame " << t << " went back to an earlier cut";
  }
  EXPECT_GE(fresh, 3) << "no longer enough fresh cuts in these frames: pick others";
}

// The synthetic performer's arms and legs are long protrusions cut along their length: a plain
// mean-value map squeezes them exponentially towards the cut tips (measured: 5% of the diagonal
// of the input farther than that from the lossless decoded surface at N = 128). The encoder's
// stretch reweighting must bring every input vertex close to the decoded surface.
TEST(Encoder, PerformerLimbsCoveredAtLossless) {
  enc::SynthOptions so;
  const TriMesh in = enc::synth_frame(so, 10);
  ASSERT_FALSE(in.V.empty());
  auto coverage = [&](int stretch_iterations) {
    EncoderOptions o;
    o.tiers = {128};
    o.lossless = true;
    o.preset = "ultrafast";
    o.stretch_iterations = stretch_iterations;
    std::vector<uint8_t> bytes;
    auto enc = Encoder::create(o, writer::vector_sink(&bytes), writer::vector_patch(&bytes));
    EXPECT_TRUE(enc.is_ok());
    if (!enc.is_ok()) return 1.0;
    EXPECT_TRUE(enc.value()->add_frame(in, "performer").is_ok());
    EXPECT_TRUE(enc.value()->finish().is_ok());
    const Decoded d = decode(bytes, 0);
    EXPECT_EQ(d.meshes.size(), 1u);
    if (d.meshes.size() != 1) return 1.0;
    expect_watertight(d.meshes[0], 0);
    TriMesh sample;  // every other input vertex keeps the brute-force distance fast
    for (size_t v = 0; v < in.V.size(); v += 2) sample.V.push_back(in.V[v]);
    return distance_to_input(sample, d.meshes[0]).first;  // of the decoded diagonal (~ input)
  };
  const double plain = coverage(0);
  const double reweighted = coverage(EncoderOptions().stretch_iterations);
  std::printf(
      "[   info   ] performer, N=128 lossless: input->decoded max %.4f (plain map %.4f) of "
      "the diagonal\n",
      reweighted, plain);
  EXPECT_LT(reweighted, 0.015);
  EXPECT_LT(reweighted, 0.5 * plain);
}

// Real data: the elephant (2,775 vertices, genus 3). Cut as it is, the handle loops and paths
// leave strips the map squeezes (lossless Hausdorff 8% of the diagonal); refined to
// refine_vertices first, the cut and the map have room (0.7%). Same surface either way.
TEST(Encoder, CoarseFrameIsRefined) {
  const std::string path = data_dir() + "/static/elephant.ply";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "no " << path;
  TriMesh in;
  ASSERT_TRUE(enc::read_mesh(path, &in).is_ok());
  ASSERT_LT(int(in.V.size()), EncoderOptions().refine_vertices) << "pick a coarser mesh";
  auto coverage = [&](int refine_vertices) {
    EncoderOptions o;
    o.tiers = {128};
    o.lossless = true;
    o.preset = "ultrafast";
    o.refine_vertices = refine_vertices;
    std::vector<FrameStats> stats;
    const std::vector<uint8_t> bytes = encode_collecting(o, {in}, &stats);
    const Decoded d = decode(bytes, 0);
    EXPECT_EQ(d.meshes.size(), 1u);
    if (d.meshes.size() != 1 || stats.size() != 1) return 1.0;
    EXPECT_EQ(stats[0].vertices, int(in.V.size()));  // of the input, not of the refined mesh
    enc::MeshTopology topo;
    EXPECT_TRUE(enc::build_topology(d.meshes[0], &topo).is_ok());
    EXPECT_TRUE(topo.is_closed() && topo.is_manifold());
    EXPECT_EQ(topo.genus(), 3);
    // Both ways: input vertices to the decoded surface, and decoded triangles (their centroids:
    // the squeezed strips are long triangles) to the input.
    TriMesh centroids;
    for (const auto& f : d.meshes[0].F)
      centroids.V.push_back((d.meshes[0].V[f[0]] + d.meshes[0].V[f[1]] + d.meshes[0].V[f[2]]) / 3);
    return std::max(distance_to_input(in, d.meshes[0]).first,
                    distance_to_input(centroids, in).first);
  };
  const double plain = coverage(0);
  const double refined = coverage(EncoderOptions().refine_vertices);
  std::printf("[   info   ] elephant, N=128 lossless: largest distance %.4f (unrefined %.4f)\n",
              refined, plain);
  EXPECT_GT(plain, 0.03) << "the unrefined elephant is no longer squeezed: pick another mesh";
  EXPECT_LT(refined, 0.015);
}

// Real data: tvmc-dancer frames 4-5, largest piece (an open fragment of ~2.9k vertices). Refined,
// frame 5's map folds (an uncut limb squeezed past what the solver resolves); the frame is then
// cut and charted as given ("unrefined"), which folds less.
TEST(Encoder, FoldingRefinedFrameFallsBackToTheInput) {
  const std::string dir = data_dir() + "/tvmc-dancer";
  if (!std::filesystem::exists(dir + "/frame_0005.ply")) GTEST_SKIP() << "no data in " << dir;
  std::vector<TriMesh> in;
  ASSERT_TRUE(read_frames(dir, 4, 2, &in));
  EncoderOptions o = fresh_cut_test_options();
  o.refine_vertices = EncoderOptions().refine_vertices;
  o.largest_component = true;
  o.condition = false;  // the case is the largest atlas island of the frames as stored
  std::vector<FrameStats> folded, fixed;
  o.fresh_cut_flips = 0;  // no fold rule: the refined chart as it is
  encode_collecting(o, in, &folded);
  o.fresh_cut_flips = EncoderOptions().fresh_cut_flips;
  const std::vector<uint8_t> bytes = encode_collecting(o, in, &fixed);
  ASSERT_EQ(folded.size(), 2u);
  ASSERT_EQ(fixed.size(), 2u);
  ASSERT_GE(folded[1].flipped, o.fresh_cut_flips)
      << "the refined frame no longer folds: pick another";
  EXPECT_EQ(fixed[1].layout_change, "unrefined");
  EXPECT_LT(fixed[1].flipped, folded[1].flipped);
  EXPECT_EQ(decode(bytes, 0).meshes.size(), 2u);
}

#endif  // GIV_HAVE_AVCODEC_ADAPTER

}  // namespace
}  // namespace giv
