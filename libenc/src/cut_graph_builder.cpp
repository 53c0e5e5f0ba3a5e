#include "cut_graph_builder.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <string>
#include <utility>

#include "feature_tracker.hpp"
#include "geodesic.hpp"
#include "geodesic_integral.hpp"
#include "handle_loops.hpp"
#include "hungarian.hpp"

namespace giv::enc {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// How an addition attaches to the graph built before it.
enum AttachKind {
  kAttachCentre = 0,    // at the centre vertex
  kAttachPathStart,     // at the attachment vertex of an earlier addition (a branch node)
  kAttachPathEnd,       // at the tip of an earlier addition
  kAttachPathInterior,  // inside an earlier addition's path: a new branch node
  kAttachRho0,          // on the handle loops (genus > 0)
};

// One path of the construction order: from the attachment vertex (path[0]) to the feature tip or
// the hole loop vertex (path.back()).
struct Addition {
  int kind = 0;      // 0 extremity, 1 hole
  int feature = -1;  // extremity feature id
  int hole = -1;     // hole index in this frame's topology
  AttachKind attach = kAttachCentre;
  int host = -1;  // addition index for kAttachPath*, -1 otherwise
  std::vector<int> path;
  std::vector<double> arc;  // cumulative length from path[0]
};

// The rotation at nodes: the cyclic order of the cut edges around each node fixes the boundary
// walk, hence whether the previous frame's interval allocation can be reused. An addition leaving
// a node with >= 2 cut edges chooses a sector between them, and must leave free one-ring slots
// beside it for the later additions that go between it and its neighbours; the next frame
// repeats both (two leaves leaving nearly the same node in nearly the same direction flip
// otherwise: 82 of pcow's 116 layouts).
struct Sector {
  int pred = -1;    // edge_label of the earlier cut edge clockwise-next to the path's first edge
  int earlier = 0;  // cut edges at the node before this addition
  int later_cw = 0, later_ccw = 0;  // later edges between it and its earlier cw / ccw neighbour
  // The other sectors: (earlier edge, later edges in the sector ccw after it), so that a host
  // vertex whose other side is too narrow for them is not chosen.
  std::vector<std::pair<int, int>> others;
  bool needed() const { return earlier >= 2 || (earlier == 1 && later_cw + later_ccw > 0); }
};

// What the next frame needs to repeat an addition (all distances normalized by sqrt(area)).
struct AdditionPrior {
  int kind = 0, feature = -1;
  Eigen::Vector3d hole_centroid = Eigen::Vector3d::Zero();
  AttachKind attach = kAttachCentre;
  int host = -1;
  double host_frac = 0;  // arc position of the attachment along the host path (0..1)
  std::vector<double> attach_sig;
  Eigen::Vector3d attach_pos = Eigen::Vector3d::Zero();
  std::vector<std::vector<double>> node_sig;  // interior MRF nodes at fractions k/K from path[0]
  // Where the path's first edge sat around path[0] (see Sector).
  Sector sector;
  std::vector<Eigen::Vector3d> node_pos;
  double length = 0;
};

struct Prior {
  bool valid = false;
  int genus = 0;
  int holes = 0;
  std::vector<int> feature_ids;  // 0 (centre) then extremity ids, ascending
  std::vector<AdditionPrior> adds;
  uint64_t key = 0;
};

uint64_t fnv(uint64_t h, int64_t x) {
  for (int i = 0; i < 8; ++i) {
    h ^= static_cast<uint64_t>(x >> (8 * i)) & 0xff;
    h *= 1099511628211ull;
  }
  return h;
}

// Per-frame working state of the construction.
struct Frame {
  const TriMesh* mesh = nullptr;
  const MeshTopology* topo = nullptr;
  const std::vector<double>* len = nullptr;
  const FeatureFrame* ff = nullptr;
  const CutGraphOptions* opt = nullptr;
  bool keep_rotation = false;  // repeat the prior's sectors (Sector) this frame
  int nv = 0;
  double diag = 1, h = 1;
  int genus = 0;
  std::vector<char> boundary_edge, on_boundary;
  std::vector<int> hole_of_vertex;  // boundary loop index per boundary vertex
  std::vector<char> in_graph;
  std::vector<char> cut_edge;
  std::vector<std::pair<int, double>> edge_key;  // (addition index or -1 for rho0, position)
  std::vector<int> edge_from;   // the endpoint nearer the start of its addition / loop
  std::vector<int> rho0;        // vertices of the handle loops
  std::vector<int> rho0_nodes;  // their branch vertices, in loop order
  std::vector<Addition> adds;
  std::vector<char> hole_linked;

  int centre() const { return ff->centre.vertex; }
  int num_features() const { return static_cast<int>(ff->dist.size()); }
  // Normalized geodesic distance from feature m (0 = centre) to v.
  double sig(int m, int v) const { return ff->dist[m][v]; }
  double sig_diff(int v, const std::vector<double>& ref) const {
    double s = 0;
    const int n = std::min<int>(num_features(), static_cast<int>(ref.size()));
    for (int m = 0; m < n; ++m) s += std::abs(sig(m, v) - ref[m]);
    return n > 0 ? s / n : 0.0;
  }
  std::vector<double> sig_of(int v) const {
    std::vector<double> s(num_features());
    for (int m = 0; m < num_features(); ++m) s[m] = sig(m, v);
    return s;
  }
  int extremity_vertex(int feature_id) const {
    for (const auto& e : ff->extremities) {
      if (e.id == feature_id) return e.vertex;
    }
    return -1;
  }
};

std::vector<double> arc_of(const Frame& fr, const std::vector<int>& path) {
  std::vector<double> arc(path.size(), 0.0);
  for (size_t i = 1; i < path.size(); ++i) {
    arc[i] = arc[i - 1] + (fr.mesh->V[path[i]] - fr.mesh->V[path[i - 1]]).norm();
  }
  return arc;
}

// Masks for searches: `blocked` = current graph, linked hole boundaries (except their attachment),
// plus `extra`; `terminal` = unlinked tips and unlinked hole boundary vertices, minus `allow`.
void make_masks(const Frame& fr, const std::vector<int>& pending_tips, std::vector<char>* blocked,
                std::vector<char>* terminal) {
  blocked->assign(fr.nv, 0);
  terminal->assign(fr.nv, 0);
  for (int v = 0; v < fr.nv; ++v) {
    if (fr.in_graph[v]) {
      (*blocked)[v] = 1;
    } else if (fr.on_boundary[v]) {
      const int hole = fr.hole_of_vertex[v];
      if (hole >= 0 && fr.hole_linked[hole]) {
        (*blocked)[v] = 1;
      } else {
        (*terminal)[v] = 1;
      }
    }
  }
  for (int t : pending_tips) (*terminal)[t] = 1;
}

void add_path_to_graph(Frame* fr, const std::vector<int>& path, int add_index) {
  for (size_t i = 0; i < path.size(); ++i) {
    fr->in_graph[path[i]] = 1;
    if (i == 0) continue;
    const int e = fr->topo->find_edge(path[i - 1], path[i]);
    if (e < 0) continue;
    fr->cut_edge[e] = 1;
    fr->edge_key[e] = {add_index, static_cast<double>(i)};
    fr->edge_from[e] = path[i - 1];
  }
}

void add_hole_loop(Frame* fr, int hole, int attach, int add_index) {
  const auto& loop = fr->topo->boundary_loops[hole];
  const auto& le = fr->topo->boundary_loop_edges[hole];
  const int n = static_cast<int>(loop.size());
  int start = 0;
  while (start < n && loop[start] != attach) ++start;
  for (int i = 0; i < n; ++i) {
    const int e = le[(start + i) % n];
    fr->cut_edge[e] = 1;
    fr->edge_key[e] = {add_index, 1e7 + i};
    fr->edge_from[e] = loop[(start + i) % n];
  }
  fr->in_graph[attach] = 1;
  fr->hole_linked[hole] = 1;
}

// A path kept in its previous sector may be at most this much longer than the free one. Forcing
// a side costs a detour or runs two paths one edge apart, which squeezes the strip between them in
// the parameterization (samba-mixed at 125-500 vertices: stretch 1e3-1e4, Hausdorff max 8.1% of
// the diagonal without a limit, 7.8% with 1.25, 5.1% with 1.05; Samba has no such detours).
constexpr double kMaxSectorDetour = 1.05;
// A longer detour, up to CutGraphOptions::max_clean_detour, is kept when at most kMaxAlongside of
// its vertices (past its first two) touch the graph.
constexpr int kMaxAlongside = 1;

// Vertices of `path` from index `skip` to the one before its end that share an edge with the graph
// built so far.
int alongside(const Frame& fr, const std::vector<int>& path, size_t skip) {
  const MeshTopology& topo = *fr.topo;
  int n = 0;
  for (size_t i = skip; i + 1 < path.size(); ++i) {
    const int v = path[i];
    for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
      if (fr.in_graph[topo.ring_vertex[k]]) {
        ++n;
        break;
      }
    }
  }
  return n;
}

