// Inspection and recovery entry points of the C API (giv_decoder_get_frame_info,
// giv_decoder_resync, giv_find_segment) and the check of index entries against the access units
// read: what the tools need to report on a file and to resume after damage, through libdec.
#include <cstring>
#include <new>
#include <string>

#include "bytes.h"
#include "container.h"
#include "decoder_state.h"
#include "format.h"
#include "giv/giv_dec.h"

using namespace giv;
using namespace giv::dec;
using namespace giv::dec::stream;

namespace giv::dec::stream {

giv_status DecoderState::check_index_entry(const Chunk& c, const AccessUnitHeader& au) {
  if (!index_loaded || seg.segment_index >= index.segments.size()) return GIV_OK;
  // Start of each segment's entries (tier-major, then access units in file order). Rebuilt when
  // the index is replaced: a new index's entries never share the live one's buffer.
  const size_t tiers = index.tier_count;
  if (index_base_of != index.entries.data() || index_base.size() != index.segments.size()) {
    if (!index_base_charge.take(&budget, index.segments.size() * sizeof(uint64_t)))
      return chunk_error(c, GIV_ERR_LIMIT, "index table exceeds max_memory");
    index_base.assign(index.segments.size(), 0);
    uint64_t at = 0;
    for (size_t s = 0; s < index.segments.size(); ++s) {
      index_base[s] = at;
      at += uint64_t(tiers) * index.segments[s].frame_count;
    }
    index_base_of = index.entries.data();
  }
  const uint64_t k =
      index_base[seg.segment_index] + uint64_t(au.tier) * seg.frame_count + unit_index;
  if (k >= index.entries.size()) return GIV_OK;  // parse_index checked the size: not reached
  const uint32_t entry = index.entries[k];
  const uint64_t relative = c.offset - seg_offset;
  if ((entry & ~fmt::kIndexIdrBit) != relative || ((entry & fmt::kIndexIdrBit) != 0) != au.idr)
    return chunk_error(c, GIV_ERR_CORRUPT,
                       "segment " + num(seg.segment_index) + " tier " + num(au.tier) +
                           " access unit " + num(unit_index) + " does not match the index (" +
                           "entry offset " + num(entry & ~fmt::kIndexIdrBit) +
                           ((entry & fmt::kIndexIdrBit) ? ", IDR" : ", not IDR") +
                           "; the chunk is at +" + num(relative) +
                           (au.idr ? ", IDR" : ", not IDR") + ")");
  return GIV_OK;
}

}  // namespace giv::dec::stream

extern "C" {

giv_status giv_decoder_get_frame_info(giv_decoder* dec, uint32_t frame, giv_frame_info* out) {
  if (!dec || !out) return GIV_ERR_INVALID_ARG;
  try {
    std::memset(out, 0, sizeof *out);
    for (auto it = dec->cache.rbegin(); it != dec->cache.rend(); ++it) {
      const SegmentMeta& m = **it;
      const fmt::SegmentHeader& h = m.header;
      if (frame < h.first_frame || frame - h.first_frame >= h.frame_count) continue;
      if (!m.layout || frame - h.first_frame >= m.records.size()) break;
      const fmt::FrameRecord& r = m.records[frame - h.first_frame];
      const fmt::Layout& l = m.layout->layout;
      out->frame = frame;
      out->segment = h.segment_index;
      out->first_frame = h.first_frame;
      out->frame_count = h.frame_count;
      out->segment_offset = m.offset;
      out->layout_id = l.id;
      out->flags = r.flags;
      std::memcpy(out->origin, r.origin, sizeof out->origin);
      out->extent = r.extent;
      out->genus = l.genus;
      out->node_count = l.node_count;
      out->path_count = uint32_t(l.paths.size());
      out->tier_count = uint8_t(l.tiers.size() < GIV_MAX_TIERS ? l.tiers.size() : GIV_MAX_TIERS);
      std::string uses;  // per path: how often it occurs in a tier (0, 1, 2 = at most "2 or more")
      for (uint32_t t = 0; t < out->tier_count; ++t) {
        const auto& segs = l.tiers[t].segments;
        uses.assign(l.paths.size(), 0);
        for (const auto& s : segs)
          if (s.path < uses.size() && uses[s.path] < 2) ++uses[s.path];
        uint32_t open = 0;
        for (const auto& s : segs) open += s.path < uses.size() && uses[s.path] == 1;
        out->boundary_segments[t] = uint32_t(segs.size());
        out->open_segments[t] = open;
      }
      return GIV_OK;
    }
    return dec->report(GIV_ERR_INVALID_ARG,
                       "get_frame_info: frame " + num(frame) + " is not in the cached segments");
  } catch (...) {
    return GIV_ERR_OUT_OF_MEMORY;
  }
}

giv_status giv_decoder_resync(giv_decoder* dec, uint64_t byte_offset) {
  if (!dec) return GIV_ERR_INVALID_ARG;
  if (!dec->have_seq) return dec->report(GIV_ERR_INVALID_ARG, "resync: no sequence header yet");
  if (byte_offset < dec->first_segment_offset)
    return dec->report(GIV_ERR_INVALID_ARG, "resync: byte " + num(byte_offset) +
                                                " is before the first segment (byte " +
                                                num(dec->first_segment_offset) + ")");
  try {
    dec->reader.reset(byte_offset, false);
    dec->sticky = GIV_OK;
    dec->error.clear();
    dec->state = State::kTop;
    dec->ready = false;
    dec->delivered = false;
    dec->current.reset();
    dec->active_tier = dec->requested_tier;
    dec->resync_pending = true;
    return GIV_OK;
  } catch (...) {
    return GIV_ERR_OUT_OF_MEMORY;
  }
}

giv_status giv_find_segment(const uint8_t* data, size_t size, size_t* pos) {
  if (!pos || (!data && size)) return GIV_ERR_INVALID_ARG;
  // A SEGM payload is kSegmentHeaderSize bytes in 1.0; later minor versions may append fields.
  constexpr uint32_t kMaxSegmentPayload = 4096;
  constexpr size_t kMinChunk = fmt::kChunkOverhead + fmt::kSegmentHeaderSize;
  for (size_t i = 0; size >= kMinChunk && i <= size - kMinChunk; ++i) {
    if (data[i] != 'S' || std::memcmp(data + i, "SEGM", 4) != 0) continue;
    const uint32_t n = load_u32(data + i + 4);
    if (n < fmt::kSegmentHeaderSize || n > kMaxSegmentPayload) continue;
    if (size - i - fmt::kChunkOverhead < n) {
      *pos = i;  // a candidate running past the data: read on and scan again from here
      return GIV_ERR_NEED_MORE_DATA;
    }
    Chunk c;
    std::string message;
    if (parse_chunk(data + i, fmt::kChunkOverhead + n, i, kMaxSegmentPayload, true, &c, &message) ==
        GIV_OK) {
      *pos = i;
      return GIV_OK;
    }
  }
  *pos = size >= kMinChunk ? size - kMinChunk + 1 : 0;  // positions not examined yet
  return GIV_ERR_NEED_MORE_DATA;
}

}  // extern "C"
