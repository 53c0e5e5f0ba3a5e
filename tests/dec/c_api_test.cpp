// C API: round trips writer -> decoder, split input == one-shot, truncation, corruption, limits,
// live streams, index and seeking.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "bytes.h"
#include "giv/giv_dec.h"
#include "giv/giv_dec.hpp"
#include "giv_test_file.h"

#ifdef GIV_HAVE_WRITER
#include <zstd.h>
#endif

namespace giv::test {
namespace {

#define REQUIRE_WRITER(file) \
  if ((file).empty()) GTEST_SKIP() << "container writer not built (GIV_BUILD_ENCODER=OFF)"

std::vector<uint8_t> with_byte(std::vector<uint8_t> f, size_t i, uint8_t v) {
  f[i] = v;
  return f;
}

giv_status final_of(const std::vector<uint8_t>& f, const giv_settings* s = nullptr) {
  DecodeOptions o;
  o.settings = s;
  return decode(f, {}, o).final_status;
}

TEST(CApi, StatusNames) {
  EXPECT_STREQ(giv_status_name(GIV_ERR_CORRUPT), "GIV_ERR_CORRUPT");
  EXPECT_STREQ(giv_status_name(GIV_END_OF_STREAM), "GIV_END_OF_STREAM");
  EXPECT_STREQ(giv_status_name(giv_status(42)), "GIV_ERR_UNKNOWN");
}

TEST(CApi, CreateDestroyAndSettings) {
  giv_settings s;
  giv_default_settings(&s);
  EXPECT_EQ(s.struct_size, sizeof(giv_settings));
  EXPECT_EQ(s.max_memory, uint64_t(256) << 20);
  EXPECT_EQ(s.max_grid_size, 2048u);
  EXPECT_EQ(s.verify_crc, 1);
  giv_decoder* dec = nullptr;
  ASSERT_EQ(giv_decoder_create(&s, &dec), GIV_OK);
  ASSERT_NE(dec, nullptr);
  EXPECT_STREQ(giv_decoder_last_error(dec), "");
  giv_decoder_destroy(&dec);
  EXPECT_EQ(dec, nullptr);
  giv_decoder_destroy(&dec);
  giv_decoder_destroy(nullptr);
  // Header/library mismatch.
  s.abi_version = 0x00020000u;
  EXPECT_EQ(giv_decoder_create(&s, &dec), GIV_ERR_INVALID_ARG);
  EXPECT_EQ(dec, nullptr);
  giv_default_settings(&s);
  s.struct_size -= 4;
  EXPECT_EQ(giv_decoder_create(&s, &dec), GIV_ERR_INVALID_ARG);
  EXPECT_EQ(giv_decoder_create(nullptr, nullptr), GIV_ERR_INVALID_ARG);
  ASSERT_EQ(giv_decoder_create(nullptr, &dec), GIV_OK);
  giv_access_unit au;
  EXPECT_EQ(giv_decoder_next_access_unit(dec, nullptr), GIV_ERR_INVALID_ARG);
  EXPECT_EQ(giv_decoder_push(dec, nullptr, 3, nullptr), GIV_ERR_INVALID_ARG);
  EXPECT_EQ(giv_decoder_next_access_unit(dec, &au), GIV_ERR_NEED_MORE_DATA);
  giv_sequence_info info;
  EXPECT_EQ(giv_decoder_get_info(dec, &info), GIV_ERR_NEED_MORE_DATA);
  EXPECT_EQ(giv_decoder_end_of_input(dec), GIV_OK);
  EXPECT_EQ(giv_decoder_get_info(dec, &info), GIV_ERR_TRUNCATED);
  giv_decoder_destroy(&dec);
}

#ifdef GIV_HAVE_WRITER
TEST(CApi, RoundTripAccessUnitsAndInfo) {
  FileOptions o;
  const std::vector<uint8_t> file = make_file(o);
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  ASSERT_EQ(dec.push(file.data(), file.size()), GIV_OK);
  giv_sequence_info info;
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.version_major, 1);
  EXPECT_EQ(info.fps_num, 30000u);
  EXPECT_EQ(info.fps_den, 1001u);
  EXPECT_EQ(info.frame_count, 6u);  // patched by the writer
  ASSERT_EQ(info.tier_count, 2);
  EXPECT_EQ(info.tiers[0].grid_size, 9u);
  EXPECT_EQ(info.tiers[1].grid_size, 5u);
  EXPECT_EQ(info.tiers[0].bit_depth, 10);
  EXPECT_EQ(info.tiers[0].profile_idc, 244);
  EXPECT_EQ(info.selected_tier, 0u);
  ASSERT_EQ(dec.end_of_input(), GIV_OK);
  const auto segs = make_segments(o);
  uint32_t frame = 0;
  for (size_t s = 0; s < segs.size(); ++s) {
    for (size_t i = 0; i < segs[s].access_units[0].size(); ++i, ++frame) {
      giv_access_unit au;
      ASSERT_EQ(dec.next_access_unit(&au), GIV_OK) << dec.last_error();
      const auto& want = segs[s].access_units[0][i];
      ASSERT_EQ(au.size, want.size());
      EXPECT_EQ(std::memcmp(au.data, want.data(), au.size), 0);
      EXPECT_EQ(au.frame, frame);
      EXPECT_EQ(au.segment, s);
      EXPECT_EQ(au.tier, 0);
      EXPECT_EQ(au.is_idr, i == 0 ? 1 : 0);
    }
  }
  giv_access_unit au;
  EXPECT_EQ(dec.next_access_unit(&au), GIV_END_OF_STREAM);
  EXPECT_EQ(dec.next_access_unit(&au), GIV_END_OF_STREAM);
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.known_segment_count, 3u);
  EXPECT_EQ(info.known_frame_count, 6u);
  EXPECT_EQ(info.index_loaded, 1);
  giv_segment_info si;
  ASSERT_EQ(dec.segment(1, &si), GIV_OK);
  EXPECT_EQ(si.first_frame, 2u);
  EXPECT_EQ(si.frame_count, 3u);
  EXPECT_EQ(dec.segment(3, &si), GIV_ERR_INVALID_ARG);
  uint32_t v = 0, t = 0;
  ASSERT_EQ(dec.mesh_capacity(1, &v, &t), GIV_OK);
  EXPECT_EQ(v, 25u);
  EXPECT_EQ(t, 32u);
  EXPECT_EQ(dec.mesh_capacity(2, &v, &t), GIV_ERR_INVALID_ARG);
}

