#include "h264_encoder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#ifdef GIV_HAVE_AVCODEC_ADAPTER
#include "giv_dec_avcodec.h"
#endif

namespace giv::enc {
namespace {

// A smooth deforming field per plane (like a geometry image) plus a little noise.
PlanarImage make_image(int w, int h, int bits, int t, uint32_t seed) {
  PlanarImage im;
  im.width = w;
  im.height = h;
  std::mt19937 rng(seed + 977u * t);
  std::uniform_int_distribution<int> noise(-2, 2);
  const double maxv = (1 << bits) - 1;
  for (int p = 0; p < 3; ++p) {
    im.plane[p].resize(size_t(w) * h);
    for (int y = 0; y < h; ++y) {
      for (int x = 0; x < w; ++x) {
        const double u = double(x) / (w - 1), v = double(y) / (h - 1);
        const double val = 0.5 + 0.35 * std::sin(3.1 * u + 2.0 * v + 0.7 * p + 0.05 * t) *
                                     std::cos(2.3 * v - 1.1 * u + 0.4 * p);
        const int q = int(std::lround(val * maxv)) + noise(rng);
        im.plane[p][size_t(y) * w + x] = uint16_t(std::clamp(q, 0, int(maxv)));
      }
    }
  }
  return im;
}

std::vector<int> nal_types(const AccessUnit& au) {
  std::vector<int> t;
  for_each_nal(au.bytes.data(), au.bytes.size(),
               [&](int type, const uint8_t*, size_t) { t.push_back(type); });
  return t;
}

bool has(const std::vector<int>& v, int x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

TEST(H264Encoder, AnnexBParsing) {
  const uint8_t s[] = {0, 0, 0, 1, 0x67, 1, 2, 0, 0, 1, 0x68, 3, 0, 0, 0, 1, 0x65, 9, 0, 0};
  std::vector<std::pair<int, size_t>> got;
  for_each_nal(s, sizeof s, [&](int t, const uint8_t*, size_t n) { got.push_back({t, n}); });
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0], std::make_pair(7, size_t(3)));
  EXPECT_EQ(got[1], std::make_pair(8, size_t(2)));
  EXPECT_EQ(got[2], std::make_pair(5, size_t(2)));
  EXPECT_TRUE(annexb_has_idr(s, sizeof s));
  EXPECT_FALSE(annexb_has_idr(s, 12));
}

TEST(H264Encoder, RejectsBadOptions) {
  H264Options o;
  EXPECT_FALSE(H264Encoder::create(o).is_ok());  // no size
  o.width = o.height = 16;
  o.bit_depth = 12;
  EXPECT_EQ(H264Encoder::create(o).status().code(), StatusCode::kInvalidArgument);
  o.bit_depth = 10;
  o.qp = 60;
  EXPECT_FALSE(H264Encoder::create(o).is_ok());
  o.qp = 20;
  o.preset = "no-such-preset";
  EXPECT_FALSE(H264Encoder::create(o).is_ok());
  o.preset = "medium";
  o.b_frames = -1;
  EXPECT_EQ(H264Encoder::create(o).status().code(), StatusCode::kInvalidArgument);
  o.b_frames = 17;
  EXPECT_EQ(H264Encoder::create(o).status().code(), StatusCode::kInvalidArgument);
}

TEST(H264Encoder, GopStructureAndForcedIdr) {
  H264Options o;
  o.width = 33;
  o.height = 33;
  o.qp = 24;
  auto enc = H264Encoder::create(o);
  ASSERT_TRUE(enc.is_ok()) << enc.status().message();
  std::vector<AccessUnit> aus;
  for (int t = 0; t < 10; ++t) {
    ASSERT_TRUE(enc.value()->encode(make_image(33, 33, 10, t, 1), t == 6, &aus).is_ok());
  }
  ASSERT_TRUE(enc.value()->flush(&aus).is_ok());
  ASSERT_EQ(aus.size(), 10u);
  for (int t = 0; t < 10; ++t) {
    const auto types = nal_types(aus[t]);
    EXPECT_EQ(aus[t].frame, t);
    const bool idr = t == 0 || t == 6;
    EXPECT_EQ(aus[t].idr, idr) << t;
    EXPECT_EQ(has(types, 5), idr) << t;
    EXPECT_EQ(has(types, 7), idr) << t;  // SPS repeated at every IDR
    EXPECT_EQ(has(types, 8), idr) << t;  // PPS
    EXPECT_FALSE(has(types, 6)) << t;    // SEI stripped
    if (!idr) {
      EXPECT_TRUE(has(types, 1)) << t;  // non-IDR slice
    }
    // Annex B: starts with a start code.
    ASSERT_GE(aus[t].bytes.size(), 4u);
    EXPECT_TRUE(aus[t].bytes[0] == 0 && aus[t].bytes[1] == 0);
  }
}

TEST(H264Encoder, Deterministic) {
  H264Options o;
  o.width = o.height = 40;
  o.qp = 18;
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 6; ++t) ims.push_back(make_image(40, 40, 10, t, 3));
  std::vector<const PlanarImage*> ptrs;
  for (auto& im : ims) ptrs.push_back(&im);
  std::vector<AccessUnit> a, b;
  ASSERT_TRUE(encode_gop(o, ptrs, &a).is_ok());
  ASSERT_TRUE(encode_gop(o, ptrs, &b).is_ok());
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].bytes, b[i].bytes) << i;
}

