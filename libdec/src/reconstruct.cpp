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

#include "reconstruct_kernels.h"
#include "weld_map.h"

namespace giv::dec {
namespace {

using kernels::choose_bd;
using kernels::compute_normals;
using kernels::dequantize_span;
using kernels::emit_run;
using kernels::row_ptr;

giv_status fail(std::string* message, giv_status status, const char* text) {
  if (message) *message = text;
  return status;
}

inline uint32_t load_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
inline void store_u32(uint8_t* p, uint32_t v) {
  std::memcpy(p, &v, 4);
}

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
  if (tier.picture_layout != fmt::kPictureLayoutPlanes &&
      (tier.picture_layout != fmt::kPictureLayoutLumaTiles || tier.bit_depth != 8))
    return fail(message, GIV_ERR_CORRUPT, "picture layout unknown or not 8-bit luma tiles");

  weld::WeldMap w;
  if (giv_status st = w.build(layout, tl, message); st != GIV_OK) return st;
  weld::VertexNumbering num;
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
  picture_layout_ = tier.picture_layout;
  layout_id_ = layout.id;
  return GIV_OK;
}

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
  if (picture_layout_ == fmt::kPictureLayoutLumaTiles) {
    // A view of the luma plane per coordinate: the tile's top-left sample, the luma stride.
    const uint32_t w = fmt::luma_tiles_width(n_), h = fmt::luma_tiles_height(n_);
    if (picture.width != w || picture.height != h)
      return fail(message, GIV_ERR_INVALID_ARG,
                  "picture size differs from the luma tiles' 3P x P (P = 16 * ceil(N / 16))");
    if (picture.bit_depth != 8)
      return fail(message, GIV_ERR_INVALID_ARG, "luma tiles picture must be 8-bit");
    if (!picture.planes[0] || picture.stride_bytes[0] < w)
      return fail(message, GIV_ERR_INVALID_ARG, "luma plane missing or stride too small");
    Picture view;
    for (uint32_t c = 0; c < 3; ++c) {
      uint32_t col, row;
      fmt::luma_tile_origin(c, n_, &col, &row);
      view.planes[c] = static_cast<const uint8_t*>(picture.planes[0]) +
                       size_t(row) * picture.stride_bytes[0] + col;
      view.stride_bytes[c] = picture.stride_bytes[0];
    }
    view.width = view.height = n_;
    view.bit_depth = 8;
    return run_view(view, record, out, message);
  }
  if (picture.width != n_ || picture.height != n_)
    return fail(message, GIV_ERR_INVALID_ARG, "picture size differs from the grid size");
  return run_view(picture, record, out, message);
}

giv_status Reconstructor::run_view(const Picture& picture, const fmt::FrameRecord& record,
                                   MeshOut* out, std::string* message) const {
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