// Neighbours of v in ccw order (face orientation); false unless v has one closed fan.
bool ccw_ring(const Frame& fr, int v, std::vector<int>* ring) {
  const MeshTopology& topo = *fr.topo;
  const int b = topo.vf_begin[v], nf = topo.vf_begin[v + 1] - b;
  if (nf < 3 || nf != topo.degree(v)) return false;
  std::vector<std::pair<int, int>> next(nf);  // (a, b) for each face (v, a, b)
  for (int k = 0; k < nf; ++k) {
    const auto& f = fr.mesh->F[topo.vf_face[b + k]];
    const int i = f[0] == v ? 0 : (f[1] == v ? 1 : 2);
    next[k] = {f[(i + 1) % 3], f[(i + 2) % 3]};
  }
  ring->assign(1, next[0].first);
  int cur = next[0].second;
  for (int s = 1; s < nf; ++s) {
    ring->push_back(cur);
    int k = 0;
    while (k < nf && next[k].first != cur) ++k;
    if (k == nf) return false;
    cur = next[k].second;
  }
  return cur == (*ring)[0];
}

// Frame-independent name of cut edge e at its end v: 4 * addition + (hole loop ? 2 : 0) +
// (edge leaves v along its addition ? 0 : 1); -1 if e is not cut, -2 on a handle loop (rho0
// loops are rebuilt every frame, their edges have no stable name).
int edge_label(const Frame& fr, int e, int v) {
  if (e < 0 || !fr.cut_edge[e]) return -1;
  const auto& k = fr.edge_key[e];
  if (k.first < 0) return -2;
  return 4 * k.first + (k.second >= 1e7 ? 2 : 0) + (fr.edge_from[e] == v ? 0 : 1);
}

// The sector addition j (already in the graph) took at its attachment node.
Sector sector_of(const Frame& fr, int j) {
  Sector sec;
  const auto& p = fr.adds[j].path;
  std::vector<int> ring;
  if (p.size() < 2 || !ccw_ring(fr, p[0], &ring)) return sec;
  const int n = static_cast<int>(ring.size());
  const int iw = static_cast<int>(std::find(ring.begin(), ring.end(), p[1]) - ring.begin());
  if (iw == n) return sec;
  std::vector<int> lab(n);
  for (int i = 0; i < n; ++i) {
    lab[i] = edge_label(fr, fr.topo->find_edge(p[0], ring[i]), p[0]);
    if (lab[i] == -2) return sec;
    if (lab[i] >= 0 && lab[i] / 4 < j) ++sec.earlier;
  }
  if (sec.earlier == 0) return sec;
  for (int dir : {-1, 1}) {  // clockwise, then ccw from the path's first edge
    int later = 0;
    for (int s = 1; s < n; ++s) {
      const int l = lab[((iw + dir * s) % n + n) % n];
      if (l < 0) continue;
      if (l / 4 < j) {
        if (dir < 0) sec.pred = l;
        break;
      }
      ++later;
    }
    (dir < 0 ? sec.later_cw : sec.later_ccw) = later;
  }
  for (int i = 0; i < n; ++i) {
    if (lab[i] < 0 || lab[i] / 4 >= j || lab[i] == sec.pred) continue;
    int later = 0;
    for (int s = 1; s < n; ++s) {
      const int l = lab[(i + s) % n];
      if (l < 0 || l / 4 == j) continue;
      if (l / 4 < j) break;
      ++later;
    }
    if (later > 0) sec.others.emplace_back(lab[i], later);
  }
  return sec;
}

// Blocks (in `edge_mask`) the edges from v that would not repeat `sec`: outside the sector that
// follows, ccw, the cut edge labelled sec.pred, or too close to its ends to leave the later
// additions their slots (dropped if nothing is left). Blocks all of v's edges when that sector is
// empty or another one lacks room for its later additions (a host vertex that cannot be used);
// no-op when v's cut edges are not the recorded ones.
void restrict_sector(const Frame& fr, int v, const Sector& sec, std::vector<char>* edge_mask) {
  std::vector<int> ring;
  if (!ccw_ring(fr, v, &ring)) return;
  const int n = static_cast<int>(ring.size());
  std::vector<int> lab(n), edge(n);
  int ip = -1, cut = 0;
  for (int i = 0; i < n; ++i) {
    edge[i] = fr.topo->find_edge(v, ring[i]);
    lab[i] = edge_label(fr, edge[i], v);
    if (lab[i] == -2) return;
    if (lab[i] == sec.pred) ip = i;
    cut += lab[i] >= 0;
  }
  if (ip < 0 || cut != sec.earlier) return;
  int len = 1;  // free slots ccw after pred
  while (len < n && lab[(ip + len) % n] == -1) ++len;
  --len;
  auto block_all = [&] {
    for (int e : edge)
      if (e >= 0) (*edge_mask)[e] = 1;
  };
  if (len == 0) return block_all();  // the path cannot leave v on that side
  for (const auto& [label, later] : sec.others) {
    const int i = static_cast<int>(std::find(lab.begin(), lab.end(), label) - lab.begin());
    int free = 0;
    while (i < n && free + 1 < n && lab[(i + free + 1) % n] == -1) ++free;
    if (i < n && free < later) return block_all();  // no room for the later additions there
  }
  const bool fits = len >= sec.later_cw + sec.later_ccw + 1;
  for (int s = 1; s < n; ++s) {
    const int i = (ip + s) % n;
    const bool ok = s <= len && (!fits || (s - 1 >= sec.later_cw && len - s >= sec.later_ccw));
    if (!ok && edge[i] >= 0) (*edge_mask)[edge[i]] = 1;
  }
}

// Classifies where `v` sits in the graph built by the first `count` additions.
void classify_attachment(const Frame& fr, int v, int count, Addition* a) {
  a->host = -1;
  if (v == fr.centre()) {
    a->attach = kAttachCentre;
    return;
  }
  for (int i = 0; i < count; ++i) {
    const auto& p = fr.adds[i].path;
    if (p.empty()) continue;
    if (p.front() == v) {
      a->attach = kAttachPathStart;
      a->host = i;
      return;
    }
    if (p.back() == v) {
      a->attach = kAttachPathEnd;
      a->host = i;
      return;
    }
  }
  for (int i = 0; i < count; ++i) {
    const auto& p = fr.adds[i].path;
    for (size_t k = 1; k + 1 < p.size(); ++k) {
      if (p[k] == v) {
        a->attach = kAttachPathInterior;
        a->host = i;
        return;
      }
    }
  }
  a->attach = kAttachRho0;
}

// An attachment a few edges from an existing node of its host would create a tiny chain whose
// order along the host cannot be kept from frame to frame: re-route the path to that node.
void snap_to_node(Frame* fr, Addition* a, const std::vector<char>& blocked,
                  const std::vector<char>& terminal) {
  const Addition& host = fr->adds[a->host];
  const std::vector<double> harc = arc_of(*fr, host.path);
  const int v = a->path.front();
  double s = -1;
  for (size_t k = 0; k < host.path.size(); ++k) {
    if (host.path[k] == v) s = harc[k];
  }
  if (s < 0) return;
  std::vector<char> is_node(fr->nv, 0);
  is_node[fr->centre()] = 1;
  for (const auto& ad : fr->adds) {
    is_node[ad.path.front()] = 1;
    is_node[ad.path.back()] = 1;
  }
  const double snap = std::max(3 * fr->h, 0.02 * fr->ff->scale);
  int best = -1;
  double best_d = snap;
  for (size_t k = 0; k < host.path.size(); ++k) {
    if (!is_node[host.path[k]]) continue;
    const double d = std::abs(harc[k] - s);
    if (d < best_d) {
      best_d = d;
      best = host.path[k];
    }
  }
  if (best < 0) return;
  std::vector<char> blk = blocked, target(fr->nv, 0);
  blk[best] = 0;
  target[best] = 1;
  DijkstraQuery q;
  q.sources = {a->path.back()};
  q.blocked_vertex = &blk;
  q.blocked_edge = &fr->boundary_edge;
  q.target = &target;
  q.terminal = &terminal;
  if (a->kind == 1) q.sources = fr->topo->boundary_loops[a->hole];
  DijkstraResult r;
  dijkstra(*fr->topo, *fr->len, q, &r);
  if (r.reached_target != best) return;
  std::vector<int> p = r.path_to(best);
  std::reverse(p.begin(), p.end());
  if (p.size() < 2) return;
  if (a->kind == 1 && p.back() != a->path.back()) {
    // A hole may now be reached at another loop vertex: keep the original route then.
    return;
  }
  a->path = std::move(p);
  classify_attachment(*fr, a->path.front(), static_cast<int>(fr->adds.size()), a);
}

