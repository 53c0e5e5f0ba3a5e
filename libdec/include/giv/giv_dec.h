/* GIV decoder: public C API (C99-compatible).
 *
 * libdec parses a GIV file (spec/README.md): the container, the sequence, segment and layout
 * metadata, and the per-frame records. It hands out the H.264 access units of one resolution tier
 * for the caller's H.264 decoder (hardware, platform or the optional giv_dec_avcodec adapter) and
 * turns each decoded picture back into a watertight triangle mesh written into caller buffers.
 *
 * Threading: a giv_decoder is not thread-safe; use one per thread. Distinct decoders are
 * independent. No function aborts, throws or reads outside the bytes it is given, on any input.
 *
 * Ownership: the decoder copies the bytes pushed into it (the caller may reuse its buffer at
 * once). Pointers it returns (giv_access_unit.data, giv_decoder_last_error) point into the decoder
 * and stay valid until the next call on that decoder. Pictures and mesh buffers belong to the
 * caller: the decoder reads the planes and writes the mesh during giv_decoder_reconstruct only.
 * Memory the decoder holds is bounded by giv_settings.max_memory; errors never leak it.
 *
 * Streaming with bounded memory: pass a `consumed` pointer to giv_decoder_push; it takes at most
 * one chunk, and the caller pushes the rest after draining next_access_unit (see push below).
 *
 * The decode loop (error handling shortened):
 * @code
 *   giv_settings s;
 *   giv_default_settings(&s);             // limits are on by default
 *   giv_decoder* dec = NULL;
 *   if (giv_decoder_create(&s, &dec) != GIV_OK) return;
 *   giv_sequence_info info;
 *   giv_status st;
 *   while ((st = giv_decoder_get_info(dec, &info)) == GIV_ERR_NEED_MORE_DATA)
 *     if (!read_and_push(dec)) break;     // giv_decoder_push(dec, buf, n, NULL) or end_of_input
 *   giv_decoder_select_tier(dec, 0);      // optional; default = first tier within the limits
 *   uint32_t max_v, max_t;
 *   giv_decoder_mesh_capacity(dec, 0, &max_v, &max_t);
 *   // allocate positions[3 * max_v], indices[3 * max_t] (e.g. mapped GPU buffers)
 *   for (;;) {
 *     giv_access_unit au;
 *     st = giv_decoder_next_access_unit(dec, &au);
 *     if (st == GIV_ERR_NEED_MORE_DATA) {    // push more bytes, or declare the end
 *       size_t n = read_file(buf, sizeof buf);
 *       if (n == 0) giv_decoder_end_of_input(dec);
 *       else giv_decoder_push(dec, buf, n, NULL);
 *       continue;
 *     }
 *     if (st == GIV_END_OF_STREAM) break;    // then drain the H.264 decoder as below
 *     if (st != GIV_OK) { puts(giv_decoder_last_error(dec)); break; }
 *     h264_send(au.data, au.size, au.frame);  // au.data is valid until the next call on dec
 *     while (h264_receive(&pic, &frame)) {    // pictures may come out later, in any order
 *       giv_mesh mesh = {positions, max_v, indices, max_t, NULL, 0, 0};
 *       if (giv_decoder_reconstruct(dec, frame, &pic, &mesh) == GIV_OK)
 *         draw(positions, mesh.vertex_count, indices, mesh.triangle_count);
 *     }
 *   }
 *   giv_decoder_destroy(&dec);              // sets dec to NULL
 * @endcode
 *
 * Random access into a file on disk (e.g. served by HTTP range requests):
 * @code
 *   // 1. push the first bytes and get_info (or giv_probe them without a decoder)
 *   // 2. read the last 20 bytes: giv_read_tail(last, 20, &index_offset)
 *   // 3. if index_offset != GIV_NO_INDEX: read [index_offset, file end) and
 *   //    giv_decoder_load_index(dec, bytes, n)
 *   // 4. giv_decoder_seek(dec, frame, &offset); flush the H.264 decoder; push bytes from offset;
 *   //    access units restart at the IDR of the segment holding frame: decode and discard
 *   //    frames before the wanted one.
 * @endcode
 * Without an index, seek uses the segments seen so far (giv_decoder_get_segment).
 */
