/* Embedding libdec the way a player does: the file arrives in chunks (as from a network), the
 * player picks a tier, seeks to a frame through the index, sends access units to an H.264 decoder
 * (here the libavcodec adapter; a real player would use its hardware decoder), and reconstructs
 * the meshes into buffers it owns (e.g. mapped GPU buffers). Frames are written out as binary PLY.
 *
 * Usage: giv_player IN.giv OUTDIR [--tier N] [--from F] [--count K] [--chunk BYTES]
 * Links only giv::dec and giv::dec_avcodec. */
#define _FILE_OFFSET_BITS 64
#define _POSIX_C_SOURCE 200809L /* fseeko, ftello */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "giv/giv_dec.h"
#include "giv_dec_avcodec.h"

typedef struct {
  FILE* file;
  uint8_t* buf; /* one network-sized chunk */
  size_t chunk, len, pos;
  int eof;
} Source;

/* Player state: what to show and the caller-owned mesh buffers. */
typedef struct {
  const char* outdir;
  uint32_t from, count, written;
  float* positions;
  uint32_t* indices;
  uint32_t max_v, max_t;
} Player;

static int write_ply(const char* path, const float* pos, uint32_t nv, const uint32_t* idx,
                     uint32_t nt) {
  FILE* f = fopen(path, "wb");
  if (!f) return 0;
  fprintf(f,
          "ply\nformat binary_little_endian 1.0\nelement vertex %u\nproperty float x\n"
          "property float y\nproperty float z\nelement face %u\n"
          "property list uchar int vertex_indices\nend_header\n",
          nv, nt);
  fwrite(pos, sizeof(float), 3 * (size_t)nv, f); /* x86/ARM hosts are little-endian */
  for (uint32_t t = 0; t < nt; ++t) {
    const uint8_t three = 3;
    int32_t tri[3] = {(int32_t)idx[3 * t], (int32_t)idx[3 * t + 1], (int32_t)idx[3 * t + 2]};
    fwrite(&three, 1, 1, f);
    fwrite(tri, sizeof tri, 1, f);
  }
  return fclose(f) == 0;
}

/* Gives the decoder bytes: what is left of the current chunk, else the next chunk from the file.
 * Returns 0 on success, -1 on a decoder error. */
static int feed(giv_decoder* dec, Source* src) {
  if (src->pos == src->len) {
    if (src->eof) return giv_decoder_end_of_input(dec) == GIV_OK ? 0 : -1;
    src->len = fread(src->buf, 1, src->chunk, src->file);
    src->pos = 0;
    if (src->len == 0) {
      src->eof = 1;
      return giv_decoder_end_of_input(dec) == GIV_OK ? 0 : -1;
    }
  }
  size_t consumed = 0; /* the decoder takes only what it needs for the next access unit */
  if (giv_decoder_push(dec, src->buf + src->pos, src->len - src->pos, &consumed) != GIV_OK)
    return -1;
  src->pos += consumed;
  return 0;
}

/* After damage: resumes at segment `want` from the index (or the segments seen), else at the
 * next SEGM chunk found by scanning the file on. Returns 0 if decoding can go on. */
static int resume(giv_decoder* dec, giv_avc_decoder* avc, Source* src, uint32_t want) {
  giv_segment_info next;
  uint64_t at = 0;
  giv_avc_reset(avc);
  if (giv_decoder_get_segment(dec, want, &next) == GIV_OK) {
    at = next.offset;
  } else { /* scan from the bytes not yet given to the decoder */
    off_t base = ftello(src->file) - (off_t)(src->len - src->pos);
    size_t have = src->len - src->pos, pos = 0;
    memmove(src->buf, src->buf + src->pos, have);
    for (;;) {
      giv_status s = giv_find_segment(src->buf, have, &pos);
      if (s == GIV_OK) break;
      memmove(src->buf, src->buf + pos, have - pos); /* keep what may start a SEGM */
      base += (off_t)pos;
      have -= pos;
      size_t n = fread(src->buf + have, 1, src->chunk - have, src->file);
      if (n == 0) return -1; /* no segment after the damage */
      have += n;
    }
    at = (uint64_t)base + pos;
  }
  if (giv_decoder_resync(dec, at) != GIV_OK || fseeko(src->file, (off_t)at, SEEK_SET) != 0)
    return -1;
  fprintf(stderr, "player: resumed at byte %llu\n", (unsigned long long)at);
  src->len = src->pos = 0;
  src->eof = 0;
  return 0;
}