// Greedy construction (Eq. 4): repeatedly link the pending item closest to the graph.
Status greedy(Frame* fr) {
  const auto& ext = fr->ff->extremities;
  const int nh = static_cast<int>(fr->topo->boundary_loops.size());
  std::vector<char> tip_done(ext.size(), 0);
  std::vector<int> pending_tips;
  for (const auto& e : ext) {
    if (!fr->in_graph[e.vertex]) pending_tips.push_back(e.vertex);
  }
  std::vector<char> blocked, terminal;
  make_masks(*fr, pending_tips, &blocked, &terminal);
  DijkstraQuery q;
  q.blocked_vertex = &blocked;
  q.blocked_edge = &fr->boundary_edge;
  q.terminal = &terminal;
  for (int v = 0; v < fr->nv; ++v) {
    if (fr->in_graph[v]) q.sources.push_back(v);
  }
  // Graph vertices are sources (exempt from `blocked`); keep them blocked so no search enters them.
  DijkstraResult dr;
  dijkstra(*fr->topo, *fr->len, q, &dr);
  // A hole whose loop already touches the handle loops is attached there with an empty path.
  for (int hole = 0; hole < nh; ++hole) {
    for (int v : fr->topo->boundary_loops[hole]) {
      if (!fr->in_graph[v]) continue;
      Addition a;
      a.kind = 1;
      a.hole = hole;
      a.path = {v};
      a.arc = {0.0};
      classify_attachment(*fr, v, static_cast<int>(fr->adds.size()), &a);
      const int idx = static_cast<int>(fr->adds.size());
      add_hole_loop(fr, hole, v, idx);
      for (int w : fr->topo->boundary_loops[hole]) {
        terminal[w] = 0;
        blocked[w] = 1;
      }
      fr->adds.push_back(std::move(a));
      break;
    }
  }
  int total = static_cast<int>(ext.size());
  for (int hole = 0; hole < nh; ++hole) total += !fr->hole_linked[hole];
  for (int step = 0; step < total; ++step) {
    int best_kind = -1, best_idx = -1, best_v = -1;
    double best = kInfDist;
    for (size_t k = 0; k < ext.size(); ++k) {
      if (tip_done[k]) continue;
      if (dr.dist[ext[k].vertex] < best) {
        best = dr.dist[ext[k].vertex];
        best_kind = 0;
        best_idx = static_cast<int>(k);
        best_v = ext[k].vertex;
      }
    }
    for (int hole = 0; hole < nh; ++hole) {
      if (fr->hole_linked[hole]) continue;
      for (int v : fr->topo->boundary_loops[hole]) {
        if (dr.dist[v] < best) {
          best = dr.dist[v];
          best_kind = 1;
          best_idx = hole;
          best_v = v;
        }
      }
    }
    if (best_kind < 0) {
      return Status(StatusCode::kBadMesh,
                    "cut graph: a feature or hole is unreachable from the centre through interior "
                    "edges");
    }
    Addition a;
    a.kind = best_kind;
    if (best_kind == 0) {
      a.feature = ext[best_idx].id;
      tip_done[best_idx] = 1;
    } else {
      a.hole = best_idx;
    }
    a.path = dr.path_to(best_v);
    if (a.path.empty()) a.path = {best_v};
    classify_attachment(*fr, a.path.front(), static_cast<int>(fr->adds.size()), &a);
    if (a.attach == kAttachPathInterior) snap_to_node(fr, &a, blocked, terminal);
    a.arc = arc_of(*fr, a.path);
    const int idx = static_cast<int>(fr->adds.size());
    add_path_to_graph(fr, a.path, idx);
    std::vector<int> new_sources = a.path;
    if (best_kind == 0) {
      terminal[best_v] = 0;
    } else {
      add_hole_loop(fr, best_idx, best_v, idx);
      for (int v : fr->topo->boundary_loops[best_idx]) {
        terminal[v] = 0;
        blocked[v] = 1;
      }
    }
    for (int v : a.path) blocked[v] = 1;
    fr->adds.push_back(std::move(a));
    q.sources = std::move(new_sources);
    dijkstra_grow(*fr->topo, *fr->len, q, &dr);
  }
  return Status::ok();
}

// A cut of one edge between two tips (a closed genus-0 mesh whose only extremity is a neighbour
// of the centre, e.g. any tetrahedron) does not open the mesh: neither end is duplicated. Re-route
// it through the third vertex of a face on the edge.
void widen_single_edge_cut(Frame* fr) {
  if (fr->genus != 0 || !fr->topo->boundary_loops.empty() || fr->adds.size() != 1) return;
  Addition& a = fr->adds[0];
  if (a.path.size() != 2) return;
  const int e = fr->topo->find_edge(a.path[0], a.path[1]);
  if (e < 0) return;
  const auto& f = fr->mesh->F[fr->topo->edges[e].f0];
  int w = -1;
  for (int v : f) {
    if (v != a.path[0] && v != a.path[1]) w = v;
  }
  if (w < 0) return;
  fr->cut_edge[e] = 0;
  a.path = {a.path[0], w, a.path[1]};
  a.arc = arc_of(*fr, a.path);
  add_path_to_graph(fr, a.path, 0);
}

// Edge lengths for the path searches: edges within `moat_rings` rings of an open boundary loop at
// least moat_min_loop * scale long count moat_penalty times (CutGraphOptions).
std::vector<double> moat_lengths(const TriMesh& mesh, const MeshTopology& topo,
                                 const CutGraphOptions& opt, double scale,
                                 const std::vector<double>& len) {
  std::vector<double> search_len = len;
  if (topo.boundary_edges.empty() || opt.moat_penalty <= 1 || opt.moat_rings <= 0)
    return search_len;
  std::vector<int> ring(mesh.V.size(), -1), front;
  for (const auto& loop : topo.boundary_loops) {
    double length = 0;
    for (size_t i = 0; i < loop.size(); ++i)
      length += (mesh.V[loop[i]] - mesh.V[loop[(i + 1) % loop.size()]]).norm();
    const bool big = length >= opt.moat_min_loop * scale;
    for (int v : loop) {
      ring[v] = 0;  // every boundary vertex: edges into any loop stay free
      if (big) front.push_back(v);
    }
  }
  for (int r = 1; r <= opt.moat_rings; ++r) {
    std::vector<int> next;
    for (int v : front) {
      for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
        const int w = topo.ring_vertex[k];
        if (ring[w] < 0) {
          ring[w] = r;
          next.push_back(w);
        }
      }
    }
    front = std::move(next);
  }
  for (size_t e = 0; e < search_len.size(); ++e) {
    const int a = ring[topo.edges[e].v0], b = ring[topo.edges[e].v1];
    // Edges into a boundary vertex keep their length: reaching a hole costs the same from
    // every direction, and a path may still end on the loop.
    if (a != 0 && b != 0 && (a > 0 || b > 0)) search_len[e] *= opt.moat_penalty;
  }
  return search_len;
}

// ---- temporal construction -------------------------------------------------------------------