#endif  // GIV_HAVE_WRITER

TEST(CApi, SelectTier) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  DecodeOptions o;
  o.tier = 1;
  const DecodeResult r = decode(file, {}, o);
  EXPECT_EQ(r.final_status, GIV_END_OF_STREAM) << r.message;
  EXPECT_EQ(r.log.find("t0 "), std::string::npos);
  EXPECT_NE(r.log.find("t1 f5 "), std::string::npos);
  // Same with one-byte pushes: the tier applies from the first segment either way.
  EXPECT_EQ(decode(
                file,
                [&] {
                  std::vector<size_t> c;
                  for (size_t i = 1; i < file.size(); ++i) c.push_back(i);
                  return c;
                }(),
                o)
                .full(),
            r.full());
  o.tier = 2;
  EXPECT_NE(decode(file, {}, o).log.find("select failed"), std::string::npos);
}

TEST(CApi, TierSwitchAppliesAtTheNextSegment) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  ASSERT_EQ(dec.push(file.data(), file.size()), GIV_OK);
  ASSERT_EQ(dec.end_of_input(), GIV_OK);
  giv_access_unit au;
  ASSERT_EQ(dec.next_access_unit(&au), GIV_OK);
  EXPECT_EQ(au.tier, 0);
  ASSERT_EQ(dec.select_tier(1), GIV_OK);
  std::string got;
  while (dec.next_access_unit(&au) == GIV_OK)
    got += std::to_string(au.tier) + ":" + std::to_string(au.frame) + (au.is_idr ? "i " : " ");
  EXPECT_EQ(got, "0:1 1:2i 1:3 1:4 1:5i ");
  giv_sequence_info info;
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.selected_tier, 1u);
}

TEST(CApi, MaxGridSizeSelectsSmallerTierOrFails) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  giv_settings s;
  giv_default_settings(&s);
  s.max_grid_size = 5;
  DecodeOptions o;
  o.settings = &s;
  const DecodeResult r = decode(file, {}, o);
  EXPECT_EQ(r.final_status, GIV_END_OF_STREAM);
  EXPECT_EQ(r.log.find("t0 "), std::string::npos);
  s.max_grid_size = 4;
  EXPECT_EQ(decode(file, {}, o).final_status, GIV_ERR_LIMIT);
  Decoder dec;
  s.max_grid_size = 5;
  ASSERT_EQ(dec.create(&s), GIV_OK);
  ASSERT_EQ(dec.push(file.data(), file.size()), GIV_OK);
  giv_sequence_info info;
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.selected_tier, 1u);
  EXPECT_EQ(dec.select_tier(0), GIV_ERR_LIMIT);
}

TEST(CApi, EverySplitPointEqualsOneShot) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  for (bool bounded : {false, true}) {
    DecodeOptions o;
    o.bounded = bounded;
    const std::string whole = decode(file, {}, DecodeOptions()).full();
    EXPECT_NE(whole.find("GIV_END_OF_STREAM"), std::string::npos) << whole;
    for (size_t cut = 0; cut <= file.size(); ++cut)
      ASSERT_EQ(decode(file, {cut}, o).full(), whole) << "cut " << cut << " bounded " << bounded;
  }
}

