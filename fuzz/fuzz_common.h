// Shared helpers of the GIV fuzz targets: a parameter reader that splits the fuzzer input into
// parameter bytes and a payload, a hard check that aborts (so libFuzzer and the replay driver both
// report it), and a small non-cryptographic hash for comparing outputs.
#ifndef GIV_FUZZ_COMMON_H
#define GIV_FUZZ_COMMON_H

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

// Invariant violated: print where and why, then abort (a libFuzzer crash / a failing replay test).
#define FUZZ_CHECK(cond, ...)                                                  \
  do {                                                                         \
    if (!(cond)) {                                                             \
      std::fprintf(stderr, "FUZZ_CHECK(%s) failed at %s:%d: ", #cond, __FILE__, \
                   __LINE__);                                                  \
      std::fprintf(stderr, __VA_ARGS__);                                       \
      std::fprintf(stderr, "\n");                                              \
      std::abort();                                                            \
    }                                                                          \
  } while (0)

namespace giv::fuzz {

// Reads little-endian parameters from the front of the input; once exhausted, returns zeros.
class Params {
 public:
  Params(const uint8_t* data, size_t size) : p_(data), n_(size) {}
  uint8_t u8() { return n_ ? (--n_, *p_++) : 0; }
  uint16_t u16() { return uint16_t(u8() | u8() << 8); }
  uint32_t u32() { return uint32_t(u16()) | uint32_t(u16()) << 16; }
  // Up to `want` bytes of payload (fewer when the input ends).
  const uint8_t* take(size_t want, size_t* got) {
    *got = want < n_ ? want : n_;
    const uint8_t* r = p_;
    p_ += *got;
    n_ -= *got;
    return r;
  }
  const uint8_t* rest() const { return p_; }
  size_t remaining() const { return n_; }

 private:
  const uint8_t* p_;
  size_t n_;
};

// FNV-1a, 64 bits.
inline uint64_t hash64(const void* data, size_t size, uint64_t h = 0xcbf29ce484222325ull) {
  const uint8_t* p = static_cast<const uint8_t*>(data);
  for (size_t i = 0; i < size; ++i) h = (h ^ p[i]) * 0x100000001b3ull;
  return h;
}

// Deterministic pseudo-random numbers (splitmix64) for choices derived from the input.
class Rng {
 public:
  explicit Rng(uint64_t seed) : s_(seed) {}
  uint64_t next() {
    uint64_t z = (s_ += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  }
  uint32_t below(uint32_t n) { return n ? uint32_t(next() % n) : 0; }

 private:
  uint64_t s_;
};

}  // namespace giv::fuzz

#endif  // GIV_FUZZ_COMMON_H
