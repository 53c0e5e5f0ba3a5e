// What `giv info` reports on a .giv file, gathered through libdec's public C API (one decoder per
// tier, fed the file once, in pieces: memory stays bounded whatever the file or pipe holds).
// libdec checks every chunk, CRC and limit; the first problem it finds is kept, naming the chunk
// and its byte offset.
#ifndef GIV_TOOLS_GIV_FILE_HPP
#define GIV_TOOLS_GIV_FILE_HPP

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "decode_util.hpp"

namespace giv::cli {

struct GivSegmentSummary {
  uint32_t index = 0, first_frame = 0, frame_count = 0, layout_id = 0;
  uint64_t offset = 0;  // of the SEGM chunk
};

struct GivLayoutSummary {
  uint32_t id = 0, genus = 0, nodes = 0, paths = 0;
  std::vector<uint32_t> segments;  // boundary segments per tier
  std::vector<uint32_t> open;      // of those, open boundary runs (no mate), per tier
};

struct GivFile {
  uint64_t bytes = 0;  // read
  bool have_sequence = false;
  giv_sequence_info info{};
  std::vector<GivSegmentSummary> segments;
  std::map<uint32_t, GivLayoutSummary> layouts;
  std::vector<uint64_t> tier_bytes;  // H.264 bytes per tier
  std::vector<uint32_t> keyframes;   // frames of tier 0's IDR access units
  uint32_t frames_seen = 0;          // frames of tier 0's access units
  bool has_index = false;
  uint64_t index_offset = 0;
  std::vector<std::string> problems;  // empty: libdec read the whole file without error
  giv_status status = GIV_OK;         // of the first problem

  bool ok() const { return problems.empty(); }
  uint32_t frame_count() const {
    return info.frame_count != GIV_UNKNOWN_COUNT ? info.frame_count : frames_seen;
  }
};

// Fails (kExitIo) only when the input cannot be read; everything else goes to problems.
GivFile scan_giv(const std::string& path);

}  // namespace giv::cli

#endif  // GIV_TOOLS_GIV_FILE_HPP
