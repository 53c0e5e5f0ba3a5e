// Bulk loops of Reconstructor::run: diagonal choice, index emission, dequantization, normals.
// SSE2 kernels (x86-64 baseline) with a portable scalar path elsewhere or with -DGIV_NO_SIMD;
// both give identical bytes: exact integer arithmetic and separate IEEE float operations.
#ifndef GIV_RECONSTRUCT_KERNELS_H
#define GIV_RECONSTRUCT_KERNELS_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "reconstruct.h"

#if defined(__SSE2__) && !defined(GIV_NO_SIMD)
#include <emmintrin.h>
#define GIV_SSE2 1
#endif

namespace giv::dec::kernels {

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
inline void compute_normals(const float* pos, uint32_t vertices, const uint32_t* idx,
                            uint32_t triangles, float* nrm) {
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

}  // namespace giv::dec::kernels

#endif  // GIV_RECONSTRUCT_KERNELS_H
