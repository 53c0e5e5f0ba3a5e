#include "mesh_refine.hpp"

#include <cstdint>
#include <queue>
#include <tuple>
#include <unordered_map>
#include <utility>

namespace giv::enc {
namespace {

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// The faces on each undirected edge (-1: none; a boundary edge has one).
using EdgeFaces = std::unordered_map<uint64_t, std::array<int, 2>>;

void attach(EdgeFaces* ef, int a, int b, int f) {
  auto& s = ef->try_emplace(edge_key(a, b), std::array<int, 2>{-1, -1}).first->second;
  (s[0] < 0 ? s[0] : s[1]) = f;
}

void detach(EdgeFaces* ef, int a, int b, int f) {
  auto it = ef->find(edge_key(a, b));
  if (it == ef->end()) return;
  auto& s = it->second;
  if (s[0] == f) s[0] = s[1];
  if (s[0] == f || s[1] == f) s[1] = -1;
  if (s[0] < 0) ef->erase(it);
}

}  // namespace

int refine_longest_edges(TriMesh* mesh, int min_vertices) {
  TriMesh& m = *mesh;
  if (int(m.V.size()) >= min_vertices || m.F.empty()) return 0;
  EdgeFaces ef;
  ef.reserve(m.F.size() * 2);
  for (int f = 0; f < int(m.F.size()); ++f)
    for (int k = 0; k < 3; ++k) attach(&ef, m.F[f][k], m.F[f][(k + 1) % 3], f);

  // Longest first; equal lengths by the lower key so that the result does not depend on hashing.
  using Item = std::tuple<double, uint64_t>;
  auto later = [](const Item& x, const Item& y) {
    return std::get<0>(x) < std::get<0>(y) ||
           (std::get<0>(x) == std::get<0>(y) && std::get<1>(x) > std::get<1>(y));
  };
  std::priority_queue<Item, std::vector<Item>, decltype(later)> heap(later);
  auto push = [&](int a, int b) { heap.emplace((m.V[a] - m.V[b]).squaredNorm(), edge_key(a, b)); };
  for (const auto& [key, faces] : ef) {
    (void)faces;
    push(int(key >> 32), int(key & 0xffffffffu));
  }

  int splits = 0;
  while (int(m.V.size()) < min_vertices && !heap.empty()) {
    const auto [len2, key] = heap.top();
    heap.pop();
    const int a = int(key >> 32), b = int(key & 0xffffffffu);
    const auto it = ef.find(key);
    // Entries of edges split earlier are stale (their length was that of the whole edge).
    if (it == ef.end() || (m.V[a] - m.V[b]).squaredNorm() != len2) continue;
    const std::array<int, 2> faces = it->second;
    const int mid = int(m.V.size());
    m.V.push_back(0.5 * (m.V[a] + m.V[b]));
    ef.erase(it);
    for (int f : faces) {
      if (f < 0) continue;
      // Rotate the face to (u, v, w) with u -> v the split edge, keeping its orientation.
      auto t = m.F[f];
      while (!((t[0] == a && t[1] == b) || (t[0] == b && t[1] == a))) t = {t[1], t[2], t[0]};
      const int u = t[0], v = t[1], w = t[2];
      detach(&ef, v, w, f);
      const int g = int(m.F.size());
      m.F[f] = {u, mid, w};
      m.F.push_back({mid, v, w});
      attach(&ef, u, mid, f);
      attach(&ef, mid, w, f);
      attach(&ef, mid, v, g);
      attach(&ef, v, w, g);
      attach(&ef, mid, w, g);
      push(u, mid);
      push(mid, v);
      push(mid, w);
    }
    ++splits;
  }
  return splits;
}

}  // namespace giv::enc
