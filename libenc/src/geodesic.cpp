#include "geodesic.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <functional>
#include <queue>
#include <utility>

namespace giv::enc {

std::vector<double> edge_lengths(const TriMesh& mesh, const MeshTopology& topo) {
  std::vector<double> len(topo.edges.size());
  for (size_t e = 0; e < len.size(); ++e) {
    len[e] = (mesh.V[topo.edges[e].v0] - mesh.V[topo.edges[e].v1]).norm();
  }
  return len;
}

std::vector<int> DijkstraResult::path_to(int v) const {
  std::vector<int> p;
  if (v < 0 || v >= static_cast<int>(dist.size()) || !std::isfinite(dist[v])) return p;
  // The parent chain is acyclic by construction; the guard only protects against misuse.
  for (size_t guard = 0; v >= 0 && guard <= dist.size(); ++guard) {
    p.push_back(v);
    v = parent[v];
  }
  std::reverse(p.begin(), p.end());
  return p;
}

void dijkstra(const MeshTopology& topo, const std::vector<double>& len, const DijkstraQuery& q,
              DijkstraResult* out) {
  out->dist.assign(topo.num_vertices, kInfDist);
  out->parent.assign(topo.num_vertices, -1);
  dijkstra_grow(topo, len, q, out);
}

void dijkstra_grow(const MeshTopology& topo, const std::vector<double>& len, const DijkstraQuery& q,
                   DijkstraResult* out) {
  const int nv = topo.num_vertices;
  out->dist.resize(nv, kInfDist);
  out->parent.resize(nv, -1);
  out->settled.clear();
  out->reached_target = -1;
  // Heap entries pack the distance as float bits (monotone for non-negative floats) above the
  // vertex id: 8-byte entries and integer compares make this ~30% faster than (double, int).
  // The exact double distances live in `dist`; the float key only orders the queue, and any
  // near-tie misordering is corrected because relaxation compares doubles (label correcting).
  auto pack = [](double d, int v) {
    const float f = static_cast<float>(d);
    uint32_t bits;
    std::memcpy(&bits, &f, sizeof(bits));
    return (static_cast<uint64_t>(bits) << 32) | static_cast<uint32_t>(v);
  };
  std::vector<uint64_t> heap;
  heap.reserve(1024);
  const auto cmp = std::greater<uint64_t>();
  const std::vector<double>* hv = q.heuristic;
  const double hs = q.heuristic_scale;
  auto h = [&](int v) { return hv ? hs * (*hv)[v] : 0.0; };
  for (int s : q.sources) {
    if (s < 0 || s >= nv) continue;
    out->dist[s] = 0;
    out->parent[s] = -1;
    heap.push_back(pack(h(s), s));
    std::push_heap(heap.begin(), heap.end(), cmp);
  }
  while (!heap.empty()) {
    std::pop_heap(heap.begin(), heap.end(), cmp);
    const uint64_t top = heap.back();
    heap.pop_back();
    const int v = static_cast<int>(top & 0xffffffffu);
    const double d = out->dist[v];
    if (top > pack(d + h(v), v)) continue;  // stale entry
    out->settled.push_back(v);
    if (q.target && (*q.target)[v]) {
      out->reached_target = v;
      return;
    }
    if (q.terminal && (*q.terminal)[v] && d > 0) continue;
    for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
      const int w = topo.ring_vertex[k];
      const int e = topo.ring_edge[k];
      if (q.blocked_edge && (*q.blocked_edge)[e]) continue;
      if (q.blocked_vertex && (*q.blocked_vertex)[w]) continue;
      const double nd = d + len[e];
      if (nd < out->dist[w] && nd <= q.max_dist) {
        out->dist[w] = nd;
        out->parent[w] = v;
        heap.push_back(pack(nd + h(w), w));
        std::push_heap(heap.begin(), heap.end(), cmp);
      }
    }
  }
}

