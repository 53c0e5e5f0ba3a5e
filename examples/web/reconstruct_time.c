/* Native counterpart of the web player's reconstruction benchmark (worker.mjs benchReconstruct):
 * decodes every picture of one tier (libdec + the libavcodec adapter), keeps them, then times
 * `reps` passes of giv_decoder_reconstruct over the same pictures, without normals, and prints
 * {"frames": F, "reconstructions": R, "ms_per_frame": M}. The browser test runs both in one run.
 * Usage: giv_reconstruct_time IN.giv [--tier T] [--reps R] */
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "giv/giv_dec.h"
#include "giv_dec_avcodec.h"

typedef struct {
  uint32_t frame;
  uint8_t* planes; /* 3 planes of n * n samples, back to back */
} Pic;

static double now_ms(void) {
  struct timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

int main(int argc, char** argv) {
  if (argc < 2) {
    fprintf(stderr, "usage: %s IN.giv [--tier T] [--reps R]\n", argv[0]);
    return 2;
  }
  long tier = 0, reps = 5;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (!strcmp(argv[i], "--tier"))
      tier = strtol(argv[i + 1], NULL, 10);
    else if (!strcmp(argv[i], "--reps"))
      reps = strtol(argv[i + 1], NULL, 10);
    else {
      fprintf(stderr, "reconstruct_time: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  FILE* f = fopen(argv[1], "rb");
  if (!f) {
    fprintf(stderr, "reconstruct_time: cannot open %s\n", argv[1]);
    return 3;
  }
  fseek(f, 0, SEEK_END);
  long size = ftell(f);
  fseek(f, 0, SEEK_SET);
  uint8_t* bytes = malloc((size_t)size);
  if (!bytes || fread(bytes, 1, (size_t)size, f) != (size_t)size) return 3;
  fclose(f);

  giv_decoder* dec = NULL;
  giv_avc_decoder* avc = NULL;
  giv_sequence_info info;
  if (giv_decoder_create(NULL, &dec) != GIV_OK || giv_avc_create(1, &avc) != GIV_OK ||
      giv_decoder_push(dec, bytes, (size_t)size, NULL) != GIV_OK ||
      giv_decoder_end_of_input(dec) != GIV_OK || giv_decoder_get_info(dec, &info) != GIV_OK ||
      tier < 0 || tier >= info.tier_count ||
      giv_decoder_select_tier(dec, (uint32_t)tier) != GIV_OK) {
    fprintf(stderr, "reconstruct_time: %s: %s\n", argv[1], giv_decoder_last_error(dec));
    return 5;
  }
  const uint32_t n = info.tiers[tier].grid_size;
  const uint8_t bits = info.tiers[tier].bit_depth;
  const size_t bps = bits > 8 ? 2 : 1, plane = (size_t)n * n * bps;
  Pic* pics = calloc(info.frame_count, sizeof(Pic));
  uint32_t count = 0;
  int done = 0;
  while (!done) {
    giv_access_unit au;
    giv_status st = giv_decoder_next_access_unit(dec, &au);
    if (st == GIV_END_OF_STREAM) {
      if (giv_avc_flush(avc) != GIV_OK) return 6;
      done = 1;
    } else if (st != GIV_OK) {
      fprintf(stderr, "reconstruct_time: %s\n", giv_decoder_last_error(dec));
      return 5;
    } else if (giv_avc_send(avc, au.data, au.size, au.frame) != GIV_OK) {
      return 6;
    }
    giv_picture pic;
    uint32_t frame;
    while (giv_avc_receive(avc, &pic, &frame) == GIV_OK && count < info.frame_count) {
      Pic* p = &pics[count++];
      p->frame = frame;
      p->planes = malloc(3 * plane);
      for (int c = 0; c < 3; ++c)
        for (uint32_t y = 0; y < n; ++y)
          memcpy(p->planes + c * plane + y * n * bps,
                 (const uint8_t*)pic.planes[c] + y * pic.stride_bytes[c], n * bps);
    }
  }
  uint32_t max_v = 0, max_t = 0;
  if (giv_decoder_mesh_capacity(dec, (uint32_t)tier, &max_v, &max_t) != GIV_OK) return 7;
  float* pos = malloc(12 * (size_t)max_v);
  uint32_t* idx = malloc(12 * (size_t)max_t);
  giv_picture pic;
  memset(&pic, 0, sizeof pic);
  pic.width = pic.height = n;
  pic.bit_depth = bits;
  for (int c = 0; c < 3; ++c) pic.stride_bytes[c] = n * bps;
  /* the pictures whose segment metadata is still cached (as in the page) */
  uint32_t usable = 0;
  for (uint32_t i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) pic.planes[c] = pics[i].planes + c * plane;
    giv_mesh mesh = {pos, max_v, idx, max_t, NULL, 0, 0};
    if (giv_decoder_reconstruct(dec, pics[i].frame, &pic, &mesh) == GIV_OK)
      pics[usable++] = pics[i];
  }
  const double t0 = now_ms();
  long runs = 0;
  for (long r = 0; r < reps; ++r)
    for (uint32_t i = 0; i < usable; ++i) {
      for (int c = 0; c < 3; ++c) pic.planes[c] = pics[i].planes + c * plane;
      giv_mesh mesh = {pos, max_v, idx, max_t, NULL, 0, 0};
      if (giv_decoder_reconstruct(dec, pics[i].frame, &pic, &mesh) != GIV_OK) return 7;
      ++runs;
    }
  const double ms = now_ms() - t0;
  printf("{\"frames\": %u, \"reconstructions\": %ld, \"ms_per_frame\": %.4f}\n", usable, runs,
         runs ? ms / (double)runs : 0.0);
  giv_avc_destroy(&avc);
  giv_decoder_destroy(&dec);
  return 0;
}