#ifndef GIV_DEC_H
#define GIV_DEC_H

#include <stddef.h>
#include <stdint.h>

#if defined(_WIN32) && !defined(GIV_DEC_STATIC)
#if defined(GIV_DEC_BUILDING)
#define GIV_API __declspec(dllexport)
#else
#define GIV_API __declspec(dllimport)
#endif
#elif defined(__GNUC__)
#define GIV_API __attribute__((visibility("default")))
#else
#define GIV_API
#endif

#if defined(__GNUC__)
#define GIV_NODISCARD __attribute__((warn_unused_result))
#else
#define GIV_NODISCARD
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* Every libdec call returns one of these. Codes are stable; new ones are only ever appended. */
typedef enum giv_status {
  GIV_OK = 0,
  GIV_ERR_INVALID_ARG = -1,    /* caller error: null pointer, bad tier, wrong buffer size */
  GIV_ERR_NEED_MORE_DATA = -2, /* not an error: push more bytes, then call again */
  GIV_ERR_TRUNCATED = -3,      /* the input ended inside a structure (after end of input) */
  GIV_ERR_CORRUPT = -4,        /* CRC mismatch, reserved bit set, inconsistent field */
  GIV_ERR_UNSUPPORTED = -5,    /* newer major version, unknown critical chunk or feature */
  GIV_ERR_LIMIT = -6,          /* a configured or format limit would be exceeded */
  GIV_ERR_OUT_OF_MEMORY = -7,  /* an allocation failed */
  GIV_ERR_INTERNAL = -8,       /* a libdec invariant broke: a bug, please report */
  GIV_END_OF_STREAM = 1        /* not an error: no more access units / frames */
} giv_status;

/* ---- Versions and limits ------------------------------------------------------------------ */

/* ABI version of this header: major << 16 | minor. The library rejects settings made with a
 * header of another major version (GIV_ERR_INVALID_ARG), so a header/library mismatch is caught. */
#define GIV_DEC_ABI_VERSION 0x00010000u
/* Bitstream version this library reads: major 1, any minor. */
#define GIV_FORMAT_VERSION_MAJOR 1
#define GIV_FORMAT_VERSION_MINOR 0

#define GIV_MAX_TIERS 8
#define GIV_UNKNOWN_COUNT 0xFFFFFFFFu /* frame_count of a live stream (not known yet) */
#define GIV_NO_INDEX UINT64_MAX       /* giv_read_tail: the file carries no INDX/TAIL */

/* Static name of a status code ("GIV_ERR_CORRUPT", ...). Never NULL. */
GIV_API const char* giv_status_name(giv_status status);

/* ---- Settings ---------------------------------------------------------------------------------
 */

/* Decoder settings. Always initialise with giv_default_settings(), then change fields.
 * Limits guard against hostile input; exceeding one gives GIV_ERR_LIMIT. 0 means "no limit
 * beyond the format's own" (spec/limits.md). */
typedef struct giv_settings {
  uint32_t struct_size;       /* sizeof(giv_settings), set by giv_default_settings */
  uint32_t abi_version;       /* GIV_DEC_ABI_VERSION, set by giv_default_settings */
  uint64_t max_memory;        /* bytes the decoder may hold in total; default 256 MiB. Counts input
                                 buffering, metadata, index and reconstruction tables; not the
                                 caller's mesh buffers */
  uint32_t max_grid_size;     /* largest tier grid N a decoder will select; default 2048 */
  uint32_t max_frames;        /* largest frame count of a sequence; default 1 << 22 */
  uint32_t max_chunk_size;    /* largest chunk payload in bytes; default 64 MiB (format: 256 MiB) */
  uint32_t max_metadata_size; /* largest decompressed LAYT or FREC body; default 16 MiB */
  int32_t verify_crc;         /* 1 (default): check every chunk CRC-32C; 0: skip the check */
  uint32_t max_cached_segments; /* segment metadata kept for giv_decoder_reconstruct; default 8 */
  uint8_t reserved[32];         /* zero; room for new fields without breaking the ABI */
} giv_settings;

/* Fills s with the library defaults for this header's version. Do not call directly; use
 * giv_default_settings. */
GIV_API void giv_default_settings_abi(giv_settings* s, uint32_t struct_size, uint32_t abi_version);