TEST(H264Encoder, RateModes) {
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 8; ++t) ims.push_back(make_image(48, 48, 10, t, 5));
  std::vector<const PlanarImage*> ptrs;
  for (auto& im : ims) ptrs.push_back(&im);
  auto total = [&](const H264Options& o) {
    std::vector<AccessUnit> aus;
    const Status s = encode_gop(o, ptrs, &aus);
    EXPECT_TRUE(s.is_ok()) << s.message();
    size_t n = 0;
    for (auto& a : aus) n += a.bytes.size();
    return n;
  };
  H264Options o;
  o.width = o.height = 48;
  o.lossless = true;
  const size_t lossless = total(o);
  o.lossless = false;
  o.qp = 30;
  const size_t qp30 = total(o);
  o.rate = H264Options::Rate::kCrf;
  o.crf = 30;
  const size_t crf30 = total(o);
  o.rate = H264Options::Rate::kBitrate;
  o.bitrate_kbps = 200;
  const size_t abr = total(o);
  EXPECT_GT(lossless, qp30);
  EXPECT_GT(lossless, crf30);
  EXPECT_GT(abr, 0u);
  EXPECT_LT(abr, lossless);
}

// Planes that are linear ramps moving with t: every sample step (and so every macroblock's
// largest step) is the same, and mb_qp_offsets gives 0 everywhere.
PlanarImage make_ramp(int w, int h, int t) {
  PlanarImage im;
  im.width = w;
  im.height = h;
  for (int p = 0; p < 3; ++p) {
    im.plane[p].resize(size_t(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        im.plane[p][size_t(y) * w + x] = uint16_t(100 + (3 + p) * x + (2 + p) * y + 5 * t);
  }
  return im;
}

TEST(MbQpOffsets, FollowTheLargestStepPerMacroblock) {
  std::vector<float> off;
  PlanarImage im = make_ramp(40, 36, 0);  // 3 x 3 macroblocks, partial ones at the right/bottom
  mb_qp_offsets(im, 3, 6, &off);
  ASSERT_EQ(off.size(), 9u);
  for (float v : off) EXPECT_EQ(v, 0.f);
  mb_qp_offsets(im, 0, 6, &off);  // strength 0: no offsets
  for (float v : off) EXPECT_EQ(v, 0.f);
  // 6 x 6 macroblocks: steps 4x longer inside macroblock (1, 1) give -3 log2(4) = -6; 16x longer in
  // (4, 0) give -12, clamped to -8. Their neighbours' edge samples see the long steps too; the
  // median macroblock is an untouched one (offset 0).
  im = make_ramp(96, 96, 0);
  for (int p = 0; p < 3; ++p)
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 96; ++x) {
        int v = 100 + x + y;
        if (x >= 16 && x < 32 && y >= 16 && y < 32) v += 3 * ((x + y) % 2);
        if (x >= 64 && x < 80 && y < 16) v += 15 * ((x + y) % 2);
        im.plane[p][size_t(y) * 96 + x] = uint16_t(v);
      }
  mb_qp_offsets(im, 3, 8, &off);
  ASSERT_EQ(off.size(), 36u);
  EXPECT_NEAR(off[1 * 6 + 1], -6.f, 1e-4);
  EXPECT_EQ(off[0 * 6 + 4], -8.f);
  EXPECT_LT(off[1 * 6 + 2], 0.f);  // edge samples next to (1, 1)
  EXPECT_EQ(off[0], 0.f);
  EXPECT_EQ(off[5 * 6 + 5], 0.f);
}

// With every offset 0 the constant-rate-factor configuration that carries the offsets codes the
// same bitstream as constant qp, IDR (ipratio) and B-frames (pbratio) included.
TEST(H264Encoder, ZeroMacroblockOffsetsMatchConstantQp) {
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 9; ++t) ims.push_back(make_ramp(48, 32, t));
  std::vector<const PlanarImage*> ptrs;
  for (const auto& im : ims) ptrs.push_back(&im);
  for (const char* preset : {"medium", "veryslow"}) {
    H264Options o;
    o.width = 48;
    o.height = 32;
    o.qp = 30;
    o.b_frames = 3;
    o.preset = preset;
    o.mb_offset_strength = 0;
    std::vector<AccessUnit> plain, with;
    ASSERT_TRUE(encode_gop(o, ptrs, &plain).is_ok());
    o.mb_offset_strength = 3;
    ASSERT_TRUE(encode_gop(o, ptrs, &with).is_ok());
    ASSERT_EQ(plain.size(), with.size());
    for (size_t i = 0; i < plain.size(); ++i) EXPECT_EQ(plain[i].bytes, with[i].bytes) << preset;
  }
}

