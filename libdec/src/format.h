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
constexpr size_t kChunkOverhead = kChunkHeaderSize + kChunkTrailerSize;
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
// exactly frame_count access units per segment, one per frame of the segment; the first of each
// tier is an IDR. Ancillary chunks may appear anywhere after SEQH and before TAIL.
// Fixed-size payloads (SEQH, SEGM) may grow in a later minor version: a file whose minor version
// is > 0 may append bytes to them, which a 1.0 decoder ignores; in a 1.0 file they are corrupt.

// ---- SEQH payload -------------------------------------------------------------------------------
// fps_num u32 | fps_den u32 | frame_count u32 (kUnknownCount = live) | tier_count u8 |
// quant_mode u8 (0 only) | reserved u16 (0) | tier_count * TierInfo (8 bytes each):
//   grid_size u16 | bit_depth u8 (8 or 10) | profile_idc u8 | chroma_format u8 |
//   picture_layout u8 (version_minor >= 1; reserved, 0, in 1.0 files) | reserved u16 (0)
// The tier profiles (spec/sequence_header.md):
//   planes:     profile_idc 244, chroma_format 3 (4:4:4), picture_layout 0, bit_depth 8 or 10
//   luma tiles: profile_idc 100, chroma_format 1 (4:2:0), picture_layout 1, bit_depth 8
//               (version_minor >= 1 only)
constexpr uint32_t kUnknownCount = 0xFFFFFFFFu;
constexpr uint8_t kQuantUniform = 0;
constexpr uint8_t kProfileHigh444 = 244;
constexpr uint8_t kProfileHigh = 100;
constexpr uint8_t kChroma444 = 3;
constexpr uint8_t kChroma420 = 1;
constexpr uint8_t kPictureLayoutPlanes = 0;
constexpr uint8_t kPictureLayoutLumaTiles = 1;
constexpr uint8_t kMinorLumaTiles = 1;  // first version_minor that defines picture_layout 1
constexpr size_t kSequenceHeaderFixedSize = 16;
constexpr size_t kTierInfoSize = 8;

// ---- SEGM payload (20 bytes) --------------------------------------------------------------------
// segment_index u32 (0, 1, 2, ... in file order) | first_frame u32 | frame_count u32 (>= 1) |
// layout_id u32 | reserved u32 (0)
// first_frame of segment k = sum of frame_count of segments 0..k-1.
constexpr size_t kSegmentHeaderSize = 20;

// ---- LAYT payload -------------------------------------------------------------------------------
// layout_id u32 | raw_size u32 | zstd frame (RFC 8878) decompressing to exactly raw_size bytes:
//   genus u8 | reserved u8 (0) | node_count u16 | path_count u16 | tier_count u8 | reserved u8 (0)
//   path_count * { start_node u16 | end_node u16 }
//   tier_count * { grid_size u16 | segment_count u16 |
//                  segment_count * { start u32 | length u32 | path u16 | flags u8 | reserved u8 } }
//   flags bit 0: reversed (the segment runs from the path's end node to its start node).
// Validity (per tier): tier_count and grid sizes equal SEQH's; segment_count >= 1; segments tile
// the perimeter [0, 4(N-1)): start of the first is 0, start of the next = start + length, the last
// ends at 4(N-1); path < path_count; every path appears once (an open-boundary run, no mate) or
// twice (mates: same length, opposite reversed flags); start_node, end_node < node_count; the end
// node of each segment is the start node of the next (cyclically). The raw body has no trailing
// bytes. LAYT layout_id equals SEGM layout_id; two LAYT with the same id in a file are identical.
constexpr size_t kLayoutFixedSize = 8;
constexpr uint8_t kLayoutSegmentReversed = 1;

// ---- FREC payload -------------------------------------------------------------------------------
// raw_size u32 | zstd frame decompressing to exactly frame_count * 24 bytes:
//   per frame: layout_id u32 (= SEGM layout_id) | flags u32 (0) | origin f32[3] (finite) |
//              extent f32 (finite, > 0)
// Dequantization (normative, float32, no contraction): step = extent / float((1 << bits) - 1);
// coordinate = origin[c] + float(q) * step.
constexpr size_t kFrameRecordSize = 24;