/* Reconstructs every picture the H.264 decoder has ready; keeps the wanted frames. */
static int drain(giv_decoder* dec, giv_avc_decoder* avc, Player* p) {
  for (;;) {
    giv_picture pic;
    uint32_t frame = 0;
    giv_status st = giv_avc_receive(avc, &pic, &frame);
    if (st == GIV_ERR_NEED_MORE_DATA || st == GIV_END_OF_STREAM) return 0;
    if (st != GIV_OK) {
      fprintf(stderr, "player: H.264 decoding failed: %s\n", giv_status_name(st));
      return -1;
    }
    if (frame < p->from || frame >= p->from + p->count) continue; /* before the seek target */
    giv_mesh mesh = {p->positions, p->max_v, p->indices, p->max_t, NULL, 0, 0};
    st = giv_decoder_reconstruct(dec, frame, &pic, &mesh);
    if (st != GIV_OK) {
      fprintf(stderr, "player: frame %u: %s: %s\n", frame, giv_status_name(st),
              giv_decoder_last_error(dec));
      return -1;
    }
    char path[4096];
    snprintf(path, sizeof path, "%s/frame_%05u.ply", p->outdir, frame);
    if (!write_ply(path, mesh.positions, mesh.vertex_count, mesh.indices, mesh.triangle_count)) {
      fprintf(stderr, "player: cannot write %s\n", path);
      return -2;
    }
    printf("frame %u: %u vertices, %u triangles\n", frame, mesh.vertex_count, mesh.triangle_count);
    ++p->written;
  }
}

