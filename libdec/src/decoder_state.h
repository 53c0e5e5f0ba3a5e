// Decoder state shared by stream.cpp (the stream state machine: chunk order, segment metadata
// cache, reconstruction) and decoder.cpp (the C API boundary). Internal to libdec.
#ifndef GIV_DECODER_STATE_H
#define GIV_DECODER_STATE_H

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "container.h"
#include "format.h"
#include "giv/giv_dec.h"
#include "metadata.h"
#include "reconstruct.h"

namespace giv::dec::stream {

inline std::string num(uint64_t v) {
  return std::to_string(v);
}

// Bytes charged to the budget for the lifetime of an object.
class Charge {
 public:
  Charge() = default;
  Charge(const Charge&) = delete;
  Charge& operator=(const Charge&) = delete;
  ~Charge() { reset(); }
  bool take(MemoryBudget* budget, uint64_t bytes) {
    reset();
    if (!budget->charge(bytes)) return false;
    budget_ = budget;
    bytes_ = bytes;
    return true;
  }
  void reset() {
    if (budget_) budget_->release(bytes_);
    budget_ = nullptr;
    bytes_ = 0;
  }

 private:
  MemoryBudget* budget_ = nullptr;
  uint64_t bytes_ = 0;
};

struct LayoutEntry {
  fmt::Layout layout;
  std::vector<uint8_t> raw;  // decompressed body, to compare later LAYT with the same id
  Charge charge;
};

struct SegmentMeta {
  fmt::SegmentHeader header;
  uint64_t offset = 0;
  uint32_t tier = 0;  // tier whose access units were returned for this segment
  std::shared_ptr<LayoutEntry> layout;
  std::vector<fmt::FrameRecord> records;
  Charge charge;
};

struct Prepared {
  std::shared_ptr<LayoutEntry> layout;
  uint32_t tier = 0;
  std::unique_ptr<Reconstructor> reconstructor;
  Charge charge;
};

enum class State { kFileHeader, kSequenceHeader, kTop, kLayout, kRecords, kUnits, kTail, kDone };
enum class Target { kSequenceHeader, kAccessUnit };

giv_status fill_sequence_info(const FileHeader& fh, const fmt::SequenceHeader& seq,
                              giv_sequence_info* out);

struct DecoderState {
  explicit DecoderState(const giv_settings& s)
      : settings(s), budget(s.max_memory), reader(&budget, s.max_chunk_size, s.verify_crc != 0) {
    limits.max_metadata_size = s.max_metadata_size;
    limits.max_frames = s.max_frames;
  }

  giv_status set_error(giv_status st, std::string message) {
    error = std::move(message);
    if (st != GIV_ERR_NEED_MORE_DATA && st != GIV_ERR_INVALID_ARG && st != GIV_OK &&
        st != GIV_END_OF_STREAM)
      sticky = st;
    return st;
  }
  // Errors of a call that does not parse the stream (a bad picture, a frame no longer cached, a
  // bad index given to load_index): reported, but they do not stop the stream.
  giv_status report(giv_status st, std::string message) {
    error = std::move(message);
    return st;
  }
  giv_status chunk_error(const Chunk& c, giv_status st, const std::string& message) {
    return set_error(st, tag_name(c.tag) + " chunk at byte " + num(c.offset) + ": " + message);
  }

  uint32_t total_frames() const {
    if (seq.frame_count != fmt::kUnknownCount) return seq.frame_count;
    if (index_loaded) {
      const fmt::IndexSegment& last = index.segments.back();
      return last.first_frame + last.frame_count;
    }
    return fmt::kUnknownCount;
  }

  void release_delivered() {
    if (delivered) reader.release();
    delivered = false;
  }
  giv_status advance(Target target);
  giv_status on_end();
  giv_status on_chunk(const Chunk& c);
  giv_status on_sequence_header(const Chunk& c);
  giv_status on_segment_header(const Chunk& c);
  giv_status on_layout(const Chunk& c);
  giv_status on_frame_records(const Chunk& c);
  giv_status on_access_unit(const Chunk& c);
  giv_status on_index(const Chunk& c);
  giv_status on_tail(const Chunk& c);
  giv_status check_index_against_seen(const fmt::Index& idx, std::string* message) const;
  // With an index loaded: the VIDU chunk just parsed must be where its entry says (inspect.cpp).
  giv_status check_index_entry(const Chunk& c, const AccessUnitHeader& au);
  giv_status push(const uint8_t* data, size_t size, size_t* consumed);
  giv_status reconstruct(uint32_t frame, const giv_picture* picture, giv_mesh* mesh);

  giv_settings settings;
  MemoryBudget budget;
  ChunkReader reader;
  ParseLimits limits;
  std::string error;
  giv_status sticky = GIV_OK;

  State state = State::kFileHeader;
  FileHeader file;
  bool have_seq = false;
  fmt::SequenceHeader seq;
  uint64_t first_segment_offset = 0;
  uint32_t requested_tier = 0, active_tier = 0;

  // Segment being parsed.
  fmt::SegmentHeader seg;
  uint64_t seg_offset = 0;
  std::shared_ptr<SegmentMeta> current;
  uint32_t unit_tier = 0, unit_index = 0;
  std::vector<uint8_t> frame_seen;
  Charge frame_seen_charge;
  uint32_t next_segment_index = 0, next_first_frame = 0;

  std::deque<std::shared_ptr<SegmentMeta>> cache;
  std::vector<fmt::IndexSegment> seen;  // contiguous prefix of segments, in order
  Charge seen_charge;
  fmt::Index index;
  bool index_loaded = false;
  Charge index_charge;
  uint64_t index_chunk_offset = 0;
  std::vector<uint64_t> index_base;  // per segment: its first entry in index.entries
  const uint32_t* index_base_of = nullptr;
  Charge index_base_charge;
  // giv_decoder_resync: the next SEGM starts the numbering afresh (segments were skipped).
  bool resync_pending = false;

  bool ready = false;
  bool delivered = false;  // the last access unit was handed out: its bytes may be dropped
  AccessUnitHeader ready_au;
  uint64_t ready_offset = 0;       // file offset of the VIDU chunk
  uint64_t ready_data_offset = 0;  // file offset of the Annex B bytes

  std::deque<Prepared> prepared;  // at most 2: the current layout and the previous one
};

}  // namespace giv::dec::stream

// The opaque handle of the C API.
struct giv_decoder : giv::dec::stream::DecoderState {
  using DecoderState::DecoderState;
};

#endif  // GIV_DECODER_STATE_H
