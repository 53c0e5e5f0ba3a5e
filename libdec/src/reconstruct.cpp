// Mesh reconstruction (spec/reconstruction.md).
//
// prepare() classifies every sample: interior samples and unmated boundary samples are singleton
// classes; mated boundary samples and repeated cut nodes form welded classes. A quad whose four
// corners are singletons ("simple") can never yield a degenerate or duplicated triangle, so its
// two triangles go straight to the output with affine indices. Only the quads that touch a welded
// class ("seam quads", a ring of about 4N) need the clean-up of rule 6; their four possible
// triangles and the groups of possible duplicates are precomputed here, so run() only evaluates
// the diagonals and counts orientations. A class can lose all its triangles only if none of its
// samples is a corner of a simple quad ("uncertain" classes); run() tracks just those.
#include "reconstruct.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

// SSE2 kernels for the two bulk loops (x86-64 baseline); a portable scalar path elsewhere or with
// -DGIV_NO_SIMD. Both give identical bytes: integer arithmetic, and separate IEEE mul / add.
#if defined(__SSE2__) && !defined(GIV_NO_SIMD)
#include <emmintrin.h>
#define GIV_SSE2 1
#endif

namespace giv::dec {
namespace {

giv_status fail(std::string* message, giv_status status, const char* text) {
  if (message) *message = text;
  return status;
}

// Grid sample -> perimeter coordinate (inverse of fmt::perimeter_to_grid) for a boundary sample.
uint32_t grid_to_perimeter(uint32_t x, uint32_t y, uint32_t l) {
  if (y == 0) return x;
  if (x == l) return l + y;
  if (y == l) return 3 * l - x;
  return 4 * l - y;
}

inline uint32_t load_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
inline void store_u32(uint8_t* p, uint32_t v) {
  std::memcpy(p, &v, 4);
}

// Weld classes of one tier: per-perimeter-sample class data plus O(1) lookups for any sample.
class WeldMap {
 public:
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

giv_status WeldMap::build(const fmt::Layout& layout, const fmt::TierLayout& tier,
                          std::string* message) {
  n_ = tier.grid_size;
  l_ = n_ - 1;
  const uint32_t perimeter = 4 * l_;
  const auto& segs = tier.segments;
  if (segs.empty()) return fail(message, GIV_ERR_CORRUPT, "layout tier has no segments");
  if (segs.size() > perimeter) return fail(message, GIV_ERR_CORRUPT, "too many layout segments");

  // Tiling, path and node bounds, mates, node continuity (format.h LAYT validity).
  std::vector<uint32_t> first_use(layout.paths.size(), UINT32_MAX);
  std::vector<uint8_t> uses(layout.paths.size(), 0);
  uint64_t expect = 0;
  for (size_t k = 0; k < segs.size(); ++k) {
    const fmt::LayoutSegment& sg = segs[k];
    if (sg.start != expect || sg.length == 0 || uint64_t(sg.start) + sg.length > perimeter)
      return fail(message, GIV_ERR_CORRUPT, "layout segments do not tile the perimeter");
    expect = uint64_t(sg.start) + sg.length;
    if (sg.path >= layout.paths.size())
      return fail(message, GIV_ERR_CORRUPT, "layout segment names a missing path");
    const fmt::LayoutPath& p = layout.paths[sg.path];
    if (p.start_node >= layout.node_count || p.end_node >= layout.node_count)
      return fail(message, GIV_ERR_CORRUPT, "layout path names a missing node");
    if (uses[sg.path] == 2) return fail(message, GIV_ERR_CORRUPT, "layout path used 3 times");
    if (uses[sg.path] == 1) {
      const fmt::LayoutSegment& mate = segs[first_use[sg.path]];
      if (mate.length != sg.length || mate.reversed == sg.reversed)
        return fail(message, GIV_ERR_CORRUPT, "layout mates differ in length or direction");
    } else {
      first_use[sg.path] = uint32_t(k);
    }
    ++uses[sg.path];
  }
  if (expect != perimeter)
    return fail(message, GIV_ERR_CORRUPT, "layout segments do not tile the perimeter");
  for (size_t k = 0; k < segs.size(); ++k) {
    const fmt::LayoutSegment& a = segs[k];
    const fmt::LayoutSegment& b = segs[(k + 1) % segs.size()];
    const fmt::LayoutPath& pa = layout.paths[a.path];
    const fmt::LayoutPath& pb = layout.paths[b.path];
    const uint16_t a_end = a.reversed ? pa.start_node : pa.end_node;
    const uint16_t b_start = b.reversed ? pb.end_node : pb.start_node;
    if (a_end != b_start)
      return fail(message, GIV_ERR_CORRUPT, "layout segment does not end where the next starts");
  }

  // Key space: nodes, then the inner positions 1..n-1 of every used path.
  std::vector<uint32_t> path_offset(layout.paths.size(), 0);
  uint32_t keys = layout.node_count;
  for (size_t p = 0; p < layout.paths.size(); ++p) {
    if (!uses[p]) continue;
    path_offset[p] = keys;
    keys += segs[first_use[p]].length - 1;
  }
  key_.assign(perimeter, UINT32_MAX);
  for (const fmt::LayoutSegment& sg : segs) {
    const fmt::LayoutPath& p = layout.paths[sg.path];
    for (uint32_t j = 0; j <= sg.length; ++j) {
      const uint32_t s = (sg.start + j) % perimeter;
      const uint32_t c = sg.reversed ? sg.length - j : j;
      const uint32_t key = c == 0           ? p.start_node
                           : c == sg.length ? p.end_node
                                            : path_offset[sg.path] + c - 1;
      if (key_[s] != UINT32_MAX && key_[s] != key)
        return fail(message, GIV_ERR_INTERNAL, "weld key conflict");  // excluded by the checks
      key_[s] = key;
    }
  }
  key_rep_.assign(keys, UINT32_MAX);
  key_count_.assign(keys, 0);
  member_start_.assign(size_t(keys) + 1, 0);
  for (uint32_t s = 0; s < perimeter; ++s) {
    uint32_t x, y;
    fmt::perimeter_to_grid(s, n_, &x, &y);
    const uint32_t k = key_[s];
    key_rep_[k] = std::min(key_rep_[k], raster(x, y));
    ++key_count_[k];
    ++member_start_[k + 1];
  }
  for (uint32_t k = 0; k < keys; ++k) member_start_[k + 1] += member_start_[k];
  members_.assign(perimeter, 0);
  std::vector<uint32_t> fill(member_start_.begin(), member_start_.end() - 1);
  for (uint32_t s = 0; s < perimeter; ++s) {
    uint32_t x, y;
    fmt::perimeter_to_grid(s, n_, &x, &y);
    members_[fill[key_[s]]++] = x | y << 16;
  }
  return GIV_OK;
}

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

}  // namespace

giv_status Reconstructor::prepare(const fmt::Layout& layout, size_t tier_index,
                                  const fmt::TierInfo& tier, std::string* message) {
  *this = Reconstructor();
  if (tier_index >= layout.tiers.size())
    return fail(message, GIV_ERR_INVALID_ARG, "tier index out of range for the layout");
  const fmt::TierLayout& tl = layout.tiers[tier_index];
  const uint32_t n = tl.grid_size;
  if (n != tier.grid_size)
    return fail(message, GIV_ERR_CORRUPT, "layout grid size differs from the sequence header");
  if (n < fmt::kMinGridSize || n > fmt::kMaxGridSize)
    return fail(message, GIV_ERR_CORRUPT, "grid size out of range");
  if (tier.bit_depth != 8 && tier.bit_depth != 10)
    return fail(message, GIV_ERR_CORRUPT, "bit depth must be 8 or 10");

  WeldMap w;
  if (giv_status st = w.build(layout, tl, message); st != GIV_OK) return st;
  VertexNumbering num;
  num.build(w);
  const uint32_t l = n - 1;

  // Columns of row y that need individual treatment (samples within one of the border); the others
  // are interior singletons whose quads are all simple.
  auto special = [&](uint32_t y, std::vector<uint32_t>* cols) {
    cols->clear();
    if (y <= 1 || y + 1 >= l) {
      for (uint32_t x = 0; x < n; ++x) cols->push_back(x);
    } else {
      for (uint32_t x : {0u, 1u, l - 1, l})
        if (cols->empty() || cols->back() < x) cols->push_back(x);
    }
  };
  auto guaranteed = [&](uint32_t x, uint32_t y) {  // corner of a simple quad
    for (uint32_t qy = y ? y - 1 : 0; qy <= std::min(y, l - 1); ++qy)
      for (uint32_t qx = x ? x - 1 : 0; qx <= std::min(x, l - 1); ++qx)
        if (w.simple_quad(qx, qy)) return true;
    return false;
  };

  // Uncertain classes and the position program, both in raster order of representatives.
  std::vector<uint32_t> cols;
  auto add_span = [&](uint32_t x, uint32_t y, uint32_t count) {
    if (!pos_ops_.empty()) {
      PosOp& last = pos_ops_.back();
      if (last.count && last.y == y && last.x + last.count == x) {
        last.count += count;
        return;
      }
    }
    pos_ops_.push_back({x, y, count});
  };
  for (uint32_t y = 0; y < n; ++y) {
    special(y, &cols);
    uint32_t next = 0;  // first column not yet handled
    for (uint32_t x : cols) {
      if (x > next) add_span(next, y, x - next);
      next = x + 1;
      if (!w.is_rep(x, y)) continue;
      if (w.singleton(x, y) && guaranteed(x, y)) {
        add_span(x, y, 1);
        continue;
      }
      UncertainClass uc;
      uc.rep = w.raster(x, y);
      uc.first = uint32_t(class_members_.size());
      if (w.boundary(x, y)) {
        const uint32_t* m;
        w.members(w.key_of(x, y), &m, &uc.count);
        class_members_.insert(class_members_.end(), m, m + uc.count);
      } else {
        uc.count = 1;
        class_members_.push_back(x | y << 16);
      }
      pos_ops_.push_back({uint32_t(uncertain_.size()), y, 0});
      uncertain_.push_back(uc);
    }
    if (n > next) add_span(next, y, n - next);
  }
  std::vector<uint32_t> unc_reps(uncertain_.size());
  for (size_t u = 0; u < uncertain_.size(); ++u) unc_reps[u] = uncertain_[u].rep;
  auto rank = [&](uint32_t r) {
    return uint32_t(std::lower_bound(unc_reps.begin(), unc_reps.end(), r) - unc_reps.begin());
  };
  auto unc_id = [&](uint32_t r) -> uint16_t {
    const uint32_t k = rank(r);
    return k < unc_reps.size() && unc_reps[k] == r ? uint16_t(k + 1) : 0;
  };

  // Seam quads and emission program, raster order of quads.
  for (uint32_t y = 0; y < l; ++y) {
    cols.clear();
    if (y == 0 || y + 1 == l) {
      for (uint32_t x = 0; x < l; ++x) cols.push_back(x);
    } else {
      cols.push_back(0);
      if (l > 1) cols.push_back(l - 1);
    }
    uint32_t next = 0;
    auto add_run = [&](uint32_t x0, uint32_t count) {
      if (!count) return;
      if (!emit_ops_.empty()) {
        EmitOp& last = emit_ops_.back();
        if (last.count && last.y == y && last.x0 + last.count == x0) {
          last.count += count;
          simple_triangles_ += 2 * count;
          return;
        }
      }
      emit_ops_.push_back({y, x0, count, num.index(x0, y), num.index(x0, y + 1),
                           rank(w.raster(x0, y)), rank(w.raster(x0, y + 1))});
      simple_triangles_ += 2 * count;
    };
    for (uint32_t x : cols) {
      if (x > next) add_run(next, x - next);
      next = x + 1;
      if (w.simple_quad(x, y)) {
        add_run(x, 1);
        continue;
      }
      emit_ops_.push_back({y, uint32_t(seam_quads_.size()), 0, 0, 0, 0, 0});
      seam_quads_.push_back({x, y});
    }
    if (l > next) add_run(next, l - next);
  }

  // The four possible triangles of every seam quad, and groups of possible duplicates.
  struct Entry {
    uint32_t sorted[3];
    uint32_t tri;
  };
  std::vector<Entry> entries;
  seam_tris_.resize(seam_quads_.size() * 4);
  for (size_t k = 0; k < seam_quads_.size(); ++k) {
    const uint32_t x = seam_quads_[k].x, y = seam_quads_[k].y;
    const uint32_t px[4] = {x, x + 1, x + 1, x}, py[4] = {y, y, y + 1, y + 1};  // a, b, c, d
    static constexpr uint8_t kCorners[4][3] = {{0, 1, 2}, {0, 2, 3}, {0, 1, 3}, {1, 2, 3}};
    for (int i = 0; i < 4; ++i) {
      SeamTri& t = seam_tris_[4 * k + i];
      uint32_t reps[3];
      for (int v = 0; v < 3; ++v) {
        const uint32_t cx = px[kCorners[i][v]], cy = py[kCorners[i][v]];
        reps[v] = w.rep(cx, cy);
        t.vtx[v] = num.index(reps[v] % n, reps[v] / n);
        t.rank[v] = rank(reps[v]);
        t.unc[v] = unc_id(reps[v]);
      }
      if (reps[0] == reps[1] || reps[1] == reps[2] || reps[0] == reps[2]) {
        t.kind = kDegenerate;
        t.positive = 0;
        continue;
      }
      t.kind = kUnique;
      // Positive: a cyclic rotation of the ascending triple.
      const int m = reps[0] < reps[1] ? (reps[0] < reps[2] ? 0 : 2) : (reps[1] < reps[2] ? 1 : 2);
      t.positive = reps[(m + 1) % 3] < reps[(m + 2) % 3];
      Entry e;
      std::copy(reps, reps + 3, e.sorted);
      std::sort(e.sorted, e.sorted + 3);
      e.tri = uint32_t(4 * k + i);
      entries.push_back(e);
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::lexicographical_compare(a.sorted, a.sorted + 3, b.sorted, b.sorted + 3) ||
           (std::equal(a.sorted, a.sorted + 3, b.sorted) && a.tri < b.tri);
  });
  for (size_t i = 0; i < entries.size();) {
    size_t j = i + 1;
    while (j < entries.size() &&
           std::equal(entries[i].sorted, entries[i].sorted + 3, entries[j].sorted))
      ++j;
    if (j - i > 1) {
      groups_.push_back({uint32_t(group_members_.size()), uint32_t(j - i)});
      for (size_t e = i; e < j; ++e) {
        group_members_.push_back(entries[e].tri);
        seam_tris_[entries[e].tri].kind = kShared;
      }
    }
    i = j;
  }

  // run() scratch inside out->positions: prefix u32[U + 1] | diag u8[Q] | keep u8[4Q] | ref u8[U].
  scratch_bytes_ = 4 * (uncertain_.size() + 1) + 5 * seam_quads_.size() + uncertain_.size();
  if (scratch_bytes_ > size_t(12) * max_vertices(n) || uncertain_.size() >= 0xFFFF)
    return fail(message, GIV_ERR_INTERNAL, "reconstruction scratch does not fit");
  classes_ = num.total();
  n_ = n;
  bit_depth_ = tier.bit_depth;
  layout_id_ = layout.id;
  return GIV_OK;
}

namespace {

template <typename T>
inline const T* row_ptr(const Picture& p, int c, uint32_t y) {
  return reinterpret_cast<const T*>(static_cast<const uint8_t*>(p.planes[c]) +
                                    size_t(y) * p.stride_bytes[c]);
}

// 1 when the b-d diagonal is used (D_ac > D_bd). Valid samples are < 1024, so the sums are
// < 2^22 and 32-bit arithmetic is exact; unsigned so that out-of-range samples (rejected after
// the fact) cannot overflow.
template <typename T>
inline uint32_t choose_bd(const T* const top[3], const T* const bot[3], uint32_t x) {
  uint32_t dac = 0, dbd = 0;
  for (int c = 0; c < 3; ++c) {
    const uint32_t e1 = uint32_t(top[c][x]) - uint32_t(bot[c][x + 1]);
    const uint32_t e2 = uint32_t(top[c][x + 1]) - uint32_t(bot[c][x]);
    dac += e1 * e1;
    dbd += e2 * e2;
  }
  return dac > dbd;
}

#ifdef GIV_SSE2
// Eight samples widened to 16-bit lanes.
inline __m128i load8x16(const uint16_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}
inline __m128i load8x16(const uint8_t* p) {
  return _mm_unpacklo_epi8(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)),
                           _mm_setzero_si128());
}
// Sum over the planes of e_c^2 for 8 lanes: pmaddwd on (X, Y) pairs plus (Z, 0).
inline void sum_squares(const __m128i e[3], __m128i* lo, __m128i* hi) {
  const __m128i z = _mm_setzero_si128();
  const __m128i xy_lo = _mm_unpacklo_epi16(e[0], e[1]), xy_hi = _mm_unpackhi_epi16(e[0], e[1]);
  const __m128i z_lo = _mm_unpacklo_epi16(e[2], z), z_hi = _mm_unpackhi_epi16(e[2], z);
  *lo = _mm_add_epi32(_mm_madd_epi16(xy_lo, xy_lo), _mm_madd_epi16(z_lo, z_lo));
  *hi = _mm_add_epi32(_mm_madd_epi16(xy_hi, xy_hi), _mm_madd_epi16(z_hi, z_hi));
}
// Quads x .. x+7 (reads columns x .. x+8): 32-bit lanes all ones where b-d is used. Valid samples
// give exact 16-bit differences and 32-bit sums; out-of-range ones just wrap (rejected later).
template <typename T>
inline void choose_bd8(const T* const top[3], const T* const bot[3], uint32_t x, __m128i* lo,
                       __m128i* hi) {
  __m128i e1[3], e2[3];
  for (int c = 0; c < 3; ++c) {
    e1[c] = _mm_sub_epi16(load8x16(top[c] + x), load8x16(bot[c] + x + 1));
    e2[c] = _mm_sub_epi16(load8x16(top[c] + x + 1), load8x16(bot[c] + x));
  }
  __m128i ac_lo, ac_hi, bd_lo, bd_hi;
  sum_squares(e1, &ac_lo, &ac_hi);
  sum_squares(e2, &bd_lo, &bd_hi);
  *lo = _mm_cmpgt_epi32(ac_lo, bd_lo);
  *hi = _mm_cmpgt_epi32(ac_hi, bd_hi);
}
// Indices of 4 quads from their masks m (0 / -1). Per pair of quads (ia, id of the first):
//   [ia, ia+1, id+1+m0, ia-m0] [id+1, id, ia+1, ia+2] [id+2+m1, ia+1-m1, id+2, id+1]
struct RunIndices {
  __m128i b0, b1, b2;
  RunIndices(uint32_t ia, uint32_t id)
      : b0(_mm_setr_epi32(int(ia), int(ia + 1), int(id + 1), int(ia))),
        b1(_mm_setr_epi32(int(id + 1), int(id), int(ia + 1), int(ia + 2))),
        b2(_mm_setr_epi32(int(id + 2), int(ia + 1), int(id + 2), int(id + 1))) {}
  inline uint32_t* pair(__m128i p, uint32_t* w) {  // p = [m1, m1, m0, m0]
    const __m128i k0 = _mm_setr_epi32(0, 0, -1, 1), k2 = _mm_setr_epi32(-1, 1, 0, 0);
    const __m128i two = _mm_set1_epi32(2);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(w), _mm_add_epi32(b0, _mm_and_si128(p, k0)));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(w + 4), b1);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(w + 8), _mm_add_epi32(b2, _mm_and_si128(p, k2)));
    b0 = _mm_add_epi32(b0, two);
    b1 = _mm_add_epi32(b1, two);
    b2 = _mm_add_epi32(b2, two);
    return w + 12;
  }
  inline uint32_t* quad4(__m128i m, uint32_t* w) {
    w = pair(_mm_shuffle_epi32(m, _MM_SHUFFLE(0, 0, 1, 1)), w);
    return pair(_mm_shuffle_epi32(m, _MM_SHUFFLE(2, 2, 3, 3)), w);
  }
};
#endif