int main(int argc, char** argv) {
  if (argc < 3) {
    fprintf(stderr, "usage: %s IN.giv OUTDIR [--tier N] [--from F] [--count K] [--chunk BYTES]\n",
            argv[0]);
    return 2;
  }
  long tier_arg = -1, from = 0, count = -1, chunk = 64 * 1024;
  for (int i = 3; i < argc; i += 2) {
    long* target = !strcmp(argv[i], "--tier")    ? &tier_arg
                   : !strcmp(argv[i], "--from")  ? &from
                   : !strcmp(argv[i], "--count") ? &count
                   : !strcmp(argv[i], "--chunk") ? &chunk
                                                 : NULL;
    if (!target) {
      fprintf(stderr, "player: unknown option %s\n", argv[i]);
      return 2;
    }
    char* end = NULL;
    errno = 0;
    const long v = i + 1 < argc ? strtol(argv[i + 1], &end, 10) : 0;
    if (i + 1 >= argc || end == argv[i + 1] || *end || errno || v < 0) {
      fprintf(stderr, "player: %s needs a number >= 0\n", argv[i]);
      return 2;
    }
    *target = v;
  }
  if (chunk < 64) {
    fprintf(stderr, "player: bad --chunk\n");
    return 2;
  }
  Source src = {fopen(argv[1], "rb"), NULL, (size_t)chunk, 0, 0, 0};
  if (!src.file) {
    fprintf(stderr, "player: cannot open %s: %s\n", argv[1], strerror(errno));
    return 1;
  }
  mkdir(argv[2], 0777);
  src.buf = malloc(src.chunk);

  int rc = 1;
  giv_decoder* dec = NULL;
  giv_avc_decoder* avc = NULL;
  Player p = {argv[2], 0, 0, 0, NULL, NULL, 0, 0};
  giv_settings settings;
  giv_default_settings(&settings);
  if (!src.buf || giv_decoder_create(&settings, &dec) != GIV_OK ||
      giv_avc_create(1, &avc) != GIV_OK) {
    fprintf(stderr, "player: cannot create the decoders\n");
    goto done;
  }

  /* 1. Headers: push chunks until the sequence header is parsed. */
  giv_sequence_info info;
  giv_status st;
  while ((st = giv_decoder_get_info(dec, &info)) == GIV_ERR_NEED_MORE_DATA)
    if (feed(dec, &src) != 0 || (src.eof && src.pos == src.len)) break;
  if (st != GIV_OK) {
    fprintf(stderr, "player: %s: not a GIV file: %s\n", argv[1], giv_decoder_last_error(dec));
    goto done;
  }

  /* 2. Tier: by grid size or index; default the first. A tier the file lacks is an error. */
  uint32_t tier = 0;
  int found = tier_arg < 0;
  for (uint32_t t = 0; t < info.tier_count && !found; ++t)
    if ((long)info.tiers[t].grid_size == tier_arg) tier = t, found = 1;
  if (!found && tier_arg < (long)info.tier_count) tier = (uint32_t)tier_arg, found = 1;
  if (!found) {
    fprintf(stderr, "player: %s has no tier %ld (%u tiers)\n", argv[1], tier_arg,
            (unsigned)info.tier_count);
    rc = 2;
    goto done;
  }
  if (giv_decoder_select_tier(dec, tier) != GIV_OK) {
    fprintf(stderr, "player: cannot select tier %u: %s\n", tier, giv_decoder_last_error(dec));
    goto done;
  }
  if (info.frame_count == GIV_UNKNOWN_COUNT || from >= (long)info.frame_count) {
    fprintf(stderr, "player: --from %ld is past the %u frames\n", from, info.frame_count);
    goto done;
  }
  p.from = (uint32_t)from;
  p.count = count < 0 || from + count > (long)info.frame_count ? info.frame_count - p.from
                                                               : (uint32_t)count;

  /* 3. Caller-owned buffers large enough for any frame of the tier. */
  if (giv_decoder_mesh_capacity(dec, tier, &p.max_v, &p.max_t) != GIV_OK) goto done;
  p.positions = malloc(sizeof(float) * 3 * (size_t)p.max_v);
  p.indices = malloc(sizeof(uint32_t) * 3 * (size_t)p.max_t);
  if (!p.positions || !p.indices) goto done;

  /* 4. The index sits at the end of the file (as an HTTP range request would fetch it): it gives
   * the seek target and, after damage, the next segment to resume at. Its offset is checked
   * against the file before anything is allocated for it. */
  {
    uint8_t tail[20];
    uint64_t index_offset = GIV_NO_INDEX;
    off_t end = -1;
    if (fseeko(src.file, 0, SEEK_END) == 0) end = ftello(src.file);
    if (end >= 20 && fseeko(src.file, end - 20, SEEK_SET) == 0 &&
        fread(tail, 1, 20, src.file) == 20 && giv_read_tail(tail, 20, &index_offset) == GIV_OK &&
        index_offset != GIV_NO_INDEX) {
      if (index_offset >= (uint64_t)end - 20 ||
          (uint64_t)end - index_offset > (uint64_t)settings.max_chunk_size + 32) {
        fprintf(stderr,
                "player: TAIL's index offset %llu does not fit the %lld-byte file: "
                "no index\n",
                (unsigned long long)index_offset, (long long)end);
      } else {
        size_t n = (size_t)((uint64_t)end - index_offset);
        uint8_t* index = malloc(n);
        if (index && fseeko(src.file, (off_t)index_offset, SEEK_SET) == 0 &&
            fread(index, 1, n, src.file) == n && giv_decoder_load_index(dec, index, n) != GIV_OK)
          fprintf(stderr, "player: index unusable (%s): seeking by scanning\n",
                  giv_decoder_last_error(dec));
        free(index);
      }
    }
    uint64_t offset = 0;
    if (giv_decoder_seek(dec, p.from, &offset) != GIV_OK) {
      fprintf(stderr, "player: seek to %u failed: %s\n", p.from, giv_decoder_last_error(dec));
      goto done;
    }
    giv_avc_reset(avc);
    if (fseeko(src.file, (off_t)offset, SEEK_SET) != 0) goto done;
    src.len = src.pos = 0;
    src.eof = 0;
  }

  /* 5. Decode loop: access units to the H.264 decoder, pictures to meshes. Damage (a bad chunk,
   * a picture that does not fit) loses frames up to the next segment: the player reports it and
   * resumes there, as it would on a live stream. */
  uint32_t segment = 0, resumed = 0; /* of the last access unit; the last resumed at */
  int damaged = 0;
  for (;;) {
    giv_access_unit au;
    st = giv_decoder_next_access_unit(dec, &au);
    if (st == GIV_ERR_NEED_MORE_DATA) {
      if (feed(dec, &src) != 0)
        st = GIV_ERR_CORRUPT; /* the error is the decoder's: resume */
      else
        continue;
    }
    if (st == GIV_END_OF_STREAM) break;
    int bad = st != GIV_OK;
    if (!bad) {
      segment = au.segment;
      if (au.frame >= p.from + p.count && au.is_idr) break; /* the range is complete */
      if (giv_avc_send(avc, au.data, au.size, au.frame) != GIV_OK)
        bad = 1;
      else if ((bad = drain(dec, avc, &p)) == -2)
        goto done; /* cannot write: not damage */
    }
    if (bad) {
      fprintf(stderr, "player: damage after segment %u: %s\n", segment,
              st != GIV_OK ? giv_decoder_last_error(dec) : "H.264 decoding failed");
      /* The pictures already in the H.264 decoder came from good access units. */
      if (giv_avc_flush(avc) == GIV_OK && drain(dec, avc, &p) == -2) goto done;
      resumed = (segment + 1 > resumed + 1 || !damaged) ? segment + 1 : resumed + 1;
      ++damaged;
      if (resume(dec, avc, &src, resumed) != 0) break;
      st = GIV_OK;
      continue;
    }
    if (p.written == p.count) break;
  }
  if (p.written < p.count) {
    if (giv_avc_flush(avc) != GIV_OK || drain(dec, avc, &p) == -2) goto done;
  }
  if (p.written != p.count) {
    fprintf(stderr, "player: decoded %u of %u frames%s\n", p.written, p.count,
            damaged ? " (frames lost to damage)" : "");
    goto done;
  }
  printf("player: %u frames of tier %u (%ux%u) from frame %u\n", p.written, tier,
         info.tiers[tier].grid_size, info.tiers[tier].grid_size, p.from);
  rc = 0;

done:
  giv_avc_destroy(&avc);
  giv_decoder_destroy(&dec);
  free(p.positions);
  free(p.indices);
  free(src.buf);
  fclose(src.file);
  return rc;
}
