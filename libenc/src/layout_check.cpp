#include "layout_check.hpp"

#include <algorithm>
#include <array>
#include <numeric>
#include <string>
#include <vector>

#include "weld_map.h"

namespace giv::enc {
namespace {

using Tri = std::array<uint32_t, 3>;  // weld classes, named by their representative raster index
using dec::weld::WeldMap;

// Above this many quads whose diagonal matters around one class (2^k choices), the class is not
// verified and the tier is refused: a cut node of degree ~10 on a tier with 1-interval paths.
constexpr int kMaxFreeQuads = 18;

// The two triangles of quad (x, y) for diagonal a-c (choice 0) and b-d (choice 1), rule 5.
struct QuadTris {
  Tri t[2][2];
};

QuadTris quad_tris(const WeldMap& w, uint32_t x, uint32_t y) {
  const uint32_t a = w.rep(x, y), b = w.rep(x + 1, y), c = w.rep(x + 1, y + 1), d = w.rep(x, y + 1);
  return {{{{{a, b, c}}, {{a, c, d}}}, {{{a, b, d}}, {{b, c, d}}}}};
}

bool degenerate(const Tri& t) {
  return t[0] == t[1] || t[1] == t[2] || t[0] == t[2];
}

Tri sorted(Tri t) {
  std::sort(t.begin(), t.end());
  return t;
}

bool contains(const Tri& t, uint32_t v) {
  return t[0] == v || t[1] == v || t[2] == v;
}

// Rule 6: a cyclic rotation of the classes in increasing representative order.
bool positive(const Tri& t) {
  const int i0 = t[0] < t[1] ? (t[0] < t[2] ? 0 : 2) : (t[1] < t[2] ? 1 : 2);
  return t[(i0 + 1) % 3] < t[(i0 + 2) % 3];
}

// Rule 6 on triangles listed in generation order: keep[i] set for the survivors.
void clean_up(const std::vector<Tri>& tris, std::vector<char>* keep) {
  keep->assign(tris.size(), 0);
  std::vector<std::pair<Tri, uint32_t>> order;
  order.reserve(tris.size());
  for (uint32_t i = 0; i < tris.size(); ++i)
    if (!degenerate(tris[i])) order.emplace_back(sorted(tris[i]), i);
  std::sort(order.begin(), order.end());
  for (size_t g = 0; g < order.size();) {
    size_t e = g;
    int pos = 0, neg = 0;
    for (; e < order.size() && order[e].first == order[g].first; ++e)
      ++(positive(tris[order[e].second]) ? pos : neg);
    if (pos != neg) {
      for (size_t j = g; j < e; ++j)  // generation order within the group
        if (positive(tris[order[j].second]) == (pos > neg)) {
          (*keep)[order[j].second] = 1;
          break;
        }
    }
    g = e;
  }
}

// The kept triangles around v (each containing v) form one directed cycle, or there are none.
bool single_fan(const std::vector<Tri>& tris, const std::vector<char>& keep, uint32_t v) {
  std::vector<std::pair<uint32_t, uint32_t>> link;  // (p, q) of each kept (v, p, q)
  for (size_t i = 0; i < tris.size(); ++i) {
    if (!keep[i]) continue;
    const Tri& t = tris[i];
    const int k = t[0] == v ? 0 : t[1] == v ? 1 : 2;
    link.emplace_back(t[(k + 1) % 3], t[(k + 2) % 3]);
  }
  if (link.empty()) return true;
  for (size_t i = 0; i < link.size(); ++i)
    for (size_t j = i + 1; j < link.size(); ++j)
      if (link[i].first == link[j].first || link[i].second == link[j].second) return false;
  // Every link vertex has one successor and one predecessor: it is one cycle iff walking from
  // the first edge returns after visiting all of them.
  size_t steps = 0;
  uint32_t at = link[0].second;
  while (steps < link.size()) {
    ++steps;
    if (at == link[0].first) break;
    size_t next = link.size();
    for (size_t j = 0; j < link.size(); ++j)
      if (link[j].first == at) next = j;
    if (next == link.size()) return false;  // open fan: a boundary in a closed layout
    at = link[next].second;
  }
  return at == link[0].first && steps == link.size();
}

struct Checker {
  const fmt::Layout& layout;
  size_t tier;
  WeldMap w;
  uint32_t n = 0, l = 0;
  mutable int bad_node = -1;  // the cut node named by the last where()

  std::string where(uint32_t r) const {
    const uint32_t x = r % n, y = r / n;
    const std::string at = " (sample " + std::to_string(x) + "," + std::to_string(y) + ")";
    if (!w.boundary(x, y)) return "the grid sample" + at;
    const uint32_t s = dec::weld::grid_to_perimeter(x, y, l);
    for (const auto& sg : layout.tiers[tier].segments) {
      if (s < sg.start || s > sg.start + sg.length) continue;
      const auto& p = layout.paths[sg.path];
      const uint32_t c = sg.reversed ? sg.start + sg.length - s : s - sg.start;
      if (c == 0 || c == sg.length) {
        bad_node = c == 0 ? p.start_node : p.end_node;
        return "cut node " + std::to_string(bad_node) + at;
      }
      return "cut path " + std::to_string(sg.path) + at;
    }
    return "the perimeter sample" + at;
  }

