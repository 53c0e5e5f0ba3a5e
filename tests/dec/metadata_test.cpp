// The syntax-structure parsers against every validity rule of spec/ (format.h).
#include "metadata.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "giv_test_file.h"

#ifdef GIV_HAVE_WRITER
#include <zstd.h>
#endif

namespace giv::dec {
namespace {

using test::simple_layout;

void put32(std::vector<uint8_t>* b, uint32_t v) {
  for (int i = 0; i < 4; ++i) b->push_back(uint8_t(v >> (8 * i)));
}
void put16(std::vector<uint8_t>* b, uint16_t v) {
  b->push_back(uint8_t(v));
  b->push_back(uint8_t(v >> 8));
}

std::vector<uint8_t> seqh(uint8_t tiers = 2, uint16_t grid = 9) {
  std::vector<uint8_t> p;
  put32(&p, 30);
  put32(&p, 1);
  put32(&p, 10);
  p.push_back(tiers);
  p.push_back(0);
  put16(&p, 0);
  for (int t = 0; t < tiers; ++t) {
    put16(&p, t == 0 ? grid : 5);
    p.insert(p.end(), {10, 244, 3, 0, 0, 0});
  }
  return p;
}

giv_status seq_status(const std::vector<uint8_t>& p, uint8_t minor = 0) {
  fmt::SequenceHeader s;
  std::string m;
  return parse_sequence_header(p.data(), p.size(), minor, &s, &m);
}

fmt::SequenceHeader two_tiers() {
  fmt::SequenceHeader s;
  std::string m;
  const auto p = seqh();
  EXPECT_EQ(parse_sequence_header(p.data(), p.size(), 0, &s, &m), GIV_OK);
  return s;
}

TEST(SequenceHeader, ValidAndEveryRule) {
  fmt::SequenceHeader s;
  std::string m;
  auto p = seqh();
  ASSERT_EQ(parse_sequence_header(p.data(), p.size(), 0, &s, &m), GIV_OK);
  EXPECT_EQ(s.fps_num, 30u);
  EXPECT_EQ(s.frame_count, 10u);
  ASSERT_EQ(s.tiers.size(), 2u);
  EXPECT_EQ(s.tiers[0].grid_size, 9);
  EXPECT_EQ(s.tiers[1].bit_depth, 10);
  auto with = [&](size_t at, uint8_t v) {
    auto q = seqh();
    q[at] = v;
    return seq_status(q);
  };
  EXPECT_EQ(with(0, 0), GIV_ERR_CORRUPT);         // fps_num 0
  EXPECT_EQ(with(4, 0), GIV_ERR_CORRUPT);         // fps_den 0
  EXPECT_EQ(with(8, 0), GIV_ERR_CORRUPT);         // frame_count 0
  EXPECT_EQ(with(13, 1), GIV_ERR_UNSUPPORTED);    // quant_mode
  EXPECT_EQ(with(14, 1), GIV_ERR_CORRUPT);        // reserved
  EXPECT_EQ(with(16, 2), GIV_ERR_CORRUPT);        // grid 2
  EXPECT_EQ(with(18, 9), GIV_ERR_UNSUPPORTED);    // bit depth
  EXPECT_EQ(with(19, 100), GIV_ERR_UNSUPPORTED);  // profile
  EXPECT_EQ(with(20, 1), GIV_ERR_UNSUPPORTED);    // chroma
  EXPECT_EQ(with(21, 1), GIV_ERR_CORRUPT);        // tier reserved
  EXPECT_EQ(with(23, 1), GIV_ERR_CORRUPT);
  EXPECT_EQ(seq_status(seqh(0)), GIV_ERR_CORRUPT);
  EXPECT_EQ(seq_status(seqh(9)), GIV_ERR_LIMIT);
  EXPECT_EQ(seq_status(seqh(1, 4097)), GIV_ERR_LIMIT);
  EXPECT_EQ(seq_status(seqh(1, 4096)), GIV_OK);
  // Size: exact in a 1.0 file, may grow in a later minor version.
  p = seqh();
  p.push_back(0);
  EXPECT_EQ(seq_status(p, 0), GIV_ERR_CORRUPT);
  EXPECT_EQ(seq_status(p, 1), GIV_OK);
  p = seqh();
  p.pop_back();
  EXPECT_EQ(seq_status(p, 1), GIV_ERR_CORRUPT);
  for (size_t n = 0; n < 16; ++n)
    EXPECT_EQ(seq_status(std::vector<uint8_t>(p.begin(), p.begin() + long(n))), GIV_ERR_CORRUPT);
}

// Version 1.1: the luma-tiles tier profile (100, 4:2:0, picture_layout 1, 8-bit) and nothing
// else; 1.0 files keep their meaning (profile 100 unsupported, the picture_layout byte reserved).
TEST(SequenceHeader, LumaTilesProfile) {
  auto tiles = [](uint8_t bits, uint8_t profile, uint8_t chroma, uint8_t layout) {
    auto q = seqh();
    q[18] = bits, q[19] = profile, q[20] = chroma, q[21] = layout;
    return q;
  };
  fmt::SequenceHeader s;
  std::string m;
  auto p = tiles(8, 100, 1, 1);
  ASSERT_EQ(parse_sequence_header(p.data(), p.size(), 1, &s, &m), GIV_OK) << m;
  EXPECT_EQ(s.tiers[0].profile_idc, 100);
  EXPECT_EQ(s.tiers[0].chroma_format, 1);
  EXPECT_EQ(s.tiers[0].picture_layout, fmt::kPictureLayoutLumaTiles);
  EXPECT_EQ(s.tiers[1].picture_layout, fmt::kPictureLayoutPlanes);      // a mixed ladder
  EXPECT_EQ(seq_status(tiles(8, 100, 1, 1), 0), GIV_ERR_UNSUPPORTED);   // not defined in 1.0
  EXPECT_EQ(seq_status(tiles(10, 244, 3, 1), 0), GIV_ERR_CORRUPT);      // reserved in 1.0
  EXPECT_EQ(seq_status(tiles(10, 244, 3, 0), 1), GIV_OK);               // planes in 1.1
  EXPECT_EQ(seq_status(tiles(10, 100, 1, 1), 1), GIV_ERR_UNSUPPORTED);  // tiles are 8-bit
  EXPECT_EQ(seq_status(tiles(8, 244, 1, 1), 1), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(seq_status(tiles(8, 100, 3, 1), 1), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(seq_status(tiles(8, 100, 1, 0), 1), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(seq_status(tiles(8, 244, 3, 1), 1), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(seq_status(tiles(8, 100, 1, 2), 1), GIV_ERR_UNSUPPORTED);  // unknown layout
  EXPECT_EQ(seq_status(tiles(8, 110, 1, 1), 1), GIV_ERR_UNSUPPORTED);
  EXPECT_EQ(seq_status(tiles(8, 100, 2, 1), 1), GIV_ERR_UNSUPPORTED);
  p = tiles(8, 100, 1, 1);
  p[22] = 1;
  EXPECT_EQ(seq_status(p, 1), GIV_ERR_CORRUPT);  // reserved u16
  EXPECT_EQ(fmt::luma_tile_pitch(128), 128u);
  EXPECT_EQ(fmt::luma_tile_pitch(40), 48u);
  EXPECT_EQ(fmt::luma_tiles_width(33), 144u);
  EXPECT_EQ(fmt::luma_tiles_height(3), 16u);
}

TEST(FileHeader, Rules) {
  FileHeader h;
  std::string m;
  uint8_t d[8] = {0x89, 'G', 'I', 'V', 1, 7, 0, 0};
  ASSERT_EQ(parse_file_header(d, 8, &h, &m), GIV_OK);
  EXPECT_EQ(h.minor, 7);
  EXPECT_EQ(parse_file_header(d, 7, &h, &m), GIV_ERR_TRUNCATED);
  d[4] = 2;
  EXPECT_EQ(parse_file_header(d, 8, &h, &m), GIV_ERR_UNSUPPORTED);
  d[4] = 1;
  d[7] = 1;
  EXPECT_EQ(parse_file_header(d, 8, &h, &m), GIV_ERR_CORRUPT);
  d[7] = 0;
  d[1] = 'g';
  EXPECT_EQ(parse_file_header(d, 8, &h, &m), GIV_ERR_CORRUPT);
}

TEST(SegmentHeader, Rules) {
  auto make = [](uint32_t first, uint32_t count, uint32_t reserved) {
    std::vector<uint8_t> p;
    put32(&p, 3);
    put32(&p, first);
    put32(&p, count);
    put32(&p, 77);
    put32(&p, reserved);
    return p;
  };
  fmt::SegmentHeader h;
  std::string m;
  auto p = make(10, 5, 0);
  ASSERT_EQ(parse_segment_header(p.data(), p.size(), 0, &h, &m), GIV_OK);
  EXPECT_EQ(h.segment_index, 3u);
  EXPECT_EQ(h.layout_id, 77u);
  p = make(10, 0, 0);
  EXPECT_EQ(parse_segment_header(p.data(), p.size(), 0, &h, &m), GIV_ERR_CORRUPT);
  p = make(10, 5, 1);
  EXPECT_EQ(parse_segment_header(p.data(), p.size(), 0, &h, &m), GIV_ERR_CORRUPT);
  p = make(0xFFFFFFF0u, 0x20, 0);
  EXPECT_EQ(parse_segment_header(p.data(), p.size(), 0, &h, &m), GIV_ERR_CORRUPT);
  p = make(1, 1, 0);
  EXPECT_EQ(parse_segment_header(p.data(), 19, 0, &h, &m), GIV_ERR_CORRUPT);
}

#ifdef GIV_HAVE_WRITER
giv_status body_status(const fmt::Layout& l, std::string* m = nullptr) {
  const auto raw = writer::ContainerWriter::serialize_layout(l);
  fmt::Layout out;
  std::string msg;
  const giv_status st = parse_layout_body(raw.data(), raw.size(), l.id, two_tiers(), &out, &msg);
  if (m) *m = msg;
  return st;
}

TEST(Layout, ValidRoundTrip) {
  const fmt::Layout l = simple_layout(5, {9, 5});
  const auto raw = writer::ContainerWriter::serialize_layout(l);
  fmt::Layout out;
  std::string m;
  ASSERT_EQ(parse_layout_body(raw.data(), raw.size(), 5, two_tiers(), &out, &m), GIV_OK) << m;
  ASSERT_EQ(out.tiers.size(), 2u);
  EXPECT_EQ(out.tiers[1].segments[1].start, 8u);
  EXPECT_TRUE(out.tiers[1].segments[1].reversed);
  EXPECT_EQ(out.paths[0].end_node, 1);
}

TEST(Layout, EveryValidityRule) {
  const fmt::Layout base = simple_layout(5, {9, 5});
  std::string m;
  auto edit = [&](auto f) {
    fmt::Layout l = base;
    f(&l);
    return body_status(l, &m);
  };
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers.pop_back(); }), GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers[0].grid_size = 10; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers[0].segments.clear(); }), GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers[0].segments[1].start = 15; }), GIV_ERR_CORRUPT);
  EXPECT_NE(m.find("start 15, expected 16"), std::string::npos) << m;
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers[0].segments[1].length = 15; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) {  // ends short of the perimeter, mates still equal
              l->tiers[0].segments[0].length = 15;
              l->tiers[0].segments[1] = {15, 15, 0, true};
            }),
            GIV_ERR_CORRUPT);
  EXPECT_NE(m.find("perimeter"), std::string::npos) << m;
  EXPECT_EQ(edit([](fmt::Layout* l) {  // runs past the perimeter
              l->tiers[0].segments[1].length = 17;
            }),
            GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) {
              l->tiers[0].segments[0].length = 0;
              l->tiers[0].segments[1].start = 0;
            }),
            GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers[0].segments[1].path = 1; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) { l->tiers[0].segments[1].reversed = false; }),
            GIV_ERR_CORRUPT);  // mates in the same direction
  EXPECT_NE(m.find("mate"), std::string::npos) << m;
  EXPECT_EQ(edit([](fmt::Layout* l) {  // mates of different lengths
              l->tiers[0].segments[0].length = 15;
              l->tiers[0].segments[1] = {15, 17, 0, true};
            }),
            GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) {  // a path three times
              l->paths = {{0, 0}};
              l->node_count = 1;
              l->tiers[1].segments = {{0, 4, 0, false}, {4, 4, 0, true}, {8, 8, 0, false}};
            }),
            GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) { l->paths.push_back({0, 1}); }), GIV_ERR_CORRUPT);  // unused
  EXPECT_NE(m.find("not used"), std::string::npos) << m;
  EXPECT_EQ(edit([](fmt::Layout* l) { l->paths[0].end_node = 2; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(edit([](fmt::Layout* l) {  // nodes do not chain: 0->1 then 0->1 reversed from 2
              l->node_count = 3;
              l->paths = {{0, 1}, {2, 0}};
              l->tiers[1].segments = {{0, 8, 0, false}, {8, 8, 1, false}};
              l->tiers[0].segments = {{0, 16, 0, false}, {16, 16, 1, false}};
            }),
            GIV_ERR_CORRUPT);
  EXPECT_NE(m.find("node"), std::string::npos) << m;
  EXPECT_EQ(edit([](fmt::Layout* l) { l->paths.clear(); }), GIV_ERR_CORRUPT);
  // An open-boundary run (a path used once) that closes on itself is valid.
  EXPECT_EQ(edit([](fmt::Layout* l) {
              l->paths = {{0, 1}, {1, 0}};
              l->tiers[1].segments = {{0, 8, 0, false}, {8, 8, 1, false}};
              l->tiers[0].segments = {{0, 16, 0, false}, {16, 16, 1, false}};
            }),
            GIV_OK)
      << m;
  // Reserved bytes and trailing bytes.
  auto raw = writer::ContainerWriter::serialize_layout(base);
  fmt::Layout out;
  auto st = [&](std::vector<uint8_t> r) {
    return parse_layout_body(r.data(), r.size(), 5, two_tiers(), &out, &m);
  };
  auto r2 = raw;
  r2[1] = 1;
  EXPECT_EQ(st(r2), GIV_ERR_CORRUPT);
  r2 = raw;
  r2[7] = 1;
  EXPECT_EQ(st(r2), GIV_ERR_CORRUPT);
  r2 = raw;
  r2[8 + 4 + 4 + 10] = 2;  // flags of tier 0 segment 0
  EXPECT_EQ(st(r2), GIV_ERR_CORRUPT);
  r2 = raw;
  r2[8 + 4 + 4 + 11] = 1;  // reserved
  EXPECT_EQ(st(r2), GIV_ERR_CORRUPT);
  r2 = raw;
  r2.push_back(0);
  EXPECT_EQ(st(r2), GIV_ERR_CORRUPT);
  EXPECT_NE(m.find("trailing"), std::string::npos);
  // Counts larger than the bytes: every prefix fails cleanly.
  for (size_t n = 0; n < raw.size(); ++n)
    EXPECT_EQ(st(std::vector<uint8_t>(raw.begin(), raw.begin() + long(n))), GIV_ERR_CORRUPT) << n;
  r2 = raw;
  r2[4] = 0xFF;  // path_count 0x..FF
  r2[5] = 0xFF;
  EXPECT_EQ(st(r2), GIV_ERR_CORRUPT);
}

std::vector<uint8_t> zstd(const std::vector<uint8_t>& raw) {
  std::vector<uint8_t> z(ZSTD_compressBound(raw.size()));
  z.resize(ZSTD_compress(z.data(), z.size(), raw.data(), raw.size(), 3));
  return z;
}

TEST(Layout, CompressedPayload) {
  const fmt::Layout l = simple_layout(5, {9, 5});
  const auto raw = writer::ContainerWriter::serialize_layout(l);
  auto payload = [&](uint32_t id, uint32_t raw_size, const std::vector<uint8_t>& body) {
    std::vector<uint8_t> p;
    put32(&p, id);
    put32(&p, raw_size);
    const auto z = zstd(body);
    p.insert(p.end(), z.begin(), z.end());
    return p;
  };
  ParseLimits lim;
  fmt::Layout out;
  std::vector<uint8_t> got;
  std::string m;
  auto p = payload(5, uint32_t(raw.size()), raw);
  ASSERT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_OK) << m;
  EXPECT_EQ(got, raw);
  EXPECT_EQ(out.id, 5u);
  // raw_size disagreeing with the frame.
  p = payload(5, uint32_t(raw.size()) - 1, raw);
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_CORRUPT);
  p = payload(5, uint32_t(raw.size()) + 1, raw);
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_CORRUPT);
  // A frame expanding past max_metadata_size (a zip bomb declared as such): LIMIT before work.
  std::vector<uint8_t> bomb(1 << 20, 0);
  p = payload(5, uint32_t(bomb.size()), bomb);
  lim.max_metadata_size = 1 << 16;
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_LIMIT);
  // ...and one lying about its size: CORRUPT, without producing more than raw_size bytes.
  p = payload(5, 1 << 12, bomb);
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_CORRUPT);
  EXPECT_LE(got.capacity(), size_t(1) << 16);
  // Garbage instead of a zstd frame; nothing after the header.
  p = {5, 0, 0, 0, 40, 0, 0, 0, 1, 2, 3, 4, 5};
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_CORRUPT);
  p.resize(8);
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_CORRUPT);
  p.resize(5);
  EXPECT_EQ(parse_layout(p.data(), p.size(), two_tiers(), lim, &out, &got, &m), GIV_ERR_CORRUPT);
}