TEST(CApi, RandomMultiSplitsEqualOneShot) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  const std::string whole = decode(file, {}).full();
  std::mt19937 rng(1234);
  for (int iter = 0; iter < 300; ++iter) {
    std::vector<size_t> cuts;
    const int n = 1 + int(rng() % 40);
    for (int i = 0; i < n; ++i) cuts.push_back(rng() % (file.size() + 1));
    std::sort(cuts.begin(), cuts.end());
    DecodeOptions o;
    o.bounded = iter % 2;
    ASSERT_EQ(decode(file, cuts, o).full(), whole) << "iteration " << iter;
  }
}

TEST(CApi, CorruptFilesGiveTheSameResultHoweverSplit) {
  std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  std::mt19937 rng(99);
  for (int iter = 0; iter < 200; ++iter) {
    std::vector<uint8_t> f = file;
    f[rng() % f.size()] ^= uint8_t(1 + rng() % 255);
    const std::string whole = decode(f, {}).full();
    std::vector<size_t> cuts;
    for (int i = 0; i < 6; ++i) cuts.push_back(rng() % (f.size() + 1));
    std::sort(cuts.begin(), cuts.end());
    DecodeOptions o;
    o.bounded = iter % 2;
    ASSERT_EQ(decode(f, cuts, o).full(), whole) << "iteration " << iter;
  }
}

TEST(CApi, TruncationAtEveryByte) {
  FileOptions fo;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  const auto chunks = split_chunks(file);
  const uint64_t index_at = chunks[size_t(find_chunk(chunks, fmt::kTagIndex))].offset;
  for (size_t len = 0; len < file.size(); ++len) {
    const std::vector<uint8_t> prefix(file.begin(), file.begin() + long(len));
    DecodeOptions o;
    const DecodeResult r = decode(prefix, {}, o);
    // The index is optional, so a file cut right before it is complete.
    const giv_status want = len == index_at ? GIV_END_OF_STREAM : GIV_ERR_TRUNCATED;
    ASSERT_EQ(r.final_status, want) << "length " << len << ": " << r.message;
    o.end_of_input = false;
    ASSERT_EQ(decode(prefix, {}, o).final_status, GIV_ERR_NEED_MORE_DATA) << "length " << len;
  }
}

TEST(CApi, LiveStreamWithoutIndex) {
  FileOptions fo;
  fo.patch = false;
  fo.index = false;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  ASSERT_EQ(dec.push(file.data(), 52), GIV_OK);
  giv_sequence_info info;
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.frame_count, GIV_UNKNOWN_COUNT);
  EXPECT_EQ(info.index_loaded, 0);
  const DecodeResult r = decode(file, {});
  EXPECT_EQ(r.final_status, GIV_END_OF_STREAM) << r.message;
  EXPECT_NE(r.log.find("t0 f5 s2"), std::string::npos);
  // A live stream may end at any segment boundary (even before the first), nowhere else.
  const auto chunks = split_chunks(file);
  for (size_t len = 0; len < file.size(); ++len) {
    bool boundary = false;
    for (const auto& c : chunks)
      if (c.tag == fmt::kTagSegmentHeader && c.offset == len) boundary = true;
    const std::vector<uint8_t> prefix(file.begin(), file.begin() + long(len));
    ASSERT_EQ(decode(prefix, {}).final_status, boundary ? GIV_END_OF_STREAM : GIV_ERR_TRUNCATED)
        << "length " << len;
  }
  uint64_t index_offset = 0;
  ASSERT_EQ(giv_read_tail(file.data(), file.size(), &index_offset), GIV_OK);
  EXPECT_EQ(index_offset, GIV_NO_INDEX);
}

TEST(CApi, SeekWithIndex) {
  FileOptions fo;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  // A player: probe the head, read the tail, load the index, seek.
  giv_sequence_info info;
  EXPECT_EQ(giv_probe(file.data(), 20, &info), GIV_ERR_NEED_MORE_DATA);
  ASSERT_EQ(giv_probe(file.data(), 64, &info), GIV_OK);
  EXPECT_EQ(info.tier_count, 2);
  ASSERT_EQ(dec.push(file.data(), 64), GIV_OK);
  ASSERT_EQ(dec.info(&info), GIV_OK);
  uint64_t index_offset = 0;
  EXPECT_EQ(giv_read_tail(file.data() + file.size() - 10, 10, &index_offset),
            GIV_ERR_NEED_MORE_DATA);
  ASSERT_EQ(giv_read_tail(file.data() + file.size() - 20, 20, &index_offset), GIV_OK);
  ASSERT_LT(index_offset, file.size());
  EXPECT_EQ(dec.load_index(file.data() + index_offset, 10), GIV_ERR_TRUNCATED);
  ASSERT_EQ(dec.load_index(file.data() + index_offset, file.size() - index_offset), GIV_OK)
      << dec.last_error();
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.index_loaded, 1);
  EXPECT_EQ(info.known_segment_count, 3u);
  for (uint32_t frame : {4u, 0u, 5u, 2u}) {
    uint64_t offset = 0;
    ASSERT_EQ(dec.seek(frame, &offset), GIV_OK);
    const uint32_t first = frame >= 5 ? 5 : frame >= 2 ? 2 : 0;
    ASSERT_LT(offset, file.size());
    EXPECT_EQ(dec::load_u32(&file[offset]), fmt::kTagSegmentHeader);
    ASSERT_EQ(dec.push(file.data() + offset, file.size() - offset), GIV_OK);
    ASSERT_EQ(dec.end_of_input(), GIV_OK);
    giv_access_unit au;
    ASSERT_EQ(dec.next_access_unit(&au), GIV_OK) << dec.last_error();
    EXPECT_EQ(au.frame, first);
    EXPECT_EQ(au.is_idr, 1);
    uint32_t count = 1;
    giv_status st;
    while ((st = dec.next_access_unit(&au)) == GIV_OK) ++count;
    EXPECT_EQ(st, GIV_END_OF_STREAM) << dec.last_error();
    EXPECT_EQ(count, 6 - first);
  }
  uint64_t offset = 0;
  EXPECT_EQ(dec.seek(6, &offset), GIV_ERR_INVALID_ARG);
}

