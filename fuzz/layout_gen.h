// Fuzz helpers: random valid layouts (spec/layout rules of format.h) and their LAYT body bytes.
#ifndef GIV_FUZZ_LAYOUT_GEN_H
#define GIV_FUZZ_LAYOUT_GEN_H

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

#include "format.h"
#include "fuzz_common.h"

namespace giv::fuzz {

struct GeneratedLayout {
  fmt::Layout layout;
  bool closed = false;     // every path has a mate
  bool planar = false;     // non-crossing pairing: a genus-0 tree layout
};

// A polygon of k segments on the perimeter of an N x N grid glued in pairs with opposite
// orientation (plus, when `open`, some unmated paths). Nodes are the classes of polygon corners
// under the gluing, so "each segment ends where the next starts" holds by construction.
// planar_only: the pairing is non-crossing (a sphere cut along a tree).
inline GeneratedLayout generate_layout(Rng* rng, uint32_t n, uint32_t id, bool planar_only,
                                       bool open) {
  GeneratedLayout g;
  const uint32_t perim = 4 * (n - 1);
  // Pair count m: the perimeter is split into 2m mated segments (+ u unmated ones).
  uint32_t unmated = open ? 1 + rng->below(2) : 0;
  uint32_t max_pairs = std::max<uint32_t>(1, std::min<uint32_t>(6, (perim - unmated) / 2));
  uint32_t m = 1 + rng->below(max_pairs);
  if (2 * m + unmated > perim) unmated = 0;
  // Lengths: m pair lengths l_i and unmated lengths u_j with 2*sum(l) + sum(u) = perim.
  std::vector<uint32_t> pair_len(m, 1), open_len(unmated, 1);
  uint32_t left = perim - 2 * m - unmated;
  while (left > 0) {
    const uint32_t pick = rng->below(m + unmated);
    if (pick < m) {
      if (left < 2) {
        if (unmated) { ++open_len[0]; --left; continue; }
        // One interval left with no unmated path: give it to a new unmated path.
        open_len.push_back(1);
        ++unmated;
        --left;
        continue;
      }
      ++pair_len[pick];
      left -= 2;
    } else {
      ++open_len[pick - m];
      --left;
    }
  }
  // Sequence of 2m + u slots: pairs arranged as a random (non-crossing, if asked) matching.
  const uint32_t k = 2 * m + unmated;
  std::vector<int> slot_pair(k, -1);  // pair id or -1 for unmated
  {
    // Build a bracket word: planar -> random Dyck word; otherwise random permutation of pairs.
    std::vector<int> word;
    if (planar_only) {
      std::vector<int> stack;
      uint32_t opened = 0;
      while (word.size() < 2 * m) {
        const bool can_open = opened < m, can_close = !stack.empty();
        if (can_open && (!can_close || rng->below(2))) {
          stack.push_back(int(opened));
          word.push_back(int(opened++));
        } else {
          word.push_back(stack.back());
          stack.pop_back();
        }
      }
    } else {
      for (uint32_t i = 0; i < m; ++i) word.push_back(int(i)), word.push_back(int(i));
      for (uint32_t i = uint32_t(word.size()); i > 1; --i) std::swap(word[i - 1], word[rng->below(i)]);
    }
    // Insert unmated slots at random positions.
    for (uint32_t j = 0; j < unmated; ++j)
      word.insert(word.begin() + rng->below(uint32_t(word.size()) + 1), -1 - int(j));
    for (uint32_t i = 0; i < k; ++i) slot_pair[i] = word[i];
  }
  // Rotate so the polygon starts anywhere (the first segment starts at perimeter 0).
  const uint32_t rot = rng->below(k);
  std::rotate(slot_pair.begin(), slot_pair.begin() + rot, slot_pair.end());

  // Paths: pair i -> path i; unmated j -> path m + j. First occurrence forward unless flipped.
  const uint32_t path_count = m + unmated;
  std::vector<int> first_seen(m, -1);
  std::vector<uint32_t> parent(k);
  std::iota(parent.begin(), parent.end(), 0u);
  auto find = [&](uint32_t v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  auto unite = [&](uint32_t a, uint32_t b) { parent[find(a)] = find(b); };
  std::vector<fmt::LayoutSegment> segs(k);
  std::vector<bool> flip(m);
  for (uint32_t i = 0; i < m; ++i) flip[i] = rng->below(2);
  uint32_t s = 0;
  for (uint32_t i = 0; i < k; ++i) {
    fmt::LayoutSegment& sg = segs[i];
    const int p = slot_pair[i];
    sg.start = s;
    if (p >= 0) {
      sg.path = uint16_t(p);
      sg.length = pair_len[uint32_t(p)];
      if (first_seen[uint32_t(p)] < 0) {
        first_seen[uint32_t(p)] = int(i);
        sg.reversed = flip[uint32_t(p)];
      } else {
        const uint32_t j = uint32_t(first_seen[uint32_t(p)]);
        sg.reversed = !segs[j].reversed;
        // Polygon corner i is where segment i starts. Mates run in opposite directions: the
        // start of one is the end of the other.
        unite(i, (j + 1) % k);
        unite((i + 1) % k, j);
      }
    } else {
      const uint32_t j = uint32_t(-1 - p);
      sg.path = uint16_t(m + j);
      sg.length = open_len[j];
      sg.reversed = rng->below(2);
    }
    s += sg.length;
  }
  // Node ids: classes of corners, numbered densely.
  std::vector<int> node_of(k, -1);
  uint16_t nodes = 0;
  for (uint32_t i = 0; i < k; ++i) {
    const uint32_t r = find(i);
    if (node_of[r] < 0) node_of[r] = nodes++;
  }
  g.layout.id = id;
  g.layout.node_count = nodes;
  g.layout.paths.resize(path_count);
  std::vector<bool> path_done(path_count);
  for (uint32_t i = 0; i < k; ++i) {
    const fmt::LayoutSegment& sg = segs[i];
    if (path_done[sg.path]) continue;
    path_done[sg.path] = true;
    const uint16_t a = uint16_t(node_of[find(i)]), b = uint16_t(node_of[find((i + 1) % k)]);
    g.layout.paths[sg.path] = sg.reversed ? fmt::LayoutPath{b, a} : fmt::LayoutPath{a, b};
  }
  // Euler characteristic of the closed surface: V - E + F with V = nodes, E = m, F = 1.
  const int chi = int(nodes) - int(m) + 1;
  g.layout.genus = uint8_t(unmated == 0 && chi <= 2 ? (2 - chi) / 2 : 0);
  fmt::TierLayout tier;
  tier.grid_size = uint16_t(n);
  tier.segments = std::move(segs);
  g.layout.tiers.push_back(std::move(tier));
  g.closed = unmated == 0;
  g.planar = planar_only;
  return g;
}

inline void put16(std::vector<uint8_t>* b, uint32_t v) {
  b->push_back(uint8_t(v));
  b->push_back(uint8_t(v >> 8));
}
inline void put32(std::vector<uint8_t>* b, uint32_t v) {
  put16(b, v & 0xffff);
  put16(b, v >> 16);
}

// The raw (decompressed) LAYT body of a layout (format.h).
inline std::vector<uint8_t> serialize_layout_body(const fmt::Layout& l) {
  std::vector<uint8_t> b;
  b.push_back(l.genus);
  b.push_back(0);
  put16(&b, l.node_count);
  put16(&b, uint32_t(l.paths.size()));
  b.push_back(uint8_t(l.tiers.size()));
  b.push_back(0);
  for (const fmt::LayoutPath& p : l.paths) {
    put16(&b, p.start_node);
    put16(&b, p.end_node);
  }
  for (const fmt::TierLayout& t : l.tiers) {
    put16(&b, t.grid_size);
    put16(&b, uint32_t(t.segments.size()));
    for (const fmt::LayoutSegment& s : t.segments) {
      put32(&b, s.start);
      put32(&b, s.length);
      put16(&b, s.path);
      b.push_back(s.reversed ? fmt::kLayoutSegmentReversed : 0);
      b.push_back(0);
    }
  }
  return b;
}

}  // namespace giv::fuzz

#endif  // GIV_FUZZ_LAYOUT_GEN_H