/* Initialises s to the defaults, recording this header's ABI version and struct size. */
static inline void giv_default_settings(giv_settings* s) {
  giv_default_settings_abi(s, (uint32_t)sizeof(giv_settings), GIV_DEC_ABI_VERSION);
}

/* ---- Sequence information ----------------------------------------------------------------------
 */

typedef struct giv_tier_info {
  uint32_t grid_size;    /* N: the picture is N x N, the mesh has at most N*N vertices */
  uint8_t bit_depth;     /* 8 or 10: sample bits of the geometry image */
  uint8_t profile_idc;   /* H.264 profile_idc (244: High 4:4:4 Predictive) */
  uint8_t chroma_format; /* 3: 4:4:4 */
  uint8_t reserved[5];
} giv_tier_info;

typedef struct giv_sequence_info {
  uint8_t version_major, version_minor; /* of the file */
  uint8_t tier_count;                   /* 1..GIV_MAX_TIERS */
  uint8_t quant_mode;                   /* 0: uniform */
  uint32_t fps_num, fps_den;            /* frame rate fps_num / fps_den */
  uint32_t frame_count;                 /* GIV_UNKNOWN_COUNT: live or not known yet */
  uint32_t known_segment_count;         /* segments whose file offset is known (index or parsed) */
  uint32_t known_frame_count;           /* frames covered by those segments */
  int32_t index_loaded;                 /* 1 when an INDX was read (in stream or load_index) */
  uint32_t selected_tier;               /* tier whose access units are returned */
  giv_tier_info tiers[GIV_MAX_TIERS];
  uint8_t reserved[32];
} giv_sequence_info;

typedef struct giv_segment_info {
  uint64_t offset; /* file offset of the segment's SEGM chunk: push from here after seek */
  uint32_t first_frame;
  uint32_t frame_count;
} giv_segment_info;

/* Parses the file header and sequence header at the start of data without a decoder.
 * GIV_ERR_NEED_MORE_DATA when size does not cover them yet (they take 8 + 28 + 8 * tiers bytes). */
GIV_API GIV_NODISCARD giv_status giv_probe(const uint8_t* data, size_t size,
                                           giv_sequence_info* out);

/* Reads the TAIL chunk from the last bytes of a file (data = the file's last size >= 20 bytes).
 * *index_offset = file offset of the INDX chunk, or GIV_NO_INDEX if the file ends with another
 * chunk (a live recording). GIV_ERR_NEED_MORE_DATA if size < 20; GIV_ERR_CORRUPT for a damaged
 * TAIL. */
GIV_API GIV_NODISCARD giv_status giv_read_tail(const uint8_t* data, size_t size,
                                               uint64_t* index_offset);

/* ---- Decoder ------------------------------------------------------------------------------------
 */

typedef struct giv_decoder giv_decoder;

/* Creates a decoder. settings may be NULL for the defaults. On failure *out is NULL. */
GIV_API GIV_NODISCARD giv_status giv_decoder_create(const giv_settings* settings,
                                                    giv_decoder** out);
/* Frees the decoder and sets *dec to NULL. Accepts NULL and a pointer to NULL. */
GIV_API void giv_decoder_destroy(giv_decoder** dec);

/* Gives the decoder the next bytes of the file, in pieces of any size: results never depend on
 * how the input was split. The decoder copies what it takes; data may be reused on return.
 * push only buffers (and parses the file and sequence headers); the chunks are parsed by
 * giv_decoder_next_access_unit, so settings such as the tier apply the same however bytes came.
 * - consumed == NULL: every byte is taken (buffering is then bounded by max_memory only).
 * - consumed != NULL: bytes are taken only until the chunk being read is complete, so at most one
 *   chunk is buffered (<= max_chunk_size + 12 bytes). *consumed says how many were taken; call
 *   giv_decoder_next_access_unit until GIV_ERR_NEED_MORE_DATA, then push the rest.
 * Returns GIV_OK or the (sticky) error of the headers or of earlier parsing. */
GIV_API GIV_NODISCARD giv_status giv_decoder_push(giv_decoder* dec, const uint8_t* data,
                                                  size_t size, size_t* consumed);
/* Declares that no byte follows: incomplete structures now give GIV_ERR_TRUNCATED. */
GIV_API GIV_NODISCARD giv_status giv_decoder_end_of_input(giv_decoder* dec);

