// Tests of mesh reconstruction (spec/reconstruction.md). The reference below is a deliberately
// slow, literal transcription of the normative rules (maps and sets, no precomputation); the fast
// Reconstructor must match it byte for byte on many random layouts and pictures.
#include "reconstruct.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <new>
#include <random>
#include <set>
#include <thread>
#include <tuple>

// ---- Allocation counter. Weak, so another test file's replacement (if any) wins without a link
// error; the test that relies on it checks that it is live and skips otherwise.
static std::atomic<size_t> g_news{0};
__attribute__((weak)) void* operator new(size_t size) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
__attribute__((weak)) void* operator new[](size_t size) {
  return operator new(size);
}
__attribute__((weak)) void operator delete(void* p) noexcept {
  std::free(p);
}
__attribute__((weak)) void operator delete[](void* p) noexcept {
  std::free(p);
}
__attribute__((weak)) void operator delete(void* p, size_t) noexcept {
  std::free(p);
}
__attribute__((weak)) void operator delete[](void* p, size_t) noexcept {
  std::free(p);
}

namespace {

using giv::dec::MeshOut;
using giv::dec::Picture;
using giv::dec::Reconstructor;
namespace fmt = giv::fmt;

// ---- Test data ---------------------------------------------------------------------------------

struct Step {
  uint16_t path;
  bool reversed;
};

// Segments from a tour of steps; length per path.
fmt::Layout make_layout(uint32_t n, uint16_t node_count, std::vector<fmt::LayoutPath> paths,
                        const std::vector<Step>& steps, const std::vector<uint32_t>& lengths) {
  fmt::Layout layout;
  layout.id = 7;
  layout.node_count = node_count;
  layout.paths = std::move(paths);
  fmt::TierLayout tier;
  tier.grid_size = uint16_t(n);
  uint32_t s = 0;
  for (const Step& st : steps) {
    fmt::LayoutSegment sg;
    sg.start = s;
    sg.length = lengths[st.path];
    sg.path = st.path;
    sg.reversed = st.reversed;
    s += sg.length;
    tier.segments.push_back(sg);
  }
  layout.tiers.push_back(tier);
  return layout;
}

// One cut path from node 0 (corner (0,0)) to node 1 (corner (L,L)) and back: a sphere cut along a
// meridian.
fmt::Layout meridian_layout(uint32_t n) {
  return make_layout(n, 2, {{0, 1}}, {{0, false}, {0, true}}, {2 * (n - 1)});
}

// Random layout. kind 0: tree; 1: tree with unmated loops (holes); 2: torus-like (a b a' b');
// 3: one unmated loop (a disk).
fmt::Layout random_layout(std::mt19937& rng, uint32_t n, int kind, uint32_t min_length = 1) {
  const uint32_t perimeter = 4 * (n - 1);
  auto rnd = [&](uint32_t k) { return uint32_t(rng() % k); };
  std::vector<fmt::LayoutPath> paths;
  std::vector<Step> steps;
  std::vector<bool> mated;
  const uint16_t spare = uint16_t(rnd(3));  // unused node ids
  uint16_t nodes = 0;
  if (kind == 2) {
    nodes = 1;
    paths = {{0, 0}, {0, 0}};
    mated = {true, true};
    steps = {{0, false}, {1, false}, {0, true}, {1, true}};
  } else if (kind == 3) {
    nodes = 1;
    paths = {{0, 0}};
    mated = {false};
    steps = {{0, false}};
  } else {
    const uint32_t max_edges =
        std::max<uint32_t>(1, (perimeter - (kind == 1 ? 2 : 0)) / (2 * min_length));
    const uint32_t edges = 1 + rnd(std::min<uint32_t>(max_edges, 12));
    nodes = uint16_t(edges + 1);
    std::vector<std::vector<uint32_t>> children(nodes);
    for (uint32_t v = 1; v < nodes; ++v) children[rnd(v)].push_back(v);
    std::vector<int> edge_of(nodes, -1);
    for (uint32_t v = 1; v < nodes; ++v) {
      edge_of[v] = int(paths.size());
      mated.push_back(true);
      paths.push_back({0, 0});  // filled below
    }
    std::vector<uint32_t> parent(nodes, 0);
    for (uint32_t v = 0; v < nodes; ++v)
      for (uint32_t c : children[v]) parent[c] = v;
    for (uint32_t v = 1; v < nodes; ++v) {
      const bool flip = rnd(2);
      paths[edge_of[v]] = {uint16_t(flip ? v : parent[v]), uint16_t(flip ? parent[v] : v)};
    }
    uint32_t budget_loops = kind == 1 ? 1 + rnd(3) : 0;
    budget_loops = std::min<uint32_t>(budget_loops, perimeter - 2 * (nodes - 1));
    std::function<void(uint32_t)> visit = [&](uint32_t v) {
      if (budget_loops && rnd(3) == 0) {
        --budget_loops;
        mated.push_back(false);
        paths.push_back({uint16_t(v), uint16_t(v)});
        steps.push_back({uint16_t(paths.size() - 1), false});
      }
      auto kids = children[v];
      std::shuffle(kids.begin(), kids.end(), rng);
      for (uint32_t c : kids) {
        const uint16_t p = uint16_t(edge_of[c]);
        steps.push_back({p, paths[p].start_node != v});
        visit(c);
        steps.push_back({p, paths[p].start_node != c});
      }
    };
    visit(0);
    while (budget_loops) {  // leftover holes at the root
      --budget_loops;
      mated.push_back(false);
      paths.push_back({0, 0});
      steps.push_back({uint16_t(paths.size() - 1), false});
    }
  }
  // Lengths: every path >= 1, sum over steps = perimeter.
  std::vector<uint32_t> lengths(paths.size(), min_length);
  uint32_t used = 0;
  for (size_t p = 0; p < paths.size(); ++p) used += (mated[p] ? 2 : 1) * min_length;
  if (used > perimeter) std::abort();
  bool has_loop = false;
  for (bool m : mated) has_loop |= !m;
  uint32_t left = perimeter - used;
  if (!has_loop && (left & 1)) std::abort();  // cannot happen: perimeter is even
  // Skewed distribution: some long, many short paths.
  while (left) {
    const uint32_t p = rnd(uint32_t(paths.size()));
    const uint32_t cost = mated[p] ? 2 : 1;
    if (cost > left) continue;
    const uint32_t grow = 1 + rnd(std::max<uint32_t>(1, left / cost / 2));
    lengths[p] += grow;
    left -= grow * cost;
  }
  // Rotate so that any step can sit at perimeter 0, and rename nodes.
  std::rotate(steps.begin(), steps.begin() + rnd(uint32_t(steps.size())), steps.end());
  std::vector<uint16_t> rename(nodes + spare);
  for (size_t i = 0; i < rename.size(); ++i) rename[i] = uint16_t(i);
  std::shuffle(rename.begin(), rename.end(), rng);
  for (auto& p : paths) p = {rename[p.start_node], rename[p.end_node]};
  return make_layout(n, uint16_t(nodes + spare), paths, steps, lengths);
}

// Samples of the three planes in raster order, and a padded Picture view of them.
struct TestPicture {
  uint32_t n = 0;
  uint8_t bits = 10;
  std::vector<uint16_t> q[3];
  std::vector<uint8_t> bytes8[3];
  std::vector<uint16_t> bytes16[3];
  size_t stride = 0;  // in samples

