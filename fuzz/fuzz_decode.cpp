// Fuzz target (5): full decode of arbitrary files through the C API, as a player would do it:
// probe, push, get_info, every access unit of the selected tier, reconstruction of each frame from
// a picture made of the access unit's bytes, then the random-access path (TAIL, INDX, seek).
// The input is the file itself (no parameter prefix), so .giv files are seeds and crashers replay
// with `giv decode`. Runs twice: CRC checks on (as deployed) and off (to reach the parsers).
// Invariants: never GIV_ERR_INTERNAL, never abort; access units are non-empty, of the selected
// tier, and each segment starts with an IDR; meshes fit the announced capacity and index only
// their own vertices; giv_probe agrees with giv_decoder_get_info.
#include <vector>

#include "api_util.h"

namespace {

constexpr int kMaxAccessUnits = 64;

struct Buffers {
  std::vector<uint8_t> plane[3];
  std::vector<float> positions, normals;
  std::vector<uint32_t> indices;
};

void check_info(const giv_sequence_info& info) {
  FUZZ_CHECK(info.tier_count >= 1 && info.tier_count <= GIV_MAX_TIERS, "tier_count %u",
             info.tier_count);
  FUZZ_CHECK(info.selected_tier < info.tier_count, "selected tier %u", info.selected_tier);
  for (uint32_t t = 0; t < info.tier_count; ++t) {
    FUZZ_CHECK(info.tiers[t].grid_size >= 3 && info.tiers[t].grid_size <= 4096, "grid %u",
               info.tiers[t].grid_size);
    FUZZ_CHECK(info.tiers[t].bit_depth == 8 || info.tiers[t].bit_depth == 10, "depth %u",
               info.tiers[t].bit_depth);
  }
}

void reconstruct(giv_decoder* dec, const giv_sequence_info& info, const giv_access_unit& au,
                 Buffers* b) {
  uint32_t maxv = 0, maxt = 0;
  giv_status st = giv_decoder_mesh_capacity(dec, au.tier, &maxv, &maxt);
  FUZZ_CHECK_STATUS(st, dec);
  if (st != GIV_OK) return;
  const giv_tier_info& ti = info.tiers[au.tier];
  const uint32_t n = ti.grid_size;
  FUZZ_CHECK(maxv >= n * n && maxt >= 2 * (n - 1) * (n - 1), "capacity %u/%u for N %u", maxv,
             maxt, n);
  const size_t bps = ti.bit_depth > 8 ? 2 : 1;
  giv_picture pic;
  std::memset(&pic, 0, sizeof pic);
  for (int c = 0; c < 3; ++c) {
    b->plane[c].resize(size_t(n) * n * bps);
    for (size_t i = 0; i < b->plane[c].size(); ++i)
      b->plane[c][i] = au.data[(i * 3 + size_t(c)) % au.size];
    if (bps == 2)  // keep most 10-bit samples in range so reconstruction runs to the end
      for (size_t i = 1; i < b->plane[c].size(); i += 2) b->plane[c][i] &= (au.frame & 1) ? 0xff : 3;
    pic.planes[c] = b->plane[c].data();
    pic.stride_bytes[c] = size_t(n) * bps;
  }
  pic.width = pic.height = n;
  pic.bit_depth = ti.bit_depth;
  b->positions.resize(size_t(maxv) * 3);
  b->normals.resize(size_t(maxv) * 3);
  b->indices.resize(size_t(maxt) * 3);
  giv_mesh mesh = {b->positions.data(), maxv, b->indices.data(), maxt,
                   (au.frame & 2) ? b->normals.data() : nullptr, 0, 0};
  st = giv_decoder_reconstruct(dec, au.frame, &pic, &mesh);
  FUZZ_CHECK_STATUS(st, dec);
  if (st != GIV_OK) return;
  FUZZ_CHECK(mesh.vertex_count <= maxv && mesh.triangle_count <= maxt, "mesh %u/%u above %u/%u",
             mesh.vertex_count, mesh.triangle_count, maxv, maxt);
  for (uint32_t i = 0; i < 3 * mesh.triangle_count; ++i)
    FUZZ_CHECK(b->indices[i] < mesh.vertex_count, "index %u >= %u", b->indices[i],
               mesh.vertex_count);
}

// Pulls access units until the end, an error or kMaxAccessUnits. Returns the final status.
giv_status drain(giv_decoder* dec, const giv_sequence_info* info, Buffers* b, int* units) {
  uint32_t last_segment = UINT32_MAX;
  for (int i = 0; i < kMaxAccessUnits; ++i) {
    giv_access_unit au;
    const giv_status st = giv_decoder_next_access_unit(dec, &au);
    FUZZ_CHECK_STATUS(st, dec);
    if (st != GIV_OK) return st;
    ++*units;
    FUZZ_CHECK(au.data != nullptr && au.size >= 1, "empty access unit");
    if (info) {
      FUZZ_CHECK(au.tier == info->selected_tier, "tier %u, selected %u", au.tier,
                 info->selected_tier);
      FUZZ_CHECK(info->frame_count == GIV_UNKNOWN_COUNT || au.frame < info->frame_count,
                 "frame %u >= %u", au.frame, info->frame_count);
    }
    if (au.segment != last_segment) FUZZ_CHECK(au.is_idr == 1, "segment %u starts without IDR", au.segment);
    last_segment = au.segment;
    if (info) reconstruct(dec, *info, au, b);
  }
  return GIV_OK;
}

void decode(const uint8_t* data, size_t size, bool verify_crc, Buffers* b) {
  const giv_settings s = giv::fuzz::fuzz_settings(verify_crc);
  giv_decoder* dec = nullptr;
  giv_status st = giv_decoder_create(&s, &dec);
  FUZZ_CHECK(st == GIV_OK && dec, "create failed");
  // Push in pieces of a size derived from the data: results must not depend on it (fuzz_container
  // checks that), but different splits reach different buffering paths.
  const size_t piece = 1 + size_t(giv::fuzz::hash64(data, size < 64 ? size : 64) % 4096);
  for (size_t off = 0; off < size; off += piece) {
    st = giv_decoder_push(dec, data + off, size - off < piece ? size - off : piece, nullptr);
    FUZZ_CHECK_STATUS(st, dec);
    if (st != GIV_OK) break;
  }
  st = giv_decoder_end_of_input(dec);
  FUZZ_CHECK_STATUS(st, dec);
  giv_sequence_info info;
  st = giv_decoder_get_info(dec, &info);
  FUZZ_CHECK_STATUS(st, dec);
  const bool have_info = st == GIV_OK;
  if (have_info) {
    check_info(info);
    giv_sequence_info probed;
    const giv_status ps = giv_probe(data, size, &probed);
    // giv_probe always checks the CRC; with verify_crc = 0 the decoder does not.
    FUZZ_CHECK(ps == GIV_OK || (!verify_crc && ps == GIV_ERR_CORRUPT),
               "get_info OK but probe says %s", giv_status_name(ps));
    FUZZ_CHECK(ps != GIV_OK || (probed.tier_count == info.tier_count &&
                                probed.fps_num == info.fps_num && probed.fps_den == info.fps_den),
               "probe and get_info differ");
    if (info.tier_count > 1) {  // exercise tier switching
      const uint32_t t = uint32_t(size % info.tier_count);
      st = giv_decoder_select_tier(dec, t);
      FUZZ_CHECK_STATUS(st, dec);
      st = giv_decoder_get_info(dec, &info);
      FUZZ_CHECK(st == GIV_OK, "get_info after select_tier");
    }
  }
  int units = 0;
  drain(dec, have_info ? &info : nullptr, b, &units);
  (void)giv_decoder_last_error(dec);

  // Random access: TAIL -> INDX -> seek -> push from the offset.
  uint64_t index_offset = 0;
  if (have_info && size >= 20 &&
      giv_read_tail(data + size - 20, 20, &index_offset) == GIV_OK && index_offset != GIV_NO_INDEX &&
      index_offset < size) {
    giv_decoder* d2 = nullptr;
    FUZZ_CHECK(giv_decoder_create(&s, &d2) == GIV_OK, "create");
    st = giv_decoder_push(d2, data, size < 4096 ? size : 4096, nullptr);
    giv_sequence_info i2;
    if (st == GIV_OK && giv_decoder_get_info(d2, &i2) == GIV_OK) {
      st = giv_decoder_load_index(d2, data + index_offset, size - size_t(index_offset));
      FUZZ_CHECK_STATUS(st, d2);
      if (st == GIV_OK && giv_decoder_get_info(d2, &i2) == GIV_OK && i2.frame_count != 0 &&
          i2.frame_count != GIV_UNKNOWN_COUNT) {
        const uint32_t frames[2] = {uint32_t(size % i2.frame_count), i2.frame_count - 1};
        for (uint32_t f : frames) {
          uint64_t off = 0;
          st = giv_decoder_seek(d2, f, &off);
          FUZZ_CHECK(st == GIV_OK || st == GIV_ERR_INVALID_ARG || st == GIV_ERR_CORRUPT,
                     "seek: %s", giv_status_name(st));
          if (st != GIV_OK || off >= size) continue;
          st = giv_decoder_push(d2, data + off, size - size_t(off), nullptr);
          FUZZ_CHECK_STATUS(st, d2);
          if (st == GIV_OK) st = giv_decoder_end_of_input(d2);
          giv_access_unit au;
          st = giv_decoder_next_access_unit(d2, &au);
          FUZZ_CHECK_STATUS(st, d2);
          if (st == GIV_OK) FUZZ_CHECK(au.is_idr == 1, "first access unit after seek is not IDR");
        }
      }
    }
    giv_decoder_destroy(&d2);
    FUZZ_CHECK(d2 == nullptr, "destroy must clear the pointer");
  }
  giv_decoder_destroy(&dec);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Buffers b;
  decode(data, size, true, &b);
  decode(data, size, false, &b);
  return 0;
}