TEST(CApi, SeekWithoutIndexUsesSegmentsSeen) {
  FileOptions fo;
  fo.patch = false;
  fo.index = false;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  // Nothing seen yet: seek goes to the first segment.
  ASSERT_EQ(dec.push(file.data(), 80), GIV_OK);
  uint64_t offset = 0;
  ASSERT_EQ(dec.seek(4, &offset), GIV_OK);
  const auto chunks = split_chunks(file);
  EXPECT_EQ(offset, chunks[1].offset);
  ASSERT_EQ(dec.push(file.data() + offset, file.size() - offset), GIV_OK);
  ASSERT_EQ(dec.end_of_input(), GIV_OK);
  giv_access_unit au;
  while (dec.next_access_unit(&au) == GIV_OK) {
  }
  giv_sequence_info info;
  ASSERT_EQ(dec.info(&info), GIV_OK);
  EXPECT_EQ(info.known_segment_count, 3u);
  ASSERT_EQ(dec.seek(3, &offset), GIV_OK);
  EXPECT_EQ(offset, chunks[size_t(find_chunk(chunks, fmt::kTagSegmentHeader, 1))].offset);
  ASSERT_EQ(dec.push(file.data() + offset, file.size() - offset), GIV_OK);
  ASSERT_EQ(dec.end_of_input(), GIV_OK);
  ASSERT_EQ(dec.next_access_unit(&au), GIV_OK);
  EXPECT_EQ(au.frame, 2u);
  EXPECT_EQ(au.segment, 1u);
  // Beyond what was seen (live: no frame_count): the last segment starting before it.
  ASSERT_EQ(dec.seek(100, &offset), GIV_OK);
  EXPECT_EQ(offset, chunks[size_t(find_chunk(chunks, fmt::kTagSegmentHeader, 2))].offset);
}

TEST(CApi, SeekClearsAnErrorAfterTheHeaders) {
  std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  auto chunks = split_chunks(file);
  const size_t v = size_t(find_chunk(chunks, fmt::kTagAccessUnit, 0));
  std::vector<uint8_t> bad = file;
  bad[chunks[v].offset + 12] ^= 0x40;  // payload byte: CRC mismatch
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  ASSERT_EQ(dec.push(bad.data(), bad.size()), GIV_OK);
  giv_access_unit au;
  EXPECT_EQ(dec.next_access_unit(&au), GIV_ERR_CORRUPT);
  EXPECT_NE(
      std::string(dec.last_error()).find("VIDU chunk at byte " + std::to_string(chunks[v].offset)),
      std::string::npos)
      << dec.last_error();
  EXPECT_EQ(dec.next_access_unit(&au), GIV_ERR_CORRUPT);  // sticky
  uint64_t offset = 0;
  ASSERT_EQ(dec.seek(0, &offset), GIV_OK);
  ASSERT_EQ(dec.push(file.data() + offset, file.size() - offset), GIV_OK);
  EXPECT_EQ(dec.next_access_unit(&au), GIV_OK);
}

TEST(CApi, FlippedBitsAreDetected) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  for (size_t i = 0; i < file.size(); ++i) {
    if (i == 5) continue;  // minor version: a 1.1 file is readable
    for (uint8_t mask : {0x01, 0x80}) {
      const giv_status st = final_of(with_byte(file, i, uint8_t(file[i] ^ mask)));
      ASSERT_TRUE(st == GIV_ERR_CORRUPT || st == GIV_ERR_UNSUPPORTED || st == GIV_ERR_LIMIT ||
                  st == GIV_ERR_TRUNCATED)
          << "byte " << i << " mask " << int(mask) << ": " << giv_status_name(st);
    }
  }
  // Without CRC checks a payload flip in an access unit goes through.
  giv_settings s;
  giv_default_settings(&s);
  s.verify_crc = 0;
  const auto chunks = split_chunks(file);
  const size_t v = size_t(find_chunk(chunks, fmt::kTagAccessUnit));
  EXPECT_EQ(final_of(with_byte(file, chunks[v].offset + 20, 0x77), &s), GIV_END_OF_STREAM);
}