// Eq. 9 restricted to the host path: lambda-weighted arc position between the vertex
// geodesically consistent with the previous attachment and the current shortest-path
// intersection, inside the interval that keeps the previous order along the host.
int choose_attachment(Frame* fr, const Prior& prior, int j, int tip,
                      const std::vector<int>& tip_sources, const std::vector<char>& blocked_base,
                      const std::vector<char>& terminal, const std::vector<char>& edge_mask,
                      int* reached) {
  *reached = -1;
  const AdditionPrior& ap = prior.adds[j];
  const double lambda = fr->opt->lambda;
  if (ap.attach == kAttachCentre) return fr->centre();
  if (ap.attach == kAttachPathStart || ap.attach == kAttachPathEnd) {
    if (ap.host < 0 || ap.host >= static_cast<int>(fr->adds.size())) return -1;
    const auto& p = fr->adds[ap.host].path;
    return ap.attach == kAttachPathStart ? p.front() : p.back();
  }
  std::vector<int> cand;     // candidate vertices
  std::vector<double> cpos;  // their arc position (host) or 0
  if (ap.attach == kAttachPathInterior) {
    if (ap.host < 0 || ap.host >= static_cast<int>(fr->adds.size())) return -1;
    const Addition& host = fr->adds[ap.host];
    // Order interval from the additions already placed on this host.
    double lo = 0, hi = host.arc.back();
    for (size_t i = 0; i < fr->adds.size(); ++i) {
      if (prior.adds[i].attach != kAttachPathInterior || prior.adds[i].host != ap.host) continue;
      const int av = fr->adds[i].path.front();
      double s = -1;
      for (size_t k = 0; k < host.path.size(); ++k) {
        if (host.path[k] == av) s = host.arc[k];
      }
      if (s < 0) continue;
      if (prior.adds[i].host_frac < ap.host_frac) lo = std::max(lo, s);
      if (prior.adds[i].host_frac >= ap.host_frac) hi = std::min(hi, s);
    }
    std::vector<char> is_node(fr->nv, 0);
    is_node[fr->centre()] = 1;
    for (const auto& a : fr->adds) {
      is_node[a.path.front()] = 1;
      is_node[a.path.back()] = 1;
    }
    for (size_t k = 1; k + 1 < host.path.size(); ++k) {
      if (is_node[host.path[k]]) continue;
      if (host.arc[k] <= lo || host.arc[k] >= hi) continue;
      cand.push_back(host.path[k]);
      cpos.push_back(host.arc[k]);
    }
  } else {  // kAttachRho0
    for (int v : fr->rho0) {
      if (v == fr->centre()) continue;
      cand.push_back(v);
      cpos.push_back(0);
    }
  }
  if (cand.empty()) return -1;
  // Geodesically consistent candidate.
  int best_c = 0;
  double best_cost = kInfDist;
  for (size_t i = 0; i < cand.size(); ++i) {
    const double c = fr->sig_diff(cand[i], ap.attach_sig) +
                     0.25 * (fr->mesh->V[cand[i]] - ap.attach_pos).norm() / fr->diag;
    if (c < best_cost) {
      best_cost = c;
      best_c = static_cast<int>(i);
    }
  }
  // Shortest-path intersection from the tip (or hole loop) to the candidate set.
  std::vector<char> target(fr->nv, 0), blocked = blocked_base;
  for (int v : cand) {
    target[v] = 1;
    blocked[v] = 0;
  }
  DijkstraQuery q;
  q.sources = tip_sources.empty() ? std::vector<int>{tip} : tip_sources;
  q.blocked_vertex = &blocked;
  q.blocked_edge = &edge_mask;
  q.target = &target;
  q.terminal = &terminal;
  DijkstraResult dr;
  dijkstra(*fr->topo, *fr->len, q, &dr);
  int best_s = -1;
  for (size_t i = 0; i < cand.size(); ++i) {
    if (cand[i] == dr.reached_target) best_s = static_cast<int>(i);
  }
  *reached = dr.reached_target;
  if (best_s < 0) return cand[best_c];
  if (ap.attach == kAttachRho0) {
    // No arc parameter on the loops: pick the candidate minimizing the weighted distances.
    const Eigen::Vector3d& ps = fr->mesh->V[cand[best_s]];
    const Eigen::Vector3d& pc = fr->mesh->V[cand[best_c]];
    int best = 0;
    double bc = kInfDist;
    for (size_t i = 0; i < cand.size(); ++i) {
      const Eigen::Vector3d& x = fr->mesh->V[cand[i]];
      const double c = lambda * (x - pc).squaredNorm() + (1 - lambda) * (x - ps).squaredNorm();
      if (c < bc) {
        bc = c;
        best = static_cast<int>(i);
      }
    }
    return cand[best];
  }
  const double s_star = lambda * cpos[best_c] + (1 - lambda) * cpos[best_s];
  int best = 0;
  for (size_t i = 0; i < cand.size(); ++i) {
    if (std::abs(cpos[i] - s_star) < std::abs(cpos[best] - s_star)) best = static_cast<int>(i);
  }
  return cand[best];
}

// Vertex at arc fraction f along a path.
int at_fraction(const std::vector<int>& path, const std::vector<double>& arc, double f) {
  const double s = f * arc.back();
  size_t k = std::lower_bound(arc.begin(), arc.end(), s) - arc.begin();
  if (k >= path.size()) k = path.size() - 1;
  if (k > 0 && s - arc[k - 1] < arc[k] - s) --k;
  return path[k];
}

// MAP path of Eqs. 5-8 from the attachment `v0` (in the graph) to the tip: Viterbi over K-1
// interior nodes, then consecutive nodes joined by shortest edge paths that avoid the graph and
// the path so far. Falls back to the plain shortest path D when a join fails. Edge paths never
// use the edges in `edge_mask` (the open boundary, and the sector restriction at v0).
std::vector<int> mrf_path(Frame* fr, const AdditionPrior& ap, int v0, int tip,
                          const std::vector<char>& blocked_base, const std::vector<char>& terminal,
                          const std::vector<char>& edge_mask) {
  // The tip's unblocked edge-graph distance field is a consistent A* heuristic for every search
  // that ends at the tip (heat fields are not: plain Dijkstra then).
  const std::vector<double>* tip_field = nullptr;
  if (!fr->ff->heat) {
    for (size_t k = 0; k < fr->ff->extremities.size(); ++k) {
      if (fr->ff->extremities[k].vertex == tip) tip_field = &fr->ff->dist[1 + k];
    }
  }
  const auto& opt = *fr->opt;
  const double lambda = opt.lambda;
  std::vector<char> blocked = blocked_base;
  blocked[tip] = 0;
  std::vector<char> target(fr->nv, 0);
  target[tip] = 1;
  DijkstraQuery q;
  q.sources = {v0};
  q.blocked_vertex = &blocked;
  q.blocked_edge = &edge_mask;
  q.target = &target;
  q.terminal = &terminal;
  q.heuristic = tip_field;
  q.heuristic_scale = fr->ff->scale * (1 - 1e-9);
  DijkstraResult dr;
  dijkstra(*fr->topo, *fr->len, q, &dr);
  std::vector<int> D = dr.path_to(tip);
  if (D.size() < 3) return D;
  const std::vector<double> darc = arc_of(*fr, D);
  const int K = std::max(2, opt.mrf_nodes);
  if (static_cast<int>(ap.node_sig.size()) != K - 1 || static_cast<int>(D.size()) < K) return D;
  const double ell = darc.back();
  const double radius = std::max(3 * fr->h, opt.mrf_radius * fr->ff->scale);
  const double sigma = 0.02;  // normalized geodesic units
  std::vector<char> nonlabel = blocked;
  for (int v = 0; v < fr->nv; ++v) nonlabel[v] |= terminal[v];
  nonlabel[tip] = 1;

  // Labels and unaries per interior node.
  std::vector<std::vector<int>> labels(K + 1);
  std::vector<std::vector<double>> unary(K + 1);
  labels[0] = {v0};
  unary[0] = {0.0};
  labels[K] = {tip};
  unary[K] = {0.0};
  DijkstraResult local;
  for (int k = 1; k < K; ++k) {
    const int dk = at_fraction(D, darc, static_cast<double>(k) / K);
    const std::vector<double> dsig = fr->sig_of(dk);
    // Point geodesically consistent with the previous node k (Def. 2), near its old position.
    int pk = dk;
    double best = kInfDist;
    const double r2 = 0.01 * fr->diag * fr->diag;  // search within 0.1 diag of the old node
    for (int v = 0; v < fr->nv; ++v) {
      if (nonlabel[v] || (fr->mesh->V[v] - ap.node_pos[k - 1]).squaredNorm() > r2) continue;
      const double c = fr->sig_diff(v, ap.node_sig[k - 1]) +
                       0.25 * (fr->mesh->V[v] - ap.node_pos[k - 1]).norm() / fr->diag;
      if (c < best) {
        best = c;
        pk = v;
      }
    }
    DijkstraQuery lq;
    lq.sources = {dk};
    if (pk != dk) lq.sources.push_back(pk);
    lq.max_dist = radius;
    lq.blocked_vertex = &nonlabel;
    lq.blocked_edge = &fr->boundary_edge;
    dijkstra(*fr->topo, *fr->len, lq, &local);
    for (int v : local.settled) {
      if (nonlabel[v] || std::find(labels[k].begin(), labels[k].end(), v) != labels[k].end()) {
        continue;
      }
      labels[k].push_back(v);
      if (static_cast<int>(labels[k].size()) >= opt.mrf_labels) break;
    }
    if (labels[k].empty()) labels[k].push_back(dk);
    for (int v : labels[k]) {
      const double ed = fr->sig_diff(v, dsig);
      const double ep = fr->sig_diff(v, ap.node_sig[k - 1]) +
                        0.25 * (fr->mesh->V[v] - ap.node_pos[k - 1]).norm() / fr->diag;
      unary[k].push_back(((1 - lambda) * ed * ed + lambda * ep * ep) / (sigma * sigma));
    }
  }
  // Viterbi over the chain v0 = x_0, x_1..x_{K-1}, x_K = tip.
  const double spacing = ell / K;
  auto pair_cost = [&](int a, int b) {
    const double d = (fr->mesh->V[a] - fr->mesh->V[b]).norm();
    const double r = (d - spacing) / spacing;
    return r * r;
  };
  std::vector<std::vector<double>> cost(K + 1);
  std::vector<std::vector<int>> back(K + 1);
  cost[0] = {0.0};
  for (int k = 1; k <= K; ++k) {
    cost[k].assign(labels[k].size(), kInfDist);
    back[k].assign(labels[k].size(), 0);
    for (size_t b = 0; b < labels[k].size(); ++b) {
      for (size_t a = 0; a < labels[k - 1].size(); ++a) {
        const double c = cost[k - 1][a] + pair_cost(labels[k - 1][a], labels[k][b]);
        if (c < cost[k][b]) {
          cost[k][b] = c;
          back[k][b] = static_cast<int>(a);
        }
      }
      cost[k][b] += unary[k][b];
    }
  }
  std::vector<int> nodes(K + 1);
  int idx = 0;
  for (int k = K; k >= 0; --k) {
    nodes[k] = labels[k][idx];
    if (k > 0) idx = back[k][idx];
  }
  // Join consecutive nodes; the path so far is blocked so the result stays simple.
  std::vector<int> path = {v0};
  std::vector<char> on_path(fr->nv, 0);
  on_path[v0] = 1;
  std::vector<char> seg_blocked = blocked;
  seg_blocked[tip] = 1;  // only the last segment may reach the tip
  for (int k = 1; k <= K; ++k) {
    const int goal = nodes[k];
    if (k == K) seg_blocked[tip] = 0;
    if (on_path[goal]) {
      if (k == K) return D;
      continue;
    }
    std::vector<char> seg_target(fr->nv, 0);
    seg_target[goal] = 1;
    DijkstraQuery sq;
    sq.sources = {path.back()};
    sq.blocked_vertex = &seg_blocked;
    sq.blocked_edge = &edge_mask;
    sq.target = &seg_target;
    sq.terminal = &terminal;
    if (k == K) {
      sq.heuristic = tip_field;
      sq.heuristic_scale = fr->ff->scale * (1 - 1e-9);
    }
    DijkstraResult sr;
    dijkstra(*fr->topo, *fr->len, sq, &sr);
    if (sr.reached_target != goal) {
      if (k == K) return D;
      continue;  // skip this node
    }
    const std::vector<int> seg = sr.path_to(goal);
    for (size_t i = 1; i < seg.size(); ++i) {
      path.push_back(seg[i]);
      on_path[seg[i]] = 1;
      seg_blocked[seg[i]] = 1;
    }
  }
  if (path.back() != tip) return D;
  return path;
}