  Status fail(const std::string& what) const {
    const auto& t = layout.tiers[tier];
    return Status(StatusCode::kInvalidArgument,
                  "layout tier " + std::to_string(tier) + " (" + std::to_string(n) + "x" +
                      std::to_string(n) + "): " + what + "; the grid is too small for this cut (" +
                      std::to_string(t.segments.size()) + " boundary segments on " +
                      std::to_string(4 * l) + " perimeter intervals)");
  }

  // Every diagonal choice of the quads around class v (given by one of its samples) leaves one
  // fan around it. Triangles containing v come only from quads with a corner in v, and so do all
  // members of their clean-up groups, so this is exact.
  Status check_class(uint32_t x0, uint32_t y0) const {
    const uint32_t v = w.rep(x0, y0);
    std::vector<uint32_t> members;
    if (w.boundary(x0, y0)) {
      const uint32_t* first;
      uint32_t count;
      w.members(w.key_of(x0, y0), &first, &count);
      members.assign(first, first + count);
    } else {
      members.push_back(x0 | y0 << 16);
    }
    std::vector<uint32_t> quads;  // raster index of the quad = generation order
    for (uint32_t m : members) {
      const uint32_t x = m & 0xFFFF, y = m >> 16;
      for (uint32_t qy = y ? y - 1 : 0; qy <= std::min(y, n - 2); ++qy)
        for (uint32_t qx = x ? x - 1 : 0; qx <= std::min(x, n - 2); ++qx)
          quads.push_back(qy * (n - 1) + qx);
    }
    std::sort(quads.begin(), quads.end());
    quads.erase(std::unique(quads.begin(), quads.end()), quads.end());
    std::vector<QuadTris> qt, key;  // triangles, and the same with sorted classes
    for (uint32_t q : quads) {
      qt.push_back(quad_tris(w, q % (n - 1), q / (n - 1)));
      key.push_back(qt.back());
      for (auto& choice : key.back().t)
        for (Tri& t : choice) t = sorted(t);
    }

    // A quad is fixed (its choice cannot matter for v) when v is one of its corners only, its
    // corners are 4 classes, none of its 3 triangles through v can come from another quad, and
    // the corner opposite v is in no other quad: both choices then give the path b -> (c) -> d
    // through a class seen nowhere else in the link.
    std::vector<char> fixed(quads.size(), 0);
    std::vector<int> free_quads;
    for (size_t i = 0; i < quads.size(); ++i) {
      const Tri& t0 = qt[i].t[0][0];  // a b c
      const uint32_t corners[4] = {t0[0], t0[1], t0[2], qt[i].t[0][1][2]};
      int at = -1, hits = 0;
      for (int k = 0; k < 4; ++k)
        if (corners[k] == v) at = k, ++hits;
      bool ok = hits == 1 && corners[0] != corners[1] && corners[0] != corners[2] &&
                corners[0] != corners[3] && corners[1] != corners[2] && corners[1] != corners[3] &&
                corners[2] != corners[3];
      const uint32_t opposite = corners[(at + 2) % 4];
      for (size_t j = 0; ok && j < quads.size(); ++j) {
        if (j == i) continue;
        for (int c = 0; ok && c < 2; ++c)
          for (int k = 0; ok && k < 2; ++k) {
            const Tri& o = key[j].t[c][k];
            if (contains(o, opposite)) ok = false;
            for (int a = 0; ok && a < 2; ++a)
              for (int b = 0; ok && b < 2; ++b)
                if (contains(key[i].t[a][b], v) && key[i].t[a][b] == o) ok = false;
          }
      }
      fixed[i] = ok;
      if (!ok) free_quads.push_back(int(i));
    }
    if (int(free_quads.size()) > kMaxFreeQuads)
      return fail("too many quads meet at " + where(v) + " to verify it");

    std::vector<Tri> tris;
    std::vector<char> keep;
    std::vector<int> choice(quads.size(), 0);
    for (uint32_t mask = 0; mask < (1u << free_quads.size()); ++mask) {
      for (size_t f = 0; f < free_quads.size(); ++f) choice[free_quads[f]] = (mask >> f) & 1;
      tris.clear();
      for (size_t i = 0; i < quads.size(); ++i)
        for (int k = 0; k < 2; ++k)
          if (contains(qt[i].t[choice[i]][k], v)) tris.push_back(qt[i].t[choice[i]][k]);
      clean_up(tris, &keep);
      if (!single_fan(tris, keep, v))
        return fail(where(v) + " is not a manifold vertex for some decoded samples");
    }
    return Status::ok();
  }