TEST(CApi, VersionAndReservedInFileHeader) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  EXPECT_EQ(final_of(with_byte(file, 4, 2)), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(final_of(with_byte(file, 4, 0)), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(final_of(with_byte(file, 5, 3)), GIV_END_OF_STREAM);
  EXPECT_EQ(final_of(with_byte(file, 6, 1)), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(with_byte(file, 0, 0x88)), GIV_ERR_CORRUPT);
  giv_sequence_info info;
  EXPECT_EQ(giv_probe(with_byte(file, 4, 2).data(), file.size(), &info), GIV_ERR_UNSUPPORTED);
}

TEST(CApi, ChunkSurgery) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  const auto chunks = split_chunks(file);
  auto rewrite = [&](uint32_t tag, int occurrence, auto edit) {
    auto c = chunks;
    const int i = find_chunk(c, tag, occurrence);
    EXPECT_GE(i, 0);
    edit(&c[size_t(i)].payload, &c, size_t(i));
    return join_chunks(file, c);
  };
  auto set = [](size_t at, uint8_t v) {
    return [=](std::vector<uint8_t>* p, auto*, size_t) { (*p)[at] = v; };
  };
  // Reserved bits.
  EXPECT_EQ(final_of(rewrite(fmt::kTagSequenceHeader, 0, set(14, 1))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagSegmentHeader, 1, set(16, 1))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagAccessUnit, 3, set(1, 3))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagAccessUnit, 3, set(2, 1))), GIV_ERR_CORRUPT);
  // Sequence header values.
  EXPECT_EQ(final_of(rewrite(fmt::kTagSequenceHeader, 0, set(13, 1))), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(final_of(rewrite(fmt::kTagSequenceHeader, 0, set(18, 12))), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(final_of(rewrite(fmt::kTagSequenceHeader, 0,
                             [](std::vector<uint8_t>* p, auto*, size_t) {
                               (*p)[16] = 0x88;  // grid 5000
                               (*p)[17] = 0x13;
                             })),
            GIV_ERR_LIMIT);
  // Counts inconsistent with bytes or with each other.
  EXPECT_EQ(final_of(rewrite(fmt::kTagSegmentHeader, 0, set(8, 3))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagSegmentHeader, 1, set(0, 5))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagFrameRecords, 0, set(0, 47))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagLayout, 0, set(0, 1))), GIV_ERR_CORRUPT);      // layout_id
  EXPECT_EQ(final_of(rewrite(fmt::kTagAccessUnit, 1, set(4, 9))), GIV_ERR_CORRUPT);  // frame
  EXPECT_EQ(final_of(rewrite(fmt::kTagAccessUnit, 0, set(1, 0))), GIV_ERR_CORRUPT);  // not IDR
  EXPECT_EQ(final_of(rewrite(fmt::kTagAccessUnit, 0, set(0, 1))), GIV_ERR_CORRUPT);  // tier order
  EXPECT_EQ(final_of(rewrite(fmt::kTagIndex, 0, set(0, 2))), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(rewrite(fmt::kTagTail, 0, set(0, 1))), GIV_ERR_CORRUPT);
  // Missing or extra chunks.
  auto drop = [&](uint32_t tag, int occ) {
    auto c = chunks;
    c.erase(c.begin() + find_chunk(c, tag, occ));
    return join_chunks(file, c);
  };
  EXPECT_EQ(final_of(drop(fmt::kTagAccessUnit, 1)), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(drop(fmt::kTagLayout, 1)), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(drop(fmt::kTagFrameRecords, 0)), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(drop(fmt::kTagSequenceHeader, 0)), GIV_ERR_CORRUPT);
  EXPECT_EQ(final_of(drop(fmt::kTagTail, 0)), GIV_ERR_TRUNCATED);
  EXPECT_EQ(final_of(drop(fmt::kTagIndex, 0)), GIV_ERR_CORRUPT);  // TAIL without INDX
  {
    auto c = chunks;
    c.push_back(c[size_t(find_chunk(c, fmt::kTagAccessUnit))]);
    EXPECT_EQ(final_of(join_chunks(file, c)), GIV_ERR_CORRUPT);  // after TAIL
    c = chunks;
    c.insert(c.begin() + 1, c[0]);
    EXPECT_EQ(final_of(join_chunks(file, c)), GIV_ERR_CORRUPT);  // second SEQH
  }
}