  TestPicture(uint32_t n_, uint8_t bits_) : n(n_), bits(bits_) {
    for (auto& p : q) p.assign(size_t(n) * n, 0);
  }
  uint16_t& at(int c, uint32_t x, uint32_t y) { return q[c][size_t(y) * n + x]; }
  Picture view() {
    stride = n + 3;
    Picture pic;
    pic.width = pic.height = n;
    pic.bit_depth = bits;
    for (int c = 0; c < 3; ++c) {
      if (bits == 8) {
        bytes8[c].assign(stride * n, 0xAB);
        for (uint32_t y = 0; y < n; ++y)
          for (uint32_t x = 0; x < n; ++x) bytes8[c][y * stride + x] = uint8_t(q[c][y * n + x]);
        pic.planes[c] = bytes8[c].data();
        pic.stride_bytes[c] = stride;
      } else {
        bytes16[c].assign(stride * n, 0xFFFF);
        for (uint32_t y = 0; y < n; ++y)
          for (uint32_t x = 0; x < n; ++x) bytes16[c][y * stride + x] = q[c][y * n + x];
        pic.planes[c] = bytes16[c].data();
        pic.stride_bytes[c] = stride * 2;
      }
    }
    return pic;
  }
};

struct Mesh {
  std::vector<float> pos, nrm;
  std::vector<uint32_t> idx;
  giv_status status = GIV_OK;
};

// Buffers pre-filled with garbage, so stale contents cannot pass for results.
struct OutBuffers {
  std::vector<float> pos, nrm;
  std::vector<uint32_t> idx;
  MeshOut out;
  OutBuffers(uint32_t n, bool normals) {
    pos.assign(size_t(Reconstructor::max_vertices(n)) * 3, std::nanf(""));
    idx.assign(size_t(Reconstructor::max_triangles(n)) * 3, 0xDEADBEEF);
    if (normals) nrm.assign(pos.size(), -7.0f);
    out.positions = pos.data();
    out.vertex_capacity = Reconstructor::max_vertices(n);
    out.indices = idx.data();
    out.triangle_capacity = Reconstructor::max_triangles(n);
    out.normals = normals ? nrm.data() : nullptr;
  }
  Mesh mesh(giv_status st) const {
    Mesh m;
    m.status = st;
    m.pos.assign(pos.begin(), pos.begin() + size_t(out.vertex_count) * 3);
    m.idx.assign(idx.begin(), idx.begin() + size_t(out.triangle_count) * 3);
    if (out.normals) m.nrm.assign(nrm.begin(), nrm.begin() + size_t(out.vertex_count) * 3);
    return m;
  }
};

Mesh fast(const fmt::Layout& layout, TestPicture& tp, const fmt::FrameRecord& rec, bool normals) {
  Reconstructor r;
  fmt::TierInfo tier;
  tier.grid_size = uint16_t(tp.n);
  tier.bit_depth = tp.bits;
  std::string msg;
  const giv_status st = r.prepare(layout, 0, tier, &msg);
  EXPECT_EQ(st, GIV_OK) << msg;
  if (st != GIV_OK) return Mesh{{}, {}, {}, st};
  OutBuffers ob(tp.n, normals);
  const Picture pic = tp.view();
  return ob.mesh(r.run(pic, rec, &ob.out, &msg));
}

// ---- Reference: the rules of spec/reconstruction.md, transcribed literally
// -----------------------

Mesh reference(const fmt::Layout& layout, const TestPicture& tp, const fmt::FrameRecord& rec,
               bool normals) {
  const uint32_t n = tp.n, perim = 4 * (n - 1);
  const auto& tier = layout.tiers[0];
  // Rule 3: keys.
  using Key = std::tuple<int, uint32_t, uint32_t>;
  std::map<uint32_t, Key> key_of;  // raster -> key
  for (const auto& sg : tier.segments) {
    for (uint32_t j = 0; j <= sg.length; ++j) {
      uint32_t x, y;
      fmt::perimeter_to_grid((sg.start + j) % perim, n, &x, &y);
      const uint32_t c = sg.reversed ? sg.length - j : j;
      Key k = c == 0           ? Key{0, layout.paths[sg.path].start_node, 0}
              : c == sg.length ? Key{0, layout.paths[sg.path].end_node, 0}
                               : Key{1, sg.path, c};
      key_of[y * n + x] = k;
    }
  }
  std::map<Key, std::set<uint32_t>> members;
  for (auto& [r, k] : key_of) members[k].insert(r);
  std::vector<uint32_t> cls(size_t(n) * n);
  for (uint32_t r = 0; r < n * n; ++r) cls[r] = key_of.count(r) ? *members[key_of[r]].begin() : r;
  auto class_members = [&](uint32_t rep) {
    return key_of.count(rep) ? members[key_of[rep]] : std::set<uint32_t>{rep};
  };
  // Rule 5: triangles from the raw samples.
  auto sq = [&](uint32_t r1, uint32_t r2) {
    int64_t d = 0;
    for (int c = 0; c < 3; ++c) {
      const int64_t e = int64_t(tp.q[c][r1]) - int64_t(tp.q[c][r2]);
      d += e * e;
    }
    return d;
  };
  std::vector<std::array<uint32_t, 3>> gen;
  for (uint32_t y = 0; y + 1 < n; ++y) {
    for (uint32_t x = 0; x + 1 < n; ++x) {
      const uint32_t a = y * n + x, b = a + 1, c = a + n + 1, d = a + n;
      if (sq(a, c) <= sq(b, d)) {
        gen.push_back({a, b, c});
        gen.push_back({a, c, d});
      } else {
        gen.push_back({a, b, d});
        gen.push_back({b, c, d});
      }
    }
  }
  for (auto& t : gen)
    for (auto& v : t) v = cls[v];
  // Rule 6.
  std::vector<bool> kept(gen.size(), false);
  std::map<std::set<uint32_t>, std::vector<size_t>> same;
  for (size_t i = 0; i < gen.size(); ++i) {
    std::set<uint32_t> s(gen[i].begin(), gen[i].end());
    if (s.size() == 3) same[s].push_back(i);
  }
  for (auto& [s, list] : same) {
    std::vector<uint32_t> v(s.begin(), s.end());
    auto is_plus = [&](const std::array<uint32_t, 3>& t) {
      for (int rot = 0; rot < 3; ++rot)
        if (t[0] == v[rot] && t[1] == v[(rot + 1) % 3] && t[2] == v[(rot + 2) % 3]) return true;
      return false;
    };
    std::vector<size_t> plus, minus;
    for (size_t i : list) (is_plus(gen[i]) ? plus : minus).push_back(i);
    if (plus.size() == minus.size()) continue;
    kept[(plus.size() > minus.size() ? plus : minus).front()] = true;
  }
  // Rule 7.
  std::set<uint32_t> used;
  for (size_t i = 0; i < gen.size(); ++i)
    if (kept[i]) used.insert(gen[i].begin(), gen[i].end());
  std::map<uint32_t, uint32_t> out_index;
  Mesh m;
  const float step = rec.extent / float((1 << tp.bits) - 1);
  for (uint32_t rep : used) {
    out_index[rep] = uint32_t(out_index.size());
    const auto mem = class_members(rep);
    for (int c = 0; c < 3; ++c) {
      uint64_t sum = 0;
      for (uint32_t r : mem) sum += tp.q[c][r];
      const float qf = float(sum) / float(mem.size());
      m.pos.push_back(rec.origin[c] + qf * step);
    }
  }
  for (size_t i = 0; i < gen.size(); ++i)
    if (kept[i])
      for (uint32_t v : gen[i]) m.idx.push_back(out_index[v]);
  // Rule 8.
  if (normals) {
    m.nrm.assign(m.pos.size(), 0.0f);
    for (size_t t = 0; t < m.idx.size(); t += 3) {
      const float* p0 = &m.pos[3 * m.idx[t]];
      const float* p1 = &m.pos[3 * m.idx[t + 1]];
      const float* p2 = &m.pos[3 * m.idx[t + 2]];
      const float u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
      const float w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]};
      const float cr[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2],
                           u[0] * w[1] - u[1] * w[0]};
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 3; ++c) m.nrm[3 * m.idx[t + k] + c] += cr[c];
    }
    for (size_t v = 0; v < m.nrm.size(); v += 3) {
      float* o = &m.nrm[v];
      const float len = sqrtf(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
      if (len == 0) {
        o[0] = 0, o[1] = 0, o[2] = 1;
      } else {
        o[0] = o[0] / len, o[1] = o[1] / len, o[2] = o[2] / len;
      }
    }
  }
  return m;
}

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * 4) == 0);
}