// Matches this frame's holes to the previous ones by centroid (Hungarian); -1 if unmatched.
std::vector<int> match_holes(const Frame& fr, const Prior& prior,
                             const std::vector<Eigen::Vector3d>& centroids) {
  std::vector<int> prev_idx;  // prior addition index per prior hole
  for (size_t j = 0; j < prior.adds.size(); ++j) {
    if (prior.adds[j].kind == 1) prev_idx.push_back(static_cast<int>(j));
  }
  const int rows = static_cast<int>(prev_idx.size()), cols = static_cast<int>(centroids.size());
  std::vector<double> cost(rows * cols);
  for (int i = 0; i < rows; ++i) {
    for (int c = 0; c < cols; ++c) {
      cost[i * cols + c] = (prior.adds[prev_idx[i]].hole_centroid - centroids[c]).norm() / fr.diag;
    }
  }
  std::vector<int> r2c;
  match_with_dummies(cost, rows, cols, 0.25, &r2c);
  std::vector<int> hole_for_add(prior.adds.size(), -1);
  for (int i = 0; i < rows; ++i) hole_for_add[prev_idx[i]] = r2c[i];
  return hole_for_add;
}

std::vector<Eigen::Vector3d> hole_centroids(const Frame& fr) {
  std::vector<Eigen::Vector3d> c;
  for (const auto& loop : fr.topo->boundary_loops) {
    Eigen::Vector3d s = Eigen::Vector3d::Zero();
    for (int v : loop) s += fr.mesh->V[v];
    c.push_back(s / std::max<size_t>(loop.size(), 1));
  }
  return c;
}

// Repeats the previous frame's additions. Returns false (state untouched beyond `fr`) when the
// structure cannot be repeated, with the reason in `why`.
bool temporal(Frame* fr, const Prior& prior, double* seconds_match, std::string* why) {
  const auto& ext = fr->ff->extremities;
  const int nh = static_cast<int>(fr->topo->boundary_loops.size());
  auto fail = [&](const char* w) {
    *why = w;
    return false;
  };
  if (prior.adds.size() != ext.size() + nh) return fail("count");
  const auto centroids = hole_centroids(*fr);
  const std::vector<int> hole_for_add = match_holes(*fr, prior, centroids);
  std::vector<int> pending_tips;
  for (const auto& e : ext) pending_tips.push_back(e.vertex);
  for (size_t j = 0; j < prior.adds.size(); ++j) {
    const AdditionPrior& ap = prior.adds[j];
    std::vector<char> blocked, terminal;
    std::vector<int> others;
    int tip = -1;
    if (ap.kind == 0) {
      tip = fr->extremity_vertex(ap.feature);
      if (tip < 0 || fr->in_graph[tip]) return fail("tip");
    } else if (hole_for_add[j] < 0 || fr->hole_linked[hole_for_add[j]]) {
      return fail("hole");
    }
    for (int t : pending_tips) {
      if (t != tip) others.push_back(t);
    }
    make_masks(*fr, others, &blocked, &terminal);
    Addition a;
    a.kind = ap.kind;
    a.feature = ap.feature;
    a.hole = ap.kind == 1 ? hole_for_add[j] : -1;
    std::vector<int> tip_sources;
    if (ap.kind == 1) {
      tip_sources = fr->topo->boundary_loops[a.hole];
      for (int v : tip_sources) terminal[v] = 0;
    }
    // Attachment and path with the given edge mask; false with the reason in `w` on failure.
    auto route = [&](const std::vector<char>& mask, const char** w) {
      const auto t0 = Clock::now();
      int reached = -1;
      int v0 = choose_attachment(fr, prior, static_cast<int>(j), tip, tip_sources, blocked,
                                 terminal, mask, &reached);
      *seconds_match += since(t0);
      if (v0 < 0) {
        *w = "host";
        return false;
      }
      if (ap.kind == 0) {
        a.path = mrf_path(fr, ap, v0, tip, blocked, terminal, mask);
        if (a.path.size() < 2 && reached >= 0 && reached != v0) {
          // The Eq. 9 point cannot reach the tip (hemmed in by the graph): use the
          // shortest-path intersection, which can by construction.
          v0 = reached;
          a.path = mrf_path(fr, ap, v0, tip, blocked, terminal, mask);
        }
      } else {
        // Shortest path from the attachment to the hole loop (no MRF for holes).
        std::vector<char> target(fr->nv, 0);
        for (int v : tip_sources) target[v] = 1;
        DijkstraQuery q;
        q.sources = {v0};
        q.blocked_vertex = &blocked;
        q.blocked_edge = &mask;
        q.target = &target;
        q.terminal = &terminal;
        DijkstraResult dr;
        dijkstra(*fr->topo, *fr->len, q, &dr);
        a.path.clear();
        if (dr.reached_target >= 0) a.path = dr.path_to(dr.reached_target);
      }
      if (a.path.size() < 2 || a.path.front() != v0) {
        *w = "path";
        return false;
      }
      classify_attachment(*fr, v0, static_cast<int>(fr->adds.size()), &a);
      if (a.attach != ap.attach || a.host != ap.host) {
        *w = "class";
        return false;
      }
      return true;
    };
    // Keep the rotation at the attachment node: the first edge leaves it in the previous
    // frame's sector (at every candidate vertex of the host for an interior attachment).
    std::vector<char> sector_mask;
    const int nadds = static_cast<int>(fr->adds.size());
    if (fr->keep_rotation && ap.sector.needed() &&
        (ap.attach == kAttachCentre || ap.host < nadds)) {
      sector_mask = fr->boundary_edge;
      if (ap.attach == kAttachCentre) {
        restrict_sector(*fr, fr->centre(), ap.sector, &sector_mask);
      } else if (ap.attach == kAttachPathInterior && ap.host >= 0) {
        const auto& hp = fr->adds[ap.host].path;
        for (size_t k = 1; k + 1 < hp.size(); ++k)
          restrict_sector(*fr, hp[k], ap.sector, &sector_mask);
      } else if ((ap.attach == kAttachPathStart || ap.attach == kAttachPathEnd) && ap.host >= 0) {
        const auto& hp = fr->adds[ap.host].path;
        restrict_sector(*fr, ap.attach == kAttachPathStart ? hp.front() : hp.back(), ap.sector,
                        &sector_mask);
      } else {
        sector_mask.clear();  // handle loops: no stable edge names
      }
    }
    // In the sector first, then free: a sector the path can only reach by a detour (around a
    // tip, alongside another path) costs more in stretch than the new layout saves.
    const char* w = "";
    const bool kept = !sector_mask.empty() && route(sector_mask, &w);
    if (kept) {
      Addition in_sector = a;
      const char* w2 = "";
      if (!route(fr->boundary_edge, &w2)) {
        a = std::move(in_sector);
      } else {
        const double detour =
            arc_of(*fr, in_sector.path).back() / std::max(arc_of(*fr, a.path).back(), 1e-300);
        if (detour <= kMaxSectorDetour || (detour <= fr->opt->max_clean_detour &&
                                           alongside(*fr, in_sector.path, 2) <= kMaxAlongside)) {
          a = std::move(in_sector);
        }
      }
    } else if (!route(fr->boundary_edge, &w)) {
      return fail(w);
    }
    a.arc = arc_of(*fr, a.path);
    const int idx = static_cast<int>(fr->adds.size());
    add_path_to_graph(fr, a.path, idx);
    if (ap.kind == 1) add_hole_loop(fr, a.hole, a.path.back(), idx);
    if (ap.kind == 0) {
      pending_tips.erase(std::find(pending_tips.begin(), pending_tips.end(), tip));
    }
    fr->adds.push_back(std::move(a));
  }
  return true;
}

