/* A consumer of the installed decoder: reads a .giv file, walks the access units of tier 0
 * without decoding H.264 and prints what it found. Built against an installed prefix by
 * tests/cli/install.sh (CMake package and pkg-config), so it sees only the installed headers. */
#include <stdio.h>
#include <stdlib.h>

#include "giv/giv_dec.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    fprintf(stderr, "usage: %s IN.giv\n", argv[0]);
    return 2;
  }
  FILE* f = fopen(argv[1], "rb");
  if (!f) {
    fprintf(stderr, "%s: cannot open\n", argv[1]);
    return 1;
  }
  giv_decoder* dec = NULL;
  if (giv_decoder_create(NULL, &dec) != GIV_OK) return 1;
  unsigned char buf[4096];
  unsigned units = 0, idr = 0;
  int ok = 1;
  for (;;) {
    giv_access_unit au;
    const giv_status st = giv_decoder_next_access_unit(dec, &au);
    if (st == GIV_ERR_NEED_MORE_DATA) {
      const size_t n = fread(buf, 1, sizeof buf, f);
      const giv_status ps = n ? giv_decoder_push(dec, buf, n, NULL) : giv_decoder_end_of_input(dec);
      if (ps != GIV_OK) {
        fprintf(stderr, "%s: %s\n", argv[1], giv_decoder_last_error(dec));
        ok = 0;
        break;
      }
      continue;
    }
    if (st == GIV_END_OF_STREAM) break;
    if (st != GIV_OK) {
      fprintf(stderr, "%s: %s\n", argv[1], giv_decoder_last_error(dec));
      ok = 0;
      break;
    }
    ++units;
    idr += au.is_idr;
  }
  giv_sequence_info info;
  if (ok && giv_decoder_get_info(dec, &info) == GIV_OK)
    printf("frames=%u tiers=%u units=%u idr=%u\n", info.frame_count, info.tier_count, units, idr);
  giv_decoder_destroy(&dec);
  fclose(f);
  return ok ? 0 : 1;
}