void expect_same(const Mesh& a, const Mesh& b, const std::string& what) {
  ASSERT_EQ(a.status, b.status) << what;
  ASSERT_EQ(a.pos.size(), b.pos.size()) << what;
  ASSERT_EQ(a.idx, b.idx) << what;
  EXPECT_TRUE(same_bits(a.pos, b.pos)) << what;
  ASSERT_EQ(a.nrm.size(), b.nrm.size()) << what;
  EXPECT_TRUE(same_bits(a.nrm, b.nrm)) << what;
}

// Edge statistics of an indexed mesh.
struct Topology {
  size_t boundary_edges = 0, nonmanifold_edges = 0, misoriented_edges = 0, edges = 0;
  long euler = 0;
};
Topology topology(const Mesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < m.idx.size(); t += 3)
    for (int k = 0; k < 3; ++k) ++directed[{m.idx[t + k], m.idx[t + (k + 1) % 3]}];
  Topology top;
  std::set<std::pair<uint32_t, uint32_t>> undirected;
  for (auto& [e, count] : directed)
    undirected.insert({std::min(e.first, e.second), std::max(e.first, e.second)});
  for (auto& e : undirected) {
    const int f = directed.count(e) ? directed[e] : 0;
    const int r = directed.count({e.second, e.first}) ? directed[{e.second, e.first}] : 0;
    if (f + r == 1) ++top.boundary_edges;
    if (f + r > 2) ++top.nonmanifold_edges;
    if (f + r == 2 && f != 1) ++top.misoriented_edges;
  }
  top.edges = undirected.size();
  top.euler = long(m.pos.size() / 3) - long(top.edges) + long(m.idx.size() / 3);
  return top;
}