TEST(CApi, AncillaryAndUnknownChunks) {
  FileOptions fo;
  fo.index = false;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  auto chunks = split_chunks(file);
  auto c = chunks;
  c.insert(c.begin() + 3, RawChunk{fmt::make_tag('n', 'o', 't', 'e'), 0, {1, 2, 3}});
  c.insert(c.begin() + 1, RawChunk{fmt::make_tag('x', 'Y', 'z', '1'), 0, {}});
  const std::vector<uint8_t> with_ancillary = join_chunks(file, c);
  const DecodeResult a = decode(with_ancillary, {});
  EXPECT_EQ(a.final_status, GIV_END_OF_STREAM) << a.message;
  // Same access units (offsets aside).
  const std::string plain = decode(file, {}).log;
  EXPECT_EQ(std::count(a.log.begin(), a.log.end(), '\n'),
            std::count(plain.begin(), plain.end(), '\n'));
  std::vector<uint8_t> bad_crc = with_ancillary;
  bad_crc[chunks[1].offset + 8 + 12 + 8] ^= 1;  // inside the "note" payload
  EXPECT_EQ(final_of(bad_crc), GIV_ERR_CORRUPT);
  c = chunks;
  c.insert(c.begin() + 2, RawChunk{fmt::make_tag('N', 'E', 'W', 'X'), 0, {1}});
  EXPECT_EQ(final_of(join_chunks(file, c)), GIV_ERR_UNSUPPORTED);
  c = chunks;
  c.insert(c.begin() + 2, RawChunk{fmt::make_tag('N', 'E', '\x01', 'X'), 0, {1}});
  EXPECT_EQ(final_of(join_chunks(file, c)), GIV_ERR_CORRUPT);
  // An ancillary chunk before SEQH is out of place.
  c = chunks;
  c.insert(c.begin(), RawChunk{fmt::make_tag('n', 'o', 't', 'e'), 0, {}});
  EXPECT_EQ(final_of(join_chunks(file, c)), GIV_ERR_CORRUPT);
}

TEST(CApi, ChunkLengthOverruns) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  const auto chunks = split_chunks(file);
  const size_t v = chunks[size_t(find_chunk(chunks, fmt::kTagAccessUnit, 2))].offset;
  std::vector<uint8_t> f = file;
  // Larger than max_chunk_size: LIMIT before buffering.
  f[v + 7] = 0x7F;
  EXPECT_EQ(final_of(f), GIV_ERR_LIMIT);
  // Beyond the end of the input: TRUNCATED.
  f = file;
  f[v + 5] = 0x10;
  EXPECT_EQ(final_of(f), GIV_ERR_TRUNCATED);
  // One byte short: the CRC lands elsewhere.
  f = file;
  f[v + 4] = uint8_t(f[v + 4] - 1);
  EXPECT_EQ(final_of(f), GIV_ERR_CORRUPT);
  giv_settings s;
  giv_default_settings(&s);
  s.max_chunk_size = 16;
  EXPECT_EQ(final_of(file, &s), GIV_ERR_LIMIT);
}

TEST(CApi, MemoryAndMetadataLimits) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  giv_settings s;
  giv_default_settings(&s);
  s.max_metadata_size = 16;  // the layout body is larger
  DecodeOptions o;
  o.settings = &s;
  DecodeResult r = decode(file, {}, o);
  EXPECT_EQ(r.final_status, GIV_ERR_LIMIT);
  EXPECT_NE(r.message.find("max_metadata_size"), std::string::npos) << r.message;
  giv_default_settings(&s);
  s.max_memory = 100;  // one-shot push of the whole file does not fit
  r = decode(file, {}, o);
  EXPECT_EQ(r.final_status, GIV_ERR_LIMIT);
  // Bounded pushes keep at most one chunk: a small budget suffices.
  s.max_memory = 4096;
  o.bounded = true;
  r = decode(file, {}, o);
  EXPECT_EQ(r.final_status, GIV_END_OF_STREAM) << r.message;
  // A long stream decodes in a budget far below its size when pushed bounded (the index, which
  // grows with the file, is left out; the segment list costs 16 bytes per segment).
  FileOptions fo;
  fo.segment_frames.assign(100, 3);
  fo.index = false;
  const std::vector<uint8_t> big = make_file(fo);
  s.max_memory = 8192;
  ASSERT_GT(big.size(), 4 * s.max_memory);
  o.bounded = true;
  r = decode(big, {}, o);
  EXPECT_EQ(r.final_status, GIV_END_OF_STREAM) << r.message;
  EXPECT_NE(r.log.find("f299 s99"), std::string::npos);
  o.bounded = false;
  EXPECT_EQ(decode(big, {}, o).final_status, GIV_ERR_LIMIT);
  giv_default_settings(&s);
  s.max_frames = 5;
  o.bounded = false;
  EXPECT_EQ(decode(file, {}, o).final_status, GIV_ERR_LIMIT);
}