// Two triangles per quad of a run of simple quads; indices are affine along the run:
// a-c: (ia, ia+1, id+1), (ia, id+1, id); b-d: (ia, ia+1, id), (ia+1, id+1, id).
template <typename T>
inline uint32_t* emit_run(const T* const top[3], const T* const bot[3], uint32_t x0, uint32_t count,
                          uint32_t ia, uint32_t id, uint32_t* w) {
  uint32_t i = 0;
#ifdef GIV_SSE2
  RunIndices ri(ia, id);
  for (; i + 8 <= count; i += 8) {
    __m128i lo, hi;
    choose_bd8<T>(top, bot, x0 + i, &lo, &hi);
    w = ri.quad4(lo, w);
    w = ri.quad4(hi, w);
  }
  ia += i;
  id += i;
#endif
  for (; i < count; ++i, ++ia, ++id, w += 6) {
    const uint32_t m = 0u - choose_bd<T>(top, bot, x0 + i);
    w[0] = ia;
    w[1] = ia + 1;
    w[2] = id + 1 + m;
    w[3] = ia - m;
    w[4] = id + 1;
    w[5] = id;
  }
  return w;
}

#ifdef GIV_SSE2
// Four samples per plane -> 12 interleaved floats: origin + float(q) * step (mulps, addps).
// Planar x, y, z of 4 vertices -> 12 interleaved floats.
inline void store_xyz4(__m128 x, __m128 y, __m128 z, float* pos) {
  const __m128 xy_lo = _mm_unpacklo_ps(x, y), xy_hi = _mm_unpackhi_ps(x, y);
  const __m128 t0 = _mm_shuffle_ps(z, xy_lo, _MM_SHUFFLE(2, 2, 0, 0));         // z0 z0 x1 x1
  const __m128 t1 = _mm_shuffle_ps(xy_lo, z, _MM_SHUFFLE(1, 1, 3, 3));         // y1 y1 z1 z1
  const __m128 t2 = _mm_shuffle_ps(z, xy_hi, _MM_SHUFFLE(2, 2, 2, 2));         // z2 z2 x3 x3
  const __m128 t3 = _mm_shuffle_ps(xy_hi, z, _MM_SHUFFLE(3, 3, 3, 3));         // y3 y3 z3 z3
  _mm_storeu_ps(pos, _mm_shuffle_ps(xy_lo, t0, _MM_SHUFFLE(2, 0, 1, 0)));      // x0 y0 z0 x1
  _mm_storeu_ps(pos + 4, _mm_shuffle_ps(t1, xy_hi, _MM_SHUFFLE(1, 0, 2, 0)));  // y1 z1 x2 y2
  _mm_storeu_ps(pos + 8, _mm_shuffle_ps(t2, t3, _MM_SHUFFLE(2, 0, 2, 0)));     // z2 x3 y3 z3
}
// 12 interleaved floats -> planar x, y, z of 4 vertices.
inline void load_xyz4(const float* pos, __m128* x, __m128* y, __m128* z) {
  const __m128 a0 = _mm_loadu_ps(pos), a1 = _mm_loadu_ps(pos + 4), a2 = _mm_loadu_ps(pos + 8);
  const __m128 x23 = _mm_shuffle_ps(a1, a2, _MM_SHUFFLE(1, 1, 2, 2));  // x2 x2 x3 x3
  *x = _mm_shuffle_ps(a0, x23, _MM_SHUFFLE(2, 0, 3, 0));
  const __m128 y01 = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(0, 0, 1, 1));  // y0 y0 y1 y1
  const __m128 y23 = _mm_shuffle_ps(a1, a2, _MM_SHUFFLE(2, 2, 3, 3));  // y2 y2 y3 y3
  *y = _mm_shuffle_ps(y01, y23, _MM_SHUFFLE(2, 0, 2, 0));
  const __m128 z01 = _mm_shuffle_ps(a0, a1, _MM_SHUFFLE(1, 1, 2, 2));  // z0 z0 z1 z1
  const __m128 z23 = _mm_shuffle_ps(a2, a2, _MM_SHUFFLE(3, 3, 0, 0));  // z2 z2 z3 z3
  *z = _mm_shuffle_ps(z01, z23, _MM_SHUFFLE(2, 0, 2, 0));
}
// Four samples per plane -> 12 interleaved floats: origin + float(q) * step (mulps, addps).
inline void dequantize4(__m128i qx, __m128i qy, __m128i qz, const __m128 o[3], __m128 step,
                        float* pos) {
  store_xyz4(_mm_add_ps(o[0], _mm_mul_ps(_mm_cvtepi32_ps(qx), step)),
             _mm_add_ps(o[1], _mm_mul_ps(_mm_cvtepi32_ps(qy), step)),
             _mm_add_ps(o[2], _mm_mul_ps(_mm_cvtepi32_ps(qz), step)), pos);
}
// One vertex as [x, y, z, 0] and back (8 + 4 byte accesses: never beyond the vertex).
inline __m128 load_xyz(const float* p) {
  return _mm_movelh_ps(_mm_loadl_pi(_mm_setzero_ps(), reinterpret_cast<const __m64*>(p)),
                       _mm_load_ss(p + 2));
}
inline void store_xyz(float* p, __m128 v) {
  _mm_storel_pi(reinterpret_cast<__m64*>(p), v);
  _mm_store_ss(p + 2, _mm_movehl_ps(v, v));
}
#endif

