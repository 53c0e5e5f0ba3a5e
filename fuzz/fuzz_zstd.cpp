// Fuzz target (2): libdec's own zstd decoder, differentially against libzstd.
// Input: one parameter byte, then the payload.
//   mode 0, 1: the payload is a zstd stream. Both decoders run with the same output limit and must
//              agree: same bytes, or both reject. libdec may additionally refuse what spec/zstd.md
//              lists as a GIV limit (window above the cap, dictionaries, empty input).
//   mode 2, 3: the payload is plain data. libzstd compresses it (level, checksum, content size and
//              window chosen by a second parameter byte); libdec must return it exactly with
//              max_output = its size, and GIV_ERR_LIMIT with one byte less.
#include <zstd.h>

#include <string>
#include <vector>

#include "fuzz_common.h"
#include "zstd_decoder.h"

namespace {

constexpr size_t kMaxOutputs[8] = {0, 1, 64, 1000, 4096, 65536, 1u << 20, 4u << 20};

ZSTD_DCtx* dctx() {
  static ZSTD_DCtx* d = ZSTD_createDCtx();
  return d;
}
ZSTD_CCtx* cctx() {
  static ZSTD_CCtx* c = ZSTD_createCCtx();
  return c;
}

bool limit_allowed(const std::string& msg) {
  // GIV-specific limits (spec/zstd.md "Limits"): libzstd accepts larger windows.
  return msg.find("window") != std::string::npos;
}

void differential(const uint8_t* src, size_t size, size_t max_output) {
  std::vector<uint8_t> ours;
  std::string msg;
  const giv_status st = giv::dec::zstd_decompress(src, size, max_output, &ours, &msg);
  FUZZ_CHECK(st == GIV_OK || st == GIV_ERR_CORRUPT || st == GIV_ERR_TRUNCATED ||
                 st == GIV_ERR_LIMIT || st == GIV_ERR_UNSUPPORTED,
             "unexpected status %d (%s)", int(st), msg.c_str());
  FUZZ_CHECK(st != GIV_OK || ours.size() <= max_output, "output %zu above limit %zu", ours.size(),
             max_output);

  std::vector<uint8_t> ref(max_output ? max_output : 1);
  const size_t r = ZSTD_decompressDCtx(dctx(), ref.data(), max_output, src, size);
  const bool ref_ok = !ZSTD_isError(r);

  if (st == GIV_OK) {
    FUZZ_CHECK(ref_ok, "libdec accepted, libzstd rejected: %s", ZSTD_getErrorName(r));
    FUZZ_CHECK(r == ours.size(), "sizes differ: libdec %zu libzstd %zu", ours.size(), r);
    FUZZ_CHECK(r == 0 || std::memcmp(ref.data(), ours.data(), r) == 0, "decoded bytes differ");
    return;
  }
  if (!ref_ok) return;
  // libzstd accepted what libdec rejected: only documented GIV restrictions may explain it.
  if (st == GIV_ERR_UNSUPPORTED) return;                                         // dictionary id
  if (st == GIV_ERR_TRUNCATED && size == 0) return;                              // empty input
  if (st == GIV_ERR_LIMIT && limit_allowed(msg)) return;                         // window cap
  if (st == GIV_ERR_CORRUPT && msg.find("window") != std::string::npos) return;  // offset > window
  // RFC 8878 3.1.1.3.2.1: the reserved bits of Symbol_Compression_Modes must be zero; libzstd
  // 1.5.4 does not check them (later versions do).
  if (st == GIV_ERR_CORRUPT && msg == "reserved bits set in sequence modes") return;
  // RFC 8878 3.1.1.2: Block_Size (an RLE block's decoded size too) is at most
  // Block_Maximum_Size = min(Window_Size, 128 KiB); libzstd 1.5.4 accepts larger RLE blocks.
  if (st == GIV_ERR_CORRUPT && msg == "block larger than the block maximum size") return;
  // A sequence bitstream must be consumed exactly (RFC 8878 4.1). libzstd 1.5.4 also updates the
  // FSE states after the last sequence, which consumes up to those bits more, and accepts a stream
  // read past its start (its final reload reports an overflow).
  if (st == GIV_ERR_CORRUPT && (msg == "sequence bitstream read past its start" ||
                                msg == "sequence bitstream has bits left for a state update after "
                                       "the last sequence"))
    return;
  FUZZ_CHECK(false, "libzstd accepted (%zu bytes), libdec rejected with %s: %s", r,
             giv_status_name(st), msg.c_str());
}

void round_trip(uint8_t cfg, const uint8_t* data, size_t size) {
  static const int kLevels[8] = {-5, -1, 1, 3, 5, 9, 13, 19};
  ZSTD_CCtx* c = cctx();
  ZSTD_CCtx_reset(c, ZSTD_reset_session_and_parameters);
  ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, kLevels[cfg & 7]);
  ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, (cfg >> 3) & 1);
  ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, (cfg >> 4) & 1);
  if (cfg & 0x20) ZSTD_CCtx_setParameter(c, ZSTD_c_windowLog, 10 + ((cfg >> 6) & 3));
  std::vector<uint8_t> z(ZSTD_compressBound(size));
  const size_t zn = ZSTD_compress2(c, z.data(), z.size(), data, size);
  FUZZ_CHECK(!ZSTD_isError(zn), "libzstd compress failed: %s", ZSTD_getErrorName(zn));

  std::vector<uint8_t> out;
  std::string msg;
  giv_status st = giv::dec::zstd_decompress(z.data(), zn, size, &out, &msg);
  FUZZ_CHECK(st == GIV_OK, "round trip of %zu bytes failed: %s %s", size, giv_status_name(st),
             msg.c_str());
  FUZZ_CHECK(out.size() == size && (size == 0 || std::memcmp(out.data(), data, size) == 0),
             "round trip differs (%zu vs %zu bytes)", out.size(), size);
  if (size > 0) {
    st = giv::dec::zstd_decompress(z.data(), zn, size - 1, &out, &msg);
    FUZZ_CHECK(st == GIV_ERR_LIMIT, "one byte short: %s %s", giv_status_name(st), msg.c_str());
  }
  // Any strict prefix of the frame is truncated or corrupt, never accepted.
  if (zn > 1) {
    const size_t cut = size_t(giv::fuzz::hash64(data, size) % (zn - 1)) + 1;
    std::vector<uint8_t> prefix(z.begin(), z.begin() + long(cut));  // exact-size copy
    st = giv::dec::zstd_decompress(prefix.data(), prefix.size(), size, &out, &msg);
    FUZZ_CHECK(st != GIV_OK, "prefix of %zu/%zu bytes accepted", cut, zn);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  giv::fuzz::Params p(data, size);
  const uint8_t mode = p.u8();
  if ((mode & 3) < 2) {
    differential(p.rest(), p.remaining(), kMaxOutputs[(mode >> 2) & 7]);
  } else {
    const uint8_t cfg = p.u8();
    round_trip(cfg, p.rest(), p.remaining());
  }
  return 0;
}