fmt::FrameRecord record_for(const fmt::Layout& layout, float ox = -1.0f, float extent = 2.0f) {
  fmt::FrameRecord rec;
  rec.layout_id = layout.id;
  rec.origin[0] = ox;
  rec.origin[1] = -1.0f;
  rec.origin[2] = -1.25f;
  rec.extent = extent;
  return rec;
}

uint16_t quantize(double v, uint8_t bits) {  // v in [-1, 1] against origin -1, extent 2
  const double maxq = double((1 << bits) - 1);
  return uint16_t(std::lround(std::clamp((v + 1.0) / 2.0 * maxq, 0.0, maxq)));
}

// The meridian sphere: corner (0,0) = north pole, (L,L) = south pole; the two halves of the
// perimeter map to the same meridian. Mate samples get independent noise of up to +-noise LSB.
TestPicture sphere_picture(uint32_t n, uint8_t bits, int noise, std::mt19937& rng) {
  TestPicture tp(n, bits);
  const double l = n - 1, pi = std::acos(-1.0);
  std::uniform_int_distribution<int> nd(-noise, noise);
  for (uint32_t y = 0; y < n; ++y) {
    for (uint32_t x = 0; x < n; ++x) {
      const double u = (x + y) / (2 * l);
      const double span = (x + y) <= l ? double(x + y) : 2 * l - (x + y);
      const double t = span == 0 ? 0 : (double(y) - double(x)) / span;
      const double lat = pi / 2 - pi * u, lon = pi * (t + 1);
      const double p[3] = {0.9 * std::cos(lat) * std::cos(lon), 0.9 * std::cos(lat) * std::sin(lon),
                           0.9 * std::sin(lat)};
      const bool border = x == 0 || y == 0 || x == n - 1 || y == n - 1;
      for (int c = 0; c < 3; ++c) {
        int v = quantize(p[c], bits) + (border ? nd(rng) : 0);
        tp.at(c, x, y) = uint16_t(std::clamp(v, 0, (1 << bits) - 1));
      }
    }
  }
  return tp;
}

// A sphere-like surface through any layout: each weld key gets one point (nodes random on the
// sphere, path samples along the chord between their nodes, pushed out), the interior is the
// harmonic extension, all projected to the sphere; then mate noise.
TestPicture layout_picture(const fmt::Layout& layout, uint8_t bits, int noise, std::mt19937& rng) {
  const auto& tier = layout.tiers[0];
  const uint32_t n = tier.grid_size, perim = 4 * (n - 1);
  std::normal_distribution<double> g;
  std::vector<std::array<double, 3>> node(layout.node_count);
  auto normalize = [](std::array<double, 3> v) {
    const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
    for (auto& c : v) c = len > 0 ? 0.9 * c / len : 0;
    return v;
  };
  for (auto& p : node) p = normalize({g(rng), g(rng), g(rng)});
  std::vector<std::array<double, 3>> grid(size_t(n) * n, {0, 0, 0});
  std::vector<bool> fixed(grid.size(), false);
  for (const auto& sg : tier.segments) {
    const auto& path = layout.paths[sg.path];
    const std::array<double, 3> bulge = {std::sin(sg.path * 1.7), std::cos(sg.path * 2.3),
                                         std::sin(sg.path * 0.9 + 1)};
    for (uint32_t j = 0; j <= sg.length; ++j) {
      const double f = double(sg.reversed ? sg.length - j : j) / sg.length;
      std::array<double, 3> v;
      for (int c = 0; c < 3; ++c)
        v[c] = (1 - f) * node[path.start_node][c] + f * node[path.end_node][c] +
               0.3 * f * (1 - f) * bulge[c];
      uint32_t x, y;
      fmt::perimeter_to_grid((sg.start + j) % perim, n, &x, &y);
      grid[y * n + x] = normalize(v);
      fixed[y * n + x] = true;
    }
  }
  for (int it = 0; it < int(2 * n); ++it) {
    auto next = grid;
    for (uint32_t y = 1; y + 1 < n; ++y)
      for (uint32_t x = 1; x + 1 < n; ++x)
        for (int c = 0; c < 3; ++c)
          next[y * n + x][c] = 0.25 * (grid[y * n + x - 1][c] + grid[y * n + x + 1][c] +
                                       grid[(y - 1) * n + x][c] + grid[(y + 1) * n + x][c]);
    grid.swap(next);
  }
  TestPicture tp(n, bits);
  std::uniform_int_distribution<int> nd(-noise, noise);
  for (uint32_t r = 0; r < n * n; ++r) {
    const auto p = fixed[r] ? grid[r] : normalize(grid[r]);
    for (int c = 0; c < 3; ++c)
      tp.q[c][r] = uint16_t(
          std::clamp(int(quantize(p[c], bits)) + (fixed[r] ? nd(rng) : 0), 0, (1 << bits) - 1));
  }
  return tp;
}

TestPicture random_picture(uint32_t n, uint8_t bits, uint32_t range, std::mt19937& rng) {
  TestPicture tp(n, bits);
  const uint32_t maxv = std::min<uint32_t>(range, 1u << bits);
  for (auto& p : tp.q)
    for (auto& v : p) v = uint16_t(rng() % maxv);
  return tp;
}

