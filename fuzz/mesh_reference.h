// A slow, literal transcription of spec/reconstruction.md rules 2-8 used as the oracle of the
// reconstruction fuzz target: the fast Reconstructor must produce exactly the same bytes.
#ifndef GIV_FUZZ_MESH_REFERENCE_H
#define GIV_FUZZ_MESH_REFERENCE_H

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <vector>

#include "format.h"

namespace giv::fuzz {

struct RefMesh {
  std::vector<float> positions, normals;
  std::vector<uint32_t> indices;
};

// q[c][y * n + x]: samples of plane c. Returns false if a 10-bit sample is >= 1024.
inline bool reference_reconstruct(const fmt::Layout& layout, size_t tier, uint32_t n,
                                  uint32_t bits, const std::vector<uint32_t> q[3],
                                  const fmt::FrameRecord& rec, RefMesh* out) {
  const uint32_t count = n * n;
  for (int c = 0; c < 3; ++c)
    for (uint32_t v : q[c])
      if (v >= (1u << bits)) return false;
  // Rule 3: keys of boundary samples; samples with the same key are one class.
  std::vector<uint32_t> parent(count);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  std::map<uint64_t, uint32_t> key_owner;
  const uint32_t perim = 4 * (n - 1);
  for (const fmt::LayoutSegment& sg : layout.tiers[tier].segments) {
    const fmt::LayoutPath& path = layout.paths[sg.path];
    for (uint32_t j = 0; j <= sg.length; ++j) {
      uint32_t x, y;
      fmt::perimeter_to_grid((sg.start + j) % perim, n, &x, &y);
      const uint32_t r = y * n + x;
      const uint32_t c = sg.reversed ? sg.length - j : j;
      uint64_t key;
      if (c == 0) key = (uint64_t(1) << 48) | path.start_node;
      else if (c == sg.length) key = (uint64_t(1) << 48) | path.end_node;
      else key = (uint64_t(2) << 48) | (uint64_t(sg.path) << 32) | c;
      auto it = key_owner.find(key);
      if (it == key_owner.end()) key_owner[key] = r;
      else parent[find(r)] = find(it->second);
    }
  }
  // Representative = lowest raster index of the class.
  std::vector<uint32_t> rep(count, UINT32_MAX);
  for (uint32_t r = 0; r < count; ++r) rep[find(r)] = std::min(rep[find(r)], r);
  std::vector<uint32_t> cls(count);
  for (uint32_t r = 0; r < count; ++r) cls[r] = rep[find(r)];
  // Rule 4: positions of classes.
  std::vector<uint64_t> sum[3];
  std::vector<uint32_t> members(count, 0);
  for (int c = 0; c < 3; ++c) sum[c].assign(count, 0);
  for (uint32_t r = 0; r < count; ++r) {
    ++members[cls[r]];
    for (int c = 0; c < 3; ++c) sum[c][cls[r]] += q[c][r];
  }
  const float step = rec.extent / float((1u << bits) - 1);
  // Rule 5: triangles in generation order, corners replaced by classes.
  struct Tri {
    uint32_t v[3];
  };
  std::vector<Tri> tris;
  auto d2 = [&](uint32_t a, uint32_t b) {
    int64_t s = 0;
    for (int c = 0; c < 3; ++c) {
      const int64_t d = int64_t(q[c][a]) - int64_t(q[c][b]);
      s += d * d;
    }
    return s;
  };
  for (uint32_t y = 0; y + 1 < n; ++y)
    for (uint32_t x = 0; x + 1 < n; ++x) {
      const uint32_t a = y * n + x, b = a + 1, c = a + n + 1, d = a + n;
      if (d2(a, c) <= d2(b, d)) {
        tris.push_back({{cls[a], cls[b], cls[c]}});
        tris.push_back({{cls[a], cls[c], cls[d]}});
      } else {
        tris.push_back({{cls[a], cls[b], cls[d]}});
        tris.push_back({{cls[b], cls[c], cls[d]}});
      }
    }
  // Rule 6: clean-up.
  // Groups by class set: sort (sorted classes, generation index); a group is a run of equal sets.
  struct Key {
    uint32_t k[3];
    size_t i;
  };
  std::vector<Key> keys;
  for (size_t i = 0; i < tris.size(); ++i) {
    const Tri& t = tris[i];
    if (t.v[0] == t.v[1] || t.v[1] == t.v[2] || t.v[0] == t.v[2]) continue;
    Key k{{t.v[0], t.v[1], t.v[2]}, i};
    std::sort(k.k, k.k + 3);
    keys.push_back(k);
  }
  std::sort(keys.begin(), keys.end(), [](const Key& a, const Key& b) {
    if (a.k[0] != b.k[0]) return a.k[0] < b.k[0];
    if (a.k[1] != b.k[1]) return a.k[1] < b.k[1];
    if (a.k[2] != b.k[2]) return a.k[2] < b.k[2];
    return a.i < b.i;
  });
  auto positive = [&](const Tri& t) {
    // Classes are named by representative, so "increasing representative" = increasing value.
    const uint32_t m = std::min({t.v[0], t.v[1], t.v[2]});
    int i0 = t.v[0] == m ? 0 : t.v[1] == m ? 1 : 2;
    return t.v[(i0 + 1) % 3] < t.v[(i0 + 2) % 3];
  };
  std::vector<bool> keep(tris.size(), false);
  for (size_t g = 0; g < keys.size();) {
    size_t e = g;
    while (e < keys.size() && std::equal(keys[e].k, keys[e].k + 3, keys[g].k)) ++e;
    size_t pos = 0, neg = 0;
    for (size_t j = g; j < e; ++j) (positive(tris[keys[j].i]) ? pos : neg)++;
    if (pos != neg) {
      const bool want = pos > neg;
      for (size_t j = g; j < e; ++j)  // in generation order within the run
        if (positive(tris[keys[j].i]) == want) {
          keep[keys[j].i] = true;
          break;
        }
    }
    g = e;
  }
  // Rule 7: vertices = referenced classes in representative order.
  std::vector<uint32_t> index_of(count, UINT32_MAX);
  for (size_t i = 0; i < tris.size(); ++i)
    if (keep[i])
      for (uint32_t v : tris[i].v) index_of[v] = 0;
  uint32_t vertices = 0;
  out->positions.clear();
  out->indices.clear();
  for (uint32_t r = 0; r < count; ++r) {
    if (index_of[r] == UINT32_MAX) continue;
    index_of[r] = vertices++;
    for (int c = 0; c < 3; ++c) {
      const float qf = float(sum[c][r]) / float(members[r]);
      const float scaled = qf * step;
      out->positions.push_back(rec.origin[c] + scaled);
    }
  }
  for (size_t i = 0; i < tris.size(); ++i)
    if (keep[i])
      for (uint32_t v : tris[i].v) out->indices.push_back(index_of[v]);
  // Rule 8: normals.
  std::vector<float> acc(size_t(vertices) * 3, 0.0f);
  const float* p = out->positions.data();
  for (size_t t = 0; t + 2 < out->indices.size(); t += 3) {
    const uint32_t v0 = out->indices[t], v1 = out->indices[t + 1], v2 = out->indices[t + 2];
    float e1[3], e2[3];
    for (int c = 0; c < 3; ++c) {
      e1[c] = p[3 * v1 + c] - p[3 * v0 + c];
      e2[c] = p[3 * v2 + c] - p[3 * v0 + c];
    }
    const float a = e1[1] * e2[2], b = e1[2] * e2[1];
    const float cx = a - b;
    const float d = e1[2] * e2[0], e = e1[0] * e2[2];
    const float cy = d - e;
    const float f = e1[0] * e2[1], g = e1[1] * e2[0];
    const float cz = f - g;
    for (uint32_t v : {v0, v1, v2}) {
      acc[3 * v] += cx;
      acc[3 * v + 1] += cy;
      acc[3 * v + 2] += cz;
    }
  }
  out->normals.assign(size_t(vertices) * 3, 0.0f);
  for (uint32_t v = 0; v < vertices; ++v) {
    const float x = acc[3 * v], y = acc[3 * v + 1], z = acc[3 * v + 2];
    const float xx = x * x, yy = y * y, zz = z * z;
    const float s = xx + yy;
    const float len = std::sqrt(s + zz);
    if (len == 0) {
      out->normals[3 * v + 2] = 1;
    } else {
      out->normals[3 * v] = x / len;
      out->normals[3 * v + 1] = y / len;
      out->normals[3 * v + 2] = z / len;
    }
  }
  return true;
}

}  // namespace giv::fuzz

#endif  // GIV_FUZZ_MESH_REFERENCE_H
