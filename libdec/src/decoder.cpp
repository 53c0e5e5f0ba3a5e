// The C API (giv/giv_dec.h): argument checks, settings, probe/tail helpers and the exception
// boundary; parsing lives in stream.cpp. Every exported function catches all exceptions.
#include <cstring>
#include <new>
#include <string>

#include "bytes.h"
#include "container.h"
#include "crc32c.h"
#include "decoder_state.h"
#include "format.h"
#include "giv/giv_dec.h"
#include "metadata.h"
#include "reconstruct.h"

using namespace giv;
using namespace giv::dec;
using namespace giv::dec::stream;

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
