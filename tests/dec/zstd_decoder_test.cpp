// Tests of libdec's zstd decoder: round trips against libzstd's compressor (when available),
// hand-made frames, and hostile inputs (truncations, bit flips, mutations).
#include "zstd_decoder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#ifdef GIV_HAVE_LIBZSTD
#include <zstd.h>
#endif

namespace {

using giv::dec::zstd_decompress;
using Bytes = std::vector<uint8_t>;
constexpr size_t kNoLimit = size_t(1) << 30;

giv_status decode(const Bytes& in, Bytes* out, size_t max_output = kNoLimit) {
  std::string msg;
  return zstd_decompress(in.data(), in.size(), max_output, out, &msg);
}

// ---- Data generators
// -----------------------------------------------------------------------------
Bytes random_bytes(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = uint8_t(rng());
  return b;
}
Bytes text_like(size_t n, uint32_t seed) {
  static const char* kWords[] = {"mesh",  "vertex", "genus", "layout", "segment", "the",
                                 "of",    "tier",   "grid",  "path",   "node",    "frame",
                                 "chart", "cut",    "seam",  "a",      "boundary"};
  std::mt19937 rng(seed);
  Bytes b;
  while (b.size() < n) {
    const char* w = kWords[rng() % (sizeof kWords / sizeof *kWords)];
    b.insert(b.end(), w, w + std::strlen(w));
    b.push_back(rng() % 9 == 0 ? '\n' : ' ');
  }
  b.resize(n);
  return b;
}
Bytes records(size_t n, uint32_t seed) {  // FREC-like: layout_id, flags, origin[3], extent
  std::mt19937 rng(seed);
  Bytes b;
  for (uint32_t i = 0; b.size() < n; ++i) {
    const float rec[4] = {float(std::sin(i * 0.01)), float(std::cos(i * 0.013)), 0.5f,
                          1.0f + float(rng() % 4) * 0.25f};
    const uint32_t head[2] = {i / 30, 0};
    const uint8_t* h = reinterpret_cast<const uint8_t*>(head);
    const uint8_t* r = reinterpret_cast<const uint8_t*>(rec);
    b.insert(b.end(), h, h + sizeof head);
    b.insert(b.end(), r, r + sizeof rec);
  }
  b.resize(n);
  return b;
}
Bytes floats(size_t n, uint32_t seed) {  // smooth vertex-like coordinates with a little noise
  std::mt19937 rng(seed);
  Bytes b(n);
  for (size_t i = 0; i + 4 <= n; i += 4) {
    const float v = float(std::sin(double(i) * 1e-3) * 100.0) + float(rng() % 16) * 1e-4f;
    std::memcpy(&b[i], &v, 4);
  }
  return b;
}
Bytes mixed(size_t n, uint32_t seed) {
  Bytes b;
  for (uint32_t k = 0; b.size() < n; ++k) {
    Bytes part;
    switch (k % 5) {
      case 0:
        part = text_like(20000, seed + k);
        break;
      case 1:
        part = records(30000, seed + k);
        break;
      case 2:
        part = floats(25000, seed + k);
        break;
      case 3:
        part = random_bytes(3000, seed + k);
        break;
      default:
        part.assign(5000 + k, uint8_t(k));
        break;
    }
    b.insert(b.end(), part.begin(), part.end());
  }
  b.resize(n);
  return b;
}

// Hand-made frame header: fcs_flag 0..3 (3.1.1.1.1), window descriptor 0 (1 KiB) unless single.
Bytes frame_header(uint64_t fcs, unsigned fcs_flag = 2, bool single = false, int dict_flag = 0,
                   uint32_t dict_id = 0, bool checksum = false) {
  Bytes f = {0x28, 0xB5, 0x2F, 0xFD};
  f.push_back(uint8_t(fcs_flag << 6 | single << 5 | checksum << 2 | dict_flag));
  if (!single) f.push_back(0x00);
  for (int i = 0; i < (dict_flag == 3 ? 4 : dict_flag); ++i) f.push_back(uint8_t(dict_id >> 8 * i));
  const int fcs_bytes = fcs_flag == 0 ? single : 1 << fcs_flag;
  if (fcs_bytes == 2) fcs -= 256;
  for (int i = 0; i < fcs_bytes; ++i) f.push_back(uint8_t(fcs >> 8 * i));
  return f;
}
void add_block(Bytes* f, unsigned type, size_t size, const Bytes& body, bool last) {
  const uint32_t bh = uint32_t(size << 3 | type << 1 | last);
  for (int i = 0; i < 3; ++i) f->push_back(uint8_t(bh >> 8 * i));
  f->insert(f->end(), body.begin(), body.end());
}
// Raw blocks of up to 1000 bytes (the 1 KiB window bounds the block size).
Bytes raw_frame(const Bytes& content, int dict_flag = 0, uint32_t dict_id = 0,
                unsigned fcs_flag = 2) {
  Bytes f = frame_header(content.size(), fcs_flag, false, dict_flag, dict_id);
  size_t p = 0;
  do {
    const size_t n = std::min<size_t>(1000, content.size() - p);
    add_block(&f, 0, n, Bytes(content.begin() + p, content.begin() + p + n),
              p + n == content.size());
    p += n;
  } while (p < content.size());
  return f;
}

TEST(ZstdDecoder, HeaderFieldSizesAndBlockKinds) {
  Bytes out;
  const Bytes content = text_like(900, 2);
  for (unsigned fcs_flag = 0; fcs_flag < 4; ++fcs_flag) {
    ASSERT_EQ(decode(raw_frame(content, 0, 0, fcs_flag), &out), GIV_OK) << fcs_flag;
    EXPECT_EQ(out, content);
  }
  // Single segment, 8-byte content size, RLE block + compressed block with RLE literals and no
  // sequences + compressed block with directly stored Huffman weights (symbols 0 and 1, 1 bit).
  Bytes f = frame_header(20 + 9 + 8, 3, true);
  add_block(&f, 1, 20, {0x5A}, false);
  add_block(&f, 2, 3, {uint8_t(1 | 9 << 3), 0x77, 0x00}, false);
  const uint32_t lh = 2 | 8 << 4 | 4 << 14;  // compressed, 1 stream, 8 literals in 4 bytes
  add_block(&f, 2, 8,
            {uint8_t(lh), uint8_t(lh >> 8), uint8_t(lh >> 16), 128, 0x10, 0b01101000, 0x01, 0},
            true);
  Bytes want(20, 0x5A);
  want.insert(want.end(), 9, 0x77);
  for (int b : {0, 1, 1, 0, 1, 0, 0, 0}) want.push_back(uint8_t(b));
#ifdef GIV_HAVE_LIBZSTD
  Bytes ref(100);
  ASSERT_EQ(ZSTD_decompress(ref.data(), ref.size(), f.data(), f.size()), want.size());
  ref.resize(want.size());
  ASSERT_EQ(ref, want);  // the hand-made frame itself is valid
#endif
  ASSERT_EQ(decode(f, &out), GIV_OK);
  EXPECT_EQ(out, want);
  f[f.size() - 5] = 0x20;  // weight 2 alone: not a complete prefix code
  EXPECT_EQ(decode(f, &out), GIV_ERR_CORRUPT);
}

TEST(ZstdDecoder, HandMadeFrames) {
  const Bytes content = text_like(2500, 1);
  Bytes out;
  ASSERT_EQ(decode(raw_frame(content), &out), GIV_OK);
  EXPECT_EQ(out, content);
  ASSERT_EQ(decode(raw_frame(content, 1, 0), &out), GIV_OK);  // dictionary id 0 = none
  EXPECT_EQ(out, content);
  EXPECT_EQ(decode(raw_frame(content, 1, 7), &out), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(decode(raw_frame(content, 3, 0x12345678), &out), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(decode(raw_frame(content), &out, content.size() - 1), GIV_ERR_LIMIT);

  Bytes bad = raw_frame(content);
  bad[4] |= 8;  // reserved bit
  EXPECT_EQ(decode(bad, &out), GIV_ERR_CORRUPT);
  bad = raw_frame(content);
  bad[10] |= 6;  // first block header: reserved block type 3
  EXPECT_EQ(decode(bad, &out), GIV_ERR_CORRUPT);
  bad = raw_frame(content);
  bad[0] ^= 1;
  EXPECT_EQ(decode(bad, &out), GIV_ERR_CORRUPT);
  bad = raw_frame(content);
  bad[6] ^= 1;  // content size no longer matches
  EXPECT_EQ(decode(bad, &out), GIV_ERR_CORRUPT);

  bad = raw_frame(content);
  bad[5] = 17 << 3;  // window 2^27: the largest accepted
  EXPECT_EQ(decode(bad, &out), GIV_OK);
  bad[5] = 17 << 3 | 1;  // 2^27 + 2^24
  EXPECT_EQ(decode(bad, &out), GIV_ERR_LIMIT);
  bad[5] = 3 << 3;  // 8 KiB window: above 4096, the output limit rounded up to a power of two
  EXPECT_EQ(decode(bad, &out, 4096), GIV_ERR_LIMIT);
  EXPECT_EQ(decode(bad, &out, 4097), GIV_OK);

  EXPECT_EQ(decode(Bytes{}, &out), GIV_ERR_TRUNCATED);
  const Bytes skip = {0x5A, 0x2A, 0x4D, 0x18, 3, 0, 0, 0, 1, 2, 3};
  ASSERT_EQ(decode(skip, &out), GIV_OK);
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(decode(Bytes(skip.begin(), skip.end() - 1), &out), GIV_ERR_TRUNCATED);
  EXPECT_EQ(zstd_decompress(nullptr, 4, kNoLimit, &out, nullptr), GIV_ERR_INVALID_ARG);
}

TEST(ZstdDecoder, GarbageNeverCrashes) {
  std::mt19937 rng(7);
  Bytes out;
  for (int it = 0; it < 20000; ++it) {
    Bytes in = random_bytes(5 + rng() % 64, uint32_t(it));
    in[0] = 0x28, in[1] = 0xB5, in[2] = 0x2F, in[3] = 0xFD;
    in[4] &= 0xF4;  // no dictionary, reserved bit clear: get into the blocks
    const giv_status s = decode(in, &out, 1 << 20);
    EXPECT_NE(s, GIV_ERR_INTERNAL);
    EXPECT_LE(out.size(), size_t(1) << 20);
  }
}

#ifdef GIV_HAVE_LIBZSTD

struct Params {
  int level = 3;
  bool checksum = false;
  bool content_size = true;
  int window_log = 0;  // 0 = level default
};

Bytes compress(const Bytes& in, const Params& p) {
  ZSTD_CCtx* c = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, p.level);
  ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, p.checksum);
  ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, p.content_size);
  if (p.window_log) ZSTD_CCtx_setParameter(c, ZSTD_c_windowLog, p.window_log);
  Bytes out(ZSTD_compressBound(in.size()));
  const size_t n = ZSTD_compress2(c, out.data(), out.size(), in.data(), in.size());
  ZSTD_freeCCtx(c);
  EXPECT_FALSE(ZSTD_isError(n)) << ZSTD_getErrorName(n);
  out.resize(ZSTD_isError(n) ? 0 : n);
  return out;
}

