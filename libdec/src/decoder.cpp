// The C API (giv/giv_dec.h): the stream state machine over ChunkReader and the metadata parsers,
// the segment metadata cache and the reconstruction entry point. Every exported function catches
// all exceptions at the boundary.
#include <cstring>
#include <deque>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "bytes.h"
#include "container.h"
#include "crc32c.h"
#include "format.h"
#include "giv/giv_dec.h"
#include "metadata.h"
#include "reconstruct.h"

namespace {

using namespace giv;
using namespace giv::dec;

std::string num(uint64_t v) {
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

uint64_t layout_bytes(const fmt::Layout& l) {
  uint64_t n = sizeof(fmt::Layout) + l.paths.size() * sizeof(fmt::LayoutPath);
  for (const auto& t : l.tiers) n += sizeof(t) + t.segments.size() * sizeof(fmt::LayoutSegment);
  return n;
}

// Estimate of a prepared reconstructor's tables for grid n (they scale with the grid area at
// worst and with the perimeter in practice).
uint64_t reconstructor_bytes(uint32_t n) {
  return uint64_t(n) * n * 4 + uint64_t(n) * 1024;
}

giv_status fill_sequence_info(const FileHeader& fh, const fmt::SequenceHeader& seq,
                              giv_sequence_info* out) {
  std::memset(out, 0, sizeof *out);
  out->version_major = fh.major;
  out->version_minor = fh.minor;
  out->tier_count = uint8_t(seq.tiers.size());
  out->quant_mode = seq.quant_mode;
  out->fps_num = seq.fps_num;
  out->fps_den = seq.fps_den;
  out->frame_count = seq.frame_count;
  for (size_t t = 0; t < seq.tiers.size() && t < GIV_MAX_TIERS; ++t) {
    out->tiers[t].grid_size = seq.tiers[t].grid_size;
    out->tiers[t].bit_depth = seq.tiers[t].bit_depth;
    out->tiers[t].profile_idc = seq.tiers[t].profile_idc;
    out->tiers[t].chroma_format = fmt::kChroma444;
  }
  return GIV_OK;
}

}  // namespace

struct giv_decoder {
  explicit giv_decoder(const giv_settings& s)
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

  bool ready = false;
  bool delivered = false;  // the last access unit was handed out: its bytes may be dropped
  AccessUnitHeader ready_au;
  uint64_t ready_offset = 0;       // file offset of the VIDU chunk
  uint64_t ready_data_offset = 0;  // file offset of the Annex B bytes