TEST(CApi, BoundedPushTakesOneChunkAtATime) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  size_t consumed = 0;
  ASSERT_EQ(dec.push(file.data(), file.size(), &consumed), GIV_OK);
  const auto chunks = split_chunks(file);
  EXPECT_EQ(consumed, chunks[1].offset + 8 + chunks[1].payload.size() + 4);  // SEQH + SEGM
}

TEST(CApi, ProbeAndTail) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  giv_sequence_info info;
  const size_t need = 8 + 28 + 8 * 2;
  for (size_t n = 0; n < need; ++n)
    ASSERT_EQ(giv_probe(file.data(), n, &info), GIV_ERR_NEED_MORE_DATA) << n;
  ASSERT_EQ(giv_probe(file.data(), need, &info), GIV_OK);
  EXPECT_EQ(info.frame_count, 6u);
  EXPECT_EQ(giv_probe(with_byte(file, 20, 0).data(), need, &info), GIV_ERR_CORRUPT);
  EXPECT_EQ(giv_probe(nullptr, 0, nullptr), GIV_ERR_INVALID_ARG);
  uint64_t off = 0;
  std::vector<uint8_t> tail(file.end() - 20, file.end());
  ASSERT_EQ(giv_read_tail(tail.data(), tail.size(), &off), GIV_OK);
  tail[10] ^= 1;
  EXPECT_EQ(giv_read_tail(tail.data(), tail.size(), &off), GIV_ERR_CORRUPT);
}

TEST(CApi, ReconstructFromAFlatPicture) {
  FileOptions fo;
  fo.bit_depth = 8;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  ASSERT_EQ(dec.push(file.data(), file.size()), GIV_OK);
  ASSERT_EQ(dec.end_of_input(), GIV_OK);
  giv_access_unit au;
  ASSERT_EQ(dec.next_access_unit(&au), GIV_OK);
  uint32_t max_v = 0, max_t = 0;
  ASSERT_EQ(dec.mesh_capacity(0, &max_v, &max_t), GIV_OK);
  std::vector<float> positions(3 * max_v);
  std::vector<uint32_t> indices(3 * max_t);
  const uint32_t n = 9;
  std::vector<uint8_t> planes[3];
  for (int c = 0; c < 3; ++c) {
    planes[c].resize(n * n);
    for (uint32_t y = 0; y < n; ++y)
      for (uint32_t x = 0; x < n; ++x)
        planes[c][y * n + x] = uint8_t(c == 0 ? x * 20 : c == 1 ? y * 20 : 100);
  }
  giv_picture pic{};
  for (int c = 0; c < 3; ++c) {
    pic.planes[c] = planes[c].data();
    pic.stride_bytes[c] = n;
  }
  pic.width = pic.height = n;
  pic.bit_depth = 8;
  giv_mesh mesh{positions.data(), max_v, indices.data(), max_t, nullptr, 0, 0};
  const giv_status st = dec.reconstruct(0, pic, &mesh);
  ASSERT_EQ(st, GIV_OK) << dec.last_error();
  EXPECT_GT(mesh.vertex_count, 0u);
  EXPECT_LE(mesh.vertex_count, max_v);
  EXPECT_GT(mesh.triangle_count, 0u);
  // Frame 0's record: origin (-1, 0.5, 2), extent 3, 8 bits: x of sample (1, 0) = -1 + 20 * 3/255.
  bool found = false;
  for (uint32_t i = 0; i < mesh.vertex_count; ++i)
    if (positions[3 * i] == -1.0f + 20.0f * (3.0f / 255.0f)) found = true;
  EXPECT_TRUE(found);
  // Unknown frame, wrong picture size.
  EXPECT_EQ(dec.reconstruct(99, pic, &mesh), GIV_ERR_INVALID_ARG);
  pic.width = 8;
  EXPECT_EQ(dec.reconstruct(0, pic, &mesh), GIV_ERR_INVALID_ARG);
}

#ifdef GIV_HAVE_WRITER
TEST(CApi, SharedLayoutIdsMustAgree) {
  FileOptions fo;
  fo.distinct_layouts = false;
  fo.index = false;
  const std::vector<uint8_t> file = make_file(fo);
  REQUIRE_WRITER(file);
  EXPECT_EQ(final_of(file), GIV_END_OF_STREAM);
  // Segment 1 repeats layout 7 with a different body: genus 1 instead of 0.
  auto chunks = split_chunks(file);
  const size_t i = size_t(find_chunk(chunks, fmt::kTagLayout, 1));
  std::vector<uint8_t> raw = writer::ContainerWriter::serialize_layout(simple_layout(7, fo.grids));
  raw[0] = 1;
  std::vector<uint8_t> z(ZSTD_compressBound(raw.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 1));
  std::vector<uint8_t>& p = chunks[i].payload;
  p.resize(8);
  p.insert(p.end(), z.begin(), z.end());
  const DecodeResult r = decode(join_chunks(file, chunks), {});
  EXPECT_EQ(r.final_status, GIV_ERR_CORRUPT);
  EXPECT_NE(r.message.find("differs"), std::string::npos) << r.message;
}

