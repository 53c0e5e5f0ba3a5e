#include "mesh_refine.hpp"

#include <cstdint>
#include <numeric>
#include <queue>
#include <tuple>
#include <utility>

#include "cut_open.hpp"

namespace giv::enc {

int refine_longest_edges(TriMesh* mesh, int min_vertices,
                         std::vector<std::array<int, 2>>* midpoint_of) {
  if (midpoint_of) midpoint_of->clear();
  if (int(mesh->V.size()) >= min_vertices || mesh->F.empty()) return 0;
  const size_t given = mesh->V.size();
  CutMesh cm;
  cm.V = std::move(mesh->V);
  cm.F = std::move(mesh->F);
  cm.orig.resize(cm.V.size());
  std::iota(cm.orig.begin(), cm.orig.end(), 0);
  CutMeshEditor editor(&cm);

  // Longest first; equal lengths by the lower vertex pair, so that the result is deterministic.
  // An interior edge is queued from both faces, and edges split earlier stay queued: an entry
  // whose edge no longer exists is skipped.
  using Item = std::tuple<double, int, int>;  // squared length, lower vertex, higher vertex
  auto later = [](const Item& x, const Item& y) {
    return std::get<0>(x) < std::get<0>(y) ||
           (std::get<0>(x) == std::get<0>(y) && std::make_pair(std::get<1>(x), std::get<2>(x)) >
                                                    std::make_pair(std::get<1>(y), std::get<2>(y)));
  };
  std::priority_queue<Item, std::vector<Item>, decltype(later)> heap(later);
  auto push = [&](int a, int b) {
    heap.emplace((cm.V[a] - cm.V[b]).squaredNorm(), std::min(a, b), std::max(a, b));
  };
  for (const auto& f : cm.F)
    for (int k = 0; k < 3; ++k) push(f[k], f[(k + 1) % 3]);

  int splits = 0;
  std::vector<int> opposite;
  while (int(cm.V.size()) < min_vertices && !heap.empty()) {
    const auto [len2, a, b] = heap.top();
    heap.pop();
    opposite.clear();
    const int mid = editor.split_edge(a, b, 0.5 * (cm.V[a] + cm.V[b]), &opposite);
    if (mid < 0) continue;
    push(a, mid);
    push(mid, b);
    for (int o : opposite) push(mid, o);
    ++splits;
  }
  if (midpoint_of && cm.split_from.size() > given)
    midpoint_of->assign(cm.split_from.begin() + long(given), cm.split_from.end());
  mesh->V = std::move(cm.V);
  mesh->F = std::move(cm.F);
  return splits;
}

}  // namespace giv::enc