/* Sequence information once the sequence header is parsed; NEED_MORE_DATA before that. */
GIV_API GIV_NODISCARD giv_status giv_decoder_get_info(giv_decoder* dec, giv_sequence_info* out);
/* Offset and frames of known segment i < known_segment_count. */
GIV_API GIV_NODISCARD giv_status giv_decoder_get_segment(giv_decoder* dec, uint32_t i,
                                                         giv_segment_info* out);

/* Selects the tier whose access units are returned (default: the first tier, in sequence-header
 * order, with grid_size <= max_grid_size). It applies from the next SEGM that
 * giv_decoder_next_access_unit parses (so at once if called before the first access unit, or
 * right after a seek); that segment's first access unit is an IDR: flush the H.264 decoder then.
 * GIV_ERR_INVALID_ARG: no such tier; GIV_ERR_LIMIT: its grid exceeds max_grid_size. */
GIV_API GIV_NODISCARD giv_status giv_decoder_select_tier(giv_decoder* dec, uint32_t tier);

typedef struct giv_access_unit {
  const uint8_t* data; /* H.264 Annex B bytes of one access unit; valid until the next call on
                          this decoder. Never NULL on GIV_OK. */
  size_t size;         /* >= 1 */
  uint32_t frame;      /* presentation index of the frame it codes */
  uint32_t segment;    /* segment_index */
  uint64_t offset;     /* file offset of its VIDU chunk */
  uint8_t tier;
  uint8_t is_idr; /* 1: random access point (always for a segment's first) */
  uint8_t reserved[6];
} giv_access_unit;

/* Next access unit of the selected tier in decode order (VIDU chunks of the other tiers are
 * skipped, after their CRC check). GIV_ERR_NEED_MORE_DATA: push bytes (or end_of_input) and call
 * again. GIV_END_OF_STREAM: the stream ended cleanly. Errors are sticky until giv_decoder_seek. */
GIV_API GIV_NODISCARD giv_status giv_decoder_next_access_unit(giv_decoder* dec,
                                                              giv_access_unit* out);

/* Loads an index: data holds the INDX chunk (the bytes of the file from TAIL's index_offset on;
 * a trailing TAIL is accepted). Needs the sequence header (GIV_ERR_INVALID_ARG before it).
 * GIV_ERR_TRUNCATED if data ends inside the chunk; GIV_ERR_CORRUPT if inconsistent. */
GIV_API GIV_NODISCARD giv_status giv_decoder_load_index(giv_decoder* dec, const uint8_t* data,
                                                        size_t size);

/* Prepares random access to frame: *byte_offset = file offset of the segment holding it (from
 * the index, else from the segments seen so far: the last one starting at or before frame). The
 * parser is reset: push bytes from *byte_offset on. Access units restart at that segment's IDR.
 * GIV_ERR_INVALID_ARG if frame >= frame_count or the sequence header is not parsed yet. */
GIV_API GIV_NODISCARD giv_status giv_decoder_seek(giv_decoder* dec, uint32_t frame,
                                                  uint64_t* byte_offset);

/* ---- Reconstruction -----------------------------------------------------------------------------
 */

/* A decoded 4:4:4 picture of the tier: plane 0 = X (H.264 Y), 1 = Y (Cb), 2 = Z (Cr).
 * bit_depth 8: uint8_t samples; 10: uint16_t samples in native byte order (2-byte aligned). */
typedef struct giv_picture {
  const void* planes[3];
  size_t stride_bytes[3];
  uint32_t width, height; /* must equal the tier's grid_size */
  uint8_t bit_depth;      /* must equal the tier's bit_depth */
  uint8_t reserved[7];
} giv_picture;

/* Caller-owned mesh buffers (e.g. mapped GPU buffers); the decoder only writes into them. */
typedef struct giv_mesh {
  float* positions;           /* 3 * vertex_capacity floats: x, y, z per vertex */
  uint32_t vertex_capacity;   /* >= max_vertices of giv_decoder_mesh_capacity */
  uint32_t* indices;          /* 3 * triangle_capacity indices, counter-clockwise triangles */
  uint32_t triangle_capacity; /* >= max_triangles */
  float* normals;             /* NULL or 3 * vertex_capacity floats */
  uint32_t vertex_count;      /* out */
  uint32_t triangle_count;    /* out */
} giv_mesh;

