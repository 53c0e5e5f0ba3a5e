// Thin C++ RAII wrapper over the C API (giv_dec.h). Header-only; no exceptions.
#ifndef GIV_DEC_HPP
#define GIV_DEC_HPP

#include <cstddef>
#include <cstdint>
#include <utility>

#include "giv/giv_dec.h"

namespace giv {

class Decoder {
 public:
  Decoder() = default;
  ~Decoder() { giv_decoder_destroy(&dec_); }
  Decoder(const Decoder&) = delete;
  Decoder& operator=(const Decoder&) = delete;
  Decoder(Decoder&& o) noexcept : dec_(std::exchange(o.dec_, nullptr)) {}
  Decoder& operator=(Decoder&& o) noexcept {
    if (this != &o) {
      giv_decoder_destroy(&dec_);
      dec_ = std::exchange(o.dec_, nullptr);
    }
    return *this;
  }

  // settings == nullptr: defaults.
  [[nodiscard]] giv_status create(const giv_settings* settings = nullptr) {
    giv_decoder_destroy(&dec_);
    return giv_decoder_create(settings, &dec_);
  }
  explicit operator bool() const { return dec_ != nullptr; }
  giv_decoder* get() const { return dec_; }

  [[nodiscard]] giv_status push(const uint8_t* data, size_t size, size_t* consumed = nullptr) {
    return giv_decoder_push(dec_, data, size, consumed);
  }
  [[nodiscard]] giv_status end_of_input() { return giv_decoder_end_of_input(dec_); }
  [[nodiscard]] giv_status info(giv_sequence_info* out) { return giv_decoder_get_info(dec_, out); }
  [[nodiscard]] giv_status segment(uint32_t i, giv_segment_info* out) {
    return giv_decoder_get_segment(dec_, i, out);
  }
  [[nodiscard]] giv_status select_tier(uint32_t tier) {
    return giv_decoder_select_tier(dec_, tier);
  }
  [[nodiscard]] giv_status next_access_unit(giv_access_unit* out) {
    return giv_decoder_next_access_unit(dec_, out);
  }
  [[nodiscard]] giv_status load_index(const uint8_t* data, size_t size) {
    return giv_decoder_load_index(dec_, data, size);
  }
  [[nodiscard]] giv_status seek(uint32_t frame, uint64_t* byte_offset) {
    return giv_decoder_seek(dec_, frame, byte_offset);
  }
  [[nodiscard]] giv_status mesh_capacity(uint32_t tier, uint32_t* max_vertices,
                                         uint32_t* max_triangles) {
    return giv_decoder_mesh_capacity(dec_, tier, max_vertices, max_triangles);
  }
  [[nodiscard]] giv_status reconstruct(uint32_t frame, const giv_picture& picture, giv_mesh* mesh) {
    return giv_decoder_reconstruct(dec_, frame, &picture, mesh);
  }
  const char* last_error() const { return giv_decoder_last_error(dec_); }

 private:
  giv_decoder* dec_ = nullptr;
};

}  // namespace giv

#endif  // GIV_DEC_HPP