Prior make_prior(const Frame& fr, const CutGraph& cut) {
  Prior p;
  p.valid = true;
  p.genus = fr.genus;
  p.holes = static_cast<int>(fr.topo->boundary_loops.size());
  p.feature_ids.push_back(0);
  for (const auto& e : fr.ff->extremities) p.feature_ids.push_back(e.id);
  p.key = cut.structure_key;
  const auto centroids = hole_centroids(fr);
  const int K = std::max(2, fr.opt->mrf_nodes);
  for (size_t j = 0; j < fr.adds.size(); ++j) {
    const Addition& a = fr.adds[j];
    AdditionPrior ap;
    ap.sector = sector_of(fr, static_cast<int>(j));
    ap.kind = a.kind;
    ap.feature = a.feature;
    if (a.kind == 1) ap.hole_centroid = centroids[a.hole];
    ap.attach = a.attach;
    ap.host = a.host;
    const int v0 = a.path.front();
    ap.attach_sig = fr.sig_of(v0);
    ap.attach_pos = fr.mesh->V[v0];
    if (a.attach == kAttachPathInterior) {
      const Addition& h = fr.adds[a.host];
      for (size_t k = 0; k < h.path.size(); ++k) {
        if (h.path[k] == v0) ap.host_frac = h.arc[k] / std::max(h.arc.back(), 1e-300);
      }
    }
    ap.length = a.arc.back() / fr.ff->scale;
    for (int k = 1; k < K; ++k) {
      const int v = at_fraction(a.path, a.arc, static_cast<double>(k) / K);
      ap.node_sig.push_back(fr.sig_of(v));
      ap.node_pos.push_back(fr.mesh->V[v]);
    }
    p.adds.push_back(std::move(ap));
  }
  return p;
}

// Turns the cut edge set into nodes and maximal paths with a deterministic, construction-based
// order (see cut_graph.hpp).
Status assemble(const Frame& fr, CutGraph* out) {
  const auto& topo = *fr.topo;
  const int nv = fr.nv;
  std::vector<int> deg(nv, 0);
  double length = 0;
  for (size_t e = 0; e < fr.cut_edge.size(); ++e) {
    if (!fr.cut_edge[e]) continue;
    ++deg[topo.edges[e].v0];
    ++deg[topo.edges[e].v1];
    length += (*fr.len)[e];
  }
  CutGraph cg;
  cg.genus = fr.genus;
  std::vector<int> node_of(nv, -1);
  auto add_node = [&](int v, int kind, int feature) {
    if (v < 0 || node_of[v] >= 0) return;
    node_of[v] = static_cast<int>(cg.nodes.size());
    CutGraph::Node n;
    n.vertex = v;
    n.kind = kind;
    n.feature = feature;
    cg.nodes.push_back(n);
  };
  add_node(fr.centre(), 0, 0);
  for (const auto& e : fr.ff->extremities) add_node(e.vertex, 1, e.id);
  for (const auto& a : fr.adds) {
    if (a.kind == 1) add_node(a.path.back(), 3, -1);
  }
  for (const auto& a : fr.adds) add_node(a.path.front(), 2, -1);
  for (int v : fr.rho0_nodes) add_node(v, 2, -1);
  for (int v = 0; v < nv; ++v) {
    if (deg[v] > 0 && deg[v] != 2) add_node(v, 2, -1);
  }
  // Walk the chains.
  std::vector<char> used(fr.cut_edge.size(), 0);
  struct Chain {
    std::pair<int, double> key;
    CutGraph::Path path;
  };
  std::vector<Chain> chains;
  for (const auto& n : cg.nodes) {
    const int s = n.vertex;
    // Incident cut edges in key order for determinism.
    std::vector<std::pair<std::pair<int, double>, int>> inc;
    for (int k = topo.ring_begin[s]; k < topo.ring_begin[s + 1]; ++k) {
      const int e = topo.ring_edge[k];
      if (fr.cut_edge[e] && !used[e]) inc.push_back({fr.edge_key[e], k});
    }
    std::sort(inc.begin(), inc.end());
    for (const auto& [key, k0] : inc) {
      if (used[topo.ring_edge[k0]]) continue;
      Chain c;
      c.key = key;
      c.path.vertices = {s};
      int prev = s, e = topo.ring_edge[k0], v = topo.ring_vertex[k0];
      bool hole = fr.boundary_edge[e];
      for (int guard = 0; guard <= static_cast<int>(fr.cut_edge.size()); ++guard) {
        used[e] = 1;
        c.path.vertices.push_back(v);
        c.key = std::min(c.key, fr.edge_key[e]);
        if (node_of[v] >= 0) break;
        int next_e = -1, next_v = -1;
        for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
          const int e2 = topo.ring_edge[k];
          if (fr.cut_edge[e2] && !used[e2]) {
            next_e = e2;
            next_v = topo.ring_vertex[k];
            break;
          }
        }
        if (next_e < 0) return Status(StatusCode::kInternal, "cut graph: dangling chain");
        hole = hole && fr.boundary_edge[next_e];
        prev = v;
        e = next_e;
        v = next_v;
      }
      (void)prev;
      c.path.start_node = node_of[s];
      c.path.end_node = node_of[c.path.vertices.back()];
      c.path.is_hole_boundary = hole;
      chains.push_back(std::move(c));
    }
  }
  for (size_t e = 0; e < used.size(); ++e) {
    if (fr.cut_edge[e] && !used[e]) {
      return Status(StatusCode::kInternal, "cut graph: a cycle without nodes");
    }
  }
  // Orient each chain like its addition / loop (attachment side first).
  for (auto& c : chains) {
    const auto& vs = c.path.vertices;
    const int e = topo.find_edge(vs[0], vs[1]);
    if (fr.edge_from[e] != vs[0]) {
      std::reverse(c.path.vertices.begin(), c.path.vertices.end());
      std::swap(c.path.start_node, c.path.end_node);
    }
  }
  std::stable_sort(chains.begin(), chains.end(),
                   [](const Chain& a, const Chain& b) { return a.key < b.key; });
  for (auto& c : chains) cg.paths.push_back(std::move(c.path));
  // Path 0 must start at the centre: it does whenever the first chain touches the centre.
  if (!cg.paths.empty() && cg.paths[0].start_node != 0 && cg.paths[0].end_node == 0) {
    std::reverse(cg.paths[0].vertices.begin(), cg.paths[0].vertices.end());
    std::swap(cg.paths[0].start_node, cg.paths[0].end_node);
  }
  cg.structure_key = cut_graph_structure_key(cg);
  *out = std::move(cg);
  (void)length;
  return Status::ok();
}

}  // namespace

uint64_t cut_graph_structure_key(const CutGraph& cut) {
  uint64_t h = 1469598103934665603ull;
  h = fnv(h, cut.genus);
  h = fnv(h, static_cast<int64_t>(cut.nodes.size()));
  for (const auto& n : cut.nodes) {
    h = fnv(h, n.kind);
    h = fnv(h, n.feature);
  }
  h = fnv(h, static_cast<int64_t>(cut.paths.size()));
  for (const auto& p : cut.paths) {
    h = fnv(h, p.start_node);
    h = fnv(h, p.end_node);
    h = fnv(h, p.is_hole_boundary ? 1 : 0);
  }
  return h;
}