#ifdef GIV_HAVE_AVCODEC_ADAPTER

// Decodes access units through the adapter into planar images.
// luma_only: 4:2:0 pictures (luma tiles), whose chroma planes are smaller: plane 0 only.
std::vector<PlanarImage> decode_all(const std::vector<AccessUnit>& aus, int expect_bits,
                                    bool luma_only = false) {
  std::vector<PlanarImage> out;
  giv_avc_decoder* d = nullptr;
  EXPECT_EQ(giv_avc_create(1, &d), GIV_OK);
  if (!d) return out;
  auto take = [&](bool flushing) {
    for (;;) {
      giv_picture pic;
      uint32_t frame = 0;
      const giv_status s = giv_avc_receive(d, &pic, &frame);
      if (s == GIV_ERR_NEED_MORE_DATA || s == GIV_END_OF_STREAM) {
        EXPECT_TRUE(flushing || s == GIV_ERR_NEED_MORE_DATA);
        return;
      }
      EXPECT_EQ(s, GIV_OK);
      if (s != GIV_OK) return;
      EXPECT_EQ(frame, out.size());
      EXPECT_EQ(pic.bit_depth, expect_bits);
      PlanarImage im;
      im.width = int(pic.width);
      im.height = int(pic.height);
      for (int p = 0; p < (luma_only ? 1 : 3); ++p) {
        im.plane[p].resize(size_t(im.width) * im.height);
        for (int y = 0; y < im.height; ++y) {
          const auto* row = static_cast<const uint8_t*>(pic.planes[p]) + y * pic.stride_bytes[p];
          for (int x = 0; x < im.width; ++x) {
            uint16_t v;
            if (pic.bit_depth == 8) {
              v = row[x];
            } else {
              std::memcpy(&v, row + 2 * x, 2);
            }
            im.plane[p][size_t(y) * im.width + x] = v;
          }
        }
      }
      out.push_back(std::move(im));
    }
  };
  for (const auto& au : aus) {
    EXPECT_EQ(giv_avc_send(d, au.bytes.data(), au.bytes.size(), uint32_t(au.frame)), GIV_OK);
    take(false);
  }
  EXPECT_EQ(giv_avc_flush(d), GIV_OK);
  take(true);
  giv_avc_destroy(&d);
  EXPECT_EQ(d, nullptr);
  return out;
}