  std::deque<Prepared> prepared;  // at most 2: the current layout and the previous one
};

giv_status giv_decoder::advance(Target target) {
  for (;;) {
    if (sticky != GIV_OK) return sticky;
    if (target == Target::kAccessUnit && ready) return GIV_OK;
    if (target == Target::kSequenceHeader && have_seq) return GIV_OK;
    if (state == State::kFileHeader) {
      uint8_t header[fmt::kFileHeaderSize];
      std::string message;
      giv_status st = reader.read_file_header(header, &message);
      if (st == GIV_ERR_NEED_MORE_DATA) return st;
      if (st == GIV_OK) st = parse_file_header(header, sizeof header, &file, &message);
      if (st != GIV_OK) return set_error(st, message);
      state = State::kSequenceHeader;
      continue;
    }
    Chunk c;
    std::string message;
    giv_status st = reader.next(&c, &message);
    if (st == GIV_ERR_NEED_MORE_DATA) return st;
    if (st == GIV_END_OF_STREAM) return on_end();
    if (st != GIV_OK) return set_error(st, message);
    st = on_chunk(c);
    if (st != GIV_OK) return st;
  }
}

giv_status giv_decoder::on_end() {
  switch (state) {
    case State::kFileHeader:
    case State::kSequenceHeader:
      return set_error(GIV_ERR_TRUNCATED, "input ends before the sequence header (SEQH)");
    case State::kTop: {
      const uint32_t total = total_frames();
      if (total != fmt::kUnknownCount && next_first_frame < total)
        return set_error(GIV_ERR_TRUNCATED, "input ends after frame " + num(next_first_frame) +
                                                " of " + num(total) + " (at byte " +
                                                num(reader.offset()) + ")");
      return GIV_END_OF_STREAM;
    }
    case State::kLayout:
    case State::kRecords:
    case State::kUnits:
      return set_error(GIV_ERR_TRUNCATED, "input ends inside segment " + num(seg.segment_index) +
                                              " (SEGM at byte " + num(seg_offset) + ")");
    case State::kTail:
      return set_error(GIV_ERR_TRUNCATED, "input ends after INDX without TAIL");
    case State::kDone:
      return GIV_END_OF_STREAM;
  }
  return GIV_ERR_INTERNAL;
}

giv_status giv_decoder::on_chunk(const Chunk& c) {
  if (state == State::kSequenceHeader && c.tag != fmt::kTagSequenceHeader)
    return chunk_error(c, GIV_ERR_CORRUPT, "the first chunk must be SEQH");
  if (state == State::kDone) return chunk_error(c, GIV_ERR_CORRUPT, "chunk after TAIL");
  switch (c.tag) {
    case fmt::kTagSequenceHeader:
      return on_sequence_header(c);
    case fmt::kTagSegmentHeader:
      return on_segment_header(c);
    case fmt::kTagLayout:
      return on_layout(c);
    case fmt::kTagFrameRecords:
      return on_frame_records(c);
    case fmt::kTagAccessUnit:
      return on_access_unit(c);
    case fmt::kTagIndex:
      return on_index(c);
    case fmt::kTagTail:
      return on_tail(c);
    default:
      if (is_ancillary(c.tag)) return GIV_OK;  // CRC checked by the reader; contents ignored
      return chunk_error(c, GIV_ERR_UNSUPPORTED, "unknown critical chunk");
  }
}

giv_status giv_decoder::on_sequence_header(const Chunk& c) {
  if (state != State::kSequenceHeader) return chunk_error(c, GIV_ERR_CORRUPT, "second SEQH");
  std::string message;
  giv_status st = parse_sequence_header(c.payload, c.size, file.minor, &seq, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  if (seq.frame_count != fmt::kUnknownCount && seq.frame_count > settings.max_frames)
    return chunk_error(
        c, GIV_ERR_LIMIT,
        "frame_count " + num(seq.frame_count) + " > max_frames " + num(settings.max_frames));
  bool found = false;
  for (uint32_t t = 0; t < seq.tiers.size() && !found; ++t) {
    if (seq.tiers[t].grid_size <= settings.max_grid_size) {
      requested_tier = active_tier = t;
      found = true;
    }
  }
  if (!found)
    return chunk_error(
        c, GIV_ERR_LIMIT,
        "every tier's grid_size exceeds max_grid_size " + num(settings.max_grid_size));
  have_seq = true;
  first_segment_offset = c.offset + fmt::kChunkOverhead + c.size;
  state = State::kTop;
  return GIV_OK;
}

giv_status giv_decoder::on_segment_header(const Chunk& c) {
  if (state != State::kTop)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       state == State::kTail ? "SEGM after INDX"
                                             : "SEGM inside segment " + num(seg.segment_index));
  std::string message;
  fmt::SegmentHeader h;
  giv_status st = parse_segment_header(c.payload, c.size, file.minor, &h, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  if (h.segment_index != next_segment_index)
    return chunk_error(
        c, GIV_ERR_CORRUPT,
        "segment_index " + num(h.segment_index) + ", expected " + num(next_segment_index));
  if (h.first_frame != next_first_frame)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       "first_frame " + num(h.first_frame) + ", expected " + num(next_first_frame));
  const uint64_t end = uint64_t(h.first_frame) + h.frame_count;
  const uint32_t total = total_frames();
  if (total != fmt::kUnknownCount && end > total)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       "frames up to " + num(end) + " exceed frame_count " + num(total));
  if (end > settings.max_frames)
    return chunk_error(
        c, GIV_ERR_LIMIT,
        "frames up to " + num(end) + " exceed max_frames " + num(settings.max_frames));
  if (index_loaded) {
    const auto& e = index.segments;
    if (h.segment_index >= e.size() || e[h.segment_index].offset != c.offset ||
        e[h.segment_index].frame_count != h.frame_count)
      return chunk_error(c, GIV_ERR_CORRUPT,
                         "segment " + num(h.segment_index) + " does not match the index");
  }
  if (h.segment_index < seen.size()) {
    if (seen[h.segment_index].offset != c.offset ||
        seen[h.segment_index].frame_count != h.frame_count)
      return chunk_error(
          c, GIV_ERR_CORRUPT,
          "segment " + num(h.segment_index) + " differs from when it was first read");
  } else if (h.segment_index == seen.size()) {
    if (!seen_charge.take(&budget, (seen.size() + 1) * sizeof(fmt::IndexSegment)))
      return chunk_error(c, GIV_ERR_LIMIT, "segment list exceeds max_memory");
    seen.push_back({c.offset, h.first_frame, h.frame_count});
  }
  if (!frame_seen_charge.take(&budget, h.frame_count))
    return chunk_error(c, GIV_ERR_LIMIT,
                       "frame_count " + num(h.frame_count) + " exceeds max_memory");
  frame_seen.assign(h.frame_count, 0);
  frame_seen.shrink_to_fit();
  seg = h;
  seg_offset = c.offset;
  active_tier = requested_tier;
  current = std::make_shared<SegmentMeta>();
  current->header = h;
  current->offset = c.offset;
  current->tier = active_tier;
  next_segment_index = h.segment_index + 1;
  next_first_frame = uint32_t(end);
  state = State::kLayout;
  return GIV_OK;
}