void expect_round_trip(const Bytes& in, const Params& p, const char* what) {
  const Bytes z = compress(in, p);
  Bytes out;
  std::string msg;
  const giv_status s = zstd_decompress(z.data(), z.size(), kNoLimit, &out, &msg);
  ASSERT_EQ(s, GIV_OK) << what << " size " << in.size() << " level " << p.level << ": " << msg;
  ASSERT_TRUE(out == in) << what << " size " << in.size() << " level " << p.level;
}

TEST(ZstdDecoder, AllLevelsAllDataKinds) {
  for (int level = -5; level <= 19; ++level) {
    if (level == 0) continue;
    const uint32_t seed = uint32_t(level + 100);
    expect_round_trip(mixed(150000, seed), {level, level % 2 == 0}, "mixed");
    expect_round_trip(text_like(20000, seed), {level, true}, "text");
    expect_round_trip(records(12000, seed), {level, false, false}, "records");
    expect_round_trip(floats(30000, seed), {level, true, false}, "floats");
    expect_round_trip(random_bytes(5000, seed), {level}, "random");
  }
}

TEST(ZstdDecoder, Sizes) {
  const size_t sizes[] = {0,     1,     2,     3,      5,      16,     100,
                          255,   256,   257,   1000,   1023,   1024,   4096,
                          65535, 65536, 65537, 131071, 131072, 131073, 300000};
  for (size_t n : sizes) {
    for (int level : {-1, 1, 3, 12}) {
      expect_round_trip(mixed(n, uint32_t(n)), {level, true}, "mixed");
      expect_round_trip(random_bytes(n, uint32_t(n)), {level, false, false}, "random");
      expect_round_trip(Bytes(n, 0xAB), {level, true, n % 2 == 0}, "constant");
    }
  }
  const Bytes big = mixed(3 << 20, 5);
  expect_round_trip(big, {1, true}, "3MB mixed");
  expect_round_trip(big, {3, false, false}, "3MB mixed");
  expect_round_trip(mixed(1 << 20, 6), {19, true}, "1MB mixed");
}