  // Connected with V - E + F = 2 - 2g when quad (x, y) takes diagonal choice(x, y). In a closed
  // tier every perimeter sample is welded, so the seam quads are the ring next to the perimeter
  // and the other (N - 3)^2 quads form one block that keeps all (N - 2)^2 inner samples.
  template <typename Choice>
  Status check_reference(Choice choice, const char* name) const {
    std::vector<Tri> seam;
    for (uint32_t y = 0; y + 1 < n; ++y)
      for (uint32_t x = 0; x + 1 < n; x += (y == 0 || y + 2 == n || x + 2 == n) ? 1 : n - 2) {
        const QuadTris q = quad_tris(w, x, y);
        seam.push_back(q.t[choice(x, y)][0]);
        seam.push_back(q.t[choice(x, y)][1]);
      }
    std::vector<char> keep;
    clean_up(seam, &keep);
    // Union-find ids: 0 = the inner samples, 1 + perimeter coordinate for boundary classes
    // (the class's representative sample's coordinate).
    std::vector<uint32_t> parent(4 * l + 1);
    std::iota(parent.begin(), parent.end(), 0u);
    std::vector<char> referenced(parent.size(), 0);
    auto id = [&](uint32_t r) {
      const uint32_t x = r % n, y = r / n;
      return w.boundary(x, y) ? 1 + dec::weld::grid_to_perimeter(x, y, l) : 0u;
    };
    auto find = [&](uint32_t a) {
      while (parent[a] != a) a = parent[a] = parent[parent[a]];
      return a;
    };
    const uint64_t inner_quads = uint64_t(n - 3) * (n - 3);
    uint64_t faces = 2 * inner_quads;
    referenced[0] = inner_quads > 0;
    for (size_t i = 0; i < seam.size(); ++i) {
      if (!keep[i]) continue;
      ++faces;
      for (uint32_t v : seam[i]) {
        referenced[id(v)] = 1;
        parent[find(id(v))] = find(id(seam[i][0]));
      }
    }
    int64_t vertices = referenced[0] ? int64_t(n - 2) * (n - 2) : 0, components = 0;
    for (uint32_t k = 0; k < parent.size(); ++k)
      if (referenced[k]) vertices += k > 0, components += find(k) == k;
    // Every vertex has one fan (check_class), so every edge is in exactly 2 triangles.
    const int64_t chi = vertices - int64_t(3 * faces / 2) + int64_t(faces);
    const int64_t want = 2 - 2 * int64_t(layout.genus);
    if (components != 1 || chi != want)
      return fail(std::string("with ") + name + " the mesh has " + std::to_string(components) +
                  " component(s) and V - E + F = " + std::to_string(chi) + ", not " +
                  std::to_string(want));
    return Status::ok();
  }

  Status run() {
    const auto& t = layout.tiers[tier];
    std::string message;
    if (w.build(layout, t, &message) != GIV_OK)
      return Status(StatusCode::kInternal, "layout tier " + std::to_string(tier) + ": " + message);
    n = w.n_;
    l = w.l_;
    std::vector<int> uses(layout.paths.size(), 0);
    for (const auto& sg : t.segments) ++uses[sg.path];
    for (int u : uses)
      if (u == 1) return Status::ok();  // open boundaries: not checked
    // Classes with a sample on a seam quad (all others have the regular fan of the grid).
    std::vector<char> seen(size_t(n) * n, 0);
    for (uint32_t y = 0; y + 1 < n; ++y)
      for (uint32_t x = 0; x + 1 < n; x += (y == 0 || y + 2 == n || x + 2 == n) ? 1 : n - 2) {
        for (uint32_t k = 0; k < 4; ++k) {
          const uint32_t cx = x + (k == 1 || k == 2), cy = y + (k >= 2);
          const uint32_t v = w.rep(cx, cy);
          if (seen[v]) continue;
          seen[v] = 1;
          GIV_RETURN_IF_ERROR(check_class(cx, cy));
        }
      }
    GIV_RETURN_IF_ERROR(check_reference([](uint32_t, uint32_t) { return 0; }, "diagonals a-c"));
    GIV_RETURN_IF_ERROR(check_reference([](uint32_t, uint32_t) { return 1; }, "diagonals b-d"));
    GIV_RETURN_IF_ERROR(check_reference([](uint32_t x, uint32_t y) { return int((x + y) & 1); },
                                        "checkerboard diagonals"));
    return check_reference([](uint32_t x, uint32_t y) { return int(~(x + y) & 1); },
                           "checkerboard diagonals");
  }
};

}  // namespace

Status check_tier_topology(const fmt::Layout& layout, size_t tier, int* node) {
  if (node) *node = -1;
  if (tier >= layout.tiers.size())
    return Status(StatusCode::kInternal, "check_tier_topology: no tier " + std::to_string(tier));
  Checker c{layout, tier, {}};
  const Status st = c.run();
  if (node && !st.is_ok()) *node = c.bad_node;
  return st;
}

}  // namespace giv::enc
