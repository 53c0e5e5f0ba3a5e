#include "persistence.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace giv::enc {
namespace {

int find(std::vector<int>& p, int x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

// Super-level-set persistence of g (maxima); `sign` only flips the reported values back.
std::vector<PersistencePair> run(const MeshTopology& topo, const std::vector<double>& g,
                                 double sign) {
  const int nv = topo.num_vertices;
  std::vector<int> order;
  order.reserve(nv);
  for (int v = 0; v < nv; ++v) {
    if (topo.degree(v) > 0 && v < static_cast<int>(g.size())) order.push_back(v);
  }
  // rank[v]: position in decreasing g (ties by id) -- a strict total order.
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return g[a] != g[b] ? g[a] > g[b] : a < b; });
  std::vector<int> rank(nv, -1);
  for (size_t i = 0; i < order.size(); ++i) rank[order[i]] = static_cast<int>(i);
  std::vector<int> parent(nv, -1), peak(nv, -1), pair_of(nv, -1);
  std::vector<PersistencePair> pairs;
  for (int v : order) {
    int root = -1;
    for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
      const int w = topo.ring_vertex[k];
      if (parent[w] < 0) continue;  // not yet active
      const int rw = find(parent, w);
      if (root < 0) {
        root = rw;
        parent[v] = rw;
        continue;
      }
      if (rw == root) continue;
      // Elder rule: the component with the lower (later) peak dies at saddle v.
      int young = rw, old = root;
      if (rank[peak[young]] < rank[peak[old]]) std::swap(young, old);
      PersistencePair& p = pairs[pair_of[peak[young]]];
      p.saddle = v;
      p.persistence = sign * (p.value - sign * g[v]);
      parent[young] = old;
      root = old;
    }
    if (root < 0) {  // no active neighbour: a local maximum is born
      parent[v] = v;
      peak[v] = v;
      pair_of[v] = static_cast<int>(pairs.size());
      PersistencePair p;
      p.extremum = v;
      p.value = sign * g[v];
      p.persistence = std::numeric_limits<double>::infinity();
      pairs.push_back(p);
    }
  }
  for (auto& p : pairs) p.persistence = std::abs(p.persistence);
  std::sort(pairs.begin(), pairs.end(), [&](const PersistencePair& a, const PersistencePair& b) {
    if (a.persistence != b.persistence) return a.persistence > b.persistence;
    return rank[a.extremum] < rank[b.extremum];
  });
  return pairs;
}

}  // namespace

std::vector<PersistencePair> maxima_persistence(const MeshTopology& topo,
                                                const std::vector<double>& f) {
  return run(topo, f, 1.0);
}

std::vector<PersistencePair> minima_persistence(const MeshTopology& topo,
                                                const std::vector<double>& f) {
  std::vector<double> g(f.size());
  for (size_t i = 0; i < f.size(); ++i) g[i] = -f[i];
  return run(topo, g, -1.0);
}

}  // namespace giv::enc