TEST(ZstdDecoder, SmallWindows) {
  const Bytes in = mixed(400000, 9);
  for (int wlog : {10, 11, 13, 17}) {
    for (int level : {1, 5, 19}) {
      expect_round_trip(in, {level, true, true, wlog}, "window");
      expect_round_trip(in, {level, false, false, wlog}, "window");
    }
  }
}

TEST(ZstdDecoder, ConcatenatedAndSkippableFrames) {
  const Bytes a = text_like(70000, 1), b = records(5000, 2), c = floats(200000, 3);
  Bytes z = compress(a, {3, true});
  const Bytes skip = {0x50, 0x2A, 0x4D, 0x18, 5, 0, 0, 0, 9, 9, 9, 9, 9};
  z.insert(z.end(), skip.begin(), skip.end());
  const Bytes zb = compress(b, {19, false, false}), zc = compress(c, {-3, true, false});
  z.insert(z.end(), zb.begin(), zb.end());
  const Bytes empty = compress(Bytes{}, {3, true});
  z.insert(z.end(), empty.begin(), empty.end());
  z.insert(z.end(), zc.begin(), zc.end());
  Bytes out;
  ASSERT_EQ(decode(z, &out), GIV_OK);
  Bytes want = a;
  want.insert(want.end(), b.begin(), b.end());
  want.insert(want.end(), c.begin(), c.end());
  EXPECT_TRUE(out == want);
  EXPECT_EQ(decode(z, &out, want.size() - 1), GIV_ERR_LIMIT);
  z.push_back(0x28);  // a stray partial magic
  EXPECT_EQ(decode(z, &out), GIV_ERR_TRUNCATED);
}

