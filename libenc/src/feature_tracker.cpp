#include "feature_tracker.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "hungarian.hpp"
#include "persistence.hpp"

namespace giv::enc {
namespace {

struct Candidate {
  int vertex;
  double persistence;
  bool strong;  // persistence >= tau * birth_ratio (tau in the first frame): may start a feature
  int field;    // index into the candidate distance fields
};

// 1 for a flat or empty mesh, so that position priors stay finite.
double scale_diagonal(const TriMesh& mesh) {
  const double d = bbox_diagonal(mesh);
  return d > 0 ? d : 1;
}

// Moves a vertex off an open boundary (cut paths must not run along it) to its interior
// neighbour with the largest (sign = +1) or smallest (sign = -1) mu.
int interior_vertex(const MeshTopology& topo, const std::vector<char>& on_boundary,
                    const std::vector<double>& mu, int v, double sign) {
  if (!on_boundary[v]) return v;
  int best = -1;
  for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
    const int w = topo.ring_vertex[k];
    if (on_boundary[w]) continue;
    if (best < 0 || sign * mu[w] > sign * mu[best]) best = w;
  }
  return best;
}

}  // namespace

Status distance_fields(const MeshTopology& topo, const std::vector<double>& edge_len,
                       const HeatGeodesic* heat, const std::vector<int>& sources, int threads,
                       std::vector<std::vector<double>>* out) {
  out->assign(sources.size(), {});
  if (heat && heat->ready()) {
    // The factorization is shared; solve sequentially (Eigen's solve is not documented as
    // thread-safe).
    for (size_t i = 0; i < sources.size(); ++i) {
      GIV_RETURN_IF_ERROR(heat->distance({sources[i]}, &(*out)[i]));
    }
    return Status::ok();
  }
  const int nt = std::clamp(threads, 1, 8);
  auto work = [&](int tid) {
    DijkstraResult r;
    DijkstraQuery q;
    q.sources.resize(1);
    for (size_t i = tid; i < sources.size(); i += nt) {
      q.sources[0] = sources[i];
      dijkstra(topo, edge_len, q, &r);
      (*out)[i] = std::move(r.dist);
    }
  };
  if (nt == 1 || sources.size() < 2) {
    for (int t = 0; t < nt; ++t) work(t);
  } else {
    std::vector<std::thread> pool;
    for (int t = 1; t < nt; ++t) pool.emplace_back(work, t);
    work(0);
    for (auto& th : pool) th.join();
  }
  return Status::ok();
}

void FeatureTracker::reset() {
  have_prev_ = false;
  prev_ = FeatureFrame();
  next_id_ = 1;
}