double plane_mse(const PlanarImage& a, const PlanarImage& b, int p) {
  double s = 0;
  for (size_t i = 0; i < a.plane[p].size(); ++i) {
    const double d = double(a.plane[p][i]) - b.plane[p][i];
    s += d * d;
  }
  return s / a.plane[p].size();
}

// Offsets reach x264: the rough macroblock is coded more finely than at constant qp.
TEST(H264Encoder, MacroblockOffsetsRefineLongSteps) {
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 4; ++t) {
    PlanarImage im = make_image(64, 64, 10, t, 41);
    for (int p = 0; p < 3; ++p)
      for (int y = 16; y < 32; ++y)
        for (int x = 16; x < 32; ++x)
          im.plane[p][size_t(y) * 64 + x] += uint16_t(40 * ((x * y + t) % 3));
    ims.push_back(std::move(im));
  }
  std::vector<const PlanarImage*> ptrs;
  for (const auto& im : ims) ptrs.push_back(&im);
  auto mb_error = [&](double strength) {
    H264Options o;
    o.width = o.height = 64;
    o.qp = 36;
    o.mb_offset_strength = strength;
    std::vector<AccessUnit> aus;
    EXPECT_TRUE(encode_gop(o, ptrs, &aus).is_ok());
    const auto dec = decode_all(aus, 10);
    double e = 0;
    for (size_t f = 0; f < dec.size() && f < ims.size(); ++f)
      for (int p = 0; p < 3; ++p)
        for (int y = 16; y < 32; ++y)
          for (int x = 16; x < 32; ++x) {
            const double d =
                double(dec[f].plane[p][size_t(y) * 64 + x]) - ims[f].plane[p][size_t(y) * 64 + x];
            e += d * d;
          }
    return e;
  };
  EXPECT_LT(mb_error(3), 0.5 * mb_error(0));
}

class LosslessTest : public ::testing::TestWithParam<int> {};

TEST_P(LosslessTest, BitExactRoundTrip) {
  const int bits = GetParam();
  H264Options o;
  o.width = 37;  // odd sizes work in 4:4:4
  o.height = 29;
  o.bit_depth = bits;
  o.lossless = true;
  o.preset = "fast";
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 7; ++t) ims.push_back(make_image(37, 29, bits, t, 11));
  ims[3].plane[1][5] = uint16_t((1 << bits) - 1);  // extremes survive
  ims[3].plane[2][6] = 0;
  std::vector<const PlanarImage*> ptrs;
  for (auto& im : ims) ptrs.push_back(&im);
  std::vector<AccessUnit> aus;
  const Status s = encode_gop(o, ptrs, &aus);
  ASSERT_TRUE(s.is_ok()) << s.message();
  const auto dec = decode_all(aus, bits);
  ASSERT_EQ(dec.size(), ims.size());
  for (size_t t = 0; t < ims.size(); ++t) {
    ASSERT_EQ(dec[t].width, 37);
    ASSERT_EQ(dec[t].height, 29);
    for (int p = 0; p < 3; ++p) EXPECT_EQ(dec[t].plane[p], ims[t].plane[p]) << t << " " << p;
  }
}

INSTANTIATE_TEST_SUITE_P(Depths, LosslessTest, ::testing::Values(8, 10));