/* Buffer sizes that fit any frame of tier. */
GIV_API GIV_NODISCARD giv_status giv_decoder_mesh_capacity(giv_decoder* dec, uint32_t tier,
                                                           uint32_t* max_vertices,
                                                           uint32_t* max_triangles);

/* Rebuilds the mesh of frame from its decoded picture. The frame's segment must be among the
 * last max_cached_segments segments parsed (frames come out of an H.264 decoder a little after
 * their access units went in). The picture is of the tier its access unit came from. No heap
 * allocation in steady state (only when the layout changes). GIV_ERR_INVALID_ARG: unknown frame,
 * picture of the wrong size or depth, buffers too small. */
GIV_API GIV_NODISCARD giv_status giv_decoder_reconstruct(giv_decoder* dec, uint32_t frame,
                                                         const giv_picture* picture,
                                                         giv_mesh* mesh);

/* ---- Inspection and recovery ---------------------------------------------------------------
 */

/* What the file says about one frame: its segment, its frame record and its boundary layout. */
typedef struct giv_frame_info {
  uint32_t frame;
  uint32_t segment;        /* segment_index of the segment holding it */
  uint32_t first_frame;    /* of that segment */
  uint32_t frame_count;    /* of that segment */
  uint64_t segment_offset; /* file offset of that segment's SEGM chunk */
  uint32_t layout_id;
  uint32_t flags;  /* frame record flags */
  float origin[3]; /* frame record: the dequantization origin ... */
  float extent;    /* ... and extent */
  uint32_t genus;  /* of the layout */
  uint32_t node_count;
  uint32_t path_count;
  uint32_t tier_count;
  uint32_t boundary_segments[GIV_MAX_TIERS]; /* boundary segments of the layout, per tier */
  uint32_t open_segments[GIV_MAX_TIERS]; /* of those, segments whose path occurs only once in the
                                            tier: an open boundary run (the source was not closed
                                            there); 0 in every tier: a watertight mesh */
  uint8_t reserved[32];
} giv_frame_info;

/* Fills *out for frame, whose segment must be among the last max_cached_segments parsed (as for
 * giv_decoder_reconstruct; e.g. call it right after the frame's access unit came out of
 * giv_decoder_next_access_unit). GIV_ERR_INVALID_ARG: frame not cached. */
GIV_API GIV_NODISCARD giv_status giv_decoder_get_frame_info(giv_decoder* dec, uint32_t frame,
                                                            giv_frame_info* out);

/* Recovery after a stream error (a damaged, missing or truncated chunk), as a player resumes:
 * clears the sticky error and resets the parser so that the next byte pushed is at file offset
 * byte_offset, where a SEGM chunk must start: a later segment from the index
 * (giv_decoder_get_segment) or one found by giv_find_segment in the bytes after the damage.
 * Access units restart at that segment's IDR (flush or reset the H.264 decoder); the frames in
 * between are lost. Unlike giv_decoder_seek, that segment need not be known nor follow the last
 * one parsed: segment and frame numbering continue from it. The caller reports the loss.
 * GIV_ERR_INVALID_ARG before the sequence header or for an offset before the first segment. */
GIV_API GIV_NODISCARD giv_status giv_decoder_resync(giv_decoder* dec, uint64_t byte_offset);

/* Scans data[0, size) for the first complete SEGM chunk with a valid CRC: GIV_OK and *pos = its
 * position in data. Otherwise GIV_ERR_NEED_MORE_DATA and *pos = the first position not ruled out
 * (drop the bytes before it, append the following bytes and scan again). No allocation. */
GIV_API GIV_NODISCARD giv_status giv_find_segment(const uint8_t* data, size_t size, size_t* pos);

/* Message of the last failure on dec, naming the structure, its file offset and the problem
 * (e.g. "LAYT chunk at byte 1234: layout tier 0: segment 3 length 0"). "" if none. Never NULL;
 * valid until the next call on dec. */
GIV_API const char* giv_decoder_last_error(const giv_decoder* dec);

#ifdef __cplusplus
}
#endif

#endif /* GIV_DEC_H */
