// GIV bitstream v1.0: constants and in-memory forms of the syntax structures.
// This header is the shared contract between libdec's parsers and libenc's writer; the normative
// text is spec/. Every byte layout below is little-endian. Names of the parse functions match the
// spec section names (parse_file_header, parse_sequence_header, parse_segment_header,
// parse_layout, parse_frame_records, parse_access_unit, parse_index).
#ifndef GIV_FORMAT_H
#define GIV_FORMAT_H

#include <cstdint>
#include <vector>

namespace giv::fmt {

// ---- File header (8 bytes) ----------------------------------------------------------------------
// magic[4] = 0x89 'G' 'I' 'V' | major u8 | minor u8 | reserved u16 (must be 0)
constexpr uint8_t kMagic[4] = {0x89, 'G', 'I', 'V'};
constexpr uint8_t kVersionMajor = 1;
constexpr uint8_t kVersionMinor = 0;
constexpr size_t kFileHeaderSize = 8;

// ---- Chunk framing ------------------------------------------------------------------------------
// tag[4] | size u32 (payload bytes) | payload[size] | crc u32 = CRC-32C(tag || payload)
// A tag whose first byte is a lowercase ASCII letter is ancillary: a decoder skips it (after the
// CRC check). Any other unknown tag is an unsupported feature.
constexpr size_t kChunkHeaderSize = 8;
constexpr size_t kChunkTrailerSize = 4;
constexpr uint32_t make_tag(char a, char b, char c, char d) {
  return uint32_t(uint8_t(a)) | uint32_t(uint8_t(b)) << 8 | uint32_t(uint8_t(c)) << 16 |
         uint32_t(uint8_t(d)) << 24;
}
constexpr uint32_t kTagSequenceHeader = make_tag('S', 'E', 'Q', 'H');
constexpr uint32_t kTagSegmentHeader = make_tag('S', 'E', 'G', 'M');
constexpr uint32_t kTagLayout = make_tag('L', 'A', 'Y', 'T');
constexpr uint32_t kTagFrameRecords = make_tag('F', 'R', 'E', 'C');
constexpr uint32_t kTagAccessUnit = make_tag('V', 'I', 'D', 'U');
constexpr uint32_t kTagIndex = make_tag('I', 'N', 'D', 'X');
constexpr uint32_t kTagTail = make_tag('T', 'A', 'I', 'L');

// Chunk order (spec/container.md):
//   file header, SEQH, { SEGM, LAYT, FREC, VIDU... }*, [INDX, TAIL]
// VIDU chunks of a segment: all of tier 0 in decode order, then tier 1, ... Each tier carries
// exactly frame_count access units per segment; the first of each tier is an IDR.

// ---- SEQH payload -------------------------------------------------------------------------------
// fps_num u32 | fps_den u32 | frame_count u32 (kUnknownCount = live) | tier_count u8 |
// quant_mode u8 (0 only) | reserved u16 (0) | tier_count * TierInfo (8 bytes each):
//   grid_size u16 | bit_depth u8 (8 or 10) | profile_idc u8 (244) | chroma_format u8 (3) |
//   reserved u8[3] (0)
constexpr uint32_t kUnknownCount = 0xFFFFFFFFu;
constexpr uint8_t kQuantUniform = 0;
constexpr uint8_t kProfileHigh444 = 244;
constexpr uint8_t kChroma444 = 3;

// ---- SEGM payload (20 bytes) --------------------------------------------------------------------
// segment_index u32 (0, 1, 2, ... in file order) | first_frame u32 | frame_count u32 (>= 1) |
// layout_id u32 | reserved u32 (0)

// ---- LAYT payload -------------------------------------------------------------------------------
// layout_id u32 | raw_size u32 | zstd frame (RFC 8878) decompressing to exactly raw_size bytes:
//   genus u8 | reserved u8 (0) | node_count u16 | path_count u16 | tier_count u8 | reserved u8 (0)
//   path_count * { start_node u16 | end_node u16 }
//   tier_count * { grid_size u16 | segment_count u16 |
//                  segment_count * { start u32 | length u32 | path u16 | flags u8 | reserved u8 } }
//   flags bit 0: reversed (the segment runs from the path's end node to its start node).
// Validity: segments tile the perimeter [0, 4(N-1)) in increasing start from 0; a path appears once
// (an open-boundary run, no mate) or twice (mates: same length, opposite directions); the end node
// of each segment is the start node of the next (cyclically).

// ---- FREC payload -------------------------------------------------------------------------------
// raw_size u32 | zstd frame decompressing to exactly frame_count * 24 bytes:
//   per frame: layout_id u32 | flags u32 (0) | origin f32[3] | extent f32 (finite, > 0)
// Dequantization (normative, float32, no contraction): step = extent / float((1 << bits) - 1);
// coordinate = origin[c] + float(q) * step.

// ---- VIDU payload -------------------------------------------------------------------------------
// tier u8 | flags u8 (bit 0: IDR) | reserved u16 (0) | frame u32 (presentation index) |
// H.264 Annex B bytes (>= 1 byte) holding one access unit. Planes: Y = X, Cb = Y, Cr = Z.
constexpr uint8_t kAccessUnitIdr = 1;

// ---- INDX payload -------------------------------------------------------------------------------
// segment_count u32 | tier_count u8 | reserved u8[3] (0) |
// segment_count * { offset u64 (file offset of the SEGM chunk) | first_frame u32 | frame_count u32 } |
// for each segment, for each tier, for each frame of the segment:
//   entry u32: bit 31 = IDR, bits 0..30 = offset of the VIDU chunk relative to the SEGM offset.
// ---- TAIL payload (8 bytes): index_offset u64 (file offset of the INDX chunk). Last chunk.

// ---- Limits that are part of the format (spec/limits.md) -----------------------------------------
constexpr uint32_t kMinGridSize = 3;
constexpr uint32_t kMaxGridSize = 4096;
constexpr uint32_t kMaxTiers = 8;
constexpr uint32_t kMaxChunkSize = 1u << 28;

// ---- In-memory forms ----------------------------------------------------------------------------
struct TierInfo {
  uint16_t grid_size = 0;
  uint8_t bit_depth = 10;
  uint8_t profile_idc = kProfileHigh444;
};

struct SequenceHeader {
  uint32_t fps_num = 30, fps_den = 1;
  uint32_t frame_count = kUnknownCount;
  uint8_t quant_mode = kQuantUniform;
  std::vector<TierInfo> tiers;
};

struct SegmentHeader {
  uint32_t segment_index = 0;
  uint32_t first_frame = 0;
  uint32_t frame_count = 0;
  uint32_t layout_id = 0;
};

struct LayoutPath {
  uint16_t start_node = 0, end_node = 0;
};

struct LayoutSegment {
  uint32_t start = 0;   // perimeter coordinate of the first sample, in grid intervals
  uint32_t length = 0;  // number of grid intervals (>= 1)
  uint16_t path = 0;
  bool reversed = false;
};

struct TierLayout {
  uint16_t grid_size = 0;
  std::vector<LayoutSegment> segments;
};

struct Layout {
  uint32_t id = 0;
  uint8_t genus = 0;
  uint16_t node_count = 0;
  std::vector<LayoutPath> paths;
  std::vector<TierLayout> tiers;  // same order as SequenceHeader::tiers
};

struct FrameRecord {
  uint32_t layout_id = 0;
  uint32_t flags = 0;
  float origin[3] = {0, 0, 0};
  float extent = 1;
};

// Perimeter coordinate s in [0, 4(N-1)) -> grid sample (x = column, y = row), counter-clockwise:
// side 0: (s, 0); side 1: (L, s-L); side 2: (3L-s, L); side 3: (0, 4L-s), with L = N-1.
inline void perimeter_to_grid(uint32_t s, uint32_t n, uint32_t* x, uint32_t* y) {
  const uint32_t l = n - 1;
  const uint32_t side = s / l, t = s % l;
  switch (side) {
    case 0: *x = t; *y = 0; break;
    case 1: *x = l; *y = t; break;
    case 2: *x = l - t; *y = l; break;
    default: *x = 0; *y = l - t; break;
  }
}

}  // namespace giv::fmt

#endif  // GIV_FORMAT_H
