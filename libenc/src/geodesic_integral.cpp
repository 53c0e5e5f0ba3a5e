#include "geodesic_integral.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <thread>
#include <unordered_map>

#include "geodesic.hpp"

namespace giv::enc {
namespace {

// Cells of a world-aligned grid: vertex -> cell id, cells numbered in order of first appearance
// after sorting by cell key (deterministic).
int assign_cells(const TriMesh& mesh, const std::vector<double>& vertex_area, double s,
                 std::vector<int>* cell_of) {
  std::unordered_map<uint64_t, int> cells;
  cells.reserve(1024);
  cell_of->assign(mesh.V.size(), -1);
  for (size_t v = 0; v < mesh.V.size(); ++v) {
    if (vertex_area[v] <= 0) continue;
    const Eigen::Vector3d& p = mesh.V[v];
    const int64_t ix = static_cast<int64_t>(std::floor(p.x() / s)) & 0x1fffff;
    const int64_t iy = static_cast<int64_t>(std::floor(p.y() / s)) & 0x1fffff;
    const int64_t iz = static_cast<int64_t>(std::floor(p.z() / s)) & 0x1fffff;
    const uint64_t key = (static_cast<uint64_t>(ix) << 42) | (static_cast<uint64_t>(iy) << 21) |
                         static_cast<uint64_t>(iz);
    auto it = cells.emplace(key, static_cast<int>(cells.size())).first;
    (*cell_of)[v] = it->second;
  }
  return static_cast<int>(cells.size());
}

}  // namespace

Status geodesic_integral(const TriMesh& mesh, const MeshTopology& topo,
                         const std::vector<double>& edge_len, const MuOptions& options,
                         MuResult* out) {
  const int nv = static_cast<int>(mesh.V.size());
  if (nv == 0 || topo.edges.empty()) return Status(StatusCode::kBadMesh, "mu: empty mesh");
  if (topo.components.size() != 1) {
    return Status(StatusCode::kBadMesh, "mu: mesh has " + std::to_string(topo.components.size()) +
                                            " connected components (need 1)");
  }
  MuResult r;
  r.vertex_area.assign(nv, 0.0);
  for (size_t f = 0; f < mesh.F.size(); ++f) {
    if (topo.face_edge[f][0] < 0) continue;
    const auto& F = mesh.F[f];
    const double a = 0.5 * (mesh.V[F[1]] - mesh.V[F[0]]).cross(mesh.V[F[2]] - mesh.V[F[0]]).norm();
    r.area += a;
    for (int v : F) r.vertex_area[v] += a / 3.0;
  }
  if (!(r.area > 0)) return Status(StatusCode::kBadMesh, "mu: zero surface area");

  // Base grid: spacing from the coefficient, grown until the cap holds.
  double s = std::sqrt(std::max(options.base_coeff, 1e-6) * r.area);
  const int cap = std::max(options.max_bases, 1);
  std::vector<int> cell_of;
  int ncells = assign_cells(mesh, r.vertex_area, s, &cell_of);
  for (int it = 0; it < 8 && ncells > cap; ++it) {
    s *= std::sqrt(static_cast<double>(ncells) / cap) * 1.02;
    ncells = assign_cells(mesh, r.vertex_area, s, &cell_of);
  }
  r.spacing = s;
  std::vector<Eigen::Vector3d> centroid(ncells, Eigen::Vector3d::Zero());
  std::vector<double> carea(ncells, 0.0);
  for (int v = 0; v < nv; ++v) {
    if (cell_of[v] < 0) continue;
    centroid[cell_of[v]] += r.vertex_area[v] * mesh.V[v];
    carea[cell_of[v]] += r.vertex_area[v];
  }
  std::vector<int> best(ncells, -1);
  std::vector<double> bestd(ncells, kInfDist);
  for (int c = 0; c < ncells; ++c) centroid[c] /= carea[c];
  for (int v = 0; v < nv; ++v) {
    const int c = cell_of[v];
    if (c < 0) continue;
    const double d = (mesh.V[v] - centroid[c]).squaredNorm();
    if (d < bestd[c] || (d == bestd[c] && v < best[c])) {
      bestd[c] = d;
      best[c] = v;
    }
  }
  // Deterministic base order (by vertex id) so the thread split and the sums are reproducible.
  std::vector<std::pair<int, double>> bases;
  for (int c = 0; c < ncells; ++c) bases.push_back({best[c], carea[c]});
  std::sort(bases.begin(), bases.end());
  for (auto& [b, a] : bases) {
    r.bases.push_back(b);
    r.base_area.push_back(a);
  }

  // The bases are summed in kParts fixed interleaved parts, then the parts in order, whatever the
  // thread count: a split by thread changed the rounding of mu with the thread count, and on
  // symmetric shapes (ties in mu) the centre with it.
  constexpr int kParts = 8;
  const int nthreads = std::clamp(options.threads, 1, kParts);
  std::vector<std::vector<double>> partial(kParts, std::vector<double>(nv, 0.0));
  auto work = [&](int tid) {
    DijkstraResult dr;
    DijkstraQuery q;
    q.sources.resize(1);
    for (int part = tid; part < kParts; part += nthreads) {
      auto& acc = partial[part];
      for (size_t i = part; i < r.bases.size(); i += kParts) {
        q.sources[0] = r.bases[i];
        dijkstra(topo, edge_len, q, &dr);
        const double w = r.base_area[i];
        for (int v = 0; v < nv; ++v) {
          if (std::isfinite(dr.dist[v])) acc[v] += w * dr.dist[v];
        }
      }
    }
  };
  if (nthreads == 1 || r.bases.size() < 2) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < nthreads; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
  }
  r.mu.assign(nv, 0.0);
  for (int part = 0; part < kParts; ++part) {
    for (int v = 0; v < nv; ++v) r.mu[v] += partial[part][v];
  }
  double lo = kInfDist, hi = 0;
  for (int v = 0; v < nv; ++v) {
    if (r.vertex_area[v] <= 0) continue;
    lo = std::min(lo, r.mu[v]);
    hi = std::max(hi, r.mu[v]);
  }
  r.mu_n.assign(nv, 0.0);
  if (hi > 0) {
    for (int v = 0; v < nv; ++v) r.mu_n[v] = r.vertex_area[v] > 0 ? (r.mu[v] - lo) / hi : 0.0;
  }
  *out = std::move(r);
  return Status::ok();
}

}  // namespace giv::enc
