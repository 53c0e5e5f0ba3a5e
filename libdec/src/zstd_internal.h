// Internals of the zstd decoder shared by zstd_decoder.cpp, zstd_fse.cpp and zstd_huffman.cpp.
// Section numbers refer to RFC 8878.
#ifndef GIV_ZSTD_INTERNAL_H
#define GIV_ZSTD_INTERNAL_H

#include <cstddef>
#include <cstdint>
#include <algorithm>
#include <cstring>

#include "giv/giv_dec.h"

namespace giv::dec::zstd {

constexpr size_t kMaxBlockSize = 128 * 1024;  // 3.1.1.2.3 Block_Maximum_Size upper bound
constexpr unsigned kMaxHufBits = 11;          // 4.2.1 Max_Number_of_Bits
constexpr unsigned kMaxFseLog = 9;            // largest accuracy log of any FSE table we accept

// First error wins; decoding functions return false after calling fail().
struct Err {
  giv_status status = GIV_OK;
  const char* msg = "";
  bool fail(giv_status s, const char* m) {
    status = s;
    msg = m;
    return false;
  }
  bool corrupt(const char* m) { return fail(GIV_ERR_CORRUPT, m); }
};

inline uint64_t load64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__
  v = __builtin_bswap64(v);
#endif
  return v;
}
inline uint32_t load32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
inline uint64_t load_le(const uint8_t* p, unsigned n) {  // n <= 8 bytes, little-endian
  uint64_t v = 0;
  for (unsigned i = 0; i < n; ++i) v |= uint64_t(p[i]) << (8 * i);
  return v;
}
inline unsigned highbit(uint32_t x) { return 31u - unsigned(__builtin_clz(x)); }  // x != 0

// Backward bitstream (4.1): read from the last byte's highest bit (after the end-mark 1 bit)
// toward the first byte. Past the first byte it yields zeros; remaining() < 0 then tells.
// Contract: after a reload, at least 57 bits can be read before the next reload.
// Hot loops keep a State copy in locals (so byte stores to the output cannot alias it) and call
// reload(State&), which only falls back to the object near the start of the stream.
class BitReader {
 public:
  struct State {
    uint64_t bits;
    unsigned used;  // bits of `bits` consumed, counted from the top; <= 64
    const uint8_t* ptr;
  };
  BitReader() = default;
  BitReader(const BitReader&) = delete;  // ptr may point into small_
  BitReader& operator=(const BitReader&) = delete;

  bool init(const uint8_t* src, size_t size) {
    if (size == 0 || src[size - 1] == 0) return false;  // no end mark
    if (size >= 8) {
      begin_ = src;
      s_.ptr = src + size - 8;
      pad_ = 0;
    } else {
      std::memset(small_, 0, sizeof small_);
      std::memcpy(small_ + 8 - size, src, size);
      begin_ = s_.ptr = small_;
      pad_ = int64_t(64 - 8 * size);
    }
    fast_ = begin_ + 8;
    s_.bits = load64(s_.ptr);
    s_.used = unsigned(__builtin_clz(src[size - 1])) - 23;  // padding zeros + the end mark
    zeros_ = 0;
    return true;
  }
  // Next n bits (n <= 57, used + n <= 64). used == 64 only happens with n == 0, where
  // "& 63" avoids UB and the final shift by 63 yields 0 whatever was shifted in.
  static uint32_t read(State& s, unsigned n) {
    const uint32_t v = uint32_t(((s.bits << (s.used & 63)) >> 1) >> (63 - n));
    s.used += n;
    return v;
  }
  void reload(State& s) {
    if (s.ptr >= fast_) {
      s.ptr -= s.used >> 3;
      s.used &= 7;
      s.bits = load64(s.ptr);
    } else {
      s_ = s;
      slow_reload();
      s = s_;
    }
  }
  State& state() { return s_; }
  uint32_t read(unsigned n) { return read(s_, n); }
  void reload() { reload(s_); }
  // Unread bits of the stream; negative once zeros past its start were read.
  int64_t remaining() const {
    return int64_t(s_.ptr - begin_) * 8 + 64 - int64_t(s_.used) - zeros_ - pad_;
  }

 private:
  void slow_reload() {
    const size_t want = s_.used >> 3, n = std::min(want, size_t(s_.ptr - begin_));
    if (n) {
      s_.ptr -= n;
      s_.used -= unsigned(8 * n);
      s_.bits = load64(s_.ptr);
    }
    if (n == want) return;
    const unsigned z = s_.used & ~7u;  // at the start: shift in whole zero bytes
    s_.bits = z >= 64 ? 0 : s_.bits << z;
    s_.used -= z;
    zeros_ += z;
  }
  State s_ = {0, 0, nullptr};
  const uint8_t* begin_ = nullptr;
  const uint8_t* fast_ = nullptr;  // reload(State&) is a plain load while ptr >= fast_
  int64_t zeros_ = 0, pad_ = 0;
  uint8_t small_[8] = {};
};

// ---- FSE (4.1.1) -------------------------------------------------------------------------------
struct FseEntry {
  uint16_t base;  // next state = base + read(nb)
  uint8_t nb;
  uint8_t sym;
};

// Reads an FSE table description: fills counts[0..*nsym) (-1 = "less than 1") and *log.
// Returns bytes consumed, 0 on error.
size_t read_fse_counts(const uint8_t* src, size_t size, unsigned max_log, unsigned max_sym,
                       int16_t* counts, unsigned* nsym, unsigned* log, Err* err);
// Builds the decoding table (1 << log entries) from normalized counts summing to 1 << log.
bool build_fse_table(const int16_t* counts, unsigned nsym, unsigned log, FseEntry* table,
                     Err* err);

// Sequence decoding table entry (4.1.1 + 3.1.1.3.2.1): the symbol already mapped to its baseline.
struct SeqEntry {
  uint32_t value;  // baseline of the code
  uint16_t base;
  uint8_t nb;
  uint8_t extra;  // extra bits added to value
};
struct SeqTable {
  SeqEntry e[1u << kMaxFseLog];
  unsigned log = 0;
};
enum SeqKind { kLiteralLength = 0, kOffset = 1, kMatchLength = 2 };
// Builds a sequence table for compression mode 0..2 (3 = repeat is handled by the caller).
// Returns bytes consumed from src (0 for predefined), or SIZE_MAX on error.
size_t read_seq_table(SeqKind kind, unsigned mode, const uint8_t* src, size_t size, SeqTable* t,
                      Err* err);

// ---- Huffman (4.2) -----------------------------------------------------------------------------
struct HufTable {
  uint16_t e[1u << kMaxHufBits];  // symbol | code length << 8, indexed by the next max_bits bits
  unsigned max_bits = 0;
};
// Reads a Huffman tree description (4.2.1). Returns bytes consumed, 0 on error.
size_t read_huffman_table(const uint8_t* src, size_t size, HufTable* t, Err* err);
// Decodes n literals from 1 or 4 streams (3.1.1.3.1.6) of src[0..size).
bool decode_huffman(const HufTable& t, bool four_streams, const uint8_t* src, size_t size,
                    uint8_t* dst, size_t n, Err* err);

uint64_t xxh64(const uint8_t* p, size_t n, uint64_t seed);

}  // namespace giv::dec::zstd

#endif  // GIV_ZSTD_INTERNAL_H