// ---- Tests
// ---------------------------------------------------------------------------------------

// N = 3, meridian layout: classes N0 {(0,0)}, A {(1,0),(0,1)}, B {(2,0),(0,2)}, centre {(1,1)},
// C {(2,1),(1,2)}, N1 {(2,2)}. Both corner quads fold away (fins or degenerate triangles), so the
// pole vertices vanish; the two middle quads give a tetrahedron on A, B, centre, C when they
// choose different diagonals, and nothing at all when they choose the same one.
TEST(Reconstruct, HandComputedN3) {
  const fmt::Layout layout = meridian_layout(3);
  TestPicture tp(3, 8);
  const uint16_t xs[9] = {0, 10, 20, 12, 50, 14, 22, 44, 30};
  for (int r = 0; r < 9; ++r) {
    tp.q[0][r] = xs[r];
    tp.q[1][r] = r == 4 ? 7 : 3;
  }
  fmt::FrameRecord rec;
  rec.layout_id = layout.id;
  rec.extent = 255.0f;  // step 1
  // Quad (1,0): D_ac = 16 <= D_bd = 900 + 16 -> (a,b,c), (a,c,d).
  // Quad (0,1): D_ac = 1024 > D_bd = 784 + 16 -> (a,b,d), (b,c,d).
  const Mesh m = fast(layout, tp, rec, true);
  ASSERT_EQ(m.status, GIV_OK);
  const std::vector<float> pos = {11, 3, 0, 21, 3, 0, 50, 7, 0, 29, 3, 0};  // A, B, centre, C
  EXPECT_EQ(m.pos, pos);
  const std::vector<uint32_t> idx = {0, 1, 3, 0, 3, 2, 0, 2, 1, 2, 3, 1};
  EXPECT_EQ(m.idx, idx);
  const Topology top = topology(m);
  EXPECT_EQ(top.boundary_edges, 0u);
  EXPECT_EQ(top.euler, 2);
  ASSERT_EQ(m.nrm.size(), 12u);
  for (size_t v = 0; v < 4; ++v) {
    const float* nv = &m.nrm[3 * v];
    EXPECT_NEAR(nv[0] * nv[0] + nv[1] * nv[1] + nv[2] * nv[2], 1.0f, 1e-6f);
  }
  expect_same(m, reference(layout, tp, rec, true), "hand N3");

  // Same diagonal in both middle quads: every triangle meets its mirror image, all fins.
  tp.q[0][7] = 30;  // quad (0,1): D_ac = 324 <= 800
  const Mesh empty = fast(layout, tp, rec, false);
  ASSERT_EQ(empty.status, GIV_OK);
  EXPECT_TRUE(empty.pos.empty());
  EXPECT_TRUE(empty.idx.empty());
}

// Hand check at N = 4 with one unmated loop (a disk: nothing welds): every quad takes diagonal
// b-d, positions are plain dequantized samples in raster order.
TEST(Reconstruct, HandComputedFlatN4) {
  const fmt::Layout layout = make_layout(4, 1, {{0, 0}}, {{0, false}}, {12});
  TestPicture tp(4, 10);
  for (uint32_t r = 0; r < 16; ++r) tp.q[0][r] = uint16_t(r * 5);
  fmt::FrameRecord rec;
  rec.layout_id = layout.id;
  rec.origin[1] = 2.0f;
  rec.extent = 1023.0f;
  // Only X varies, by 5 per column and 20 per row: D_ac = 25^2 = 625 > D_bd = 15^2 = 225 -> b-d.
  const Mesh m = fast(layout, tp, rec, false);
  ASSERT_EQ(m.status, GIV_OK);
  ASSERT_EQ(m.pos.size(), 48u);
  for (uint32_t r = 0; r < 16; ++r) {
    EXPECT_EQ(m.pos[3 * r], float(r * 5));
    EXPECT_EQ(m.pos[3 * r + 1], 2.0f);
  }
  std::vector<uint32_t> idx;
  for (uint32_t y = 0; y < 3; ++y)
    for (uint32_t x = 0; x < 3; ++x) {
      const uint32_t a = y * 4 + x, b = a + 1, c = a + 5, d = a + 4;
      idx.insert(idx.end(), {a, b, d, b, c, d});
    }
  EXPECT_EQ(m.idx, idx);
  const Topology top = topology(m);
  EXPECT_EQ(top.boundary_edges, 12u);
  EXPECT_EQ(top.euler, 1);
}

TEST(Reconstruct, MatchesReferenceOnRandomLayouts) {
  std::mt19937 rng(12345);
  const uint32_t sizes[] = {3, 4, 5, 6, 7, 8, 9, 12, 17};
  int cases = 0;
  for (uint32_t n : sizes) {
    for (int kind = 0; kind < 4; ++kind) {
      for (int rep = 0; rep < 6; ++rep) {
        const fmt::Layout layout = random_layout(rng, n, kind);
        const uint8_t bits = (rep & 1) ? 8 : 10;
        TestPicture tp = rep % 3 == 0   ? random_picture(n, bits, 1u << bits, rng)
                         : rep % 3 == 1 ? random_picture(n, bits, 3, rng)  // many ties
                                        : layout_picture(layout, bits, 3, rng);
        const fmt::FrameRecord rec = record_for(layout, -1.0f + 0.01f * rep, 2.0f + 0.1f * kind);
        const bool normals = rep != 5;
        const std::string what = "n=" + std::to_string(n) + " kind=" + std::to_string(kind) +
                                 " rep=" + std::to_string(rep);
        expect_same(fast(layout, tp, rec, normals), reference(layout, tp, rec, normals), what);
        ++cases;
      }
    }
  }
  EXPECT_EQ(cases, 9 * 4 * 6);
}

