// Chunk framing: CRC-32C, the bounds-checked reader, parse_chunk and ChunkReader.
#include "container.h"

#include <gtest/gtest.h>

#include <cstring>
#include <string>

#include "bytes.h"
#include "crc32c.h"
#include "giv_test_file.h"

namespace giv::dec {
namespace {

TEST(Crc32c, KnownVectors) {
  const char* s = "123456789";
  EXPECT_EQ(crc32c(reinterpret_cast<const uint8_t*>(s), 9), 0xE3069283u);
  EXPECT_EQ(crc32c(nullptr, 0), 0u);
  std::vector<uint8_t> zeros(32, 0);
  EXPECT_EQ(crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);  // RFC 3720 B.4
  std::vector<uint8_t> ones(32, 0xFF);
  EXPECT_EQ(crc32c(ones.data(), ones.size()), 0x62A8AB43u);
}

TEST(Crc32c, IncrementalEqualsOneShot) {
  std::vector<uint8_t> d(1000);
  for (size_t i = 0; i < d.size(); ++i) d[i] = uint8_t(i * 131 + 7);
  const uint32_t whole = crc32c(d.data(), d.size());
  for (size_t cut = 0; cut <= d.size(); cut += 37)
    EXPECT_EQ(crc32c_update(crc32c(d.data(), cut), d.data() + cut, d.size() - cut), whole);
}

TEST(ByteReader, NeverReadsPastTheEnd) {
  const uint8_t d[6] = {1, 2, 3, 4, 5, 6};
  ByteReader r(d, sizeof d);
  EXPECT_EQ(r.u16(), 0x0201);
  EXPECT_EQ(r.u32(), 0x06050403u);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.u8(), 0);
  EXPECT_FALSE(r.ok());
  ByteReader r2(d, 5);
  EXPECT_EQ(r2.u64(), 0u);
  EXPECT_FALSE(r2.ok());
  EXPECT_EQ(r2.remaining(), 5u);
  ByteReader r3(d, 6);
  EXPECT_FALSE(r3.skip(7));
  EXPECT_EQ(r3.u8(), 0);  // failure is sticky
}

TEST(Chunk, TagsAndClasses) {
  EXPECT_EQ(tag_name(fmt::kTagLayout), "LAYT");
  EXPECT_EQ(tag_name(0x01020304u), "0x01020304");
  EXPECT_TRUE(is_ancillary(fmt::make_tag('n', 'o', 't', 'e')));
  EXPECT_FALSE(is_ancillary(fmt::kTagAccessUnit));
}

TEST(Chunk, ParseChunkStatuses) {
  const std::vector<uint8_t> c =
      test::chunk_bytes(fmt::kTagSegmentHeader, std::vector<uint8_t>(20, 0));
  Chunk k;
  std::string m;
  for (size_t n = 0; n < c.size(); ++n)
    EXPECT_EQ(parse_chunk(c.data(), n, 0, 1000, true, &k, &m), GIV_ERR_NEED_MORE_DATA) << n;
  ASSERT_EQ(parse_chunk(c.data(), c.size(), 0, 1000, true, &k, &m), GIV_OK);
  EXPECT_EQ(k.tag, fmt::kTagSegmentHeader);
  EXPECT_EQ(k.size, 20u);
  EXPECT_EQ(parse_chunk(c.data(), c.size(), 0, 19, true, &k, &m), GIV_ERR_LIMIT);
  std::vector<uint8_t> bad = c;
  bad[10] ^= 1;
  EXPECT_EQ(parse_chunk(bad.data(), bad.size(), 77, 1000, true, &k, &m), GIV_ERR_CORRUPT);
  EXPECT_NE(m.find("SEGM chunk at byte 77"), std::string::npos) << m;
  EXPECT_EQ(parse_chunk(bad.data(), bad.size(), 0, 1000, false, &k, &m), GIV_OK);
  bad = c;
  bad[0] = 'Z';  // unknown critical
  EXPECT_EQ(parse_chunk(bad.data(), bad.size(), 0, 1000, true, &k, &m), GIV_ERR_UNSUPPORTED);
  bad[0] = 0;
  EXPECT_EQ(parse_chunk(bad.data(), 8, 0, 1000, true, &k, &m), GIV_ERR_CORRUPT);
}

TEST(ChunkReader, SplitsAndEnd) {
  std::vector<uint8_t> stream = {0x89, 'G', 'I', 'V', 1, 0, 0, 0};
  for (int i = 0; i < 3; ++i) {
    const auto c = test::chunk_bytes(fmt::make_tag('a', 'b', 'c', char('0' + i)),
                                     std::vector<uint8_t>(size_t(i * 5), uint8_t(i)));
    stream.insert(stream.end(), c.begin(), c.end());
  }
  for (size_t cut = 0; cut <= stream.size(); ++cut) {
    MemoryBudget budget(1 << 20);
    ChunkReader r(&budget, 1000, true);
    std::string m;
    uint8_t h[8];
    ASSERT_EQ(r.append(stream.data(), cut, &m), GIV_OK);
    std::vector<std::string> got;
    auto pump = [&] {
      for (;;) {
        giv_status st;
        if (got.empty()) {
          st = r.read_file_header(h, &m);
          if (st == GIV_OK) got.push_back("hdr");
          if (st != GIV_OK) return st;
          continue;
        }
        Chunk k;
        st = r.next(&k, &m);
        if (st != GIV_OK) return st;
        got.push_back(tag_name(k.tag) + ":" + std::to_string(k.size) + "@" +
                      std::to_string(k.offset));
      }
    };
    EXPECT_EQ(pump(), GIV_ERR_NEED_MORE_DATA);
    ASSERT_EQ(r.append(stream.data() + cut, stream.size() - cut, &m), GIV_OK);
    EXPECT_EQ(pump(), GIV_ERR_NEED_MORE_DATA);
    r.set_end_of_input();
    EXPECT_EQ(pump(), GIV_END_OF_STREAM);
    ASSERT_EQ(got.size(), 4u) << cut;
    EXPECT_EQ(got[3], "abc2:10@37");
    EXPECT_EQ(budget.used() > 0, true);
  }
}

TEST(ChunkReader, TruncatedAfterEnd) {
  std::vector<uint8_t> stream = {0x89, 'G', 'I', 'V', 1, 0, 0, 0};
  const auto c = test::chunk_bytes(fmt::make_tag('a', 'b', 'c', 'd'), {1, 2, 3});
  stream.insert(stream.end(), c.begin(), c.end() - 1);
  MemoryBudget budget(1 << 20);
  ChunkReader r(&budget, 1000, true);
  std::string m;
  uint8_t h[8];
  ASSERT_EQ(r.append(stream.data(), stream.size(), &m), GIV_OK);
  ASSERT_EQ(r.read_file_header(h, &m), GIV_OK);
  Chunk k;
  EXPECT_EQ(r.next(&k, &m), GIV_ERR_NEED_MORE_DATA);
  EXPECT_EQ(r.bytes_wanted(), 1u);
  r.set_end_of_input();
  EXPECT_EQ(r.next(&k, &m), GIV_ERR_TRUNCATED);
  EXPECT_NE(m.find("abcd chunk at byte 8"), std::string::npos) << m;
}

TEST(ChunkReader, BudgetLimitsBuffering) {
  MemoryBudget budget(64);
  ChunkReader r(&budget, 1000, true);
  std::string m;
  std::vector<uint8_t> big(65, 0);
  EXPECT_EQ(r.append(big.data(), big.size(), &m), GIV_ERR_LIMIT);
  EXPECT_EQ(r.append(big.data(), 60, &m), GIV_OK);
  EXPECT_LE(budget.used(), 64u);
}

}  // namespace
}  // namespace giv::dec