TEST(H264Encoder, LossyQpEqualQualityAcrossPlanes) {
  H264Options o;
  o.width = o.height = 64;
  o.qp = 20;
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 8; ++t) ims.push_back(make_image(64, 64, 10, t, 21));
  std::vector<const PlanarImage*> ptrs;
  for (auto& im : ims) ptrs.push_back(&im);
  std::vector<AccessUnit> aus;
  ASSERT_TRUE(encode_gop(o, ptrs, &aus).is_ok());
  const auto dec = decode_all(aus, 10);
  ASSERT_EQ(dec.size(), ims.size());
  double mse[3] = {0, 0, 0};
  for (size_t t = 0; t < ims.size(); ++t) {
    for (int p = 0; p < 3; ++p) mse[p] += plane_mse(ims[t], dec[t], p) / ims.size();
  }
  std::printf("[   info   ] qp 20, 10-bit: MSE per plane %.3f %.3f %.3f LSB^2\n", mse[0], mse[1],
              mse[2]);
  const double lo = std::min({mse[0], mse[1], mse[2]}), hi = std::max({mse[0], mse[1], mse[2]});
  EXPECT_GT(lo, 0.0);  // lossy at qp 20
  EXPECT_LT(hi, 8.0) << "MSE in LSB^2 (10-bit)";
  EXPECT_LT(hi / lo, 1.6) << mse[0] << " " << mse[1] << " " << mse[2];
}

// With B-frames the access units come out in decode order: their frames are a permutation of the
// pictures, not the identity, and the adapter still returns every picture in presentation order
// (each decoded picture is far closer to its own source than to its neighbours').
TEST(H264Encoder, BFramesReorderAndDecodeInPresentationOrder) {
  H264Options o;
  o.width = o.height = 32;
  o.qp = 24;
  o.b_frames = 3;
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 12; ++t) ims.push_back(make_image(32, 32, 10, t, 31));
  std::vector<const PlanarImage*> ptrs;
  for (auto& im : ims) ptrs.push_back(&im);
  std::vector<AccessUnit> aus;
  const Status s = encode_gop(o, ptrs, &aus);
  ASSERT_TRUE(s.is_ok()) << s.message();
  ASSERT_EQ(aus.size(), ims.size());
  EXPECT_EQ(aus[0].frame, 0);
  EXPECT_TRUE(aus[0].idr);
  std::vector<int> seen(ims.size(), 0);
  int reordered = 0;
  for (size_t i = 0; i < aus.size(); ++i) {
    ASSERT_GE(aus[i].frame, 0);
    ASSERT_LT(aus[i].frame, int64_t(ims.size()));
    ++seen[size_t(aus[i].frame)];
    reordered += aus[i].frame != int64_t(i);
  }
  for (int c : seen) EXPECT_EQ(c, 1);
  EXPECT_GT(reordered, 0) << "x264 used no B-frame";
  const auto dec = decode_all(aus, 10);
  ASSERT_EQ(dec.size(), ims.size());
  for (size_t t = 0; t < ims.size(); ++t) {
    const double own = plane_mse(ims[t], dec[t], 0);
    EXPECT_LT(own, 8.0) << t;
    if (t > 0) {
      EXPECT_LT(4 * own, plane_mse(ims[t - 1], dec[t], 0)) << t;
    }
    if (t + 1 < ims.size()) {
      EXPECT_LT(4 * own, plane_mse(ims[t + 1], dec[t], 0)) << t;
    }
  }
}

TEST(H264Encoder, EverySegmentDecodesAlone) {
  H264Options o;
  o.width = o.height = 24;
  o.lossless = true;
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 4; ++t) ims.push_back(make_image(24, 24, 10, t + 100, 4));
  std::vector<const PlanarImage*> ptrs;
  for (auto& im : ims) ptrs.push_back(&im);
  std::vector<AccessUnit> first, second;
  ASSERT_TRUE(encode_gop(o, {ptrs[0], ptrs[1]}, &first).is_ok());
  ASSERT_TRUE(encode_gop(o, {ptrs[2], ptrs[3]}, &second).is_ok());
  const auto dec = decode_all(second, 10);  // a fresh decoder that never saw `first`
  ASSERT_EQ(dec.size(), 2u);
  EXPECT_EQ(dec[0].plane[0], ims[2].plane[0]);
  EXPECT_EQ(dec[1].plane[2], ims[3].plane[2]);
}