Status validate_cut_graph(const TriMesh& mesh, const MeshTopology& topo, const CutGraph& cut) {
  const int nv = static_cast<int>(mesh.V.size());
  auto fail = [](const std::string& m) { return Status(StatusCode::kInternal, "cut graph: " + m); };
  std::vector<int> node_of(nv, -1);
  for (size_t i = 0; i < cut.nodes.size(); ++i) {
    const int v = cut.nodes[i].vertex;
    if (v < 0 || v >= nv) return fail("node vertex out of range");
    if (node_of[v] >= 0) return fail("two nodes on vertex " + std::to_string(v));
    node_of[v] = static_cast<int>(i);
  }
  std::vector<char> cut_edge(topo.edges.size(), 0);
  std::vector<int> owner(nv, -1);  // path owning an interior vertex
  int holes = 0;
  for (size_t p = 0; p < cut.paths.size(); ++p) {
    const auto& P = cut.paths[p];
    const auto& vs = P.vertices;
    const std::string ps = "path " + std::to_string(p) + ": ";
    if (vs.size() < 2) return fail(ps + "fewer than 2 vertices");
    if (P.start_node < 0 || P.start_node >= static_cast<int>(cut.nodes.size()) || P.end_node < 0 ||
        P.end_node >= static_cast<int>(cut.nodes.size())) {
      return fail(ps + "bad node index");
    }
    if (cut.nodes[P.start_node].vertex != vs.front() || cut.nodes[P.end_node].vertex != vs.back()) {
      return fail(ps + "ends do not match its nodes");
    }
    if (P.is_hole_boundary) ++holes;
    for (size_t i = 0; i < vs.size(); ++i) {
      if (vs[i] < 0 || vs[i] >= nv) return fail(ps + "vertex out of range");
      if (i > 0) {
        const int e = topo.find_edge(vs[i - 1], vs[i]);
        if (e < 0) return fail(ps + "consecutive vertices share no edge");
        if (cut_edge[e]) return fail(ps + "edge used twice");
        cut_edge[e] = 1;
        const bool be = topo.edges[e].num_faces == 1;
        if (be != P.is_hole_boundary) {
          return fail(ps + (be ? "runs along an open boundary" : "hole path leaves the boundary"));
        }
      }
      if (i > 0 && i + 1 < vs.size()) {
        if (node_of[vs[i]] >= 0) return fail(ps + "passes through a node");
        if (owner[vs[i]] >= 0) return fail(ps + "touches another path");
        owner[vs[i]] = static_cast<int>(p);
      }
    }
  }
  // Interior vertices must not be used as ends by other paths either (they are no nodes) -- done.
  // Every edge of a hole loop is cut, the cut is connected, and chi(cut) = 1 - 2g - holes.
  for (int e : topo.boundary_edges) {
    if (!cut_edge[e]) return fail("boundary edge not part of a hole path");
  }
  std::vector<int> cut_vertices;
  std::vector<char> in_cut(nv, 0);
  int ne = 0;
  for (size_t e = 0; e < cut_edge.size(); ++e) {
    if (!cut_edge[e]) continue;
    ++ne;
    for (int v : {topo.edges[e].v0, topo.edges[e].v1}) {
      if (!in_cut[v]) {
        in_cut[v] = 1;
        cut_vertices.push_back(v);
      }
    }
  }
  for (const auto& n : cut.nodes) {
    if (!in_cut[n.vertex] && !cut.paths.empty()) return fail("node not on the cut");
  }
  if (!cut_vertices.empty()) {
    std::vector<char> seen(nv, 0);
    std::vector<int> stack = {cut_vertices[0]};
    seen[cut_vertices[0]] = 1;
    size_t count = 0;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      ++count;
      for (int k = topo.ring_begin[v]; k < topo.ring_begin[v + 1]; ++k) {
        const int w = topo.ring_vertex[k];
        if (cut_edge[topo.ring_edge[k]] && !seen[w]) {
          seen[w] = 1;
          stack.push_back(w);
        }
      }
    }
    if (count != cut_vertices.size()) return fail("not connected");
  }
  const int nb = static_cast<int>(topo.boundary_loops.size());
  const int chi = static_cast<int>(cut_vertices.size()) - ne;
  if (!cut_vertices.empty() && chi != 1 - 2 * cut.genus - nb) {
    return fail("chi(cut) = " + std::to_string(chi) + ", expected " +
                std::to_string(1 - 2 * cut.genus - nb) + " (cutting would not give one disk)");
  }
  if (holes < nb) return fail("a hole has no boundary path");
  if (cut.structure_key != cut_graph_structure_key(cut)) return fail("stale structure_key");
  return Status::ok();
}

struct CutGraphBuilder::Impl {
  CutGraphOptions opt;
  FeatureTracker tracker;
  Prior prior;
  int rotation_age = 0;  // frames with the current structure and rotation (rotation_period)
  uint64_t last_key = 0;
  bool have_key = false;
  // Connectivity cache.
  std::vector<std::array<int, 3>> cache_F;
  size_t cache_nv = 0;
  std::shared_ptr<const MeshTopology> topo;
  std::shared_ptr<const MuResult> mu;
  std::vector<double> cache_len;
  int mu_age = 0;
  explicit Impl(const CutGraphOptions& o) : opt(o), tracker(tracker_options(o)) {}
  static FeatureOptions tracker_options(const CutGraphOptions& o) {
    FeatureOptions f;
    f.persistence = o.persistence;
    f.max_extremities = o.max_extremities;
    f.nms_radius = o.nms_radius;
    // Features are tracked in both modes (stable ids); the baseline only drops the cut priors.
    f.temporal = true;
    f.threads = o.threads;
    return f;
  }
};

CutGraphBuilder::CutGraphBuilder(CutGraphOptions options)
    : impl_(std::make_unique<Impl>(options)) {}
CutGraphBuilder::~CutGraphBuilder() = default;
CutGraphBuilder::CutGraphBuilder(CutGraphBuilder&&) noexcept = default;
CutGraphBuilder& CutGraphBuilder::operator=(CutGraphBuilder&&) noexcept = default;
const CutGraphOptions& CutGraphBuilder::options() const {
  return impl_->opt;
}

void CutGraphBuilder::reset() {
  impl_->tracker.reset();
  impl_->prior = Prior();
  impl_->rotation_age = 0;
  impl_->have_key = false;
  impl_->topo.reset();
  impl_->mu.reset();
  impl_->cache_F.clear();
  impl_->mu_age = 0;
}