// Dequantizes count consecutive samples into interleaved xyz; returns the OR of the raw samples.
template <typename T>
inline uint32_t dequantize_span(const T* const r[3], uint32_t count, const float origin[3],
                                float step, float* pos) {
  uint32_t i = 0, any = 0;
#ifdef GIV_SSE2
  const __m128 o[3] = {_mm_set1_ps(origin[0]), _mm_set1_ps(origin[1]), _mm_set1_ps(origin[2])};
  const __m128 st = _mm_set1_ps(step);
  const __m128i zero = _mm_setzero_si128();
  __m128i acc = zero;
  for (; i + 8 <= count; i += 8, pos += 24) {
    const __m128i qx = load8x16(r[0] + i), qy = load8x16(r[1] + i), qz = load8x16(r[2] + i);
    acc = _mm_or_si128(acc, _mm_or_si128(qx, _mm_or_si128(qy, qz)));
    dequantize4(_mm_unpacklo_epi16(qx, zero), _mm_unpacklo_epi16(qy, zero),
                _mm_unpacklo_epi16(qz, zero), o, st, pos);
    dequantize4(_mm_unpackhi_epi16(qx, zero), _mm_unpackhi_epi16(qy, zero),
                _mm_unpackhi_epi16(qz, zero), o, st, pos + 12);
  }
  uint16_t lanes[8];
  _mm_storeu_si128(reinterpret_cast<__m128i*>(lanes), acc);
  for (uint16_t v : lanes) any |= v;
#endif
  for (; i < count; ++i, pos += 3) {
    for (int c = 0; c < 3; ++c) {
      any |= r[c][i];
      pos[c] = origin[c] + float(r[c][i]) * step;
    }
  }
  return any;
}

