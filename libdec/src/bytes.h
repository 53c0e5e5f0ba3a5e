// Bounds-checked little-endian reader and writer helpers shared by the parsers.
// The reader never reads past its end: a short read sets a sticky failure flag and yields 0, so a
// parser can read a whole fixed structure and check ok() once.
#ifndef GIV_BYTES_H
#define GIV_BYTES_H

#include <cstddef>
#include <cstdint>
#include <cstring>

namespace giv::dec {

inline uint16_t load_u16(const uint8_t* p) {
  return uint16_t(p[0] | p[1] << 8);
}
inline uint32_t load_u32(const uint8_t* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}
inline uint64_t load_u64(const uint8_t* p) {
  return uint64_t(load_u32(p)) | uint64_t(load_u32(p + 4)) << 32;
}

class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  size_t remaining() const { return size_ - pos_; }
  size_t position() const { return pos_; }
  bool ok() const { return ok_; }
  const uint8_t* current() const { return data_ + pos_; }

  uint8_t u8() { return has(1) ? data_[pos_++] : 0; }
  uint16_t u16() { return take<uint16_t>(2, load_u16); }
  uint32_t u32() { return take<uint32_t>(4, load_u32); }
  uint64_t u64() { return take<uint64_t>(8, load_u64); }
  float f32() {
    const uint32_t bits = u32();
    float f;
    std::memcpy(&f, &bits, sizeof f);
    return f;
  }
  // Skips n bytes; fails (and skips nothing) when fewer remain.
  bool skip(size_t n) {
    if (!has(n)) return false;
    pos_ += n;
    return true;
  }

 private:
  bool has(size_t n) {
    if (!ok_ || n > size_ - pos_) {
      ok_ = false;
      return false;
    }
    return true;
  }
  template <typename T, typename F>
  T take(size_t n, F load) {
    if (!has(n)) return 0;
    const T v = load(data_ + pos_);
    pos_ += n;
    return v;
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace giv::dec

#endif  // GIV_BYTES_H
