// Test helpers: small valid GIV files made with the container writer, chunk surgery, and a
// decode driver that turns a whole run of the C API into a comparable log.
#ifndef GIV_TESTS_DEC_GIV_TEST_FILE_H
#define GIV_TESTS_DEC_GIV_TEST_FILE_H

#include <cstdint>
#include <string>
#include <vector>

#include "format.h"
#include "giv/giv_dec.h"

#ifdef GIV_HAVE_WRITER
#include "container_writer.hpp"
#endif

namespace giv::test {

// A valid one-path layout for the given grids: path 0 (node 0 -> node 1) runs along half the
// perimeter forwards and comes back reversed along the other half.
fmt::Layout simple_layout(uint32_t id, const std::vector<uint16_t>& grids);

struct FileOptions {
  std::vector<uint16_t> grids = {9, 5};
  std::vector<uint32_t> segment_frames = {2, 3, 1};
  uint8_t bit_depth = 10;
  bool known_count = false;  // frame_count in begin(); else kUnknownCount (patched if patch)
  bool patch = true;
  bool index = true;
  bool distinct_layouts = true;  // a new layout id per segment, else one id for all
};

#ifdef GIV_HAVE_WRITER
std::vector<writer::SegmentData> make_segments(const FileOptions& o);
fmt::SequenceHeader make_sequence(const FileOptions& o);
#endif
// Empty when the writer is not built (tests then skip).
std::vector<uint8_t> make_file(const FileOptions& o = FileOptions());

struct RawChunk {
  uint32_t tag;
  uint64_t offset;
  std::vector<uint8_t> payload;
};
// Splits a well-formed file into its 8-byte header and chunks.
std::vector<RawChunk> split_chunks(const std::vector<uint8_t>& file);
// Reassembles with fresh CRCs.
std::vector<uint8_t> join_chunks(const std::vector<uint8_t>& file_header,
                                 const std::vector<RawChunk>& chunks);
std::vector<uint8_t> chunk_bytes(uint32_t tag, const std::vector<uint8_t>& payload);
// Index of the first chunk with tag (n-th occurrence), or -1.
int find_chunk(const std::vector<RawChunk>& chunks, uint32_t tag, int occurrence = 0);

struct DecodeOptions {
  bool bounded = false;  // push with a consumed pointer
  bool end_of_input = true;
  int tier = -1;  // select_tier before decoding
  const giv_settings* settings = nullptr;
};

struct DecodeResult {
  std::string log;  // one line per access unit
  giv_status final_status = GIV_OK;
  std::string message;  // last error when final_status is an error
  std::string full() const { return log + giv_status_name(final_status) + " " + message; }
};

// Pushes data in pieces cut at the (sorted) offsets in cuts, drains access units as it goes.
DecodeResult decode(const std::vector<uint8_t>& data, const std::vector<size_t>& cuts,
                    const DecodeOptions& o = DecodeOptions());

uint32_t hash32(const uint8_t* data, size_t size);

}  // namespace giv::test

#endif  // GIV_TESTS_DEC_GIV_TEST_FILE_H