TEST(ZstdDecoder, OutputLimit) {
  const Bytes in = mixed(100000, 4);
  for (bool content_size : {true, false}) {
    const Bytes z = compress(in, {3, false, content_size});
    Bytes out;
    EXPECT_EQ(decode(z, &out, in.size() - 1), GIV_ERR_LIMIT);
    EXPECT_LE(out.capacity(), in.size() - 1);  // never allocated past the limit
    EXPECT_EQ(decode(z, &out, in.size()), GIV_OK);
    EXPECT_EQ(decode(z, &out, 1000), GIV_ERR_LIMIT);
    EXPECT_EQ(decode(z, &out, 0), GIV_ERR_LIMIT);
  }
}

TEST(ZstdDecoder, EveryTruncationFails) {
  for (const Params& p : {Params{3, true}, Params{19, false, false}, Params{-1, false, true},
                          Params{7, true, false, 10}}) {
    const Bytes in = mixed(p.window_log ? 40000 : 9000, 11);  // many 1 KiB blocks in the last
    const Bytes z = compress(in, p);
    Bytes out;
    for (size_t n = 0; n < z.size(); ++n) {
      const Bytes cut(z.begin(), z.begin() + n);
      const giv_status s = decode(cut, &out);
      ASSERT_TRUE(s == GIV_ERR_TRUNCATED || s == GIV_ERR_CORRUPT) << n << " " << s;
    }
  }
}

