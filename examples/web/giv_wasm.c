/* Thin WebAssembly binding of libdec's C API (giv/giv_dec.h) for the web player.
 *
 * JavaScript cannot read C structs portably, so each struct the C API fills is flattened here into
 * a uint32 array the caller passes (a view of WebAssembly memory). Every function returns the
 * giv_status of the libdec call it wraps; nothing is added to libdec itself. Built by
 * examples/web/CMakeLists.txt with emscripten from libdec's own sources (no fork). */
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "giv/giv_dec.h"

#define GW_EXPORT __attribute__((used, visibility("default")))

#ifdef __cplusplus
extern "C" {
#endif

GW_EXPORT void* gw_malloc(uint32_t n) {
  return malloc(n ? n : 1);
}
GW_EXPORT void gw_free(void* p) {
  free(p);
}
GW_EXPORT const char* gw_status_name(int st) {
  return giv_status_name((giv_status)st);
}

GW_EXPORT giv_decoder* gw_create(void) {
  giv_settings s;
  giv_default_settings(&s);
  giv_decoder* dec = NULL;
  return giv_decoder_create(&s, &dec) == GIV_OK ? dec : NULL;
}
GW_EXPORT void gw_destroy(giv_decoder* dec) {
  giv_decoder_destroy(&dec);
}
GW_EXPORT const char* gw_last_error(const giv_decoder* dec) {
  return giv_decoder_last_error(dec);
}
GW_EXPORT int gw_push(giv_decoder* dec, const uint8_t* data, uint32_t size) {
  return giv_decoder_push(dec, data, size, NULL);
}
GW_EXPORT int gw_end_of_input(giv_decoder* dec) {
  return giv_decoder_end_of_input(dec);
}

/* out[0..9]: version_major, version_minor, tier_count, quant_mode, fps_num, fps_den, frame_count,
 * known_segment_count, known_frame_count, index_loaded; then per tier t:
 * out[10 + 4t ..]: grid_size, bit_depth, profile_idc, chroma_format. 10 + 4 * 8 = 42 words. */
GW_EXPORT int gw_get_info(giv_decoder* dec, uint32_t* out) {
  giv_sequence_info i;
  giv_status st = giv_decoder_get_info(dec, &i);
  if (st != GIV_OK) return st;
  const uint32_t head[10] = {i.version_major,     i.version_minor,
                             i.tier_count,        i.quant_mode,
                             i.fps_num,           i.fps_den,
                             i.frame_count,       i.known_segment_count,
                             i.known_frame_count, (uint32_t)i.index_loaded};
  for (int k = 0; k < 10; ++k) out[k] = head[k];
  for (int t = 0; t < GIV_MAX_TIERS; ++t) {
    out[10 + 4 * t] = i.tiers[t].grid_size;
    out[11 + 4 * t] = i.tiers[t].bit_depth;
    out[12 + 4 * t] = i.tiers[t].profile_idc;
    out[13 + 4 * t] = i.tiers[t].chroma_format;
  }
  return GIV_OK;
}

/* out: offset low, offset high, first_frame, frame_count. */
GW_EXPORT int gw_get_segment(giv_decoder* dec, uint32_t i, uint32_t* out) {
  giv_segment_info s;
  giv_status st = giv_decoder_get_segment(dec, i, &s);
  if (st != GIV_OK) return st;
  out[0] = (uint32_t)s.offset;
  out[1] = (uint32_t)(s.offset >> 32);
  out[2] = s.first_frame;
  out[3] = s.frame_count;
  return GIV_OK;
}

GW_EXPORT int gw_select_tier(giv_decoder* dec, uint32_t tier) {
  return giv_decoder_select_tier(dec, tier);
}

/* out: data pointer, size, frame, segment, offset low, offset high, tier, is_idr. */
GW_EXPORT int gw_next_access_unit(giv_decoder* dec, uint32_t* out) {
  giv_access_unit au;
  giv_status st = giv_decoder_next_access_unit(dec, &au);
  if (st != GIV_OK) return st;
  out[0] = (uint32_t)(uintptr_t)au.data;
  out[1] = (uint32_t)au.size;
  out[2] = au.frame;
  out[3] = au.segment;
  out[4] = (uint32_t)au.offset;
  out[5] = (uint32_t)(au.offset >> 32);
  out[6] = au.tier;
  out[7] = au.is_idr;
  return GIV_OK;
}

/* out: index offset low, high (both 0xFFFFFFFF: no index). */
GW_EXPORT int gw_read_tail(const uint8_t* data, uint32_t size, uint32_t* out) {
  uint64_t off = 0;
  giv_status st = giv_read_tail(data, size, &off);
  if (st != GIV_OK) return st;
  out[0] = (uint32_t)off;
  out[1] = (uint32_t)(off >> 32);
  return GIV_OK;
}
GW_EXPORT int gw_load_index(giv_decoder* dec, const uint8_t* data, uint32_t size) {
  return giv_decoder_load_index(dec, data, size);
}
/* out: byte offset low, high. */
GW_EXPORT int gw_seek(giv_decoder* dec, uint32_t frame, uint32_t* out) {
  uint64_t off = 0;
  giv_status st = giv_decoder_seek(dec, frame, &off);
  if (st != GIV_OK) return st;
  out[0] = (uint32_t)off;
  out[1] = (uint32_t)(off >> 32);
  return GIV_OK;
}

/* out: max_vertices, max_triangles. */
GW_EXPORT int gw_mesh_capacity(giv_decoder* dec, uint32_t tier, uint32_t* out) {
  return giv_decoder_mesh_capacity(dec, tier, &out[0], &out[1]);
}

/* io[0..2]: plane pointers, io[3..5]: strides in bytes, io[6]: width, io[7]: height, io[8]: bits,
 * io[9]: positions, io[10]: vertex capacity, io[11]: indices, io[12]: triangle capacity,
 * io[13]: normals (0: none). On GIV_OK io[14] = vertex_count, io[15] = triangle_count. */
GW_EXPORT int gw_reconstruct(giv_decoder* dec, uint32_t frame, uint32_t* io) {
  giv_picture pic;
  memset(&pic, 0, sizeof pic);
  for (int c = 0; c < 3; ++c) {
    pic.planes[c] = (const void*)(uintptr_t)io[c];
    pic.stride_bytes[c] = io[3 + c];
  }
  pic.width = io[6];
  pic.height = io[7];
  pic.bit_depth = (uint8_t)io[8];
  giv_mesh mesh = {(float*)(uintptr_t)io[9],
                   io[10],
                   (uint32_t*)(uintptr_t)io[11],
                   io[12],
                   (float*)(uintptr_t)io[13],
                   0,
                   0};
  giv_status st = giv_decoder_reconstruct(dec, frame, &pic, &mesh);
  io[14] = mesh.vertex_count;
  io[15] = mesh.triangle_count;
  return st;
}

#ifdef __cplusplus
}
#endif
