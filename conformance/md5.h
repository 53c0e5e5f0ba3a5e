// MD5 (RFC 1321) for conformance hashes: plane samples, meshes, metadata bodies. Header-only,
// written from the RFC; checked against the RFC's test suite by `giv_conformance --self-test`.
#ifndef GIV_CONFORMANCE_MD5_H
#define GIV_CONFORMANCE_MD5_H

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

namespace giv::conf {

class Md5 {
 public:
  Md5() { reset(); }
  void reset() {
    h_[0] = 0x67452301u;
    h_[1] = 0xefcdab89u;
    h_[2] = 0x98badcfeu;
    h_[3] = 0x10325476u;
    len_ = 0;
    fill_ = 0;
  }
  void update(const void* data, size_t size) {
    const uint8_t* p = static_cast<const uint8_t*>(data);
    len_ += size;
    while (size > 0) {
      const size_t n = size < 64 - fill_ ? size : 64 - fill_;
      std::memcpy(buf_ + fill_, p, n);
      fill_ += n;
      p += n;
      size -= n;
      if (fill_ == 64) {
        block(buf_);
        fill_ = 0;
      }
    }
  }
  void update_u32(uint32_t v) {
    const uint8_t b[4] = {uint8_t(v), uint8_t(v >> 8), uint8_t(v >> 16), uint8_t(v >> 24)};
    update(b, 4);
  }
  // Lowercase hex digest; the object must be reset() before reuse.
  std::string hex() {
    const uint64_t bits = len_ * 8;
    const uint8_t pad = 0x80;
    update(&pad, 1);
    const uint8_t zero = 0;
    while (fill_ != 56) update(&zero, 1);
    uint8_t l[8];
    for (int i = 0; i < 8; ++i) l[i] = uint8_t(bits >> (8 * i));
    update(l, 8);
    static const char* kHex = "0123456789abcdef";
    std::string s;
    for (uint32_t w : h_)
      for (int i = 0; i < 4; ++i) {
        const uint8_t b = uint8_t(w >> (8 * i));
        s += kHex[b >> 4];
        s += kHex[b & 15];
      }
    return s;
  }
  static std::string of(const void* data, size_t size) {
    Md5 m;
    m.update(data, size);
    return m.hex();
  }

 private:
  static uint32_t rol(uint32_t x, int c) { return (x << c) | (x >> (32 - c)); }
  void block(const uint8_t* b) {
    static const uint32_t k[64] = {
        0xd76aa478, 0xe8c7b756, 0x242070db, 0xc1bdceee, 0xf57c0faf, 0x4787c62a, 0xa8304613,
        0xfd469501, 0x698098d8, 0x8b44f7af, 0xffff5bb1, 0x895cd7be, 0x6b901122, 0xfd987193,
        0xa679438e, 0x49b40821, 0xf61e2562, 0xc040b340, 0x265e5a51, 0xe9b6c7aa, 0xd62f105d,
        0x02441453, 0xd8a1e681, 0xe7d3fbc8, 0x21e1cde6, 0xc33707d6, 0xf4d50d87, 0x455a14ed,
        0xa9e3e905, 0xfcefa3f8, 0x676f02d9, 0x8d2a4c8a, 0xfffa3942, 0x8771f681, 0x6d9d6122,
        0xfde5380c, 0xa4beea44, 0x4bdecfa9, 0xf6bb4b60, 0xbebfbc70, 0x289b7ec6, 0xeaa127fa,
        0xd4ef3085, 0x04881d05, 0xd9d4d039, 0xe6db99e5, 0x1fa27cf8, 0xc4ac5665, 0xf4292244,
        0x432aff97, 0xab9423a7, 0xfc93a039, 0x655b59c3, 0x8f0ccc92, 0xffeff47d, 0x85845dd1,
        0x6fa87e4f, 0xfe2ce6e0, 0xa3014314, 0x4e0811a1, 0xf7537e82, 0xbd3af235, 0x2ad7d2bb,
        0xeb86d391};
    static const int r[16] = {7, 12, 17, 22, 5, 9, 14, 20, 4, 11, 16, 23, 6, 10, 15, 21};
    uint32_t m[16];
    for (int i = 0; i < 16; ++i)
      m[i] = uint32_t(b[4 * i]) | uint32_t(b[4 * i + 1]) << 8 | uint32_t(b[4 * i + 2]) << 16 |
             uint32_t(b[4 * i + 3]) << 24;
    uint32_t a = h_[0], bb = h_[1], c = h_[2], d = h_[3];
    for (int i = 0; i < 64; ++i) {
      uint32_t f;
      int g;
      if (i < 16) {
        f = (bb & c) | (~bb & d);
        g = i;
      } else if (i < 32) {
        f = (d & bb) | (~d & c);
        g = (5 * i + 1) & 15;
      } else if (i < 48) {
        f = bb ^ c ^ d;
        g = (3 * i + 5) & 15;
      } else {
        f = c ^ (bb | ~d);
        g = (7 * i) & 15;
      }
      const uint32_t t = d;
      d = c;
      c = bb;
      bb = bb + rol(a + f + k[i] + m[g], r[(i / 16) * 4 + (i & 3)]);
      a = t;
    }
    h_[0] += a;
    h_[1] += bb;
    h_[2] += c;
    h_[3] += d;
  }

  uint32_t h_[4];
  uint64_t len_;
  uint8_t buf_[64];
  size_t fill_;
};

}  // namespace giv::conf

#endif  // GIV_CONFORMANCE_MD5_H
