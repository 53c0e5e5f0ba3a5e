// Fuzz target (3): the syntax-structure parsers of metadata.h on arbitrary payloads, with an
// independent check of every rule for what they accept: a layout that parses must satisfy each
// validity rule of format.h/spec and serialize back to exactly the input bytes; frame records are
// finite with extent > 0; an index is contiguous and increasing; and so on.
// Input: selector u8 | minor u8 | tier_count u8 | per tier: grid u16, depth u8 | frame_count u32 |
//        layout_id u32 | payload.
#include <cmath>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "layout_gen.h"
#include "metadata.h"

namespace {

namespace fmt = giv::fmt;
using giv::dec::ParseLimits;

void check_layout(const fmt::Layout& l, const fmt::SequenceHeader& seq, const uint8_t* raw,
                  size_t size) {
  FUZZ_CHECK(l.tiers.size() == seq.tiers.size(), "tier count");
  FUZZ_CHECK(!l.paths.empty(), "no paths");
  for (const fmt::LayoutPath& p : l.paths)
    FUZZ_CHECK(p.start_node < l.node_count && p.end_node < l.node_count, "node out of range");
  for (size_t t = 0; t < l.tiers.size(); ++t) {
    const fmt::TierLayout& tl = l.tiers[t];
    FUZZ_CHECK(tl.grid_size == seq.tiers[t].grid_size, "grid size");
    const uint32_t perim = 4 * (uint32_t(tl.grid_size) - 1);
    FUZZ_CHECK(!tl.segments.empty(), "no segments");
    uint64_t s = 0;
    std::vector<int> uses(l.paths.size(), 0);
    std::vector<const fmt::LayoutSegment*> first(l.paths.size(), nullptr);
    for (size_t i = 0; i < tl.segments.size(); ++i) {
      const fmt::LayoutSegment& sg = tl.segments[i];
      FUZZ_CHECK(sg.start == s, "segment %zu starts at %u, expected %llu", i, sg.start,
                 (unsigned long long)s);
      FUZZ_CHECK(sg.length >= 1, "segment %zu length 0", i);
      FUZZ_CHECK(sg.path < l.paths.size(), "path index");
      s += sg.length;
      if (++uses[sg.path] == 1) {
        first[sg.path] = &sg;
      } else {
        FUZZ_CHECK(uses[sg.path] == 2, "path %u used %d times", sg.path, uses[sg.path]);
        FUZZ_CHECK(first[sg.path]->length == sg.length, "mates of different length");
        FUZZ_CHECK(first[sg.path]->reversed != sg.reversed, "mates with the same direction");
      }
      const fmt::LayoutSegment& nx = tl.segments[(i + 1) % tl.segments.size()];
      const fmt::LayoutPath& p = l.paths[sg.path];
      const fmt::LayoutPath& q = l.paths[nx.path];
      const uint16_t end = sg.reversed ? p.start_node : p.end_node;
      const uint16_t start = nx.reversed ? q.end_node : q.start_node;
      FUZZ_CHECK(end == start, "segment %zu ends at node %u, next starts at %u", i, end, start);
    }
    FUZZ_CHECK(s == perim, "segments cover %llu of %u", (unsigned long long)s, perim);
    for (size_t p = 0; p < uses.size(); ++p) FUZZ_CHECK(uses[p] >= 1, "path %zu unused", p);
  }
  // Reserved bytes zero, flags only bit 0, no trailing bytes: the body round trips.
  const std::vector<uint8_t> again = giv::fuzz::serialize_layout_body(l);
  FUZZ_CHECK(again.size() == size && std::memcmp(again.data(), raw, size) == 0,
             "accepted layout body does not round trip (%zu vs %zu bytes)", again.size(), size);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  giv::fuzz::Params p(data, size);
  const uint8_t selector = p.u8() % 9;
  const uint8_t minor = p.u8() & 1;
  fmt::SequenceHeader seq;
  seq.tiers.resize(1 + p.u8() % 3);
  for (fmt::TierInfo& t : seq.tiers) {
    t.grid_size = uint16_t(3 + p.u16() % 4094);
    t.bit_depth = (p.u8() & 1) ? 10 : 8;
  }
  const uint32_t frame_count = p.u32();
  seq.frame_count = frame_count;
  const uint32_t layout_id = p.u32();
  const uint8_t* payload = p.rest();
  const size_t n = p.remaining();
  ParseLimits limits;
  limits.max_metadata_size = 1u << 20;
  limits.max_frames = 1u << 16;
  std::string msg;
  giv_status st;
  switch (selector) {
    case 0: {
      giv::dec::FileHeader h;
      st = giv::dec::parse_file_header(payload, n, &h, &msg);
      if (st == GIV_OK) FUZZ_CHECK(h.major == 1 && n >= 8, "file header");
      break;
    }
    case 1: {
      fmt::SequenceHeader s;
      st = giv::dec::parse_sequence_header(payload, n, minor, &s, &msg);
      if (st == GIV_OK) {
        FUZZ_CHECK(!s.tiers.empty() && s.tiers.size() <= fmt::kMaxTiers, "tier count");
        FUZZ_CHECK(s.fps_num > 0 && s.fps_den > 0, "fps %u/%u", s.fps_num, s.fps_den);
        for (const fmt::TierInfo& t : s.tiers)
          FUZZ_CHECK(t.grid_size >= 3 && t.grid_size <= 4096 &&
                         (t.bit_depth == 8 || t.bit_depth == 10) &&
                         (t.profile_idc == 244 || (t.profile_idc == 100 && t.bit_depth == 8)),
                     "tier info");
        FUZZ_CHECK(n == 16 + 8 * s.tiers.size() || minor > 0, "SEQH size %zu", n);
      }
      break;
    }
    case 2: {
      fmt::SegmentHeader h;
      st = giv::dec::parse_segment_header(payload, n, minor, &h, &msg);
      if (st == GIV_OK) FUZZ_CHECK(h.frame_count >= 1 && (n == 20 || minor > 0), "SEGM");
      break;
    }
    case 3: {
      fmt::Layout l;
      st = giv::dec::parse_layout_body(payload, n, layout_id, seq, &l, &msg);
      if (st == GIV_OK) check_layout(l, seq, payload, n);
      break;
    }
    case 4: {
      fmt::Layout l;
      std::vector<uint8_t> raw;
      st = giv::dec::parse_layout(payload, n, seq, limits, &l, &raw, &msg);
      if (st == GIV_OK) {
        FUZZ_CHECK(raw.size() <= limits.max_metadata_size, "raw above the limit");
        check_layout(l, seq, raw.data(), raw.size());
      }
      break;
    }
    case 5: {
      std::vector<fmt::FrameRecord> r;
      const uint32_t fc = 1 + frame_count % 64;
      st = giv::dec::parse_frame_records(payload, n, fc, layout_id, limits, &r, &msg);
      if (st == GIV_OK) {
        FUZZ_CHECK(r.size() == fc, "record count %zu of %u", r.size(), fc);
        for (const fmt::FrameRecord& rec : r)
          FUZZ_CHECK(rec.layout_id == layout_id && rec.flags == 0 && std::isfinite(rec.extent) &&
                         rec.extent > 0 && std::isfinite(rec.origin[0]) &&
                         std::isfinite(rec.origin[1]) && std::isfinite(rec.origin[2]),
                     "bad record accepted");
      }
      break;
    }
    case 6: {
      giv::dec::AccessUnitHeader h;
      st = giv::dec::parse_access_unit(payload, n, uint32_t(seq.tiers.size()), &h, &msg);
      if (st == GIV_OK)
        FUZZ_CHECK(h.tier < seq.tiers.size() && h.size >= 1 && h.data >= payload &&
                       h.data + h.size <= payload + n,
                   "access unit");
      break;
    }
    case 7: {
      fmt::Index idx;
      if (frame_count & 1) seq.frame_count = fmt::kUnknownCount;
      st = giv::dec::parse_index(payload, n, seq, limits, &idx, &msg);
      if (st == GIV_OK) {
        FUZZ_CHECK(idx.tier_count == seq.tiers.size() && !idx.segments.empty(), "index header");
        uint64_t frames = 0, prev = 0;
        size_t e = 0;
        for (size_t s = 0; s < idx.segments.size(); ++s) {
          const fmt::IndexSegment& sg = idx.segments[s];
          FUZZ_CHECK(sg.first_frame == frames && sg.frame_count >= 1, "index segments");
          FUZZ_CHECK(s == 0 || sg.offset > prev, "offsets must increase");
          prev = sg.offset;
          frames += sg.frame_count;
          uint32_t last = 0;
          for (size_t t = 0; t < idx.tier_count; ++t)
            for (uint32_t f = 0; f < sg.frame_count; ++f, ++e) {
              FUZZ_CHECK(e < idx.entries.size(), "entries");
              const uint32_t off = idx.entries[e] & ~fmt::kIndexIdrBit;
              FUZZ_CHECK((t == 0 && f == 0) || off > last, "entries must increase");
              if (f == 0) FUZZ_CHECK(idx.entries[e] & fmt::kIndexIdrBit, "tier without IDR");
              last = off;
            }
        }
        FUZZ_CHECK(e == idx.entries.size(), "extra entries");
        FUZZ_CHECK(seq.frame_count == fmt::kUnknownCount || frames == seq.frame_count,
                   "frames %llu vs %u", (unsigned long long)frames, seq.frame_count);
      }
      break;
    }
    default: {
      uint64_t off;
      st = giv::dec::parse_tail(payload, n, &off, &msg);
      if (st == GIV_OK) FUZZ_CHECK(n == 8, "TAIL size %zu", n);
      break;
    }
  }
  FUZZ_CHECK(st == GIV_OK || st == GIV_ERR_CORRUPT || st == GIV_ERR_UNSUPPORTED ||
                 st == GIV_ERR_LIMIT || st == GIV_ERR_TRUNCATED || st == GIV_ERR_OUT_OF_MEMORY,
             "status %d: %s", int(st), msg.c_str());
  return 0;
}
