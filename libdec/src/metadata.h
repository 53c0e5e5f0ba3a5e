// Parsers of the GIV syntax structures (spec/*.md, one function per spec section).
// Each takes one chunk payload (CRC already checked by the container layer), validates every
// rule of spec/ that can be checked from the payload alone and fills the in-memory form.
// Failures return CORRUPT / UNSUPPORTED / LIMIT / OUT_OF_MEMORY with a message naming the field;
// the caller prefixes the chunk and its file offset. No function throws.
#ifndef GIV_METADATA_H
#define GIV_METADATA_H

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "format.h"
#include "giv/giv_dec.h"

namespace giv::dec {

// Limits a parser enforces before it allocates.
struct ParseLimits {
  size_t max_metadata_size = size_t(16) << 20;  // raw (decompressed) LAYT / FREC bytes
  uint32_t max_frames = 1u << 22;
};

struct FileHeader {
  uint8_t major = 0, minor = 0;
};

// Exactly fmt::kFileHeaderSize bytes. Wrong magic or nonzero reserved: CORRUPT; major != 1:
// UNSUPPORTED.
giv_status parse_file_header(const uint8_t* data, size_t size, FileHeader* out,
                             std::string* message);

giv_status parse_sequence_header(const uint8_t* payload, size_t size, uint8_t minor,
                                 fmt::SequenceHeader* out, std::string* message);

giv_status parse_segment_header(const uint8_t* payload, size_t size, uint8_t minor,
                                fmt::SegmentHeader* out, std::string* message);

// Validates a decompressed layout body against seq (all rules of spec/layout.md).
giv_status parse_layout_body(const uint8_t* raw, size_t size, uint32_t layout_id,
                             const fmt::SequenceHeader& seq, fmt::Layout* out,
                             std::string* message);

// LAYT payload: layout_id, raw_size, zstd frame. raw receives the decompressed body (kept by the
// decoder to compare later layouts with the same id).
giv_status parse_layout(const uint8_t* payload, size_t size, const fmt::SequenceHeader& seq,
                        const ParseLimits& limits, fmt::Layout* out, std::vector<uint8_t>* raw,
                        std::string* message);

// FREC payload of a segment with frame_count frames and the given layout_id.
giv_status parse_frame_records(const uint8_t* payload, size_t size, uint32_t frame_count,
                               uint32_t layout_id, const ParseLimits& limits,
                               std::vector<fmt::FrameRecord>* out, std::string* message);

struct AccessUnitHeader {
  uint8_t tier = 0;
  bool idr = false;
  uint32_t frame = 0;
  const uint8_t* data = nullptr;  // Annex B bytes, inside the payload
  size_t size = 0;
};

// VIDU payload; tier < tier_count is checked, the per-segment rules by the container layer.
giv_status parse_access_unit(const uint8_t* payload, size_t size, uint32_t tier_count,
                             AccessUnitHeader* out, std::string* message);

// INDX payload, checked against seq (tier_count, frame_count when known).
giv_status parse_index(const uint8_t* payload, size_t size, const fmt::SequenceHeader& seq,
                       const ParseLimits& limits, fmt::Index* out, std::string* message);

giv_status parse_tail(const uint8_t* payload, size_t size, uint64_t* index_offset,
                      std::string* message);

}  // namespace giv::dec

#endif  // GIV_METADATA_H