// Rule 8. The SSE2 path does the same IEEE operations per component as the scalar one.
void compute_normals(const float* pos, uint32_t vertices, const uint32_t* idx, uint32_t triangles,
                     float* nrm) {
  std::fill(nrm, nrm + size_t(3) * vertices, 0.0f);
  for (uint32_t t = 0; t < triangles; ++t, idx += 3) {
    const float* p0 = pos + size_t(3) * idx[0];
    const float* p1 = pos + size_t(3) * idx[1];
    const float* p2 = pos + size_t(3) * idx[2];
#ifdef GIV_SSE2
    const __m128 v0 = load_xyz(p0);
    const __m128 e1 = _mm_sub_ps(load_xyz(p1), v0), e2 = _mm_sub_ps(load_xyz(p2), v0);
    // (e1.y e2.z - e1.z e2.y, e1.z e2.x - e1.x e2.z, e1.x e2.y - e1.y e2.x)
    const __m128 e1_yzx = _mm_shuffle_ps(e1, e1, _MM_SHUFFLE(3, 0, 2, 1));
    const __m128 e2_zxy = _mm_shuffle_ps(e2, e2, _MM_SHUFFLE(3, 1, 0, 2));
    const __m128 e1_zxy = _mm_shuffle_ps(e1, e1, _MM_SHUFFLE(3, 1, 0, 2));
    const __m128 e2_yzx = _mm_shuffle_ps(e2, e2, _MM_SHUFFLE(3, 0, 2, 1));
    const __m128 cr = _mm_sub_ps(_mm_mul_ps(e1_yzx, e2_zxy), _mm_mul_ps(e1_zxy, e2_yzx));
    for (int v = 0; v < 3; ++v) {
      float* o = nrm + size_t(3) * idx[v];
      store_xyz(o, _mm_add_ps(load_xyz(o), cr));
    }
#else
    const float e1x = p1[0] - p0[0], e1y = p1[1] - p0[1], e1z = p1[2] - p0[2];
    const float e2x = p2[0] - p0[0], e2y = p2[1] - p0[1], e2z = p2[2] - p0[2];
    const float cx = e1y * e2z - e1z * e2y;
    const float cy = e1z * e2x - e1x * e2z;
    const float cz = e1x * e2y - e1y * e2x;
    for (int v = 0; v < 3; ++v) {
      float* o = nrm + size_t(3) * idx[v];
      o[0] += cx;
      o[1] += cy;
      o[2] += cz;
    }
#endif
  }
  uint32_t v = 0;
#ifdef GIV_SSE2
  const __m128 zero = _mm_setzero_ps(), one = _mm_set1_ps(1.0f);
  for (; v + 4 <= vertices; v += 4, nrm += 12) {
    __m128 x, y, z;
    load_xyz4(nrm, &x, &y, &z);
    const __m128 len =
        _mm_sqrt_ps(_mm_add_ps(_mm_add_ps(_mm_mul_ps(x, x), _mm_mul_ps(y, y)), _mm_mul_ps(z, z)));
    const __m128 is_zero = _mm_cmpeq_ps(len, zero);
    x = _mm_andnot_ps(is_zero, _mm_div_ps(x, len));
    y = _mm_andnot_ps(is_zero, _mm_div_ps(y, len));
    z = _mm_or_ps(_mm_andnot_ps(is_zero, _mm_div_ps(z, len)), _mm_and_ps(is_zero, one));
    store_xyz4(x, y, z, nrm);
  }
#endif
  for (; v < vertices; ++v, nrm += 3) {
    const float len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    if (len == 0.0f) {
      nrm[0] = 0.0f;
      nrm[1] = 0.0f;
      nrm[2] = 1.0f;
    } else {
      nrm[0] /= len;
      nrm[1] /= len;
      nrm[2] /= len;
    }
  }
}

}  // namespace

