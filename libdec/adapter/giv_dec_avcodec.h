/* giv_dec_avcodec: optional adapter that decodes GIV access units with libavcodec's H.264 decoder.
 * It is a separate library (giv_dec_avcodec); the core giv_dec never links libavcodec.
 *
 * Two layers:
 *  - giv_avc_*: an H.264 decoder. Send each access unit from giv_decoder_next_access_unit, receive
 *    decoded pictures as giv_picture (zero-copy views into libavcodec's frame), flush at the end or
 *    before a seek.
 *  - giv_avc_file_*: "file bytes in, meshes out" for tools and tests: open a whole .giv file in
 *    memory or on disk, pick a tier, iterate the reconstructed meshes in presentation order.
 * Same rules as libdec: no exceptions or aborts escape; every call returns a giv_status. */
#ifndef GIV_DEC_AVCODEC_H
#define GIV_DEC_AVCODEC_H

#include <stddef.h>
#include <stdint.h>

#include "giv/giv_dec.h"

#ifdef __cplusplus
extern "C" {
#endif

/* ---- H.264 decoder ------------------------------------------------------------------------- */

typedef struct giv_avc_decoder giv_avc_decoder;

/* Creates an H.264 decoder. threads <= 1: one thread (no frame-threading delay, deterministic);
 * threads > 1: libavcodec slice/frame threads (pictures then come out a few access units later). */
GIV_NODISCARD giv_status giv_avc_create(int threads, giv_avc_decoder** out);
/* Frees the decoder and sets *dec to NULL. Accepts NULL and a pointer to NULL. */
void giv_avc_destroy(giv_avc_decoder** dec);

/* Bounds the pictures the decoder accepts to width x height samples (0, 0: no bound beyond
 * libavcodec's). Call it with the tier's grid_size before sending access units of a stream that
 * may be hostile: a sequence parameter set announcing a larger picture then fails at once
 * (giv_avc_send or giv_avc_receive return GIV_ERR_CORRUPT) instead of allocating for it, and a
 * picture of another size than the bound is refused by giv_avc_receive (GIV_ERR_CORRUPT). */
GIV_NODISCARD giv_status giv_avc_set_picture_size(giv_avc_decoder* dec, uint32_t width,
                                                  uint32_t height);

/* Sends one access unit (Annex B bytes; copied). frame is carried to the picture it decodes to.
 * GIV_ERR_CORRUPT: libavcodec rejected the bytes (the decoder stays usable; send the next IDR). */
GIV_NODISCARD giv_status giv_avc_send(giv_avc_decoder* dec, const uint8_t* data, size_t size,
                                      uint32_t frame);

/* Next decoded picture, if any. *picture points into the decoder's frame: valid until the next
 * call on dec. Returns GIV_OK, GIV_ERR_NEED_MORE_DATA (send more), or GIV_END_OF_STREAM after
 * giv_avc_flush once every picture was returned (the decoder is then ready for new access units,
 * e.g. from a new segment or after a seek). GIV_ERR_UNSUPPORTED: not a 4:4:4 8/10-bit picture. */
GIV_NODISCARD giv_status giv_avc_receive(giv_avc_decoder* dec, giv_picture* picture,
                                         uint32_t* frame);

/* End of the stream: pictures still inside the decoder come out of giv_avc_receive, then
 * GIV_END_OF_STREAM. */
GIV_NODISCARD giv_status giv_avc_flush(giv_avc_decoder* dec);
/* Drops everything inside the decoder (seek): the next access unit sent must be an IDR. */
void giv_avc_reset(giv_avc_decoder* dec);

/* ---- Convenience: a whole file to meshes ---------------------------------------------------- */

typedef struct giv_avc_file giv_avc_file;

/* A reconstructed frame; arrays owned by the giv_avc_file, valid until the next call on it. */
typedef struct giv_avc_mesh {
  uint32_t frame;
  const float* positions; /* 3 * vertex_count */
  uint32_t vertex_count;
  const uint32_t* indices; /* 3 * triangle_count, counter-clockwise */
  uint32_t triangle_count;
} giv_avc_mesh;

/* Opens the bytes of a .giv file (copied) / a file on disk, decoding tier `tier`.
 * settings may be NULL (libdec defaults). On failure *out is NULL; giv_avc_open_error() says why.
 */
GIV_NODISCARD giv_status giv_avc_file_open_memory(const uint8_t* data, size_t size, uint32_t tier,
                                                  const giv_settings* settings, giv_avc_file** out);
GIV_NODISCARD giv_status giv_avc_file_open_path(const char* path, uint32_t tier,
                                                const giv_settings* settings, giv_avc_file** out);
/* Message of the last failed open on this thread ("" if none). */
const char* giv_avc_open_error(void);
void giv_avc_file_close(giv_avc_file** file);

GIV_NODISCARD giv_status giv_avc_file_info(giv_avc_file* file, giv_sequence_info* info);
/* Next mesh in presentation order; GIV_END_OF_STREAM after the last one. */
GIV_NODISCARD giv_status giv_avc_file_next(giv_avc_file* file, giv_avc_mesh* mesh);
/* Last error on file (libdec's or libavcodec's), "" if none. Never NULL. */
const char* giv_avc_file_error(const giv_avc_file* file);

#ifdef __cplusplus
}
#endif

#endif /* GIV_DEC_AVCODEC_H */
