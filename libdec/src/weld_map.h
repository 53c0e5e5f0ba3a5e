// Weld classes of one tier layout (spec/reconstruction.md rule 3) and the output numbering of
// their representatives (rule 7), with O(1) queries per sample. Used by Reconstructor::prepare.
#ifndef GIV_WELD_MAP_H
#define GIV_WELD_MAP_H

#include <cstdint>
#include <string>
#include <vector>

#include "format.h"
#include "giv/giv_dec.h"

namespace giv::dec::weld {

// Grid sample -> perimeter coordinate (inverse of fmt::perimeter_to_grid) for a boundary sample.
inline uint32_t grid_to_perimeter(uint32_t x, uint32_t y, uint32_t l) {
  if (y == 0) return x;
  if (x == l) return l + y;
  if (y == l) return 3 * l - x;
  return 4 * l - y;
}

// Weld classes of one tier: per-perimeter-sample class data plus O(1) lookups for any sample.
class WeldMap {
 public:
  // Validates the tier layout (format.h LAYT validity) and builds the classes.
  giv_status build(const fmt::Layout& layout, const fmt::TierLayout& tier, std::string* message);

  uint32_t raster(uint32_t x, uint32_t y) const { return y * n_ + x; }
  bool boundary(uint32_t x, uint32_t y) const { return x == 0 || y == 0 || x == l_ || y == l_; }
  uint32_t key_of(uint32_t x, uint32_t y) const { return key_[grid_to_perimeter(x, y, l_)]; }
  // Lowest raster index of the class of (x, y).
  uint32_t rep(uint32_t x, uint32_t y) const {
    return boundary(x, y) ? key_rep_[key_of(x, y)] : raster(x, y);
  }
  uint32_t class_size(uint32_t x, uint32_t y) const {
    return boundary(x, y) ? key_count_[key_of(x, y)] : 1;
  }
  bool singleton(uint32_t x, uint32_t y) const { return class_size(x, y) == 1; }
  bool is_rep(uint32_t x, uint32_t y) const { return rep(x, y) == raster(x, y); }
  bool simple_quad(uint32_t x, uint32_t y) const {
    return singleton(x, y) && singleton(x + 1, y) && singleton(x + 1, y + 1) && singleton(x, y + 1);
  }
  // Members of the class with this key, as x | y << 16.
  void members(uint32_t key, const uint32_t** first, uint32_t* count) const {
    *first = members_.data() + member_start_[key];
    *count = member_start_[key + 1] - member_start_[key];
  }

  uint32_t n_ = 0, l_ = 0;

 private:
  std::vector<uint32_t> key_;        // per perimeter coordinate
  std::vector<uint32_t> key_rep_;    // per key: lowest raster index
  std::vector<uint32_t> key_count_;  // per key: number of distinct samples
  std::vector<uint32_t> member_start_, members_;
};

// Output index of every representative when all classes are referenced, in O(1) per query.
class VertexNumbering {
 public:
  void build(const WeldMap& w) {
    const uint32_t n = w.n_, l = w.l_;
    row_base_.assign(size_t(n) + 1, 0);
    first_prefix_.assign(size_t(n) + 1, 0);
    last_prefix_.assign(size_t(n) + 1, 0);
    for (uint32_t x = 0; x < n; ++x) {
      first_prefix_[x + 1] = first_prefix_[x] + w.is_rep(x, 0);
      last_prefix_[x + 1] = last_prefix_[x] + w.is_rep(x, l);
    }
    left_rep_.assign(n, 0);
    right_rep_.assign(n, 0);
    for (uint32_t y = 0; y < n; ++y) {
      uint32_t count;
      if (y == 0) {
        count = first_prefix_[n];
      } else if (y == l) {
        count = last_prefix_[n];
      } else {
        left_rep_[y] = w.is_rep(0, y);
        right_rep_[y] = w.is_rep(l, y);
        count = left_rep_[y] + (n - 2) + right_rep_[y];
      }
      row_base_[y + 1] = row_base_[y] + count;
    }
    l_ = l;
  }
  uint32_t total() const { return row_base_.back(); }
  // Valid for a representative (x, y).
  uint32_t index(uint32_t x, uint32_t y) const {
    if (y == 0) return row_base_[0] + first_prefix_[x];
    if (y == l_) return row_base_[y] + last_prefix_[x];
    return row_base_[y] + (x == 0 ? 0 : left_rep_[y] + (x - 1));
  }

 private:
  uint32_t l_ = 0;
  std::vector<uint32_t> row_base_, first_prefix_, last_prefix_;
  std::vector<uint8_t> left_rep_, right_rep_;
};

}  // namespace giv::dec::weld

#endif  // GIV_WELD_MAP_H