giv_status Reconstructor::run(const Picture& picture, const fmt::FrameRecord& record, MeshOut* out,
                              std::string* message) const {
  if (!out) return fail(message, GIV_ERR_INVALID_ARG, "null mesh output");
  out->vertex_count = 0;
  out->triangle_count = 0;
  if (!prepared()) return fail(message, GIV_ERR_INVALID_ARG, "reconstructor not prepared");
  if (!out->positions || !out->indices)
    return fail(message, GIV_ERR_INVALID_ARG, "null mesh output buffer");
  if (out->vertex_capacity < max_vertices(n_) || out->triangle_capacity < max_triangles(n_))
    return fail(message, GIV_ERR_INVALID_ARG, "mesh output capacity below max_vertices/triangles");
  if (picture.width != n_ || picture.height != n_)
    return fail(message, GIV_ERR_INVALID_ARG, "picture size differs from the grid size");
  if (picture.bit_depth != bit_depth_)
    return fail(message, GIV_ERR_INVALID_ARG, "picture bit depth differs from the tier");
  const size_t bytes = bit_depth_ > 8 ? 2 : 1;
  for (int c = 0; c < 3; ++c) {
    if (!picture.planes[c] || picture.stride_bytes[c] < n_ * bytes)
      return fail(message, GIV_ERR_INVALID_ARG, "picture plane missing or stride too small");
    if (bytes == 2 &&
        ((reinterpret_cast<uintptr_t>(picture.planes[c]) | picture.stride_bytes[c]) & 1))
      return fail(message, GIV_ERR_INVALID_ARG, "10-bit picture plane not 2-byte aligned");
  }
  if (record.layout_id != layout_id_)
    return fail(message, GIV_ERR_INVALID_ARG, "frame record names another layout");
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(record.origin[c]))
      return fail(message, GIV_ERR_CORRUPT, "frame origin not finite");
  if (!std::isfinite(record.extent) || !(record.extent > 0.0f))
    return fail(message, GIV_ERR_CORRUPT, "frame extent not finite and positive");
  if (bytes == 2) return run_typed<uint16_t>(picture, record, out, message);
  return run_typed<uint8_t>(picture, record, out, message);
}