TEST(Reconstruct, SphereIsWatertightWithNoisyMates) {
  std::mt19937 rng(7);
  for (uint32_t n : {9u, 33u, 65u, 129u}) {
    for (int noise : {0, 2, 8}) {
      const fmt::Layout layout = meridian_layout(n);
      TestPicture tp = sphere_picture(n, 10, noise, rng);
      const fmt::FrameRecord rec = record_for(layout, -1.0f, 2.0f);
      const Mesh m = fast(layout, tp, rec, true);
      ASSERT_EQ(m.status, GIV_OK);
      const Topology top = topology(m);
      EXPECT_EQ(top.boundary_edges, 0u) << n << " " << noise;
      EXPECT_EQ(top.nonmanifold_edges, 0u) << n << " " << noise;
      EXPECT_EQ(top.misoriented_edges, 0u) << n << " " << noise;
      EXPECT_EQ(top.euler, 2) << n << " " << noise;
      // Counter-clockwise about the outward normal: normals point away from the centre.
      size_t inward = 0;
      for (size_t v = 0; v < m.pos.size(); v += 3) {
        const float dot = m.pos[v] * m.nrm[v] + m.pos[v + 1] * m.nrm[v + 1] +
                          (m.pos[v + 2] + 0.25f) * m.nrm[v + 2];
        inward += dot <= 0;
      }
      // Mate noise of 8 LSB is several sample spacings near the poles at N = 129: allow a rare
      // local fold there, none without noise.
      EXPECT_LE(inward, noise ? m.pos.size() / 3 / 1000 : 0) << n << " " << noise;
      if (n == 65) expect_same(m, reference(layout, tp, rec, true), "sphere 65");
    }
  }
}

// Centre C, branch node B, extremities E1, E2, E3: paths C-B, B-E1, B-E2, C-E3.
TEST(Reconstruct, TreeLayoutIsWatertight) {
  enum { C, B, E1, E2, E3 };
  const std::vector<fmt::LayoutPath> paths = {{C, B}, {B, E1}, {B, E2}, {C, E3}};
  const std::vector<Step> tour = {{0, false}, {1, false}, {1, true},  {2, false},
                                  {2, true},  {0, true},  {3, false}, {3, true}};
  std::mt19937 rng(99);
  for (uint32_t n : {9u, 17u, 33u}) {
    const uint32_t half = 2 * (n - 1);  // sum of the four path lengths
    const std::vector<uint32_t> lengths = {half / 4 + 1, half / 4, half / 4 - 1, half / 4};
    const fmt::Layout layout = make_layout(n, 5, paths, tour, lengths);
    for (int noise : {0, 3}) {
      TestPicture tp = layout_picture(layout, 10, noise, rng);
      const fmt::FrameRecord rec = record_for(layout);
      const Mesh m = fast(layout, tp, rec, false);
      ASSERT_EQ(m.status, GIV_OK);
      const Topology top = topology(m);
      EXPECT_EQ(top.boundary_edges, 0u) << n;
      EXPECT_EQ(top.nonmanifold_edges, 0u) << n;
      EXPECT_EQ(top.misoriented_edges, 0u) << n;
      EXPECT_EQ(top.euler, 2) << n;
      expect_same(m, reference(layout, tp, rec, false), "tree");
    }
  }
}

// Random trees with random pictures (random diagonals everywhere): welding is combinatorial, so
// the result must be a closed, consistently oriented genus-0 surface. Paths get >= 2 intervals:
// with 1-interval paths (two tips either side of a corner, or N = 3) the rules can pinch an edge
// into 4 triangles (1 to 3 random layouts in 1000); see spec/reconstruction.md.
TEST(Reconstruct, RandomTreesAreWatertight) {
  std::mt19937 rng(2024);
  int failures = 0, empty = 0;
  for (int i = 0; i < 400; ++i) {
    const uint32_t n = 3 + rng() % 22;
    const fmt::Layout layout = random_layout(rng, n, 0, 2);
    TestPicture tp =
        (i & 1) ? random_picture(n, 10, 1024, rng) : layout_picture(layout, 10, 4, rng);
    const Mesh m = fast(layout, tp, record_for(layout), false);
    ASSERT_EQ(m.status, GIV_OK);
    const Topology top = topology(m);
    // At N = 3 everything can fold away (see HandComputedN3): an empty mesh is closed too.
    const bool ok = top.boundary_edges == 0 && top.nonmanifold_edges == 0 &&
                    top.misoriented_edges == 0 && (top.euler == 2 || (m.idx.empty() && n == 3));
    empty += m.idx.empty();
    if (!ok && failures++ < 5)
      ADD_FAILURE() << "case " << i << " n=" << n << " segments=" << layout.tiers[0].segments.size()
                    << " boundary=" << top.boundary_edges
                    << " nonmanifold=" << top.nonmanifold_edges
                    << " misoriented=" << top.misoriented_edges << " euler=" << top.euler
                    << " V=" << m.pos.size() / 3;
  }
  EXPECT_EQ(failures, 0);
  EXPECT_LT(empty, 40);
}

// A path used once is an open boundary: its inner samples stay unwelded, leaving one hole.
TEST(Reconstruct, UnmatedSegmentLeavesOneHole) {
  // Nodes 0 (tip), 1; path 0: 0-1 mated; path 1: loop at 1 (hole boundary), unmated.
  const uint32_t n = 17, hole = 20;
  const uint32_t mated = (4 * (n - 1) - hole) / 2;
  const fmt::Layout layout =
      make_layout(n, 2, {{0, 1}, {1, 1}}, {{0, false}, {1, false}, {0, true}}, {mated, hole});
  std::mt19937 rng(5);
  TestPicture tp = layout_picture(layout, 10, 2, rng);
  const Mesh m = fast(layout, tp, record_for(layout), false);
  ASSERT_EQ(m.status, GIV_OK);
  const Topology top = topology(m);
  EXPECT_EQ(top.boundary_edges, hole);
  EXPECT_EQ(top.nonmanifold_edges, 0u);
  EXPECT_EQ(top.misoriented_edges, 0u);
  EXPECT_EQ(top.euler, 1);
  expect_same(m, reference(layout, tp, record_for(layout), false), "hole");
}