// Luma tiles: a High profile 8-bit 4:2:0 stream of 3P x P whose luma plane holds X, Y, Z at
// columns c * P (spec/video.md), the padding repeating the tile's edge, chroma 128.
TEST(H264Encoder, LumaTilesLayout) {
  const int n = 40, p = 48;  // P = 16 * ceil(40 / 16)
  std::vector<PlanarImage> ims;
  for (int t = 0; t < 3; ++t) ims.push_back(make_image(n, n, 8, t, 7));
  std::vector<const PlanarImage*> ptrs;
  for (const auto& im : ims) ptrs.push_back(&im);
  H264Options o;
  o.width = o.height = n;
  o.bit_depth = 8;
  o.luma_tiles = true;
  o.qp = 1;
  o.mb_offset_strength = 0;
  o.b_frames = 2;
  std::vector<AccessUnit> aus;
  ASSERT_TRUE(encode_gop(o, ptrs, &aus).is_ok());
  ASSERT_EQ(aus.size(), 3u);
  bool sps = false;
  for_each_nal(aus[0].bytes.data(), aus[0].bytes.size(), [&](int type, const uint8_t* d, size_t) {
    if (type != 7) return;
    sps = true;
    EXPECT_EQ(d[1], 100);  // profile_idc: High
  });
  EXPECT_TRUE(sps);
  const auto dec = decode_all(aus, 8, true);
  ASSERT_EQ(dec.size(), 3u);
  for (size_t f = 0; f < dec.size(); ++f) {
    ASSERT_EQ(dec[f].width, 3 * p);
    ASSERT_EQ(dec[f].height, p);
    double err = 0, pad = 0;
    for (int c = 0; c < 3; ++c)
      for (int y = 0; y < p; ++y)
        for (int x = 0; x < p; ++x) {
          const int sx = std::min(x, n - 1), sy = std::min(y, n - 1);
          const double d = double(dec[f].plane[0][size_t(y) * 3 * p + c * p + x]) -
                           ims[f].plane[c][size_t(sy) * n + sx];
          (x < n && y < n ? err : pad) += d * d;
        }
    EXPECT_LT(err / (3 * n * n), 2.0) << f;  // qp 1: nearly exact, in the right tile
    EXPECT_LT(pad / (3 * (p * p - n * n)), 2.0) << f;
  }
  o.lossless = true;
  EXPECT_FALSE(H264Encoder::create(o).is_ok());  // no lossless High profile
  o.lossless = false;
  o.bit_depth = 10;
  EXPECT_FALSE(H264Encoder::create(o).is_ok());
}

TEST(H264Adapter, RejectsGarbageWithoutCrashing) {
  giv_avc_decoder* d = nullptr;
  ASSERT_EQ(giv_avc_create(1, &d), GIV_OK);
  std::vector<uint8_t> junk(300);
  std::mt19937 rng(7);
  for (auto& b : junk) b = uint8_t(rng());
  junk[0] = junk[1] = junk[2] = 0;
  junk[3] = 1;
  const giv_status sent = giv_avc_send(d, junk.data(), junk.size(), 0);
  EXPECT_TRUE(sent == GIV_OK || sent == GIV_ERR_CORRUPT);
  giv_picture pic;
  uint32_t frame;
  const giv_status s = giv_avc_receive(d, &pic, &frame);
  EXPECT_NE(s, GIV_OK);
  EXPECT_EQ(giv_avc_send(nullptr, junk.data(), 1, 0), GIV_ERR_INVALID_ARG);
  EXPECT_EQ(giv_avc_send(d, nullptr, 1, 0), GIV_ERR_INVALID_ARG);
  giv_avc_destroy(&d);
  giv_avc_destroy(&d);  // NULL is fine
}

#endif  // GIV_HAVE_AVCODEC_ADAPTER

}  // namespace
}  // namespace giv::enc