giv_status giv_decoder::on_layout(const Chunk& c) {
  if (state != State::kLayout) return chunk_error(c, GIV_ERR_CORRUPT, "LAYT must follow SEGM");
  std::string message;
  ByteReader r(c.payload, c.size);
  const uint32_t id = r.u32();
  const uint32_t raw_size = r.u32();
  if (r.ok() && id != seg.layout_id)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       "layout_id " + num(id) + ", SEGM says " + num(seg.layout_id));
  auto entry = std::make_shared<LayoutEntry>();
  // Raw body plus its parsed form: about twice the raw size.
  if (r.ok() && raw_size <= limits.max_metadata_size &&
      !entry->charge.take(&budget, 2 * uint64_t(raw_size) + sizeof(LayoutEntry)))
    return chunk_error(c, GIV_ERR_LIMIT,
                       "layout of " + num(raw_size) + " bytes exceeds max_memory");
  giv_status st =
      parse_layout(c.payload, c.size, seq, limits, &entry->layout, &entry->raw, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  if (!entry->charge.take(&budget, entry->raw.capacity() + layout_bytes(entry->layout)))
    return chunk_error(c, GIV_ERR_LIMIT, "layout exceeds max_memory");
  // Reuse an identical layout still in use, so its prepared reconstructor is kept.
  for (const auto& m : cache) {
    if (m->layout && m->layout->layout.id == id) {
      if (m->layout->raw != entry->raw)
        return chunk_error(c, GIV_ERR_CORRUPT,
                           "layout_id " + num(id) + " differs from the LAYT of segment " +
                               num(m->header.segment_index));
      entry = m->layout;
      break;
    }
  }
  current->layout = std::move(entry);
  state = State::kRecords;
  return GIV_OK;
}