template <typename T>
giv_status Reconstructor::run_typed(const Picture& picture, const fmt::FrameRecord& record,
                                    MeshOut* out, std::string* message) const {
  const size_t q = seam_quads_.size(), u_count = uncertain_.size();
  uint8_t* const prefix = reinterpret_cast<uint8_t*>(out->positions);
  uint8_t* const diag = prefix + 4 * (u_count + 1);
  uint8_t* const keep = diag + q;
  uint8_t* const ref = keep + 4 * q;

  // 1. Seam quads: diagonals, then rule 6 over the precomputed duplicate groups.
  for (size_t k = 0; k < q; ++k) {
    const uint32_t x = seam_quads_[k].x, y = seam_quads_[k].y;
    const T* top[3] = {row_ptr<T>(picture, 0, y), row_ptr<T>(picture, 1, y),
                       row_ptr<T>(picture, 2, y)};
    const T* bot[3] = {row_ptr<T>(picture, 0, y + 1), row_ptr<T>(picture, 1, y + 1),
                       row_ptr<T>(picture, 2, y + 1)};
    diag[k] = uint8_t(choose_bd<T>(top, bot, x));
  }
  std::memset(keep, 0, 4 * q);
  std::memset(ref, 0, u_count);
  auto generated = [&](uint32_t t) { return diag[t >> 2] == ((t & 2) >> 1); };
  for (size_t k = 0; k < q; ++k) {
    const size_t t = 4 * k + 2 * diag[k];
    keep[t] = seam_tris_[t].kind == kUnique;
    keep[t + 1] = seam_tris_[t + 1].kind == kUnique;
  }
  for (const SharedGroup& g : groups_) {
    uint32_t plus = 0, minus = 0, first_plus = UINT32_MAX, first_minus = UINT32_MAX;
    for (uint32_t i = 0; i < g.count; ++i) {
      const uint32_t t = group_members_[g.first + i];
      if (!generated(t)) continue;
      if (seam_tris_[t].positive) {
        if (!plus++) first_plus = t;
      } else {
        if (!minus++) first_minus = t;
      }
    }
    if (plus != minus) keep[plus > minus ? first_plus : first_minus] = 1;
  }
  uint32_t kept = 0;
  for (size_t t = 0; t < 4 * q; ++t) {
    if (!keep[t]) continue;
    ++kept;
    for (int v = 0; v < 3; ++v)
      if (seam_tris_[t].unc[v]) ref[seam_tris_[t].unc[v] - 1] = 1;
  }
  const uint32_t triangles = simple_triangles_ + kept;
  // Unreferenced uncertain classes: prefix counts for renumbering, and their ids, kept in the
  // unused tail of out->indices (each one lost >= 1 of at most 3 dropped-triangle slots).
  uint32_t* const unref_list = out->indices + size_t(3) * triangles;
  uint32_t unref = 0;
  for (size_t u = 0; u < u_count; ++u) {
    store_u32(prefix + 4 * u, unref);
    if (!ref[u]) unref_list[unref++] = uint32_t(u);
  }
  store_u32(prefix + 4 * u_count, unref);
  const bool renumber = unref != 0;
  auto shift = [&](uint32_t rank) { return renumber ? load_u32(prefix + 4 * size_t(rank)) : 0u; };

  // 2. Triangles in generation order.
  uint32_t* w = out->indices;
  for (const EmitOp& op : emit_ops_) {
    if (op.count == 0) {
      const size_t t0 = 4 * size_t(op.x0) + 2 * diag[op.x0];
      for (size_t t = t0; t < t0 + 2; ++t) {
        if (!keep[t]) continue;
        const SeamTri& st = seam_tris_[t];
        for (int v = 0; v < 3; ++v) *w++ = st.vtx[v] - shift(st.rank[v]);
      }
      continue;
    }
    const T* top[3] = {row_ptr<T>(picture, 0, op.y), row_ptr<T>(picture, 1, op.y),
                       row_ptr<T>(picture, 2, op.y)};
    const T* bot[3] = {row_ptr<T>(picture, 0, op.y + 1), row_ptr<T>(picture, 1, op.y + 1),
                       row_ptr<T>(picture, 2, op.y + 1)};
    w = emit_run<T>(top, bot, op.x0, op.count, op.top - shift(op.top_rank),
                    op.bottom - shift(op.bottom_rank), w);
  }
  if (w != out->indices + size_t(3) * triangles)
    return fail(message, GIV_ERR_INTERNAL, "triangle count mismatch");

  // 3. Positions (overwrites the scratch above), raster order of representatives. The OR of
  // every sample read validates the 10-bit range: each sample belongs to exactly one class.
  const float step = record.extent / float((1u << bit_depth_) - 1);
  float* pos = out->positions;
  uint32_t next_unref = 0, any = 0;
  for (const PosOp& op : pos_ops_) {
    if (op.count) {
      const T* r[3] = {row_ptr<T>(picture, 0, op.y) + op.x, row_ptr<T>(picture, 1, op.y) + op.x,
                       row_ptr<T>(picture, 2, op.y) + op.x};
      any |= dequantize_span<T>(r, op.count, record.origin, step, pos);
      pos += size_t(3) * op.count;
      continue;
    }
    const UncertainClass& uc = uncertain_[op.x];
    uint64_t sum[3] = {0, 0, 0};
    for (uint32_t i = 0; i < uc.count; ++i) {
      const uint32_t m = class_members_[uc.first + i];
      const uint32_t x = m & 0xFFFF, y = m >> 16;
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = row_ptr<T>(picture, c, y)[x];
        any |= v;
        sum[c] += v;
      }
    }
    if (next_unref < unref && unref_list[next_unref] == op.x) {
      ++next_unref;
      continue;
    }
    for (int c = 0; c < 3; ++c) pos[c] = record.origin[c] + float(sum[c]) / float(uc.count) * step;
    pos += 3;
  }
  if (any >> 10) return fail(message, GIV_ERR_CORRUPT, "10-bit sample above 1023");
  const uint32_t vertices = uint32_t((pos - out->positions) / 3);
  if (vertices != classes_ - unref) return fail(message, GIV_ERR_INTERNAL, "vertex count mismatch");

  if (out->normals)
    compute_normals(out->positions, vertices, out->indices, triangles, out->normals);
  out->vertex_count = vertices;
  out->triangle_count = triangles;
  return GIV_OK;
}

}  // namespace giv::dec