Status FeatureTracker::track(const TriMesh& mesh, const MeshTopology& topo,
                             const std::vector<double>& edge_len, const MuResult& mu,
                             const HeatGeodesic* heat, FeatureFrame* out) {
  const int nv = static_cast<int>(mesh.V.size());
  if (static_cast<int>(mu.mu_n.size()) != nv || nv == 0) {
    return Status(StatusCode::kInvalidArgument, "features: mu does not match the mesh");
  }
  const bool use_prev = opt_.temporal && have_prev_;
  FeatureFrame fr;
  fr.first = !use_prev;
  fr.scale = std::sqrt(std::max(mu.area, 1e-300));
  fr.heat = heat && heat->ready();
  const double diag = scale_diagonal(mesh);
  std::vector<char> on_boundary(nv, 0);
  for (int e : topo.boundary_edges)
    on_boundary[topo.edges[e].v0] = on_boundary[topo.edges[e].v1] = 1;

  // 1. Candidate extremities: persistent maxima (weaker ones only if they continue a track).
  const double tau = opt_.persistence;
  const double tau_low = use_prev ? tau * std::clamp(opt_.keep_ratio, 0.0, 1.0) : tau;
  const double tau_birth = use_prev ? tau * std::max(opt_.birth_ratio, 1.0) : tau;
  std::vector<Candidate> cand;
  const int max_cand = std::max(2 * opt_.max_extremities, 4);
  const std::vector<PersistencePair> maxima = maxima_persistence(topo, mu.mu_n);
  for (const auto& p : maxima) {
    if (p.persistence < tau_low || static_cast<int>(cand.size()) >= max_cand) break;
    const int v = interior_vertex(topo, on_boundary, mu.mu_n, p.extremum, 1.0);
    if (v < 0) continue;
    bool dup = false;
    for (const auto& c : cand) dup |= c.vertex == v;
    if (dup) continue;
    cand.push_back({v, p.persistence, p.persistence >= tau_birth, static_cast<int>(cand.size())});
  }
  // A track whose maximum is no longer a candidate because it merged into the global maximum of a
  // near-symmetric shape (the two differ by less than tau_birth above their saddle) continues at
  // its own maximum, and the global one is then the same feature, not a new one.
  const double track_r = opt_.track_radius;
  if (use_prev && track_r > 0 && !cand.empty() && std::isinf(cand[0].persistence)) {
    for (const Feature& pe : prev_.extremities) {
      bool covered = false;
      for (const auto& c : cand)
        covered |= (mesh.V[c.vertex] - pe.position).norm() < track_r * diag;
      if (covered) continue;
      const PersistencePair* best = nullptr;
      for (const auto& p : maxima) {
        if (p.saddle < 0 || (mesh.V[p.extremum] - pe.position).norm() >= track_r * diag) continue;
        if (!best || p.value > best->value) best = &p;
      }
      if (!best || mu.mu_n[cand[0].vertex] - mu.mu_n[best->saddle] >= tau_birth) continue;
      const int v = interior_vertex(topo, on_boundary, mu.mu_n, best->extremum, 1.0);
      bool dup = v < 0;
      for (const auto& c : cand) dup |= c.vertex == v;
      if (dup) continue;
      cand[0].strong = false;
      cand.push_back({v, best->persistence, false, static_cast<int>(cand.size())});
    }
  }
  std::vector<int> srcs;
  for (const auto& c : cand) srcs.push_back(c.vertex);
  std::vector<std::vector<double>> cf;
  GIV_RETURN_IF_ERROR(distance_fields(topo, edge_len, heat, srcs, opt_.threads, &cf));
  for (auto& f : cf) {
    for (double& d : f) d /= fr.scale;
  }
  // 2. Geodesic non-maximum suppression (candidates are in decreasing persistence).
  if (opt_.nms_radius > 0) {
    std::vector<Candidate> kept;
    for (const auto& c : cand) {
      bool near = false;
      for (const auto& k : kept) near |= cf[k.field][c.vertex] < opt_.nms_radius;
      if (!near) kept.push_back(c);
    }
    cand = std::move(kept);
  }

  // 3. Centre helpers.
  auto global_min_centre = [&]() {
    int best = -1;
    for (int v = 0; v < nv; ++v) {
      if (topo.degree(v) == 0 || on_boundary[v]) continue;
      if (best < 0 || mu.mu_n[v] < mu.mu_n[best]) best = v;
    }
    return best;
  };
  double mu_min = 1e300;
  for (int v = 0; v < nv; ++v) {
    if (topo.degree(v) > 0) mu_min = std::min(mu_min, mu.mu_n[v]);
  }
  // Geodesically consistent centre w.r.t. matched extremities (prev index -> candidate).
  auto consistent_centre = [&](const std::vector<int>& match) {
    std::vector<std::pair<const std::vector<double>*, double>> terms;
    for (size_t i = 0; i < match.size(); ++i) {
      if (match[i] < 0) continue;
      terms.push_back({&cf[cand[match[i]].field], prev_.dist[1 + i][prev_.centre.vertex]});
    }
    if (terms.empty()) return global_min_centre();
    int best = -1;
    double best_cost = 1e300;
    for (int v = 0; v < nv; ++v) {
      if (topo.degree(v) == 0 || on_boundary[v]) continue;
      double c = 0;
      for (const auto& [f, g] : terms) c += std::abs((*f)[v] - g);
      c /= terms.size();
      c += opt_.w_pos_centre * (mesh.V[v] - prev_.centre.position).norm() / diag;
      c += opt_.w_mu_centre * (mu.mu_n[v] - mu_min);
      if (c < best_cost) {
        best_cost = c;
        best = v;
      }
    }
    return best;
  };

  std::vector<int> assigned_id(cand.size(), -1);
  int centre = -1;
  if (!use_prev) {
    centre = global_min_centre();
  } else {
    // 4. Hungarian matching, first without, then with the distance-to-centre term.
    const int rows = static_cast<int>(prev_.extremities.size());
    const int cols = static_cast<int>(cand.size());
    std::vector<double> row_dummy(rows, opt_.unmatched_cost), col_dummy(cols);
    for (int j = 0; j < cols; ++j) col_dummy[j] = cand[j].strong ? opt_.unmatched_cost : 0.0;
    auto match_with = [&](int c_now) {
      std::vector<double> cost(static_cast<size_t>(rows) * cols);
      for (int i = 0; i < rows; ++i) {
        const Feature& pe = prev_.extremities[i];
        const double g_prev = prev_.dist[1 + i][prev_.centre.vertex];
        for (int j = 0; j < cols; ++j) {
          double c = std::abs(pe.mu_n - mu.mu_n[cand[j].vertex]) +
                     opt_.w_pos * (mesh.V[cand[j].vertex] - pe.position).norm() / diag;
          if (c_now >= 0) c += opt_.w_geo * std::abs(cf[cand[j].field][c_now] - g_prev);
          cost[i * cols + j] = c;
        }
      }
      std::vector<int> m;
      match_with_dummies(cost, rows, cols, row_dummy, col_dummy, &m);
      return m;
    };
    std::vector<int> m = match_with(-1);
    centre = consistent_centre(m);
    for (int it = 0; it < 2; ++it) {
      std::vector<int> m2 = match_with(centre);
      if (m2 == m) break;
      m = std::move(m2);
      centre = consistent_centre(m);
    }
    for (int i = 0; i < rows; ++i) {
      if (m[i] >= 0) {
        assigned_id[m[i]] = prev_.extremities[i].id;
      } else {
        ++fr.vanished;
      }
    }
  }
  if (centre < 0)
    return Status(StatusCode::kBadMesh, "features: no interior vertex for the centre");

  // 5. Extremities: matched ones keep their id, unmatched strong ones are born, weak ones dropped.
  std::vector<int> order;
  for (size_t j = 0; j < cand.size(); ++j) {
    if (cand[j].vertex == centre) continue;
    if (assigned_id[j] >= 0 || cand[j].strong) order.push_back(static_cast<int>(j));
  }
  // Cap: keep matched ones first, then by persistence.
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const bool ma = assigned_id[a] >= 0, mb = assigned_id[b] >= 0;
    if (ma != mb) return ma;
    return cand[a].persistence > cand[b].persistence;
  });
  if (static_cast<int>(order.size()) > opt_.max_extremities) {
    for (size_t k = opt_.max_extremities; k < order.size(); ++k) {
      if (assigned_id[order[k]] >= 0) ++fr.vanished;
    }
    order.resize(std::max(opt_.max_extremities, 0));
  }
  if (!use_prev) next_id_ = 1;
  std::vector<std::pair<int, int>> id_cand;  // (id, candidate)
  for (int j : order) {
    int id = assigned_id[j];
    if (id < 0) {
      id = next_id_++;
      if (use_prev) ++fr.appeared;
    }
    id_cand.push_back({id, j});
  }
  std::sort(id_cand.begin(), id_cand.end());

  fr.centre.id = 0;
  fr.centre.vertex = centre;
  fr.centre.position = mesh.V[centre];
  fr.centre.mu_n = mu.mu_n[centre];
  fr.dist.clear();
  {
    std::vector<std::vector<double>> cd;
    GIV_RETURN_IF_ERROR(distance_fields(topo, edge_len, heat, {centre}, 1, &cd));
    for (double& d : cd[0]) d /= fr.scale;
    fr.dist.push_back(std::move(cd[0]));
  }
  // A closed mesh needs at least one extremity to be cut open (a genus-0 one has nothing else). On
  // a shape with no persistent maximum apart from the centre (the icosahedron: mu is constant) the
  // vertex farthest from the centre stands in; it keeps the id of a lone previous extremity.
  if (id_cand.empty() && topo.boundary_edges.empty()) {
    int far = -1;
    for (int v = 0; v < nv; ++v) {
      if (v == centre || topo.degree(v) == 0 || !std::isfinite(fr.dist[0][v])) continue;
      if (far < 0 || fr.dist[0][v] > fr.dist[0][far]) far = v;
    }
    if (far >= 0) {
      std::vector<std::vector<double>> fd;
      GIV_RETURN_IF_ERROR(distance_fields(topo, edge_len, heat, {far}, 1, &fd));
      for (double& d : fd[0]) d /= fr.scale;
      cand.push_back({far, 0.0, true, static_cast<int>(cf.size())});
      cf.push_back(std::move(fd[0]));
      const int id =
          use_prev && prev_.extremities.size() == 1 ? prev_.extremities[0].id : next_id_++;
      id_cand.push_back({id, static_cast<int>(cand.size()) - 1});
    }
  }
  for (const auto& [id, j] : id_cand) {
    Feature f;
    f.id = id;
    f.vertex = cand[j].vertex;
    f.position = mesh.V[f.vertex];
    f.mu_n = mu.mu_n[f.vertex];
    f.persistence = cand[j].persistence;
    fr.extremities.push_back(f);
    fr.dist.push_back(std::move(cf[cand[j].field]));
  }
  prev_ = fr;
  prev_diag_ = diag;
  have_prev_ = true;
  *out = std::move(fr);
  return Status::ok();
}

}  // namespace giv::enc