giv_status giv_decoder::on_frame_records(const Chunk& c) {
  if (state != State::kRecords) return chunk_error(c, GIV_ERR_CORRUPT, "FREC must follow LAYT");
  std::string message;
  const uint64_t bytes =
      uint64_t(seg.frame_count) * (fmt::kFrameRecordSize + sizeof(fmt::FrameRecord));
  if (bytes <= limits.max_metadata_size * 3 &&
      !current->charge.take(&budget, bytes + sizeof(SegmentMeta)))
    return chunk_error(c, GIV_ERR_LIMIT, "frame records exceed max_memory");
  giv_status st = parse_frame_records(c.payload, c.size, seg.frame_count, seg.layout_id, limits,
                                      &current->records, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  if (!current->charge.take(
          &budget, current->records.capacity() * sizeof(fmt::FrameRecord) + sizeof(SegmentMeta)))
    return chunk_error(c, GIV_ERR_LIMIT, "frame records exceed max_memory");
  for (auto it = cache.begin(); it != cache.end(); ++it) {
    if ((*it)->header.segment_index == seg.segment_index) {
      cache.erase(it);
      break;
    }
  }
  cache.push_back(std::move(current));
  while (cache.size() > settings.max_cached_segments) cache.pop_front();
  unit_tier = 0;
  unit_index = 0;
  state = State::kUnits;
  return GIV_OK;
}

giv_status giv_decoder::on_access_unit(const Chunk& c) {
  if (state != State::kUnits)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       state == State::kTop || state == State::kTail
                           ? "VIDU outside a segment (segment already has all access units)"
                           : "VIDU before the segment's LAYT and FREC");
  std::string message;
  AccessUnitHeader au;
  giv_status st = parse_access_unit(c.payload, c.size, uint32_t(seq.tiers.size()), &au, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  auto where = [&] { return "segment " + num(seg.segment_index) + ": "; };
  if (au.tier != unit_tier)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       where() + "VIDU of tier " + num(au.tier) + " while tier " + num(unit_tier) +
                           " has " + num(unit_index) + " of " + num(seg.frame_count) +
                           " access units");
  if (au.frame < seg.first_frame || au.frame - seg.first_frame >= seg.frame_count)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       where() + "frame " + num(au.frame) + " outside [" + num(seg.first_frame) +
                           ", " + num(uint64_t(seg.first_frame) + seg.frame_count) + ")");
  uint8_t& seen_frame = frame_seen[au.frame - seg.first_frame];
  if (seen_frame)
    return chunk_error(
        c, GIV_ERR_CORRUPT,
        where() + "tier " + num(au.tier) + " codes frame " + num(au.frame) + " twice");
  if (unit_index == 0 && !au.idr)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       where() + "first access unit of tier " + num(au.tier) + " is not an IDR");
  seen_frame = 1;
  if (++unit_index == seg.frame_count) {
    unit_index = 0;
    std::fill(frame_seen.begin(), frame_seen.end(), 0);
    if (++unit_tier == seq.tiers.size()) state = State::kTop;
  }
  if (au.tier == active_tier) {
    ready = true;
    ready_au = au;
    ready_offset = c.offset;
    ready_data_offset = c.offset + fmt::kChunkHeaderSize + fmt::kAccessUnitHeaderSize;
  }
  return GIV_OK;
}

giv_status giv_decoder::check_index_against_seen(const fmt::Index& idx,
                                                 std::string* message) const {
  for (size_t i = 0; i < seen.size(); ++i) {
    if (i >= idx.segments.size() || idx.segments[i].offset != seen[i].offset ||
        idx.segments[i].frame_count != seen[i].frame_count) {
      *message = "index entry of segment " + num(i) + " does not match the SEGM at byte " +
                 num(seen[i].offset);
      return GIV_ERR_CORRUPT;
    }
  }
  return GIV_OK;
}

giv_status giv_decoder::on_index(const Chunk& c) {
  if (state != State::kTop)
    return chunk_error(c, GIV_ERR_CORRUPT, "INDX inside a segment or after INDX");
  std::string message;
  fmt::Index idx;
  if (!index_charge.take(&budget, 2 * uint64_t(c.size)))
    return chunk_error(c, GIV_ERR_LIMIT, "index exceeds max_memory");
  giv_status st = parse_index(c.payload, c.size, seq, limits, &idx, &message);
  if (st == GIV_OK) st = check_index_against_seen(idx, &message);
  if (st == GIV_OK && idx.segments.size() != next_segment_index)
    st = GIV_ERR_CORRUPT, message = "index has " + num(idx.segments.size()) +
                                    " segments, the file " + num(next_segment_index);
  if (st != GIV_OK) return chunk_error(c, st, message);
  index = std::move(idx);
  index_loaded = true;
  index_chunk_offset = c.offset;
  state = State::kTail;
  return GIV_OK;
}