TEST(Reconstruct, DeterministicAcrossRunsInstancesAndThreads) {
  std::mt19937 rng(11);
  const uint32_t n = 33;
  const fmt::Layout layout = random_layout(rng, n, 1);
  TestPicture tp = random_picture(n, 10, 1024, rng);
  const fmt::FrameRecord rec = record_for(layout);
  const Mesh first = fast(layout, tp, rec, true);
  expect_same(first, fast(layout, tp, rec, true), "second instance");

  Reconstructor r;
  fmt::TierInfo tier;
  tier.grid_size = uint16_t(n);
  ASSERT_EQ(r.prepare(layout, 0, tier, nullptr), GIV_OK);
  const Picture pic = tp.view();
  OutBuffers a(n, true), b(n, true);
  std::thread t1([&] {
    for (int i = 0; i < 20; ++i) EXPECT_EQ(r.run(pic, rec, &a.out, nullptr), GIV_OK);
  });
  std::thread t2([&] {
    for (int i = 0; i < 20; ++i) EXPECT_EQ(r.run(pic, rec, &b.out, nullptr), GIV_OK);
  });
  t1.join();
  t2.join();
  expect_same(first, a.mesh(GIV_OK), "thread a");
  expect_same(first, b.mesh(GIV_OK), "thread b");
}

TEST(Reconstruct, RunRejectsBadArguments) {
  const uint32_t n = 9;
  const fmt::Layout layout = meridian_layout(n);
  Reconstructor r;
  fmt::TierInfo tier;
  tier.grid_size = uint16_t(n);
  tier.bit_depth = 10;
  std::mt19937 rng(1);
  TestPicture tp = sphere_picture(n, 10, 0, rng);
  Picture pic = tp.view();
  fmt::FrameRecord rec = record_for(layout);
  OutBuffers ob(n, false);
  std::string msg;
  EXPECT_EQ(r.run(pic, rec, &ob.out, &msg), GIV_ERR_INVALID_ARG);  // not prepared
  ASSERT_EQ(r.prepare(layout, 0, tier, &msg), GIV_OK);
  EXPECT_EQ(r.run(pic, rec, &ob.out, &msg), GIV_OK);
  EXPECT_GT(ob.out.triangle_count, 0u);
  EXPECT_EQ(r.run(pic, rec, nullptr, &msg), GIV_ERR_INVALID_ARG);

  auto expect = [&](giv_status want, const char* what, auto mutate) {
    OutBuffers o(n, true);
    Picture p = pic;
    fmt::FrameRecord fr = rec;
    mutate(o.out, p, fr);
    EXPECT_EQ(r.run(p, fr, &o.out, &msg), want) << what;
    EXPECT_EQ(o.out.vertex_count, 0u) << what;
    EXPECT_EQ(o.out.triangle_count, 0u) << what;
  };
  using M = MeshOut&;
  using P = Picture&;
  using R = fmt::FrameRecord&;
  expect(GIV_ERR_INVALID_ARG, "vertex capacity", [](M o, P, R) { --o.vertex_capacity; });
  expect(GIV_ERR_INVALID_ARG, "triangle capacity", [](M o, P, R) { --o.triangle_capacity; });
  expect(GIV_ERR_INVALID_ARG, "null positions", [](M o, P, R) { o.positions = nullptr; });
  expect(GIV_ERR_INVALID_ARG, "null indices", [](M o, P, R) { o.indices = nullptr; });
  expect(GIV_ERR_INVALID_ARG, "width", [](M, P p, R) { p.width = 8; });
  expect(GIV_ERR_INVALID_ARG, "height", [](M, P p, R) { p.height = 10; });
  expect(GIV_ERR_INVALID_ARG, "bit depth", [](M, P p, R) { p.bit_depth = 8; });
  expect(GIV_ERR_INVALID_ARG, "null plane", [](M, P p, R) { p.planes[2] = nullptr; });
  expect(GIV_ERR_INVALID_ARG, "stride", [](M, P p, R) { p.stride_bytes[1] = 17; });
  expect(GIV_ERR_INVALID_ARG, "layout id", [](M, P, R f) { f.layout_id++; });
  expect(GIV_ERR_CORRUPT, "extent 0", [](M, P, R f) { f.extent = 0; });
  expect(GIV_ERR_CORRUPT, "extent nan", [](M, P, R f) { f.extent = std::nanf(""); });
  expect(GIV_ERR_CORRUPT, "origin inf", [](M, P, R f) { f.origin[1] = INFINITY; });

  // 10-bit samples must be < 1024, anywhere in the picture: interior, welded border samples, the
  // pole corners (which fold away and are not output), both mates.
  const uint32_t spots[][2] = {{4, 5}, {0, 0}, {n - 1, n - 1}, {3, 0}, {0, 3}, {n - 1, 2}, {1, 1}};
  for (int c = 0; c < 3; ++c) {
    for (const auto& xy : spots) {
      TestPicture bad = tp;
      bad.at(c, xy[0], xy[1]) = uint16_t(1024 + 77 * c);
      Picture bp = bad.view();
      OutBuffers o(n, false);
      EXPECT_EQ(r.run(bp, rec, &o.out, &msg), GIV_ERR_CORRUPT) << c << " " << xy[0] << "," << xy[1];
      EXPECT_EQ(o.out.triangle_count, 0u);
    }
  }
  // Larger buffers than needed are fine.
  OutBuffers big(n + 1, true);
  EXPECT_EQ(r.run(pic, rec, &big.out, &msg), GIV_OK);
  EXPECT_EQ(big.out.vertex_count, ob.out.vertex_count);
}

