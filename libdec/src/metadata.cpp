// Syntax-structure parsers; see metadata.h and spec/.
#include "metadata.h"

#include <algorithm>
#include <cmath>
#include <new>

#include "bytes.h"
#include "zstd_decoder.h"

namespace giv::dec {
namespace {

giv_status fail(giv_status status, std::string* message, std::string text) {
  if (message) *message = std::move(text);
  return status;
}

std::string num(uint64_t v) {
  return std::to_string(v);
}

// A fixed payload of `expected` bytes; minor versions > 0 may append bytes (spec/container.md).
giv_status check_fixed_size(const char* what, size_t size, size_t expected, uint8_t minor,
                            std::string* message) {
  if (size < expected || (size > expected && minor == 0))
    return fail(
        GIV_ERR_CORRUPT, message,
        std::string(what) + " payload is " + num(size) + " bytes, expected " + num(expected));
  return GIV_OK;
}

// Decompresses a metadata zstd frame that must produce exactly raw_size bytes.
giv_status decompress_exact(const char* what, const uint8_t* src, size_t size, size_t raw_size,
                            std::vector<uint8_t>* out, std::string* message) {
  if (size == 0) return fail(GIV_ERR_CORRUPT, message, std::string(what) + ": empty zstd frame");
  std::string zmsg;
  giv_status st = zstd_decompress(src, size, raw_size, out, &zmsg);
  if (st == GIV_ERR_LIMIT)
    return fail(GIV_ERR_CORRUPT, message,
                std::string(what) + ": zstd frame decompresses to more than raw_size " +
                    num(raw_size) + " bytes");
  if (st == GIV_ERR_TRUNCATED || st == GIV_ERR_NEED_MORE_DATA) st = GIV_ERR_CORRUPT;
  if (st != GIV_OK) return fail(st, message, std::string(what) + ": zstd: " + zmsg);
  if (out->size() != raw_size)
    return fail(GIV_ERR_CORRUPT, message,
                std::string(what) + ": zstd frame decompresses to " + num(out->size()) +
                    " bytes, raw_size says " + num(raw_size));
  return GIV_OK;
}

uint16_t segment_start_node(const fmt::Layout& l, const fmt::LayoutSegment& s) {
  const fmt::LayoutPath& p = l.paths[s.path];
  return s.reversed ? p.end_node : p.start_node;
}
uint16_t segment_end_node(const fmt::Layout& l, const fmt::LayoutSegment& s) {
  const fmt::LayoutPath& p = l.paths[s.path];
  return s.reversed ? p.start_node : p.end_node;
}

}  // namespace

giv_status parse_file_header(const uint8_t* data, size_t size, FileHeader* out,
                             std::string* message) {
  if (size < fmt::kFileHeaderSize)
    return fail(GIV_ERR_TRUNCATED, message, "file header: " + num(size) + " of 8 bytes");
  for (int i = 0; i < 4; ++i)
    if (data[i] != fmt::kMagic[i])
      return fail(GIV_ERR_CORRUPT, message, "file header: bad magic (not a GIV file)");
  out->major = data[4];
  out->minor = data[5];
  if (out->major != fmt::kVersionMajor)
    return fail(GIV_ERR_UNSUPPORTED, message,
                "file header: version " + num(out->major) + "." + num(out->minor) +
                    ", this decoder reads major version 1");
  if (load_u16(data + 6) != 0) return fail(GIV_ERR_CORRUPT, message, "file header: reserved != 0");
  return GIV_OK;
}

giv_status parse_sequence_header(const uint8_t* payload, size_t size, uint8_t minor,
                                 fmt::SequenceHeader* out, std::string* message) {
  ByteReader r(payload, size);
  fmt::SequenceHeader seq;
  seq.fps_num = r.u32();
  seq.fps_den = r.u32();
  seq.frame_count = r.u32();
  const uint8_t tier_count = r.u8();
  seq.quant_mode = r.u8();
  const uint16_t reserved = r.u16();
  if (!r.ok())
    return fail(GIV_ERR_CORRUPT, message,
                "SEQH payload is " + num(size) + " bytes, need at least 16");
  if (seq.fps_num == 0 || seq.fps_den == 0)
    return fail(GIV_ERR_CORRUPT, message,
                "SEQH: fps " + num(seq.fps_num) + "/" + num(seq.fps_den) + " has a zero term");
  if (seq.frame_count == 0) return fail(GIV_ERR_CORRUPT, message, "SEQH: frame_count 0");
  if (tier_count == 0) return fail(GIV_ERR_CORRUPT, message, "SEQH: tier_count 0");
  if (tier_count > fmt::kMaxTiers)
    return fail(GIV_ERR_LIMIT, message, "SEQH: tier_count " + num(tier_count) + " > 8");
  if (seq.quant_mode != fmt::kQuantUniform)
    return fail(GIV_ERR_UNSUPPORTED, message, "SEQH: quant_mode " + num(seq.quant_mode));
  if (reserved != 0) return fail(GIV_ERR_CORRUPT, message, "SEQH: reserved != 0");
  giv_status st = check_fixed_size("SEQH", size,
                                   fmt::kSequenceHeaderFixedSize + tier_count * fmt::kTierInfoSize,
                                   minor, message);
  if (st != GIV_OK) return st;
  for (uint32_t t = 0; t < tier_count; ++t) {
    fmt::TierInfo tier;
    tier.grid_size = r.u16();
    tier.bit_depth = r.u8();
    tier.profile_idc = r.u8();
    tier.chroma_format = r.u8();
    tier.picture_layout = r.u8();  // a reserved byte (0) in 1.0 files
    const bool reserved_zero = r.u8() == 0 && r.u8() == 0;
    const bool tiles_defined = minor >= fmt::kMinorLumaTiles;
    const std::string where = "SEQH tier " + num(t) + ": ";
    if (tier.grid_size < fmt::kMinGridSize)
      return fail(GIV_ERR_CORRUPT, message, where + "grid_size " + num(tier.grid_size) + " < 3");
    if (tier.grid_size > fmt::kMaxGridSize)
      return fail(GIV_ERR_LIMIT, message, where + "grid_size " + num(tier.grid_size) + " > 4096");
    if (tier.bit_depth != 8 && tier.bit_depth != 10)
      return fail(GIV_ERR_UNSUPPORTED, message, where + "bit_depth " + num(tier.bit_depth));
    const bool high = tiles_defined && tier.profile_idc == fmt::kProfileHigh;
    if (tier.profile_idc != fmt::kProfileHigh444 && !high)
      return fail(GIV_ERR_UNSUPPORTED, message, where + "profile_idc " + num(tier.profile_idc));
    const bool c420 = tiles_defined && tier.chroma_format == fmt::kChroma420;
    if (tier.chroma_format != fmt::kChroma444 && !c420)
      return fail(GIV_ERR_UNSUPPORTED, message, where + "chroma_format " + num(tier.chroma_format));
    if (!tiles_defined) {
      if (tier.picture_layout != 0 || !reserved_zero)
        return fail(GIV_ERR_CORRUPT, message, where + "reserved != 0");
    } else {
      const bool tiles = tier.picture_layout == fmt::kPictureLayoutLumaTiles;
      if (tier.picture_layout != fmt::kPictureLayoutPlanes && !tiles)
        return fail(GIV_ERR_UNSUPPORTED, message,
                    where + "picture_layout " + num(tier.picture_layout));
      if (!reserved_zero) return fail(GIV_ERR_CORRUPT, message, where + "reserved != 0");
      // The two profiles of spec/sequence_header.md; any other combination is not defined.
      const bool planes_ok = !high && !c420 && !tiles;
      const bool tiles_ok = high && c420 && tiles && tier.bit_depth == 8;
      if (!planes_ok && !tiles_ok)
        return fail(GIV_ERR_UNSUPPORTED, message,
                    where + "profile_idc " + num(tier.profile_idc) + ", chroma_format " +
                        num(tier.chroma_format) + ", picture_layout " + num(tier.picture_layout) +
                        ", bit_depth " + num(tier.bit_depth) + " is not a defined tier profile");
    }
    seq.tiers.push_back(tier);
  }
  *out = std::move(seq);
  return GIV_OK;
}

giv_status parse_segment_header(const uint8_t* payload, size_t size, uint8_t minor,
                                fmt::SegmentHeader* out, std::string* message) {
  giv_status st = check_fixed_size("SEGM", size, fmt::kSegmentHeaderSize, minor, message);
  if (st != GIV_OK) return st;
  ByteReader r(payload, size);
  fmt::SegmentHeader h;
  h.segment_index = r.u32();
  h.first_frame = r.u32();
  h.frame_count = r.u32();
  h.layout_id = r.u32();
  const uint32_t reserved = r.u32();
  if (reserved != 0) return fail(GIV_ERR_CORRUPT, message, "SEGM: reserved != 0");
  if (h.frame_count == 0) return fail(GIV_ERR_CORRUPT, message, "SEGM: frame_count 0");
  if (uint64_t(h.first_frame) + h.frame_count >= fmt::kUnknownCount)
    return fail(GIV_ERR_CORRUPT, message,
                "SEGM: first_frame " + num(h.first_frame) + " + frame_count " + num(h.frame_count) +
                    " overflows");
  *out = h;
  return GIV_OK;
}

giv_status parse_layout_body(const uint8_t* raw, size_t size, uint32_t layout_id,
                             const fmt::SequenceHeader& seq, fmt::Layout* out,
                             std::string* message) {
  ByteReader r(raw, size);
  fmt::Layout l;
  l.id = layout_id;
  l.genus = r.u8();
  const uint8_t reserved0 = r.u8();
  l.node_count = r.u16();
  const uint16_t path_count = r.u16();
  const uint8_t tier_count = r.u8();
  const uint8_t reserved1 = r.u8();
  if (!r.ok())
    return fail(GIV_ERR_CORRUPT, message, "layout body is " + num(size) + " bytes, need 8");
  if (reserved0 != 0 || reserved1 != 0)
    return fail(GIV_ERR_CORRUPT, message, "layout: reserved != 0");
  if (tier_count != seq.tiers.size())
    return fail(GIV_ERR_CORRUPT, message,
                "layout: tier_count " + num(tier_count) + ", SEQH has " + num(seq.tiers.size()));
  if (path_count == 0) return fail(GIV_ERR_CORRUPT, message, "layout: path_count 0");
  if (size_t(path_count) * 4 > r.remaining())
    return fail(GIV_ERR_CORRUPT, message,
                "layout: path_count " + num(path_count) + " exceeds the body");
  l.paths.resize(path_count);
  for (uint32_t p = 0; p < path_count; ++p) {
    l.paths[p].start_node = r.u16();
    l.paths[p].end_node = r.u16();
    if (l.paths[p].start_node >= l.node_count || l.paths[p].end_node >= l.node_count)
      return fail(GIV_ERR_CORRUPT, message,
                  "layout: path " + num(p) + " node >= node_count " + num(l.node_count));
  }
  std::vector<uint8_t> uses(path_count);
  std::vector<uint32_t> first_use(path_count);
  l.tiers.resize(tier_count);
  for (uint32_t t = 0; t < tier_count; ++t) {
    fmt::TierLayout& tl = l.tiers[t];
    const std::string where = "layout tier " + num(t) + ": ";
    tl.grid_size = r.u16();
    const uint16_t segment_count = r.u16();
    if (!r.ok()) return fail(GIV_ERR_CORRUPT, message, where + "body ends in the tier header");
    if (tl.grid_size != seq.tiers[t].grid_size)
      return fail(
          GIV_ERR_CORRUPT, message,
          where + "grid_size " + num(tl.grid_size) + ", SEQH says " + num(seq.tiers[t].grid_size));
    const uint32_t perimeter = 4 * (uint32_t(tl.grid_size) - 1);
    if (segment_count == 0) return fail(GIV_ERR_CORRUPT, message, where + "segment_count 0");
    if (segment_count > perimeter)
      return fail(GIV_ERR_CORRUPT, message,
                  where + "segment_count " + num(segment_count) + " > perimeter " + num(perimeter));
    if (size_t(segment_count) * 12 > r.remaining())
      return fail(GIV_ERR_CORRUPT, message,
                  where + "segment_count " + num(segment_count) + " exceeds the body");
    tl.segments.resize(segment_count);
    std::fill(uses.begin(), uses.end(), 0);
    uint64_t expected_start = 0;
    for (uint32_t i = 0; i < segment_count; ++i) {
      fmt::LayoutSegment& s = tl.segments[i];
      s.start = r.u32();
      s.length = r.u32();
      s.path = r.u16();
      const uint8_t flags = r.u8();
      const uint8_t reserved = r.u8();
      auto seg = [&] { return where + "segment " + num(i) + " "; };
      s.reversed = (flags & fmt::kLayoutSegmentReversed) != 0;
      if ((flags & ~fmt::kLayoutSegmentReversed) != 0 || reserved != 0)
        return fail(GIV_ERR_CORRUPT, message, seg() + "reserved flag bits set");
      if (s.start != expected_start)
        return fail(GIV_ERR_CORRUPT, message,
                    seg() + "start " + num(s.start) + ", expected " + num(expected_start));
      if (s.length == 0) return fail(GIV_ERR_CORRUPT, message, seg() + "length 0");
      if (uint64_t(s.start) + s.length > perimeter)
        return fail(GIV_ERR_CORRUPT, message,
                    seg() + "ends at " + num(uint64_t(s.start) + s.length) + " > perimeter " +
                        num(perimeter));
      if (s.path >= path_count)
        return fail(GIV_ERR_CORRUPT, message, seg() + "path " + num(s.path) + " >= path_count");
      expected_start = uint64_t(s.start) + s.length;
      if (uses[s.path] == 2)
        return fail(GIV_ERR_CORRUPT, message,
                    seg() + "path " + num(s.path) + " appears more than twice");
      if (uses[s.path] == 1) {
        const fmt::LayoutSegment& mate = tl.segments[first_use[s.path]];
        if (mate.length != s.length || mate.reversed == s.reversed)
          return fail(GIV_ERR_CORRUPT, message,
                      seg() + "is not a mate of segment " + num(first_use[s.path]) +
                          " (length or direction)");
      } else {
        first_use[s.path] = i;
      }
      ++uses[s.path];
    }
    if (expected_start != perimeter)
      return fail(
          GIV_ERR_CORRUPT, message,
          where + "segments end at " + num(expected_start) + ", perimeter is " + num(perimeter));
    for (uint32_t p = 0; p < path_count; ++p)
      if (uses[p] == 0)
        return fail(GIV_ERR_CORRUPT, message, where + "path " + num(p) + " is not used");
    for (uint32_t i = 0; i < segment_count; ++i) {
      const fmt::LayoutSegment& a = tl.segments[i];
      const fmt::LayoutSegment& b = tl.segments[(i + 1) % segment_count];
      if (segment_end_node(l, a) != segment_start_node(l, b))
        return fail(GIV_ERR_CORRUPT, message,
                    where + "segment " + num(i) + " ends at node " + num(segment_end_node(l, a)) +
                        ", next starts at node " + num(segment_start_node(l, b)));
    }
  }
  if (r.remaining() != 0)
    return fail(GIV_ERR_CORRUPT, message,
                "layout: " + num(r.remaining()) + " trailing bytes after the last tier");
  *out = std::move(l);
  return GIV_OK;
}

giv_status parse_layout(const uint8_t* payload, size_t size, const fmt::SequenceHeader& seq,
                        const ParseLimits& limits, fmt::Layout* out, std::vector<uint8_t>* raw,
                        std::string* message) {
  ByteReader r(payload, size);
  const uint32_t layout_id = r.u32();
  const uint32_t raw_size = r.u32();
  if (!r.ok())
    return fail(GIV_ERR_CORRUPT, message, "LAYT payload is " + num(size) + " bytes, need 9+");
  if (raw_size > limits.max_metadata_size)
    return fail(GIV_ERR_LIMIT, message,
                "LAYT: raw_size " + num(raw_size) + " > max_metadata_size " +
                    num(limits.max_metadata_size));
  if (raw_size < fmt::kLayoutFixedSize)
    return fail(GIV_ERR_CORRUPT, message, "LAYT: raw_size " + num(raw_size) + " < 8");
  giv_status st = decompress_exact("LAYT", r.current(), r.remaining(), raw_size, raw, message);
  if (st != GIV_OK) return st;
  return parse_layout_body(raw->data(), raw->size(), layout_id, seq, out, message);
}

giv_status parse_frame_records(const uint8_t* payload, size_t size, uint32_t frame_count,
                               uint32_t layout_id, const ParseLimits& limits,
                               std::vector<fmt::FrameRecord>* out, std::string* message) {
  ByteReader r(payload, size);
  const uint32_t raw_size = r.u32();
  if (!r.ok())
    return fail(GIV_ERR_CORRUPT, message, "FREC payload is " + num(size) + " bytes, need 5+");
  const uint64_t expected = uint64_t(frame_count) * fmt::kFrameRecordSize;
  if (expected > limits.max_metadata_size)
    return fail(GIV_ERR_LIMIT, message,
                "FREC: " + num(expected) + " raw bytes > max_metadata_size " +
                    num(limits.max_metadata_size));
  if (raw_size != expected)
    return fail(GIV_ERR_CORRUPT, message,
                "FREC: raw_size " + num(raw_size) + ", frame_count " + num(frame_count) +
                    " needs " + num(expected));
  std::vector<uint8_t> raw;
  giv_status st = decompress_exact("FREC", r.current(), r.remaining(), raw_size, &raw, message);
  if (st != GIV_OK) return st;
  ByteReader body(raw.data(), raw.size());
  std::vector<fmt::FrameRecord> records(frame_count);
  for (uint32_t i = 0; i < frame_count; ++i) {
    fmt::FrameRecord& rec = records[i];
    rec.layout_id = body.u32();
    rec.flags = body.u32();
    for (float& o : rec.origin) o = body.f32();
    rec.extent = body.f32();
    auto where = [&] { return "FREC record " + num(i) + ": "; };
    if (rec.layout_id != layout_id)
      return fail(GIV_ERR_CORRUPT, message,
                  where() + "layout_id " + num(rec.layout_id) + ", segment has " + num(layout_id));
    if (rec.flags != 0) return fail(GIV_ERR_CORRUPT, message, where() + "flags != 0");
    for (float o : rec.origin)
      if (!std::isfinite(o)) return fail(GIV_ERR_CORRUPT, message, where() + "origin not finite");
    if (!std::isfinite(rec.extent) || !(rec.extent > 0))
      return fail(GIV_ERR_CORRUPT, message, where() + "extent not finite and > 0");
  }
  *out = std::move(records);
  return GIV_OK;
}

giv_status parse_access_unit(const uint8_t* payload, size_t size, uint32_t tier_count,
                             AccessUnitHeader* out, std::string* message) {
  if (size <= fmt::kAccessUnitHeaderSize)
    return fail(GIV_ERR_CORRUPT, message,
                "VIDU payload is " + num(size) + " bytes, need 9+ (header and Annex B bytes)");
  ByteReader r(payload, size);
  AccessUnitHeader h;
  h.tier = r.u8();
  const uint8_t flags = r.u8();
  const uint16_t reserved = r.u16();
  h.frame = r.u32();
  h.idr = (flags & fmt::kAccessUnitIdr) != 0;
  if ((flags & ~fmt::kAccessUnitIdr) != 0 || reserved != 0)
    return fail(GIV_ERR_CORRUPT, message, "VIDU: reserved bits set");
  if (h.tier >= tier_count)
    return fail(GIV_ERR_CORRUPT, message,
                "VIDU: tier " + num(h.tier) + " >= tier_count " + num(tier_count));
  h.data = r.current();
  h.size = r.remaining();
  *out = h;
  return GIV_OK;
}

giv_status parse_index(const uint8_t* payload, size_t size, const fmt::SequenceHeader& seq,
                       const ParseLimits& limits, fmt::Index* out, std::string* message) {
  ByteReader r(payload, size);
  const uint32_t segment_count = r.u32();
  fmt::Index idx;
  idx.tier_count = r.u8();
  const bool reserved_zero = r.u8() == 0 && r.u8() == 0 && r.u8() == 0;
  if (!r.ok()) return fail(GIV_ERR_CORRUPT, message, "INDX payload is " + num(size) + " bytes");
  if (!reserved_zero) return fail(GIV_ERR_CORRUPT, message, "INDX: reserved != 0");
  if (idx.tier_count != seq.tiers.size())
    return fail(GIV_ERR_CORRUPT, message,
                "INDX: tier_count " + num(idx.tier_count) + ", SEQH has " + num(seq.tiers.size()));
  if (segment_count == 0) return fail(GIV_ERR_CORRUPT, message, "INDX: segment_count 0");
  if (uint64_t(segment_count) * fmt::kIndexSegmentSize > r.remaining())
    return fail(GIV_ERR_CORRUPT, message,
                "INDX: segment_count " + num(segment_count) + " exceeds the payload");
  idx.segments.resize(segment_count);
  uint64_t frames = 0;
  for (uint32_t s = 0; s < segment_count; ++s) {
    fmt::IndexSegment& e = idx.segments[s];
    e.offset = r.u64();
    e.first_frame = r.u32();
    e.frame_count = r.u32();
    auto where = [&] { return "INDX segment " + num(s) + ": "; };
    if (e.first_frame != frames)
      return fail(GIV_ERR_CORRUPT, message,
                  where() + "first_frame " + num(e.first_frame) + ", expected " + num(frames));
    if (e.frame_count == 0) return fail(GIV_ERR_CORRUPT, message, where() + "frame_count 0");
    if (s > 0 ? e.offset <= idx.segments[s - 1].offset : e.offset < fmt::kFileHeaderSize)
      return fail(GIV_ERR_CORRUPT, message, where() + "offset " + num(e.offset) + " out of order");
    frames += e.frame_count;
    if (frames > limits.max_frames)
      return fail(GIV_ERR_LIMIT, message,
                  where() + "frames " + num(frames) + " > max_frames " + num(limits.max_frames));
  }
  if (seq.frame_count != fmt::kUnknownCount && frames != seq.frame_count)
    return fail(GIV_ERR_CORRUPT, message,
                "INDX: " + num(frames) + " frames, SEQH says " + num(seq.frame_count));
  const uint64_t entries = frames * idx.tier_count;
  if (entries * 4 != r.remaining())
    return fail(GIV_ERR_CORRUPT, message,
                "INDX: " + num(r.remaining()) + " bytes of entries, expected " + num(entries * 4));
  idx.entries.resize(size_t(entries));
  size_t k = 0;
  for (uint32_t s = 0; s < segment_count; ++s) {
    const fmt::IndexSegment& e = idx.segments[s];
    const uint64_t span =
        s + 1 < segment_count ? idx.segments[s + 1].offset - e.offset : UINT64_MAX;
    uint32_t previous = 0;
    for (uint32_t t = 0; t < idx.tier_count; ++t) {
      for (uint32_t f = 0; f < e.frame_count; ++f, ++k) {
        const uint32_t v = r.u32();
        idx.entries[k] = v;
        const uint32_t offset = v & ~fmt::kIndexIdrBit;
        auto where = [&] {
          return "INDX segment " + num(s) + " tier " + num(t) + " entry " + num(f) + ": ";
        };
        if (offset <= previous || offset >= span)
          return fail(GIV_ERR_CORRUPT, message,
                      where() + "offset " + num(offset) + " out of order");
        if (f == 0 && !(v & fmt::kIndexIdrBit))
          return fail(GIV_ERR_CORRUPT, message, where() + "first access unit is not an IDR");
        previous = offset;
      }
    }
  }
  *out = std::move(idx);
  return GIV_OK;
}

giv_status parse_tail(const uint8_t* payload, size_t size, uint64_t* index_offset,
                      std::string* message) {
  if (size != fmt::kTailPayloadSize)
    return fail(GIV_ERR_CORRUPT, message, "TAIL payload is " + num(size) + " bytes, expected 8");
  *index_offset = load_u64(payload);
  if (*index_offset < fmt::kFileHeaderSize)
    return fail(GIV_ERR_CORRUPT, message, "TAIL: index_offset " + num(*index_offset));
  return GIV_OK;
}

}  // namespace giv::dec