giv_status giv_decoder::on_tail(const Chunk& c) {
  if (state != State::kTail) return chunk_error(c, GIV_ERR_CORRUPT, "TAIL without INDX");
  std::string message;
  uint64_t offset = 0;
  giv_status st = parse_tail(c.payload, c.size, &offset, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  if (offset != index_chunk_offset)
    return chunk_error(
        c, GIV_ERR_CORRUPT,
        "index_offset " + num(offset) + ", INDX is at byte " + num(index_chunk_offset));
  state = State::kDone;
  return GIV_OK;
}

giv_status giv_decoder::push(const uint8_t* data, size_t size, size_t* consumed) {
  // Push only buffers (and parses the file and sequence headers, for early errors); chunks are
  // parsed by next_access_unit, so what happens never depends on how the input was split.
  if (consumed) *consumed = 0;
  if (sticky != GIV_OK) return sticky;
  release_delivered();
  std::string message;
  if (!consumed) {
    giv_status st = reader.append(data, size, &message);
    if (st != GIV_OK) return set_error(st, message);
  } else {
    // Take bytes until the structure being read is complete: at most one chunk is buffered.
    while (size > 0) {
      size_t take = reader.bytes_wanted();
      if (take == 0) {
        if (have_seq) break;
        giv_status st = advance(Target::kSequenceHeader);
        if (st != GIV_OK && st != GIV_ERR_NEED_MORE_DATA) return st;
        continue;
      }
      if (take > size) take = size;
      giv_status st = reader.append(data, take, &message);
      if (st != GIV_OK) return set_error(st, message);
      data += take;
      size -= take;
      *consumed += take;
    }
  }
  if (have_seq) return GIV_OK;
  const giv_status st = advance(Target::kSequenceHeader);
  return st == GIV_ERR_NEED_MORE_DATA ? GIV_OK : st;
}

giv_status giv_decoder::reconstruct(uint32_t frame, const giv_picture* picture, giv_mesh* mesh) {
  if (!have_seq) return report(GIV_ERR_INVALID_ARG, "reconstruct: no sequence header yet");
  std::shared_ptr<SegmentMeta> meta;
  for (auto it = cache.rbegin(); it != cache.rend(); ++it) {
    const fmt::SegmentHeader& h = (*it)->header;
    if (frame >= h.first_frame && frame - h.first_frame < h.frame_count) {
      meta = *it;
      break;
    }
  }
  if (!meta)
    return report(GIV_ERR_INVALID_ARG,
                  "reconstruct: frame " + num(frame) + " is not in the cached segments");
  Prepared* p = nullptr;
  for (auto& q : prepared)
    if (q.layout == meta->layout && q.tier == meta->tier) p = &q;
  if (!p) {
    if (prepared.size() >= 2) prepared.pop_front();
    prepared.emplace_back();
    p = &prepared.back();
    const fmt::TierInfo& tier = seq.tiers[meta->tier];
    if (!p->charge.take(&budget, reconstructor_bytes(tier.grid_size))) {
      prepared.pop_back();
      return report(GIV_ERR_LIMIT,
                    "reconstruct: tables for grid " + num(tier.grid_size) + " exceed max_memory");
    }
    p->reconstructor = std::make_unique<Reconstructor>();
    std::string message;
    giv_status st = p->reconstructor->prepare(meta->layout->layout, meta->tier, tier, &message);
    if (st != GIV_OK) {
      prepared.pop_back();
      return report(st, "layout " + num(meta->layout->layout.id) + " tier " + num(meta->tier) +
                            ": " + message);
    }
    p->layout = meta->layout;
    p->tier = meta->tier;
  }
  Picture pic;
  for (int i = 0; i < 3; ++i) {
    pic.planes[i] = picture->planes[i];
    pic.stride_bytes[i] = picture->stride_bytes[i];
  }
  pic.width = picture->width;
  pic.height = picture->height;
  pic.bit_depth = picture->bit_depth;
  MeshOut out;
  out.positions = mesh->positions;
  out.vertex_capacity = mesh->vertex_capacity;
  out.indices = mesh->indices;
  out.triangle_capacity = mesh->triangle_capacity;
  out.normals = mesh->normals;
  std::string message;
  giv_status st =
      p->reconstructor->run(pic, meta->records[frame - meta->header.first_frame], &out, &message);
  mesh->vertex_count = st == GIV_OK ? out.vertex_count : 0;
  mesh->triangle_count = st == GIV_OK ? out.triangle_count : 0;
  if (st != GIV_OK) return report(st, "reconstruct frame " + num(frame) + ": " + message);
  return GIV_OK;
}

// ---- C API
// ---------------------------------------------------------------------------------------

#define GIV_GUARD(dec, ...)                                                        \
  try {                                                                            \
    __VA_ARGS__                                                                    \
  } catch (const std::bad_alloc&) {                                                \
    return (dec) ? (dec)->set_error(GIV_ERR_OUT_OF_MEMORY, "out of memory")        \
                 : GIV_ERR_OUT_OF_MEMORY;                                          \
  } catch (...) {                                                                  \
    return (dec) ? (dec)->set_error(GIV_ERR_INTERNAL, "internal error: exception") \
                 : GIV_ERR_INTERNAL;                                               \
  }

extern "C" {

void giv_default_settings_abi(giv_settings* s, uint32_t struct_size, uint32_t abi_version) {
  if (!s) return;
  std::memset(s, 0, sizeof *s);
  s->struct_size = struct_size;
  s->abi_version = abi_version;
  s->max_memory = uint64_t(256) << 20;
  s->max_grid_size = 2048;
  s->max_frames = 1u << 22;
  s->max_chunk_size = 64u << 20;
  s->max_metadata_size = 16u << 20;
  s->verify_crc = 1;
  s->max_cached_segments = 8;
}

giv_status giv_probe(const uint8_t* data, size_t size, giv_sequence_info* out) {
  if (!out || (!data && size)) return GIV_ERR_INVALID_ARG;
  giv_decoder* dec = nullptr;
  GIV_GUARD(dec, {
    if (size < fmt::kFileHeaderSize) return GIV_ERR_NEED_MORE_DATA;
    FileHeader fh;
    std::string message;
    giv_status st = parse_file_header(data, size, &fh, &message);
    if (st != GIV_OK) return st;
    Chunk c;
    st = parse_chunk(data + fmt::kFileHeaderSize, size - fmt::kFileHeaderSize, fmt::kFileHeaderSize,
                     fmt::kMaxChunkSize, true, &c, &message);
    if (st != GIV_OK) return st;
    if (c.tag != fmt::kTagSequenceHeader) return GIV_ERR_CORRUPT;
    fmt::SequenceHeader seq;
    st = parse_sequence_header(c.payload, c.size, fh.minor, &seq, &message);
    if (st != GIV_OK) return st;
    fill_sequence_info(fh, seq, out);
    return GIV_OK;
  })
}

giv_status giv_read_tail(const uint8_t* data, size_t size, uint64_t* index_offset) {
  if (!index_offset || (!data && size)) return GIV_ERR_INVALID_ARG;
  if (size < fmt::kTailChunkSize) return GIV_ERR_NEED_MORE_DATA;
  const uint8_t* p = data + size - fmt::kTailChunkSize;
  *index_offset = GIV_NO_INDEX;
  if (load_u32(p) != fmt::kTagTail || load_u32(p + 4) != fmt::kTailPayloadSize) return GIV_OK;
  uint32_t crc = crc32c_update(0, p, 4);
  crc = crc32c_update(crc, p + fmt::kChunkHeaderSize, fmt::kTailPayloadSize);
  if (crc != load_u32(p + fmt::kChunkHeaderSize + fmt::kTailPayloadSize)) return GIV_ERR_CORRUPT;
  std::string message;
  uint64_t offset = 0;
  giv_status st = parse_tail(p + fmt::kChunkHeaderSize, fmt::kTailPayloadSize, &offset, &message);
  if (st == GIV_OK) *index_offset = offset;
  return st;
}

giv_status giv_decoder_create(const giv_settings* settings, giv_decoder** out) {
  if (!out) return GIV_ERR_INVALID_ARG;
  *out = nullptr;
  giv_settings s;
  giv_default_settings(&s);
  if (settings) {
    if (settings->struct_size != sizeof(giv_settings) ||
        (settings->abi_version >> 16) != (GIV_DEC_ABI_VERSION >> 16))
      return GIV_ERR_INVALID_ARG;
    s = *settings;
  }
  if (s.max_memory == 0) s.max_memory = UINT64_MAX;
  if (s.max_grid_size == 0 || s.max_grid_size > fmt::kMaxGridSize)
    s.max_grid_size = fmt::kMaxGridSize;
  if (s.max_frames == 0 || s.max_frames > fmt::kUnknownCount - 1)
    s.max_frames = fmt::kUnknownCount - 1;
  if (s.max_chunk_size == 0 || s.max_chunk_size > fmt::kMaxChunkSize)
    s.max_chunk_size = fmt::kMaxChunkSize;
  if (s.max_metadata_size == 0) s.max_metadata_size = UINT32_MAX;
  if (s.max_cached_segments == 0) s.max_cached_segments = 8;
  giv_decoder* dec = nullptr;
  GIV_GUARD(dec, {
    *out = new giv_decoder(s);
    return GIV_OK;
  })
}

void giv_decoder_destroy(giv_decoder** dec) {
  if (!dec) return;
  delete *dec;
  *dec = nullptr;
}

giv_status giv_decoder_push(giv_decoder* dec, const uint8_t* data, size_t size, size_t* consumed) {
  if (consumed) *consumed = 0;
  if (!dec || (!data && size)) return GIV_ERR_INVALID_ARG;
  GIV_GUARD(dec, { return dec->push(data, size, consumed); })
}

giv_status giv_decoder_end_of_input(giv_decoder* dec) {
  if (!dec) return GIV_ERR_INVALID_ARG;
  dec->reader.set_end_of_input();
  return dec->sticky;
}

giv_status giv_decoder_get_info(giv_decoder* dec, giv_sequence_info* out) {
  if (!dec || !out) return GIV_ERR_INVALID_ARG;
  GIV_GUARD(dec, {
    giv_status st = dec->advance(Target::kSequenceHeader);
    if (!dec->have_seq) return st == GIV_OK ? GIV_ERR_INTERNAL : st;
    fill_sequence_info(dec->file, dec->seq, out);
    out->frame_count = dec->total_frames();
    const auto& segs = dec->index_loaded ? dec->index.segments : dec->seen;
    out->known_segment_count = uint32_t(segs.size());
    out->known_frame_count = segs.empty() ? 0 : segs.back().first_frame + segs.back().frame_count;
    out->index_loaded = dec->index_loaded;
    out->selected_tier = dec->requested_tier;
    return GIV_OK;
  })
}

giv_status giv_decoder_get_segment(giv_decoder* dec, uint32_t i, giv_segment_info* out) {
  if (!dec || !out) return GIV_ERR_INVALID_ARG;
  const auto& segs = dec->index_loaded ? dec->index.segments : dec->seen;
  if (i >= segs.size()) return GIV_ERR_INVALID_ARG;
  out->offset = segs[i].offset;
  out->first_frame = segs[i].first_frame;
  out->frame_count = segs[i].frame_count;
  return GIV_OK;
}

giv_status giv_decoder_select_tier(giv_decoder* dec, uint32_t tier) {
  if (!dec) return GIV_ERR_INVALID_ARG;
  if (!dec->have_seq)
    return dec->set_error(GIV_ERR_INVALID_ARG, "select_tier: no sequence header yet");
  GIV_GUARD(dec, {
    if (tier >= dec->seq.tiers.size())
      return dec->set_error(GIV_ERR_INVALID_ARG,
                            "select_tier: tier " + num(tier) + " of " + num(dec->seq.tiers.size()));
    if (dec->seq.tiers[tier].grid_size > dec->settings.max_grid_size) return GIV_ERR_LIMIT;
    dec->requested_tier = tier;
    return GIV_OK;
  })
}

giv_status giv_decoder_next_access_unit(giv_decoder* dec, giv_access_unit* out) {
  if (!dec || !out) return GIV_ERR_INVALID_ARG;
  GIV_GUARD(dec, {
    std::memset(out, 0, sizeof *out);
    dec->release_delivered();
    giv_status st = dec->advance(Target::kAccessUnit);
    if (st != GIV_OK) return st;
    dec->ready = false;
    dec->delivered = true;
    out->data = dec->reader.at(dec->ready_data_offset);
    out->size = dec->ready_au.size;
    out->frame = dec->ready_au.frame;
    out->segment = dec->seg.segment_index;
    out->offset = dec->ready_offset;
    out->tier = dec->ready_au.tier;
    out->is_idr = dec->ready_au.idr ? 1 : 0;
    return out->data ? GIV_OK : dec->set_error(GIV_ERR_INTERNAL, "access unit not buffered");
  })
}

giv_status giv_decoder_load_index(giv_decoder* dec, const uint8_t* data, size_t size) {
  if (!dec || (!data && size)) return GIV_ERR_INVALID_ARG;
  if (!dec->have_seq) return dec->report(GIV_ERR_INVALID_ARG, "load_index: no sequence header yet");
  GIV_GUARD(dec, {
    Chunk c;
    std::string message;
    giv_status st = parse_chunk(data, size, 0, dec->settings.max_chunk_size,
                                dec->settings.verify_crc != 0, &c, &message);
    if (st == GIV_ERR_NEED_MORE_DATA)
      return dec->report(GIV_ERR_TRUNCATED, "load_index: data ends inside the INDX chunk");
    if (st != GIV_OK) return dec->report(st, "load_index: " + message);
    if (c.tag != fmt::kTagIndex)
      return dec->report(GIV_ERR_CORRUPT, "load_index: chunk " + tag_name(c.tag) + " is not INDX");
    Charge charge;
    if (!charge.take(&dec->budget, 2 * uint64_t(c.size)))
      return dec->report(GIV_ERR_LIMIT, "load_index: index exceeds max_memory");
    fmt::Index idx;
    st = parse_index(c.payload, c.size, dec->seq, dec->limits, &idx, &message);
    if (st == GIV_OK) st = dec->check_index_against_seen(idx, &message);
    if (st != GIV_OK) return dec->report(st, "load_index: INDX: " + message);
    charge.reset();
    dec->index_charge.reset();
    if (!dec->index_charge.take(&dec->budget, 2 * uint64_t(c.size)))
      return dec->report(GIV_ERR_LIMIT, "load_index: index exceeds max_memory");
    dec->index = std::move(idx);
    dec->index_loaded = true;
    return GIV_OK;
  })
}

giv_status giv_decoder_seek(giv_decoder* dec, uint32_t frame, uint64_t* byte_offset) {
  if (!dec || !byte_offset) return GIV_ERR_INVALID_ARG;
  if (!dec->have_seq) return dec->set_error(GIV_ERR_INVALID_ARG, "seek: no sequence header yet");
  GIV_GUARD(dec, {
    const uint32_t total = dec->total_frames();
    if (total != fmt::kUnknownCount && frame >= total)
      return dec->set_error(GIV_ERR_INVALID_ARG,
                            "seek: frame " + num(frame) + " >= frame_count " + num(total));
    fmt::IndexSegment target{dec->first_segment_offset, 0, 0};
    uint32_t target_index = 0;
    const auto& segs = dec->index_loaded ? dec->index.segments : dec->seen;
    for (size_t i = 0; i < segs.size() && segs[i].first_frame <= frame; ++i) {
      target = segs[i];
      target_index = uint32_t(i);
    }
    dec->reader.reset(target.offset, false);
    dec->sticky = GIV_OK;
    dec->error.clear();
    dec->state = State::kTop;
    dec->ready = false;
    dec->delivered = false;
    dec->current.reset();
    dec->next_segment_index = target_index;
    dec->next_first_frame = target.first_frame;
    dec->active_tier = dec->requested_tier;
    *byte_offset = target.offset;
    return GIV_OK;
  })
}

giv_status giv_decoder_mesh_capacity(giv_decoder* dec, uint32_t tier, uint32_t* max_vertices,
                                     uint32_t* max_triangles) {
  if (!dec || !max_vertices || !max_triangles) return GIV_ERR_INVALID_ARG;
  if (!dec->have_seq || tier >= dec->seq.tiers.size()) return GIV_ERR_INVALID_ARG;
  const uint32_t n = dec->seq.tiers[tier].grid_size;
  *max_vertices = Reconstructor::max_vertices(n);
  *max_triangles = Reconstructor::max_triangles(n);
  return GIV_OK;
}

giv_status giv_decoder_reconstruct(giv_decoder* dec, uint32_t frame, const giv_picture* picture,
                                   giv_mesh* mesh) {
  if (!dec || !picture || !mesh) return GIV_ERR_INVALID_ARG;
  GIV_GUARD(dec, { return dec->reconstruct(frame, picture, mesh); })
}

const char* giv_decoder_last_error(const giv_decoder* dec) {
  return dec ? dec->error.c_str() : "";
}

}  // extern "C"
