#include "handle_loops.hpp"

#include <algorithm>
#include <cmath>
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

}  // namespace

Status handle_loops(const MeshTopology& topo, const std::vector<double>& edge_len, int root,
                    const DijkstraResult& tree, std::vector<std::vector<int>>* loops) {
  loops->clear();
  const int nv = topo.num_vertices;
  const int nf = static_cast<int>(topo.face_edge.size());
  if (root < 0 || root >= nv || static_cast<int>(tree.dist.size()) != nv) {
    return Status(StatusCode::kInvalidArgument, "handle_loops: bad root or tree");
  }
  const int ne = static_cast<int>(topo.edges.size());
  std::vector<char> in_tree(ne, 0);
  for (int v = 0; v < nv; ++v) {
    if (tree.parent[v] >= 0) {
      const int e = topo.find_edge(v, tree.parent[v]);
      if (e >= 0) in_tree[e] = 1;
    }
    // Vertices unreachable through interior edges (boundary "ear" tips) are simply not spanned:
    // their extra dual cycle is a boundary edge, skipped below.
  }
  // Dual nodes: faces, then one virtual node per boundary loop.
  const int nb = static_cast<int>(topo.boundary_loops.size());
  std::vector<int> hole_of_edge(ne, -1);
  std::vector<char> on_boundary(nv, 0);
  for (int k = 0; k < nb; ++k) {
    for (int e : topo.boundary_loop_edges[k]) hole_of_edge[e] = k;
    for (int v : topo.boundary_loops[k]) on_boundary[v] = 1;
  }
  struct DualEdge {
    double w;
    int e, a, b;
  };
  std::vector<DualEdge> dual;
  for (int e = 0; e < ne; ++e) {
    if (in_tree[e]) continue;
    const auto& E = topo.edges[e];
    if (E.num_faces > 2) return Status(StatusCode::kBadMesh, "handle_loops: non-manifold edge");
    const int a = E.f0;
    const int b = E.num_faces == 2 ? E.f1 : (hole_of_edge[e] >= 0 ? nf + hole_of_edge[e] : -1);
    if (b < 0) continue;
    // Boundary edges go first so the virtual hole nodes join the cotree before any real edge.
    // Edges touching an open boundary also go first: a loop through them would touch the hole.
    const bool touches = on_boundary[E.v0] || on_boundary[E.v1];
    const double w =
        E.num_faces == 1 || touches ? kInfDist : tree.dist[E.v0] + edge_len[e] + tree.dist[E.v1];
    dual.push_back({std::isnan(w) ? 1e300 : w, e, a, b});
  }
  std::sort(dual.begin(), dual.end(), [](const DualEdge& x, const DualEdge& y) {
    return x.w != y.w ? x.w > y.w : x.e < y.e;
  });
  std::vector<int> p(nf + nb);
  std::iota(p.begin(), p.end(), 0);
  std::vector<int> leftover;
  for (const auto& d : dual) {
    const int ra = find(p, d.a), rb = find(p, d.b);
    if (ra != rb) {
      p[ra] = rb;
    } else if (hole_of_edge[d.e] < 0) {
      leftover.push_back(d.e);
    }
  }
  std::vector<std::pair<double, std::vector<int>>> out;
  for (int e : leftover) {
    const int u = topo.edges[e].v0, v = topo.edges[e].v1;
    std::vector<int> pu = tree.path_to(u), pv = tree.path_to(v);
    if (pu.empty() || pv.empty()) continue;
    std::vector<int> loop = pu;
    for (auto it = pv.rbegin(); it != pv.rend(); ++it) loop.push_back(*it);
    out.push_back({tree.dist[u] + edge_len[e] + tree.dist[v], std::move(loop)});
  }
  std::sort(out.begin(), out.end());
  for (auto& [w, l] : out) loops->push_back(std::move(l));
  return Status::ok();
}

void prune_cut(const MeshTopology& topo, const std::vector<char>& keep,
               std::vector<char>* cut_edge) {
  const int nv = topo.num_vertices;
  std::vector<int> deg(nv, 0);
  for (size_t e = 0; e < cut_edge->size(); ++e) {
    if ((*cut_edge)[e]) {
      ++deg[topo.edges[e].v0];
      ++deg[topo.edges[e].v1];
    }
  }
  std::vector<int> stack;
  for (int v = 0; v < nv; ++v) {
    if (deg[v] == 1 && !keep[v]) stack.push_back(v);
  }
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    if (deg[v] != 1 || keep[v]) continue;
    for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
      const int e = topo.ring_edge[k];
      if (!(*cut_edge)[e]) continue;
      (*cut_edge)[e] = 0;
      --deg[v];
      const int w = topo.ring_vertex[k];
      if (--deg[w] == 1 && !keep[w]) stack.push_back(w);
      break;
    }
  }
}

}  // namespace giv::enc