TEST(FrameRecords, Rules) {
  auto payload = [&](std::vector<fmt::FrameRecord> recs, int32_t delta = 0) {
    const auto raw = writer::ContainerWriter::serialize_records(recs);
    std::vector<uint8_t> p;
    put32(&p, uint32_t(int32_t(raw.size()) + delta));
    const auto z = zstd(raw);
    p.insert(p.end(), z.begin(), z.end());
    return p;
  };
  fmt::FrameRecord r;
  r.layout_id = 9;
  r.origin[1] = -2.5f;
  r.extent = 4;
  ParseLimits lim;
  std::vector<fmt::FrameRecord> out;
  std::string m;
  auto p = payload({r, r, r});
  ASSERT_EQ(parse_frame_records(p.data(), p.size(), 3, 9, lim, &out, &m), GIV_OK) << m;
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(out[2].origin[1], -2.5f);
  EXPECT_EQ(parse_frame_records(p.data(), p.size(), 2, 9, lim, &out, &m), GIV_ERR_CORRUPT);
  EXPECT_EQ(parse_frame_records(p.data(), p.size(), 3, 8, lim, &out, &m), GIV_ERR_CORRUPT);
  p = payload({r, r, r}, 1);
  EXPECT_EQ(parse_frame_records(p.data(), p.size(), 3, 9, lim, &out, &m), GIV_ERR_CORRUPT);
  lim.max_metadata_size = 71;
  p = payload({r, r, r});
  EXPECT_EQ(parse_frame_records(p.data(), p.size(), 3, 9, lim, &out, &m), GIV_ERR_LIMIT);
  lim = ParseLimits();
  auto bad = [&](auto f) {
    fmt::FrameRecord q = r;
    f(&q);
    const auto pp = payload({r, q});
    return parse_frame_records(pp.data(), pp.size(), 2, 9, lim, &out, &m);
  };
  EXPECT_EQ(bad([](fmt::FrameRecord* q) { q->flags = 1; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(bad([](fmt::FrameRecord* q) { q->extent = 0; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(bad([](fmt::FrameRecord* q) { q->extent = -1; }), GIV_ERR_CORRUPT);
  EXPECT_EQ(bad([](fmt::FrameRecord* q) { q->extent = std::numeric_limits<float>::infinity(); }),
            GIV_ERR_CORRUPT);
  EXPECT_EQ(bad([](fmt::FrameRecord* q) { q->origin[2] = std::nanf(""); }), GIV_ERR_CORRUPT);
  EXPECT_NE(m.find("FREC record 1"), std::string::npos) << m;
  EXPECT_EQ(bad([](fmt::FrameRecord* q) { q->layout_id = 1; }), GIV_ERR_CORRUPT);
}
#endif  // GIV_HAVE_WRITER

TEST(AccessUnit, Rules) {
  std::vector<uint8_t> p = {1, 1, 0, 0, 7, 0, 0, 0, 0, 0, 1};
  AccessUnitHeader h;
  std::string m;
  ASSERT_EQ(parse_access_unit(p.data(), p.size(), 2, &h, &m), GIV_OK);
  EXPECT_EQ(h.tier, 1);
  EXPECT_TRUE(h.idr);
  EXPECT_EQ(h.frame, 7u);
  EXPECT_EQ(h.size, 3u);
  EXPECT_EQ(h.data, p.data() + 8);
  EXPECT_EQ(parse_access_unit(p.data(), p.size(), 1, &h, &m), GIV_ERR_CORRUPT);
  EXPECT_EQ(parse_access_unit(p.data(), 8, 2, &h, &m), GIV_ERR_CORRUPT);  // no Annex B bytes
  p[1] = 2;
  EXPECT_EQ(parse_access_unit(p.data(), p.size(), 2, &h, &m), GIV_ERR_CORRUPT);
  p[1] = 0;
  p[3] = 1;
  EXPECT_EQ(parse_access_unit(p.data(), p.size(), 2, &h, &m), GIV_ERR_CORRUPT);
}

TEST(Index, Rules) {
  // Two segments of 2 and 1 frames, one tier.
  auto make = [](std::vector<uint32_t> entries, uint32_t seg1_first = 2, uint64_t seg1_off = 500) {
    std::vector<uint8_t> p;
    put32(&p, 2);
    p.insert(p.end(), {1, 0, 0, 0});
    put32(&p, 100);
    put32(&p, 0);
    put32(&p, 0);
    put32(&p, 2);
    put32(&p, uint32_t(seg1_off));
    put32(&p, uint32_t(seg1_off >> 32));
    put32(&p, seg1_first);
    put32(&p, 1);
    for (uint32_t e : entries) put32(&p, e);
    return p;
  };
  fmt::SequenceHeader seq;
  seq.frame_count = 3;
  seq.tiers.resize(1);
  ParseLimits lim;
  fmt::Index idx;
  std::string m;
  const uint32_t I = fmt::kIndexIdrBit;
  auto p = make({I | 40, 80, I | 40});
  ASSERT_EQ(parse_index(p.data(), p.size(), seq, lim, &idx, &m), GIV_OK) << m;
  EXPECT_EQ(idx.segments[1].offset, 500u);
  EXPECT_EQ(idx.entries.size(), 3u);
  auto st = [&](const std::vector<uint8_t>& q) {
    return parse_index(q.data(), q.size(), seq, lim, &idx, &m);
  };
  EXPECT_EQ(st(make({40, 80, I | 40})), GIV_ERR_CORRUPT);       // first not IDR
  EXPECT_EQ(st(make({I | 80, 40, I | 40})), GIV_ERR_CORRUPT);   // out of order
  EXPECT_EQ(st(make({I | 40, 400, I | 40})), GIV_ERR_CORRUPT);  // past the next segment
  EXPECT_EQ(st(make({I | 40, 80})), GIV_ERR_CORRUPT);           // count vs bytes
  EXPECT_EQ(st(make({I | 40, 80, I | 40, 0})), GIV_ERR_CORRUPT);
  EXPECT_EQ(st(make({I | 40, 80, I | 40}, 3)), GIV_ERR_CORRUPT);       // not contiguous
  EXPECT_EQ(st(make({I | 40, 80, I | 40}, 2, 100)), GIV_ERR_CORRUPT);  // offsets
  seq.frame_count = 4;
  EXPECT_EQ(st(make({I | 40, 80, I | 40})), GIV_ERR_CORRUPT);  // SEQH frame_count
  seq.frame_count = fmt::kUnknownCount;
  EXPECT_EQ(st(make({I | 40, 80, I | 40})), GIV_OK);
  lim.max_frames = 2;
  EXPECT_EQ(st(make({I | 40, 80, I | 40})), GIV_ERR_LIMIT);
  lim = ParseLimits();
  seq.tiers.resize(2);
  EXPECT_EQ(st(make({I | 40, 80, I | 40})), GIV_ERR_CORRUPT);  // tier_count
  seq.tiers.resize(1);
  p = make({I | 40, 80, I | 40});
  p[5] = 1;
  EXPECT_EQ(st(p), GIV_ERR_CORRUPT);  // reserved
  p = make({I | 40, 80, I | 40});
  p[3] = 0x10;  // segment_count huge
  EXPECT_EQ(st(p), GIV_ERR_CORRUPT);
  uint64_t off = 0;
  const uint8_t t[8] = {100, 0, 0, 0, 0, 0, 0, 0};
  EXPECT_EQ(parse_tail(t, 8, &off, &m), GIV_OK);
  EXPECT_EQ(off, 100u);
  EXPECT_EQ(parse_tail(t, 7, &off, &m), GIV_ERR_CORRUPT);
}

}  // namespace
}  // namespace giv::dec