#endif  // GIV_HAVE_WRITER

TEST(CApi, DuplicateFrameInATier) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  auto chunks = split_chunks(file);
  // Segment 1 (frames 2..4), tier 0: the third access unit claims frame 3 again.
  const size_t i = size_t(find_chunk(chunks, fmt::kTagAccessUnit, 4 + 2));
  ASSERT_EQ(dec::load_u32(&chunks[i].payload[4]), 4u);
  chunks[i].payload[4] = 3;
  const DecodeResult r = decode(join_chunks(file, chunks), {});
  EXPECT_EQ(r.final_status, GIV_ERR_CORRUPT);
  EXPECT_NE(r.message.find("twice"), std::string::npos) << r.message;
}

TEST(CApi, CallErrorsAreNotSticky) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  Decoder dec;
  ASSERT_EQ(dec.create(), GIV_OK);
  ASSERT_EQ(dec.push(file.data(), file.size()), GIV_OK);
  giv_access_unit au;
  ASSERT_EQ(dec.next_access_unit(&au), GIV_OK);
  // A damaged index given by the caller, a bad picture: reported, the stream goes on.
  const auto chunks = split_chunks(file);
  const RawChunk& indx = chunks[size_t(find_chunk(chunks, fmt::kTagIndex))];
  std::vector<uint8_t> bad(file.begin() + long(indx.offset), file.end());
  bad[9] ^= 1;
  EXPECT_EQ(dec.load_index(bad.data(), bad.size()), GIV_ERR_CORRUPT);
  EXPECT_NE(std::string(dec.last_error()).find("load_index"), std::string::npos);
  EXPECT_EQ(dec.load_index(file.data(), 64), GIV_ERR_CORRUPT);  // SEQH, not INDX
  giv_picture pic{};
  giv_mesh mesh{};
  EXPECT_EQ(dec.reconstruct(0, pic, &mesh), GIV_ERR_INVALID_ARG);
  EXPECT_EQ(dec.next_access_unit(&au), GIV_OK);
  EXPECT_EQ(au.frame, 1u);
}

// Structural mutations (flips, insertions, deletions, duplicated and dropped chunks, cuts): the
// decoder reports a file-level status, never INTERNAL, and the same one however the input is split.
TEST(CApi, MutationsNeverBreakInvariants) {
  const std::vector<uint8_t> file = make_file();
  REQUIRE_WRITER(file);
  std::mt19937 rng(7);
  int errors = 0;
  for (int iter = 0; iter < 1500; ++iter) {
    std::vector<uint8_t> f = file;
    const int edits = 1 + int(rng() % 3);
    for (int e = 0; e < edits && !f.empty(); ++e) {
      const size_t at = rng() % f.size();
      switch (rng() % 6) {
        case 0:
          f[at] ^= uint8_t(1u << (rng() % 8));
          break;
        case 1:
          f.insert(f.begin() + long(at), uint8_t(rng()));
          break;
        case 2:
          f.erase(f.begin() + long(at));
          break;
        case 3:
          f.resize(at);
          break;
        case 4: {  // duplicate or drop a whole chunk, keeping CRCs valid
          auto chunks = split_chunks(f);
          if (chunks.empty()) break;
          const size_t c = rng() % chunks.size();
          if (rng() % 2)
            chunks.insert(chunks.begin() + long(rng() % chunks.size()), chunks[c]);
          else
            chunks.erase(chunks.begin() + long(c));
          f = join_chunks(f, chunks);
          break;
        }
        default: {  // rewrite a payload byte with a valid CRC
          auto chunks = split_chunks(f);
          if (chunks.empty()) break;
          RawChunk& c = chunks[rng() % chunks.size()];
          if (!c.payload.empty()) c.payload[rng() % c.payload.size()] = uint8_t(rng());
          f = join_chunks(f, chunks);
          break;
        }
      }
    }
    const DecodeResult whole = decode(f, {});
    ASSERT_NE(whole.final_status, GIV_ERR_INTERNAL) << whole.message;
    ASSERT_NE(whole.final_status, GIV_ERR_INVALID_ARG) << whole.message;
    ASSERT_NE(whole.final_status, GIV_ERR_NEED_MORE_DATA);
    if (whole.final_status != GIV_END_OF_STREAM) {
      ++errors;
      ASSERT_FALSE(whole.message.empty());
    }
    std::vector<size_t> cuts;
    for (int i = 0; i < 4; ++i) cuts.push_back(rng() % (f.size() + 1));
    std::sort(cuts.begin(), cuts.end());
    DecodeOptions o;
    o.bounded = iter % 2;
    ASSERT_EQ(decode(f, cuts, o).full(), whole.full()) << "iteration " << iter;
  }
  EXPECT_GT(errors, 1000);
}

}  // namespace
}  // namespace giv::test