// ---- VIDU payload -------------------------------------------------------------------------------
// tier u8 | flags u8 (bit 0: IDR) | reserved u16 (0) | frame u32 (presentation index) |
// H.264 Annex B bytes (>= 1 byte) holding one access unit. Planes (picture_layout 0): Y = X,
// Cb = Y, Cr = Z; luma tiles (picture_layout 1): see luma_tile_pitch.
// frame lies in [first_frame, first_frame + frame_count) of the segment and is distinct within a
// tier; tier is the tier whose access units are being carried (tier-major order).
constexpr uint8_t kAccessUnitIdr = 1;
constexpr size_t kAccessUnitHeaderSize = 8;

// ---- INDX payload -------------------------------------------------------------------------------
// segment_count u32 | tier_count u8 | reserved u8[3] (0) |
// segment_count * { offset u64 (file offset of the SEGM chunk) | first_frame u32 | frame_count u32
// } | for each segment, for each tier, for each frame of the segment:
//   entry u32: bit 31 = IDR, bits 0..30 = offset of the VIDU chunk relative to the SEGM offset.
// Validity: tier_count and the sum of frame_count equal SEQH's (when known); segments are
// contiguous from frame 0; offsets strictly increase; per segment the entries strictly increase,
// and the first entry of each tier has the IDR bit; the payload holds no other bytes.
constexpr size_t kIndexFixedSize = 8;
constexpr size_t kIndexSegmentSize = 16;
constexpr uint32_t kIndexIdrBit = 0x80000000u;
// ---- TAIL payload (8 bytes): index_offset u64 (file offset of the INDX chunk). Last chunk.
// A file with an index therefore ends with the 20 bytes of TAIL.
constexpr size_t kTailPayloadSize = 8;
constexpr size_t kTailChunkSize = kChunkOverhead + kTailPayloadSize;

// ---- Limits that are part of the format (spec/limits.md)
// -----------------------------------------
constexpr uint32_t kMinGridSize = 3;
constexpr uint32_t kMaxGridSize = 4096;
constexpr uint32_t kMaxTiers = 8;
constexpr uint32_t kMaxChunkSize = 1u << 28;

// ---- In-memory forms ----------------------------------------------------------------------------
struct TierInfo {
  uint16_t grid_size = 0;
  uint8_t bit_depth = 10;
  uint8_t profile_idc = kProfileHigh444;
  uint8_t chroma_format = kChroma444;
  uint8_t picture_layout = kPictureLayoutPlanes;
};

// ---- Luma tiles (picture_layout 1, spec/video.md) ----------------------------------------------
// The picture is 3P x P luma samples, P = 16 * ceil(N / 16): coordinate c (0 = X, 1 = Y, 2 = Z)
// of grid sample (x, y) is the luma sample at column c * P + x, row y. Columns c * P + N ..
// (c + 1) * P - 1 and rows N .. P - 1 are padding (the encoder repeats the tile's last column and
// row there); decoders ignore them and the chroma planes.
inline uint32_t luma_tile_pitch(uint32_t n) {
  return (n + 15) / 16 * 16;
}
inline uint32_t luma_tiles_width(uint32_t n) {
  return 3 * luma_tile_pitch(n);
}
inline uint32_t luma_tiles_height(uint32_t n) {
  return luma_tile_pitch(n);
}
// Top-left luma sample of coordinate c's tile.
inline void luma_tile_origin(uint32_t c, uint32_t n, uint32_t* col, uint32_t* row) {
  *col = c * luma_tile_pitch(n);
  *row = 0;
}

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

struct IndexSegment {
  uint64_t offset = 0;  // file offset of the SEGM chunk
  uint32_t first_frame = 0;
  uint32_t frame_count = 0;
};

struct Index {
  uint8_t tier_count = 0;
  std::vector<IndexSegment> segments;
  // Per segment, per tier, per frame: bit 31 IDR, bits 0..30 VIDU offset relative to the SEGM.
  std::vector<uint32_t> entries;
};

// Perimeter coordinate s in [0, 4(N-1)) -> grid sample (x = column, y = row), counter-clockwise:
// side 0: (s, 0); side 1: (L, s-L); side 2: (3L-s, L); side 3: (0, 4L-s), with L = N-1.
inline void perimeter_to_grid(uint32_t s, uint32_t n, uint32_t* x, uint32_t* y) {
  const uint32_t l = n - 1;
  const uint32_t side = s / l, t = s % l;
  switch (side) {
    case 0:
      *x = t;
      *y = 0;
      break;
    case 1:
      *x = l;
      *y = t;
      break;
    case 2:
      *x = l - t;
      *y = l;
      break;
    default:
      *x = 0;
      *y = l - t;
      break;
  }
}

}  // namespace giv::fmt

#endif  // GIV_FORMAT_H