Status HeatGeodesic::init(const TriMesh& mesh, const MeshTopology& topo, double t_scale) {
  ready_ = false;
  nv_ = static_cast<int>(mesh.V.size());
  if (nv_ == 0 || topo.edges.empty())
    return Status(StatusCode::kBadMesh, "heat method: empty mesh");
  double sum = 0;
  for (const auto& e : topo.edges) sum += (mesh.V[e.v0] - mesh.V[e.v1]).norm();
  h_ = sum / topo.edges.size();
  const double t = t_scale * h_ * h_;

  faces_.clear();
  faces_.reserve(mesh.F.size());
  mass_ = Eigen::VectorXd::Zero(nv_);
  total_area_ = 0;
  std::vector<Eigen::Triplet<double>> lt;
  lt.reserve(mesh.F.size() * 12);
  const double min_area = 1e-14 * h_ * h_;
  std::vector<double> edge_w(topo.edges.size(), 0.0);
  for (size_t f = 0; f < mesh.F.size(); ++f) {
    if (topo.face_edge[f][0] < 0) continue;  // repeated index
    FaceData fd;
    Eigen::Vector3d x[3];
    for (int i = 0; i < 3; ++i) {
      fd.v[i] = mesh.F[f][i];
      x[i] = mesh.V[fd.v[i]];
    }
    const Eigen::Vector3d c = (x[1] - x[0]).cross(x[2] - x[0]);
    const double a2 = c.norm();
    if (!(a2 > 2 * min_area)) continue;  // zero-area face: contributes nothing
    fd.area = 0.5 * a2;
    fd.n = c / a2;
    for (int i = 0; i < 3; ++i) {
      fd.e[i] = x[(i + 2) % 3] - x[(i + 1) % 3];
      const Eigen::Vector3d a = x[(i + 1) % 3] - x[i], b = x[(i + 2) % 3] - x[i];
      fd.cot[i] = a.dot(b) / a.cross(b).norm();
    }
    for (int k = 0; k < 3; ++k) {
      edge_w[topo.face_edge[f][k]] += 0.5 * fd.cot[k];
      mass_[fd.v[k]] += fd.area / 3.0;
    }
    total_area_ += fd.area;
    faces_.push_back(fd);
  }
  if (faces_.empty()) return Status(StatusCode::kBadMesh, "heat method: no non-degenerate face");
  // Negative cotangent weights (obtuse, stretched triangles, e.g. on steep protrusions) break the
  // maximum principle: the heat solution oscillates and far-field gradients point anywhere. Clamp
  // them at 0 (an M-matrix); the small loss of accuracy is far better than wrong directions.
  for (size_t e = 0; e < edge_w.size(); ++e) {
    const double w = std::max(edge_w[e], 0.0);
    if (w == 0) continue;
    const int i = topo.edges[e].v0, j = topo.edges[e].v1;
    lt.emplace_back(i, j, -w);
    lt.emplace_back(j, i, -w);
    lt.emplace_back(i, i, w);
    lt.emplace_back(j, j, w);
  }
  // Isolated vertices: give them unit mass / identity rows so the systems stay non-singular.
  for (int v = 0; v < nv_; ++v) {
    if (mass_[v] <= 0) {
      mass_[v] = 0;
      lt.emplace_back(v, v, 1.0);
    }
  }
  Eigen::SparseMatrix<double> L(nv_, nv_);
  L.setFromTriplets(lt.begin(), lt.end());
  Eigen::SparseMatrix<double> Md(nv_, nv_);
  {
    std::vector<Eigen::Triplet<double>> mt;
    for (int v = 0; v < nv_; ++v) mt.emplace_back(v, v, mass_[v]);
    Md.setFromTriplets(mt.begin(), mt.end());
  }
  // eps * M removes the constant null space of L (one per component) without visibly biasing phi:
  // the smallest non-zero eigenvalue of M^-1 L is ~1/Area.
  const double eps = 1e-8 / total_area_;
  heat_ = std::make_unique<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>();
  poisson_ = std::make_unique<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>>();
  Eigen::SparseMatrix<double> A = Md + t * L;
  Eigen::SparseMatrix<double> P = L + eps * Md;
  heat_->analyzePattern(A);
  heat_->factorize(A);
  if (heat_->info() != Eigen::Success) {
    return Status(StatusCode::kInternal, "heat method: factorization of M + tL failed");
  }
  poisson_->analyzePattern(P);
  poisson_->factorize(P);
  if (poisson_->info() != Eigen::Success) {
    return Status(StatusCode::kInternal, "heat method: factorization of L failed");
  }
  ready_ = true;
  return Status::ok();
}

Status HeatGeodesic::distance(const std::vector<int>& sources, std::vector<double>* out) const {
  if (!ready_) return Status(StatusCode::kInternal, "heat method: not initialized");
  Eigen::VectorXd delta = Eigen::VectorXd::Zero(nv_);
  int ns = 0;
  for (int s : sources) {
    if (s < 0 || s >= nv_ || mass_[s] <= 0) continue;
    delta[s] = 1.0;
    ++ns;
  }
  if (ns == 0) return Status(StatusCode::kInvalidArgument, "heat method: no valid source");
  const Eigen::VectorXd u = heat_->solve(delta);
  Eigen::VectorXd div = Eigen::VectorXd::Zero(nv_);
  for (const auto& fd : faces_) {
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    for (int i = 0; i < 3; ++i) g += u[fd.v[i]] * fd.n.cross(fd.e[i]);
    const double gn = g.norm();
    if (!(gn > 0)) continue;
    const Eigen::Vector3d X = -g / gn;
    for (int i = 0; i < 3; ++i) {
      // e1 = x_{i+1} - x_i (opposite angle at i+2), e2 = x_{i+2} - x_i (opposite angle at i+1).
      const Eigen::Vector3d e1 = fd.e[(i + 2) % 3];
      const Eigen::Vector3d e2 = -fd.e[(i + 1) % 3];
      div[fd.v[i]] += 0.5 * (fd.cot[(i + 2) % 3] * e1.dot(X) + fd.cot[(i + 1) % 3] * e2.dot(X));
    }
  }
  // Crane's Delta phi = div X with Delta = -L.
  const Eigen::VectorXd phi = poisson_->solve(-div);
  double shift = 0;
  for (int s : sources) {
    if (s >= 0 && s < nv_ && mass_[s] > 0) shift += phi[s];
  }
  shift /= ns;
  out->assign(nv_, kInfDist);
  for (int v = 0; v < nv_; ++v) {
    if (mass_[v] > 0) (*out)[v] = std::max(0.0, phi[v] - shift);
  }
  return Status::ok();
}

}  // namespace giv::enc
