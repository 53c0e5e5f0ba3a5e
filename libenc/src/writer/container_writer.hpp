// GIV container writer (spec/container.md): file header, SEQH, segments (SEGM, LAYT, FREC,
// VIDU tier-major), INDX and TAIL. Writes through a byte sink, so files, memory buffers and
// sockets work alike; a seekable sink may also patch SEQH's frame_count at the end.
#ifndef GIV_CONTAINER_WRITER_HPP
#define GIV_CONTAINER_WRITER_HPP

#include <cstdint>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "format.h"

namespace giv::writer {

struct SegmentData {
  fmt::SegmentHeader header;  // segment_index and first_frame are filled in by write_segment
  fmt::Layout layout;         // layout.id == header.layout_id
  std::vector<fmt::FrameRecord> records;                        // [frame in segment]
  std::vector<std::vector<std::vector<uint8_t>>> access_units;  // [tier][decode order] Annex B
  std::vector<std::vector<uint8_t>> idr;                        // [tier][decode order] 0/1
  // Optional [tier][decode order] frame within the segment the access unit codes (presentation
  // order); empty = decode order is presentation order.
  std::vector<std::vector<uint32_t>> frame_of_au;
};

class ContainerWriter {
 public:
  using Sink = std::function<bool(const uint8_t*, size_t)>;
  using Patch = std::function<bool(uint64_t offset, const uint8_t*, size_t)>;  // seekable sinks

  explicit ContainerWriter(Sink sink, Patch patch = nullptr, int zstd_level = 19);

  // File header + SEQH. seq.frame_count may be kUnknownCount (live); finish() then patches it if
  // a Patch was given. A known frame_count must match the frames written.
  bool begin(const fmt::SequenceHeader& seq);
  // SEGM, LAYT, FREC, then the VIDU chunks of tier 0, tier 1, ...
  bool write_segment(const SegmentData& seg);
  // INDX + TAIL (if write_index), then patches SEQH frame_count through Patch when it was unknown.
  bool finish(bool write_index = true);

  uint64_t bytes_written() const { return offset_; }
  const std::string& error() const { return error_; }
  // VIDU bytes (whole chunks) per tier, and everything else (headers, LAYT, FREC, INDX, TAIL).
  const std::vector<uint64_t>& tier_bytes() const { return tier_bytes_; }
  uint64_t metadata_bytes() const { return metadata_bytes_; }
  uint32_t frames_written() const { return frames_; }

  // Raw (pre-zstd) bodies, as spec/layout.md and spec/frame_records.md define them.
  static std::vector<uint8_t> serialize_layout(const fmt::Layout& layout);
  static std::vector<uint8_t> serialize_records(const std::vector<fmt::FrameRecord>& records);
  // One chunk: tag | size | payload | CRC-32C(tag || payload).
  static std::vector<uint8_t> make_chunk(uint32_t tag, const uint8_t* payload, size_t size);
  static std::vector<uint8_t> serialize_sequence_header(const fmt::SequenceHeader& seq);

  // Writes a whole file (with index; frame_count patched when seq's is unknown). On failure
  // *error (if non-null) says why and the file may be partial.
  static bool write_file(const std::string& path, const fmt::SequenceHeader& seq,
                         const std::vector<SegmentData>& segments, std::string* error = nullptr,
                         int zstd_level = 19);

 private:
  bool fail(std::string message);
  bool emit(const std::vector<uint8_t>& bytes);
  bool emit_chunk(uint32_t tag, const std::vector<uint8_t>& payload, uint64_t* counter);
  bool compress(const std::vector<uint8_t>& raw, std::vector<uint8_t>* out);

  Sink sink_;
  Patch patch_;
  int level_;
  fmt::SequenceHeader seq_;
  bool begun_ = false, finished_ = false, failed_ = false;
  uint64_t offset_ = 0;
  uint64_t seqh_offset_ = 0;
  uint32_t frames_ = 0;
  std::string error_;
  std::vector<uint64_t> tier_bytes_;
  uint64_t metadata_bytes_ = 0;
  fmt::Index index_;
};

// A FILE*-backed sink with patching (fseeko). Owns the FILE when opened from a path.
class FileSink {
 public:
  explicit FileSink(const std::string& path);  // "wb"; check ok()
  explicit FileSink(FILE* file);               // borrowed (e.g. stdout); patch fails if unseekable
  ~FileSink();
  FileSink(const FileSink&) = delete;
  FileSink& operator=(const FileSink&) = delete;
  bool ok() const { return file_ != nullptr; }
  ContainerWriter::Sink sink();
  ContainerWriter::Patch patch();
  bool close();  // flushes (and closes an owned file); false on an I/O error

 private:
  FILE* file_ = nullptr;
  bool owned_ = false;
};

// Sink that appends to a byte vector (tests, in-memory muxing), with patching.
ContainerWriter::Sink vector_sink(std::vector<uint8_t>* out);
ContainerWriter::Patch vector_patch(std::vector<uint8_t>* out);

}  // namespace giv::writer

#endif  // GIV_CONTAINER_WRITER_HPP