Status CutGraphBuilder::build(const TriMesh& mesh, CutGraph* out, CutGraphStats* stats) {
  if (out == nullptr) return Status(StatusCode::kInvalidArgument, "cut graph: null output");
  CutGraphStats st;
  const auto t_start = Clock::now();
  const CutGraphOptions& opt = impl_->opt;
  if (mesh.V.size() < 4 || mesh.F.size() < 4) {
    return Status(StatusCode::kBadMesh, "cut graph: mesh too small (" +
                                            std::to_string(mesh.V.size()) + " vertices, " +
                                            std::to_string(mesh.F.size()) + " faces)");
  }
  // ---- topology and mu. Both are cached while the connectivity repeats (same face array):
  // topology depends on it alone, and mu is intrinsic, so it barely changes under the
  // near-isometric motion between frames; it is refreshed every mu_reuse_frames + 1 frames.
  auto t0 = Clock::now();
  Impl& im = *impl_;
  const bool same_conn = im.topo && mesh.F == im.cache_F && mesh.V.size() == im.cache_nv;
  for (size_t v = 0; v < mesh.V.size(); ++v) {
    if (!mesh.V[v].allFinite()) {
      return Status(StatusCode::kBadMesh,
                    "cut graph: vertex " + std::to_string(v) + " is not finite");
    }
  }
  std::shared_ptr<const MeshTopology> topo_sp = same_conn ? im.topo : nullptr;
  if (!topo_sp) {
    auto t = std::make_shared<MeshTopology>();
    GIV_RETURN_IF_ERROR(build_topology(mesh, t.get()));
    topo_sp = t;
  }
  const MeshTopology& topo = *topo_sp;
  if (topo.components.size() != 1) {
    return Status(StatusCode::kBadMesh, "cut graph: mesh has " +
                                            std::to_string(topo.components.size()) +
                                            " connected components (need 1)");
  }
  if (!topo.degenerate_faces.empty()) {
    return Status(StatusCode::kBadMesh,
                  "cut graph: " + std::to_string(topo.degenerate_faces.size()) +
                      " degenerate faces (repeated vertex index)");
  }
  if (!topo.nonmanifold_edges.empty() || !topo.nonmanifold_vertices.empty()) {
    return Status(StatusCode::kBadMesh,
                  "cut graph: non-manifold mesh (" + std::to_string(topo.nonmanifold_edges.size()) +
                      " edges, " + std::to_string(topo.nonmanifold_vertices.size()) + " vertices)");
  }
  if (!topo.inconsistent_edges.empty()) {
    return Status(StatusCode::kBadMesh, "cut graph: inconsistent face orientation (" +
                                            std::to_string(topo.inconsistent_edges.size()) +
                                            " edges)");
  }
  const int genus = topo.genus();
  if (genus < 0) return Status(StatusCode::kBadMesh, "cut graph: genus undefined");
  const std::vector<double> len = edge_lengths(mesh, topo);
  std::shared_ptr<MuResult> mu_sp;
  // Guard: near-isometric motion only (mean relative edge-length change and its 99th percentile).
  bool isometric = same_conn && im.mu && im.cache_len.size() == len.size();
  if (isometric) {
    double num = 0, den = 0;
    std::vector<float> rel(len.size());
    for (size_t e = 0; e < len.size(); ++e) {
      num += std::abs(len[e] - im.cache_len[e]);
      den += im.cache_len[e];
      rel[e] = static_cast<float>(std::abs(len[e] - im.cache_len[e]) /
                                  std::max(im.cache_len[e], 1e-300));
    }
    const size_t k = rel.size() * 99 / 100;
    std::nth_element(rel.begin(), rel.begin() + k, rel.end());
    isometric = num <= 0.04 * den && rel[k] <= 0.35f;
  }
  if (isometric && im.mu_age < opt.mu_reuse_frames) {
    mu_sp = std::make_shared<MuResult>(*im.mu);
    mu_sp->area = 0;  // the scale must follow the current geometry
    for (const auto& f : mesh.F) {
      mu_sp->area += 0.5 * (mesh.V[f[1]] - mesh.V[f[0]]).cross(mesh.V[f[2]] - mesh.V[f[0]]).norm();
    }
    st.mu_reused = true;
  } else {
    MuOptions mo;
    mo.base_coeff = opt.mu_base_coeff;
    mo.max_bases = opt.mu_max_bases;
    mo.threads = opt.threads;
    mu_sp = std::make_shared<MuResult>();
    GIV_RETURN_IF_ERROR(geodesic_integral(mesh, topo, len, mo, mu_sp.get()));
  }
  const MuResult& mu = *mu_sp;
  st.bases = static_cast<int>(mu.bases.size());
  st.seconds_mu = since(t0);

  // ---- features (heat distance fields on small meshes)
  t0 = Clock::now();
  HeatGeodesic heat;
  const bool use_heat = static_cast<int>(mesh.V.size()) <= opt.heat_max_vertices;
  if (use_heat) GIV_RETURN_IF_ERROR(heat.init(mesh, topo));
  FeatureTracker trial = impl_->tracker;  // commit the tracker state only on success
  FeatureFrame ff;
  GIV_RETURN_IF_ERROR(trial.track(mesh, topo, len, mu, use_heat ? &heat : nullptr, &ff));
  st.extremities = static_cast<int>(ff.extremities.size());
  st.seconds_features = since(t0);
  if (genus == 0 && topo.boundary_loops.empty() && ff.extremities.empty()) {
    return Status(StatusCode::kBadMesh, "cut graph: no extremity found on a closed genus-0 mesh");
  }

  // ---- graph
  t0 = Clock::now();
  Frame fr;
  fr.mesh = &mesh;
  fr.topo = &topo;
  // Search lengths: penalized near long open boundaries.
  const std::vector<double> search_len = moat_lengths(mesh, topo, opt, ff.scale, len);
  fr.len = &search_len;
  fr.ff = &ff;
  fr.opt = &opt;
  const bool free_rotation = opt.rotation_period > 0 && im.rotation_age >= opt.rotation_period;
  fr.keep_rotation = opt.keep_rotation && !free_rotation;
  fr.nv = static_cast<int>(mesh.V.size());
  fr.diag = std::max(bbox_diagonal(mesh), 1e-300);
  double hsum = 0;
  for (double l : len) hsum += l;
  fr.h = hsum / std::max<size_t>(len.size(), 1);
  fr.genus = genus;
  fr.boundary_edge.assign(topo.edges.size(), 0);
  fr.on_boundary.assign(fr.nv, 0);
  fr.hole_of_vertex.assign(fr.nv, -1);
  for (int e : topo.boundary_edges) fr.boundary_edge[e] = 1;
  for (size_t k = 0; k < topo.boundary_loops.size(); ++k) {
    for (int v : topo.boundary_loops[k]) {
      fr.on_boundary[v] = 1;
      fr.hole_of_vertex[v] = static_cast<int>(k);
    }
  }
  fr.hole_linked.assign(topo.boundary_loops.size(), 0);
  auto init_graph = [&]() -> Status {
    fr.in_graph.assign(fr.nv, 0);
    fr.cut_edge.assign(topo.edges.size(), 0);
    fr.edge_key.assign(topo.edges.size(), {0, 0.0});
    fr.edge_from.assign(topo.edges.size(), -1);
    fr.adds.clear();
    fr.rho0.clear();
    fr.rho0_nodes.clear();
    std::fill(fr.hole_linked.begin(), fr.hole_linked.end(), 0);
    fr.in_graph[fr.centre()] = 1;
    if (genus == 0) return Status::ok();
    DijkstraQuery q;
    q.sources = {fr.centre()};
    q.blocked_edge = &fr.boundary_edge;
    std::vector<char> bterm(fr.on_boundary.begin(), fr.on_boundary.end());
    q.terminal = &bterm;
    DijkstraResult tree;
    dijkstra(topo, search_len, q, &tree);
    std::vector<std::vector<int>> loops;
    GIV_RETURN_IF_ERROR(handle_loops(topo, search_len, fr.centre(), tree, &loops));
    if (static_cast<int>(loops.size()) != 2 * genus) {
      return Status(StatusCode::kInternal, "cut graph: tree-cotree gave " +
                                               std::to_string(loops.size()) + " loops for genus " +
                                               std::to_string(genus));
    }
    std::vector<std::pair<int, double>> key(topo.edges.size(), {-1, 0.0});
    double pos = 0;
    for (const auto& loop : loops) {
      for (size_t i = 1; i < loop.size(); ++i) {
        const int e = topo.find_edge(loop[i - 1], loop[i]);
        if (e < 0) continue;
        if (!fr.cut_edge[e]) {
          key[e] = {-1, pos};
          fr.edge_from[e] = loop[i - 1];
        }
        fr.cut_edge[e] = 1;
        pos += 1;
      }
    }
    std::vector<char> keep(fr.nv, 0);
    keep[fr.centre()] = 1;
    for (const auto& e : ff.extremities) keep[e.vertex] = 1;
    prune_cut(topo, keep, &fr.cut_edge);
    std::vector<int> deg(fr.nv, 0);
    for (size_t e = 0; e < fr.cut_edge.size(); ++e) {
      if (!fr.cut_edge[e]) continue;
      fr.edge_key[e] = key[e];
      ++deg[topo.edges[e].v0];
      ++deg[topo.edges[e].v1];
    }
    std::vector<char> seen(fr.nv, 0);
    for (const auto& loop : loops) {
      for (int v : loop) {
        if (deg[v] == 0 || seen[v]) continue;
        seen[v] = 1;
        fr.in_graph[v] = 1;
        fr.rho0.push_back(v);
        if (deg[v] != 2) fr.rho0_nodes.push_back(v);
      }
    }
    return Status::ok();
  };
  GIV_RETURN_IF_ERROR(init_graph());

  const Prior& prior = impl_->prior;
  std::vector<int> ids = {0};
  for (const auto& e : ff.extremities) ids.push_back(e.id);
  bool done = false;
  std::string change;
  if (!opt.temporal || !prior.valid) {
    change = "first";
  } else if (prior.genus != genus) {
    change = "genus";
  } else if (prior.holes != static_cast<int>(topo.boundary_loops.size())) {
    change = "holes";
  } else if (prior.feature_ids != ids) {
    change = prior.feature_ids.size() == ids.size()
                 ? std::string("features")
                 : "features " + std::to_string(prior.feature_ids.size() - 1) + "->" +
                       std::to_string(ids.size() - 1);
  } else {
    double sm = 0;
    std::string why;
    done = temporal(&fr, prior, &sm, &why);
    st.seconds_match = sm;
    change = done ? "graph" : "attach:" + why;
    if (!done) GIV_RETURN_IF_ERROR(init_graph());
  }
  st.temporal_used = done;
  if (!done) GIV_RETURN_IF_ERROR(greedy(&fr));
  widen_single_edge_cut(&fr);
  CutGraph cg;
  GIV_RETURN_IF_ERROR(assemble(fr, &cg));
  // Safety net: never hand an invalid cut to cut-open (cheap, O(V + |cut|)).
  GIV_RETURN_IF_ERROR(validate_cut_graph(mesh, topo, cg));
  for (size_t e = 0; e < fr.cut_edge.size(); ++e) {
    if (fr.cut_edge[e]) st.cut_length += len[e];
  }
  st.seconds_paths = since(t0) - st.seconds_match;

  // ---- commit
  st.structure_changed = !impl_->have_key || impl_->last_key != cg.structure_key;
  if (st.structure_changed) st.change = impl_->have_key ? change : "first";
  impl_->last_key = cg.structure_key;
  impl_->have_key = true;
  impl_->tracker = std::move(trial);
  if (!same_conn) {
    im.cache_F = mesh.F;
    im.cache_nv = mesh.V.size();
    im.topo = topo_sp;
  }
  im.mu_age = st.mu_reused ? im.mu_age + 1 : 0;
  if (!st.mu_reused) {
    im.mu = mu_sp;
    im.cache_len = len;  // lengths mu was computed with
  }
  if (opt.temporal) {
    Prior next = make_prior(fr, cg);
    bool same = !st.structure_changed && next.adds.size() == im.prior.adds.size();
    for (size_t j = 0; same && j < next.adds.size(); ++j)
      same = next.adds[j].sector.pred == im.prior.adds[j].sector.pred;
    im.rotation_age = same && !free_rotation ? im.rotation_age + 1 : 1;
    im.prior = std::move(next);
  }
  *out = std::move(cg);
  st.seconds_total = since(t_start);
  if (stats) *stats = st;
  return Status::ok();
}

}  // namespace giv::enc
