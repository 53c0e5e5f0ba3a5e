// An independent walk over a whole .giv file for `giv info` and `giv verify`: every chunk with its
// CRC-32C, the sequence/segment/layout/frame metadata and the access-unit table. Never throws on
// bad input: what is wrong goes to `problems`, each naming the chunk and its byte offset.
#ifndef GIV_TOOLS_GIV_FILE_HPP
#define GIV_TOOLS_GIV_FILE_HPP

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "../libdec/src/format.h"

namespace giv::cli {

struct GivAccessUnit {
  uint8_t tier = 0;
  bool idr = false;
  uint32_t frame = 0;
  uint32_t segment = 0;
  uint64_t offset = 0;  // of the VIDU chunk
  uint32_t bytes = 0;   // H.264 bytes
};

struct GivSegment {
  fmt::SegmentHeader header;
  uint64_t offset = 0;  // of the SEGM chunk
};

struct GivLayoutSummary {
  fmt::Layout layout;
  // Per tier: segments whose path appears once (open-boundary runs, no mate after cutting).
  std::vector<int> unmated_segments;
};

struct GivFile {
  uint64_t bytes = 0;
  int version_major = -1, version_minor = -1;
  bool have_sequence = false;
  fmt::SequenceHeader sequence;
  std::vector<GivSegment> segments;
  std::map<uint32_t, GivLayoutSummary> layouts;
  std::vector<fmt::FrameRecord> frames;  // concatenated FREC records, in frame order
  std::vector<GivAccessUnit> units;
  std::vector<uint64_t> tier_bytes;        // H.264 bytes per tier
  std::vector<uint64_t> tier_chunk_bytes;  // VIDU chunk bytes per tier (with framing)
  // Per tier: "avc1.PPCCLL" from the first SPS of the tier (profile_idc, constraint flags,
  // level_idc, hex), the codec string a web player asks for; "" if no SPS was seen.
  std::vector<std::string> tier_codec;
  uint64_t metadata_bytes = 0;  // everything that is not a VIDU chunk
  int chunks = 0, crc_errors = 0, ancillary_chunks = 0;
  bool has_index = false;
  uint64_t index_offset = 0;
  std::vector<std::string> problems;

  bool ok() const { return problems.empty(); }
  int frame_count() const;  // from SEQH, else the frames seen
};

GivFile parse_giv(const std::vector<uint8_t>& data);
// "avc1.PPCCLL" of the first SPS NAL unit (type 7) in Annex B bytes, "" if none.
std::string avc1_codec_string(const uint8_t* data, size_t size);
uint32_t crc32c(const uint8_t* data, size_t size, uint32_t crc = 0);
std::string tag_name(uint32_t tag);

}  // namespace giv::cli

#endif  // GIV_TOOLS_GIV_FILE_HPP