TEST(ZstdDecoder, BitFlips) {
  const Bytes in = mixed(6000, 12);
  for (bool checksum : {true, false}) {
    const Bytes z = compress(in, {5, checksum});
    Bytes out;
    int corrupt = 0, ok = 0;
    for (size_t bit = 0; bit < 8 * z.size(); ++bit) {
      Bytes f = z;
      f[bit / 8] ^= uint8_t(1 << bit % 8);
      const giv_status s = decode(f, &out);
      ASSERT_NE(s, GIV_ERR_INTERNAL);
      if (s == GIV_OK) {
        ++ok;
        EXPECT_EQ(out.size(), in.size()) << "flip " << bit;  // content size is checked
        if (checksum) {
          EXPECT_TRUE(out == in) << "flip " << bit << " decoded to wrong data";
        }
      }
      corrupt += s == GIV_ERR_CORRUPT;
    }
    if (checksum) {
      EXPECT_GT(corrupt, int(8 * z.size() * 9 / 10));
      EXPECT_LT(ok, int(8 * z.size() / 20));
    }
  }
}

// Random mutations of valid frames: no crash, and agreement with libzstd whenever both succeed.
TEST(ZstdDecoder, MutationsAgreeWithLibzstd) {
  std::mt19937 rng(99);
  std::vector<Bytes> seeds;
  for (int level : {-2, 1, 4, 9, 19})
    seeds.push_back(compress(mixed(3000 + 2000 * size_t(level + 2), uint32_t(level + 50)),
                             {level, false, level % 2 == 0}));
  Bytes out, ref(1 << 20);
  int agreed = 0;
  for (int it = 0; it < 20000; ++it) {
    Bytes f = seeds[size_t(it) % seeds.size()];
    const int edits = 1 + int(rng() % 4);
    for (int e = 0; e < edits; ++e) {
      const size_t at = 5 + rng() % (f.size() - 5);
      switch (rng() % 3) {
        case 0:
          f[at] = uint8_t(rng());
          break;
        case 1:
          f[at] ^= uint8_t(1 << rng() % 8);
          break;
        default:
          f.erase(f.begin() + long(at));
          break;
      }
    }
    const giv_status s = decode(f, &out, ref.size());
    ASSERT_NE(s, GIV_ERR_INTERNAL);
    const size_t r = ZSTD_decompress(ref.data(), ref.size(), f.data(), f.size());
    if (s == GIV_OK && !ZSTD_isError(r)) {
      ASSERT_EQ(out.size(), r) << "iteration " << it;
      ASSERT_EQ(std::memcmp(out.data(), ref.data(), r), 0) << "iteration " << it;
      ++agreed;
    }
  }
  EXPECT_GT(agreed, 0);
}

#endif  // GIV_HAVE_LIBZSTD

}  // namespace

// Found by fuzz_zstd (fuzz/corpus/fuzz_zstd/d_seq_leftover): bits are left in the sequence
// bitstream after the last of two sequences. libzstd 1.5.4 decodes it (42 bytes) because it
// updates the states once more; the bitstream is not consumed exactly, so libdec rejects it.
TEST(ZstdDecoder, SequenceBitstreamBitsLeftAfterTheLastSequence) {
  const Bytes frame = {0x28, 0xb5, 0x2f, 0xfd, 0x20, 0x2a, 0xbd, 0x00, 0x00, 0x78, 0x98,
                       0x9a, 0x93, 0x89, 0x47, 0x49, 0x56, 0x01, 0x00, 0x00, 0x00, 0x79,
                       0x6f, 0x75, 0x74, 0x02, 0x00, 0xdd, 0x62, 0xc4, 0x2b, 0x45};
  Bytes out;
  std::string msg;
  EXPECT_EQ(zstd_decompress(frame.data(), frame.size(), kNoLimit, &out, &msg), GIV_ERR_CORRUPT);
  EXPECT_EQ(msg, "sequence bitstream has bits left for a state update after the last sequence");
  Bytes ref(64);
  EXPECT_EQ(ZSTD_decompress(ref.data(), ref.size(), frame.data(), frame.size()), 42u);
}
