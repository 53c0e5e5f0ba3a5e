// libdec's own Zstandard (RFC 8878) frame decoder for the zstd-compressed metadata chunks (LAYT,
// FREC). Hardened for untrusted input; supported features and limits: spec/zstd.md.
#ifndef GIV_ZSTD_DECODER_H
#define GIV_ZSTD_DECODER_H

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "giv/giv_dec.h"

namespace giv::dec {

// Decodes one or more concatenated zstd frames (skippable frames are skipped) from src[0..size).
// Output larger than max_output -> GIV_ERR_LIMIT (checked before allocating: never allocate more than
// max_output bytes of output, and bound window/table allocations). Input ending inside a frame ->
// GIV_ERR_TRUNCATED; malformed data, checksum mismatch, reserved bits set -> GIV_ERR_CORRUPT;
// dictionary ids != 0 -> GIV_ERR_UNSUPPORTED; std::bad_alloc -> GIV_ERR_OUT_OF_MEMORY.
// On error *message (if non-null) gets a short human-readable reason; *out content is unspecified.
giv_status zstd_decompress(const uint8_t* src, size_t size, size_t max_output,
                           std::vector<uint8_t>* out, std::string* message);

}  // namespace giv::dec

#endif  // GIV_ZSTD_DECODER_H