#ifdef GIV_HAVE_WRITER
namespace giv::writer {
namespace {

TEST(ContainerWriter, AccountingAndPatch) {
  test::FileOptions o;
  std::vector<uint8_t> out;
  ContainerWriter w(vector_sink(&out), vector_patch(&out), 3);
  ASSERT_TRUE(w.begin(test::make_sequence(o)));
  for (const auto& s : test::make_segments(o)) ASSERT_TRUE(w.write_segment(s)) << w.error();
  ASSERT_TRUE(w.finish());
  EXPECT_EQ(w.bytes_written(), out.size());
  ASSERT_EQ(w.tier_bytes().size(), 2u);
  EXPECT_EQ(w.tier_bytes()[0] + w.tier_bytes()[1] + w.metadata_bytes(), out.size());
  EXPECT_EQ(w.tier_bytes()[1], w.tier_bytes()[0] + 6);  // tier 1: fake units 1 byte longer
  EXPECT_EQ(w.frames_written(), 6u);
  EXPECT_EQ(dec::load_u32(&out[8 + 8 + 8]), 6u);  // SEQH frame_count patched
  EXPECT_EQ(out, test::make_file(o));             // deterministic
  // Without a patch the count stays unknown; without an index the file ends with a VIDU.
  std::vector<uint8_t> live;
  ContainerWriter l(vector_sink(&live));
  ASSERT_TRUE(l.begin(test::make_sequence(o)));
  for (const auto& s : test::make_segments(o)) ASSERT_TRUE(l.write_segment(s));
  ASSERT_TRUE(l.finish(false));
  EXPECT_EQ(dec::load_u32(&live[24]), fmt::kUnknownCount);
  EXPECT_LT(live.size(), out.size());
}

TEST(ContainerWriter, RejectsInconsistentSegments) {
  test::FileOptions o;
  auto check = [&](auto edit, bool begin_ok = true) {
    std::vector<uint8_t> out;
    ContainerWriter w(vector_sink(&out));
    fmt::SequenceHeader seq = test::make_sequence(o);
    auto segs = test::make_segments(o);
    edit(&seq, &segs[0]);
    if (!w.begin(seq)) return !begin_ok && !w.error().empty();
    const bool ok = w.write_segment(segs[0]);
    return !ok && !w.error().empty();
  };
  using S = fmt::SequenceHeader;
  EXPECT_TRUE(check([](S*, SegmentData* d) { d->records.pop_back(); }));
  EXPECT_TRUE(check([](S*, SegmentData* d) { d->idr[1][0] = 0; }));
  EXPECT_TRUE(check([](S*, SegmentData* d) { d->access_units[0][1].clear(); }));
  EXPECT_TRUE(check([](S*, SegmentData* d) { d->access_units.pop_back(); }));
  EXPECT_TRUE(check([](S*, SegmentData* d) { d->layout.id = 1; }));
  EXPECT_TRUE(check([](S*, SegmentData* d) { d->frame_of_au = {{0, 0}, {0, 1}}; }));
  EXPECT_TRUE(check([](S* s, SegmentData*) { s->tiers.clear(); }, false));
  EXPECT_TRUE(check([](S* s, SegmentData*) { s->tiers[0].grid_size = 2; }, false));
  EXPECT_TRUE(check([](S* s, SegmentData*) { s->frame_count = 1; }));
  // A known frame_count must be met at finish.
  std::vector<uint8_t> out;
  ContainerWriter w(vector_sink(&out));
  fmt::SequenceHeader seq = test::make_sequence(o);
  seq.frame_count = 7;
  ASSERT_TRUE(w.begin(seq));
  for (const auto& s : test::make_segments(o)) ASSERT_TRUE(w.write_segment(s));
  EXPECT_FALSE(w.finish());
  // A failing sink stops everything.
  ContainerWriter broken([](const uint8_t*, size_t) { return false; });
  EXPECT_FALSE(broken.begin(seq));
  EXPECT_FALSE(broken.write_segment(test::make_segments(o)[0]));
}

TEST(ContainerWriter, FrameOrderOfAccessUnits) {
  test::FileOptions o;
  o.segment_frames = {3};
  auto segs = test::make_segments(o);
  segs[0].frame_of_au = {{0, 2, 1}, {0, 1, 2}};
  std::vector<uint8_t> out;
  ContainerWriter w(vector_sink(&out), vector_patch(&out), 3);
  ASSERT_TRUE(w.begin(test::make_sequence(o)));
  ASSERT_TRUE(w.write_segment(segs[0]));
  ASSERT_TRUE(w.finish());
  const test::DecodeResult r = test::decode(out, {});
  EXPECT_EQ(r.final_status, GIV_END_OF_STREAM) << r.message;
  EXPECT_NE(r.log.find("t0 f0 s0 idr1"), std::string::npos);
  EXPECT_LT(r.log.find("t0 f2"), r.log.find("t0 f1"));
}

TEST(ContainerWriter, WriteFileMatchesMemory) {
  test::FileOptions o;
  const std::string path = ::testing::TempDir() + "giv_writer_test.giv";
  std::string error;
  ASSERT_TRUE(
      ContainerWriter::write_file(path, test::make_sequence(o), test::make_segments(o), &error, 3))
      << error;
  FILE* f = std::fopen(path.c_str(), "rb");
  ASSERT_NE(f, nullptr);
  std::vector<uint8_t> disk;
  uint8_t buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) disk.insert(disk.end(), buf, buf + n);
  std::fclose(f);
  std::remove(path.c_str());
  EXPECT_EQ(disk, test::make_file(o));
  EXPECT_FALSE(ContainerWriter::write_file("/nonexistent-dir/x.giv", test::make_sequence(o),
                                           test::make_segments(o), &error));
  EXPECT_NE(error.find("cannot open"), std::string::npos);
}

}  // namespace
}  // namespace giv::writer
#endif  // GIV_HAVE_WRITER