TEST(Reconstruct, PrepareRejectsInvalidLayouts) {
  const uint32_t n = 9, l = n - 1;
  auto check = [&](giv_status want, const char* what, auto mutate) {
    fmt::Layout layout =
        make_layout(n, 3, {{0, 1}, {1, 2}}, {{0, false}, {1, false}, {1, true}, {0, true}}, {l, l});
    fmt::TierInfo tier;
    tier.grid_size = uint16_t(n);
    size_t tier_index = 0;
    mutate(layout, tier, tier_index);
    Reconstructor r;
    std::string msg;
    EXPECT_EQ(r.prepare(layout, tier_index, tier, &msg), want) << what;
    EXPECT_EQ(r.prepared(), want == GIV_OK) << what;
    if (want != GIV_OK) {
      EXPECT_FALSE(msg.empty()) << what;
    }
  };
  using L = fmt::Layout&;
  using T = fmt::TierInfo&;
  using I = size_t&;
  auto segs = [](L y) -> std::vector<fmt::LayoutSegment>& { return y.tiers[0].segments; };
  check(GIV_OK, "valid", [](L, T, I) {});
  check(GIV_ERR_INVALID_ARG, "tier index", [](L, T, I i) { i = 1; });
  check(GIV_ERR_CORRUPT, "grid size", [](L, T t, I) { t.grid_size = 10; });
  check(GIV_ERR_CORRUPT, "tiny grid", [](L y, T t, I) { t.grid_size = y.tiers[0].grid_size = 2; });
  check(GIV_ERR_CORRUPT, "bit depth", [](L, T t, I) { t.bit_depth = 12; });
  check(GIV_ERR_CORRUPT, "no segments", [&](L y, T, I) { segs(y).clear(); });
  check(GIV_ERR_CORRUPT, "gap", [&](L y, T, I) { segs(y)[1].start++; });
  check(GIV_ERR_CORRUPT, "short", [&](L y, T, I) { segs(y)[3].length--; });
  check(GIV_ERR_CORRUPT, "long", [&](L y, T, I) { segs(y)[3].length = 0xFFFFFFF0u; });
  check(GIV_ERR_CORRUPT, "zero length", [&](L y, T, I) {
    segs(y)[0].length = 0;
    segs(y)[1].start = 0;
  });
  check(GIV_ERR_CORRUPT, "path range", [&](L y, T, I) { segs(y)[1].path = 5; });
  check(GIV_ERR_CORRUPT, "node range", [](L y, T, I) { y.paths[1].end_node = 3; });
  check(GIV_ERR_CORRUPT, "same direction", [&](L y, T, I) { segs(y)[2].reversed = false; });
  check(GIV_ERR_CORRUPT, "continuity", [](L y, T, I) { y.paths[1].start_node = 2; });
  check(GIV_ERR_CORRUPT, "mate length", [&](L y, T, I) {
    segs(y)[1].length++;
    segs(y)[2].start++;
    segs(y)[2].length--;
  });
  check(GIV_ERR_CORRUPT, "path thrice", [&](L y, T, I) {
    // 0 fwd, 0 rev, 0 fwd, 0 rev over a loop path 0 -> 0.
    y.paths[0] = {0, 0};
    for (auto& s : segs(y)) s.path = 0;
    segs(y)[1].reversed = true;
    segs(y)[2].reversed = false;
  });
}

TEST(Reconstruct, RunDoesNotAllocate) {
  const size_t before_probe = g_news.load();
  void* volatile probe = ::operator new(16);  // a call, not a new-expression: never elided
  const bool counting = g_news.load() != before_probe;
  ::operator delete(probe);
  if (!counting) GTEST_SKIP() << "another operator new replacement is active";
  std::mt19937 rng(3);
  for (uint32_t n : {3u, 17u, 64u}) {
    const fmt::Layout layout = random_layout(rng, n, 1);
    TestPicture tp = random_picture(n, 10, 1024, rng);
    const Picture pic = tp.view();
    Reconstructor r;
    fmt::TierInfo tier;
    tier.grid_size = uint16_t(n);
    ASSERT_EQ(r.prepare(layout, 0, tier, nullptr), GIV_OK);
    OutBuffers ob(n, true);
    const fmt::FrameRecord rec = record_for(layout);
    const size_t before = g_news.load();
    const giv_status st = r.run(pic, rec, &ob.out, nullptr);
    EXPECT_EQ(g_news.load(), before) << n;
    EXPECT_EQ(st, GIV_OK);
  }
}

// prepare() memory and time are O(N) plus the layout, not O(N^2): the largest grid is cheap.
TEST(Reconstruct, PrepareLargestGrid) {
  std::mt19937 rng(8);
  for (int kind = 0; kind < 4; ++kind) {
    const fmt::Layout layout = random_layout(rng, fmt::kMaxGridSize, kind);
    Reconstructor r;
    fmt::TierInfo tier;
    tier.grid_size = uint16_t(fmt::kMaxGridSize);
    std::string msg;
    EXPECT_EQ(r.prepare(layout, 0, tier, &msg), GIV_OK) << msg;
    EXPECT_EQ(r.grid_size(), fmt::kMaxGridSize);
  }
}

TEST(Reconstruct, StaticBounds) {
  EXPECT_EQ(Reconstructor::max_vertices(128), 16384u);
  EXPECT_EQ(Reconstructor::max_triangles(128), 2u * 127 * 127);
  EXPECT_EQ(Reconstructor::max_triangles(4096), 2u * 4095 * 4095);
}

}  // namespace
