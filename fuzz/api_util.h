// Fuzz helpers for the C API: settings within the fuzzing memory budget and status checks.
#ifndef GIV_FUZZ_API_UTIL_H
#define GIV_FUZZ_API_UTIL_H

#include "fuzz_common.h"
#include "giv/giv_dec.h"

namespace giv::fuzz {

// Limits well below libFuzzer's -rss_limit_mb=2560 / -malloc_limit_mb=512 (fuzz/run.sh).
inline giv_settings fuzz_settings(bool verify_crc) {
  giv_settings s;
  giv_default_settings(&s);
  s.max_memory = 64u << 20;
  s.max_grid_size = 256;
  s.max_chunk_size = 16u << 20;
  s.max_metadata_size = 1u << 20;
  s.max_frames = 1u << 16;
  s.verify_crc = verify_crc ? 1 : 0;
  return s;
}

inline bool known_status(giv_status st) {
  return st == GIV_OK || st == GIV_END_OF_STREAM || (st <= GIV_ERR_INVALID_ARG && st >= GIV_ERR_INTERNAL);
}

// Any status a decoder may return on hostile input: never INTERNAL (a libdec bug).
#define FUZZ_CHECK_STATUS(st, dec)                                                       \
  FUZZ_CHECK(giv::fuzz::known_status(st) && (st) != GIV_ERR_INTERNAL, "status %d: %s", \
             int(st), (dec) ? giv_decoder_last_error(dec) : "")

}  // namespace giv::fuzz

#endif  // GIV_FUZZ_API_UTIL_H
