// The stream state machine: file header, chunk order, per-segment checks, the segment metadata
// cache, the index, and reconstruction through a cached Reconstructor (spec/container.md,
// spec/segment.md).
#include <algorithm>
#include <cstring>
#include <new>

#include "bytes.h"
#include "decoder_state.h"

namespace giv::dec::stream {
namespace {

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

}  // namespace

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

giv_status DecoderState::advance(Target target) {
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

giv_status DecoderState::on_end() {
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

giv_status DecoderState::on_chunk(const Chunk& c) {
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

giv_status DecoderState::on_sequence_header(const Chunk& c) {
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

giv_status DecoderState::on_segment_header(const Chunk& c) {
  if (state != State::kTop)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       state == State::kTail ? "SEGM after INDX"
                                             : "SEGM inside segment " + num(seg.segment_index));
  std::string message;
  fmt::SegmentHeader h;
  giv_status st = parse_segment_header(c.payload, c.size, file.minor, &h, &message);
  if (st != GIV_OK) return chunk_error(c, st, message);
  if (resync_pending) {  // giv_decoder_resync: continue from whichever segment is here
    next_segment_index = h.segment_index;
    next_first_frame = h.first_frame;
    resync_pending = false;
  }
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

giv_status DecoderState::on_layout(const Chunk& c) {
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

giv_status DecoderState::on_frame_records(const Chunk& c) {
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

giv_status DecoderState::on_access_unit(const Chunk& c) {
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
  st = check_index_entry(c, au);
  if (st != GIV_OK) return st;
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

giv_status DecoderState::check_index_against_seen(const fmt::Index& idx,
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

giv_status DecoderState::on_index(const Chunk& c) {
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

giv_status DecoderState::on_tail(const Chunk& c) {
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

giv_status DecoderState::push(const uint8_t* data, size_t size, size_t* consumed) {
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

giv_status DecoderState::reconstruct(uint32_t frame, const giv_picture* picture, giv_mesh* mesh) {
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

}  // namespace giv::dec::stream
