#include "cut_open.hpp"

#include <cstdint>
#include <numeric>
#include <string>
#include <unordered_map>

namespace giv::enc {
namespace {

uint64_t edge_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (uint64_t(uint32_t(a)) << 32) | uint32_t(b);
}

// Outgoing halfedges per vertex, CSR: halfedge 3f+c runs from F[f][c] to F[f][c+1].
struct OutHalfedges {
  std::vector<int> begin, target, he;
  void build(int nv, const std::vector<std::array<int, 3>>& F) {
    begin.assign(nv + 1, 0);
    for (const auto& f : F)
      for (int v : f) ++begin[v + 1];
    std::partial_sum(begin.begin(), begin.end(), begin.begin());
    target.resize(begin[nv]);
    he.resize(begin[nv]);
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    for (int f = 0; f < int(F.size()); ++f)
      for (int c = 0; c < 3; ++c) {
        const int i = fill[F[f][c]]++;
        target[i] = F[f][(c + 1) % 3];
        he[i] = 3 * f + c;
      }
  }
  // Number of halfedges a->b; *h is the last one found.
  int find(int a, int b, int* h) const {
    int count = 0;
    for (int i = begin[a]; i < begin[a + 1]; ++i)
      if (target[i] == b) ++count, *h = he[i];
    return count;
  }
};

struct UnionFind {
  std::vector<int> p;
  explicit UnionFind(int n) : p(n) { std::iota(p.begin(), p.end(), 0); }
  int find(int x) {
    while (p[x] != x) x = p[x] = p[p[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) p[std::max(a, b)] = std::min(a, b);
  }
};

struct CutEdge {
  int path, k;   // edge k of path joins vertices[k] and vertices[k+1]
  int seen = 0;  // halfedges of the mesh on this edge
};

Status invalid(const std::string& what) {
  return Status(StatusCode::kInvalidArgument, "cut_open: " + what);
}

}  // namespace

Status cut_open(const TriMesh& mesh, const CutGraph& cut, CutOpenResult* out) {
  const int nv = int(mesh.V.size()), nf = int(mesh.F.size());
  if (nf == 0) return Status(StatusCode::kBadMesh, "cut_open: mesh has no faces");
  for (const auto& f : mesh.F) {
    for (int v : f)
      if (v < 0 || v >= nv)
        return Status(StatusCode::kBadMesh, "cut_open: face index out of range");
    if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0])
      return Status(StatusCode::kBadMesh, "cut_open: degenerate face (repeated vertex)");
  }
  if (cut.paths.empty()) return invalid("cut graph has no paths");

  // Cut edges, validated against the graph's own contract.
  std::unordered_map<uint64_t, CutEdge> cut_edges;
  std::vector<int> cut_degree(nv, 0);
  std::vector<char> is_node(nv, 0);
  for (const auto& n : cut.nodes) {
    if (n.vertex < 0 || n.vertex >= nv) return invalid("node vertex out of range");
    is_node[n.vertex] = 1;
  }
  const int num_nodes = int(cut.nodes.size());
  for (int p = 0; p < int(cut.paths.size()); ++p) {
    const auto& path = cut.paths[p];
    const auto& pv = path.vertices;
    if (path.start_node < 0 || path.start_node >= num_nodes || path.end_node < 0 ||
        path.end_node >= num_nodes)
      return invalid("path " + std::to_string(p) + ": node index out of range");
    if (pv.size() < 2) return invalid("path " + std::to_string(p) + " has fewer than 2 vertices");
    if (pv.front() != cut.nodes[path.start_node].vertex ||
        pv.back() != cut.nodes[path.end_node].vertex)
      return invalid("path " + std::to_string(p) + " does not join its nodes");
    for (size_t k = 0; k < pv.size(); ++k) {
      if (pv[k] < 0 || pv[k] >= nv) return invalid("path vertex out of range");
      if (k + 1 == pv.size()) break;
      if (pv[k] == pv[k + 1]) return invalid("path repeats a vertex");
      auto ins = cut_edges.emplace(edge_key(pv[k], pv[k + 1]), CutEdge{p, int(k)});
      if (!ins.second) return invalid("an edge is used twice by the cut graph");
      ++cut_degree[pv[k]];
      ++cut_degree[pv[k + 1]];
    }
  }
  for (int p = 0; p < int(cut.paths.size()); ++p) {
    const auto& pv = cut.paths[p].vertices;
    // An edge between two tips is the whole cut: neither end is duplicated, so its two sides
    // would be the same vertex pair and the slit would not exist in the corner table.
    if (pv.size() == 2 && !cut.paths[p].is_hole_boundary && cut_degree[pv[0]] == 1 &&
        cut_degree[pv[1]] == 1)
      return invalid("a single-edge cut cannot open the mesh (needs at least two edges)");
    for (size_t k = 1; k + 1 < pv.size(); ++k)
      if (is_node[pv[k]] || cut_degree[pv[k]] != 2)
        return invalid("path " + std::to_string(p) + " passes through a node or another path");
  }

  OutHalfedges out_he;
  out_he.build(nv, mesh.F);

  // Join the wedges of every vertex across non-cut interior edges.
  UnionFind uf(3 * nf);
  std::vector<char> boundary_he(3 * nf, 0);
  for (int f = 0; f < nf; ++f) {
    for (int c = 0; c < 3; ++c) {
      const int a = mesh.F[f][c], b = mesh.F[f][(c + 1) % 3];
      int same = -1, twin = 0;
      if (out_he.find(a, b, &same) != 1)
        return Status(StatusCode::kBadMesh,
                      "cut_open: non-manifold or inconsistently oriented edge");
      const int twins = out_he.find(b, a, &twin);
      const int g = twin / 3, cg = twin % 3;
      if (twins > 1) return Status(StatusCode::kBadMesh, "cut_open: non-manifold edge");
      auto it = cut_edges.find(edge_key(a, b));
      if (it != cut_edges.end()) {
        ++it->second.seen;
        const bool hole = cut.paths[it->second.path].is_hole_boundary;
        if (hole && twins != 0) return invalid("a hole-boundary path runs over an interior edge");
        if (!hole && twins == 0) return invalid("a cut path runs along an open boundary");
        boundary_he[3 * f + c] = 1;
        continue;
      }
      if (twins == 0) return invalid("an open boundary is not part of the cut graph");
      // g's halfedge b->a starts at corner cg (b); a is at corner cg+1.
      uf.unite(3 * f + c, 3 * g + (cg + 1) % 3);
      uf.unite(3 * f + (c + 1) % 3, 3 * g + cg);
    }
  }
  for (const auto& [key, e] : cut_edges) {
    const bool hole = cut.paths[e.path].is_hole_boundary;
    if (e.seen != (hole ? 1 : 2)) return invalid("a cut path edge is not an edge of the mesh");
  }

  // One vertex per wedge class; the first class of each vertex keeps its id.
  CutOpenResult r;
  CutMesh& cm = r.mesh;
  cm.V = mesh.V;
  cm.orig.resize(nv);
  std::iota(cm.orig.begin(), cm.orig.end(), 0);
  cm.F = mesh.F;
  std::vector<int> class_id(3 * nf, -1);
  std::vector<char> used(nv, 0);
  for (int i = 0; i < 3 * nf; ++i) {
    const int root = uf.find(i);
    const int v = mesh.F[i / 3][i % 3];
    if (class_id[root] < 0) {
      if (!used[v]) {
        used[v] = 1;
        class_id[root] = v;
      } else {
        class_id[root] = int(cm.V.size());
        cm.V.push_back(mesh.V[v]);
        cm.orig.push_back(v);
      }
    }
    cm.F[i / 3][i % 3] = class_id[root];
  }
  const int nv_cut = int(cm.V.size());
  r.added_vertices = nv_cut - nv;

  // Boundary: exactly one outgoing boundary halfedge per boundary vertex of a disk.
  std::vector<int> next_he(nv_cut, -1);
  int num_boundary = 0;
  int start_he = -1, start_alt = -1;
  for (int h = 0; h < 3 * nf; ++h) {
    if (!boundary_he[h]) continue;
    ++num_boundary;
    const int a = cm.F[h / 3][h % 3];
    if (next_he[a] >= 0) return invalid("the cut pinches the surface (not a disk)");
    next_he[a] = h;
    const int oa = mesh.F[h / 3][h % 3];
    const CutEdge& e = cut_edges.at(edge_key(oa, mesh.F[h / 3][(h % 3 + 1) % 3]));
    if (e.path != 0) continue;
    const auto& pv = cut.paths[0].vertices;
    if (e.k == 0 && oa == pv[0]) start_he = h;
    if (e.k == int(pv.size()) - 2 && oa == pv.back()) start_alt = h;
  }
  if (start_he < 0) start_he = start_alt;  // path 0 is a hole loop walked backwards
  if (start_he < 0) return invalid("path 0 is not on the boundary");

  std::vector<int> walk;
  walk.reserve(num_boundary);
  for (int h = start_he;;) {
    walk.push_back(h);
    const int b = cm.F[h / 3][(h % 3 + 1) % 3];
    h = next_he[b];
    if (h < 0) return invalid("boundary walk is broken");
    if (h == start_he) break;
    if (int(walk.size()) > num_boundary) return invalid("boundary walk does not close");
  }
  if (int(walk.size()) != num_boundary)
    return invalid("the cut leaves more than one boundary loop (not a disk)");
  {
    int referenced = 0;
    std::vector<char> ref(nv_cut, 0);
    for (const auto& f : cm.F)
      for (int v : f) referenced += !ref[v], ref[v] = 1;
    const int edges = (3 * nf + num_boundary) / 2;
    if (referenced - edges + nf != 1)
      return invalid("the cut surface is not a disk (Euler characteristic " +
                     std::to_string(referenced - edges + nf) + ")");
  }

  // Path arclengths along the canonical direction.
  const int np = int(cut.paths.size());
  std::vector<std::vector<double>> cum(np);
  r.path_length.resize(np);
  for (int p = 0; p < np; ++p) {
    const auto& pv = cut.paths[p].vertices;
    cum[p].resize(pv.size());
    cum[p][0] = 0;
    for (size_t k = 1; k < pv.size(); ++k)
      cum[p][k] = cum[p][k - 1] + (mesh.V[pv[k]] - mesh.V[pv[k - 1]]).norm();
    r.path_length[p] = cum[p].back();
    if (!cut.paths[p].is_hole_boundary) r.cut_edges += int(pv.size()) - 1;
  }
  auto fraction = [&](int p, int idx) {
    const double len = r.path_length[p];
    const int m = int(cut.paths[p].vertices.size());
    return len > 0 ? cum[p][idx] / len : double(idx) / (m - 1);
  };

  // Segments: a new one starts wherever the walk leaves a node along a path.
  std::vector<int> forward_count(np, 0), reverse_count(np, 0);
  int expect_k = -1;
  for (int h : walk) {
    const int oa = mesh.F[h / 3][h % 3], ob = mesh.F[h / 3][(h % 3 + 1) % 3];
    const CutEdge& e = cut_edges.at(edge_key(oa, ob));
    const auto& pv = cut.paths[e.path].vertices;
    const int m = int(pv.size());
    const bool fwd = pv[e.k] == oa;
    const int b = cm.F[h / 3][(h % 3 + 1) % 3];
    if ((fwd && e.k == 0) || (!fwd && e.k == m - 2)) {
      if (!r.segments.empty() && expect_k != -2) return invalid("a boundary segment is cut short");
      BoundarySegment s;
      s.path = e.path;
      s.reversed = !fwd;
      s.verts.push_back(cm.F[h / 3][h % 3]);
      s.frac.push_back(fraction(e.path, fwd ? 0 : m - 1));
      r.segments.push_back(std::move(s));
      (fwd ? forward_count : reverse_count)[e.path]++;
    } else {
      const BoundarySegment& s = r.segments.back();
      if (s.path != e.path || s.reversed == fwd || e.k != expect_k)
        return invalid("boundary walk leaves a path between nodes");
    }
    BoundarySegment& s = r.segments.back();
    s.verts.push_back(b);
    s.frac.push_back(fraction(e.path, fwd ? e.k + 1 : e.k));
    const bool done = fwd ? e.k == m - 2 : e.k == 0;
    expect_k = done ? -2 : (fwd ? e.k + 1 : e.k - 1);
  }
  if (expect_k != -2) return invalid("the last boundary segment is cut short");
  for (int p = 0; p < np; ++p) {
    const bool ok = cut.paths[p].is_hole_boundary ? forward_count[p] + reverse_count[p] == 1
                                                  : forward_count[p] == 1 && reverse_count[p] == 1;
    if (!ok) return invalid("path " + std::to_string(p) + " does not bound the disk as expected");
  }
  *out = std::move(r);
  return Status::ok();
}

CutMeshEditor::CutMeshEditor(CutMesh* mesh) : m_(mesh) {
  const int nv = int(m_->V.size());
  begin_.assign(nv + 1, 0);
  for (const auto& f : m_->F)
    for (int v : f) ++begin_[v + 1];
  std::partial_sum(begin_.begin(), begin_.end(), begin_.begin());
  face_.resize(begin_[nv]);
  std::vector<int> fill(begin_.begin(), begin_.end() - 1);
  for (int f = 0; f < int(m_->F.size()); ++f)
    for (int v : m_->F[f]) face_[fill[v]++] = f;
}

std::vector<int>& CutMeshEditor::faces_of(int v) {
  auto it = touched_.find(v);
  if (it != touched_.end()) return it->second;
  std::vector<int>& list = touched_[v];
  if (v + 1 < int(begin_.size()))
    list.assign(face_.begin() + begin_[v], face_.begin() + begin_[v + 1]);
  return list;
}

int CutMeshEditor::edge_face_count(int a, int b) const {
  auto count = [&](auto first, auto last) {
    int n = 0;
    for (auto it = first; it != last; ++it) {
      const auto& t = m_->F[*it];
      n += (t[0] == b || t[1] == b || t[2] == b);
    }
    return n;
  };
  auto it = touched_.find(a);
  if (it != touched_.end()) return count(it->second.begin(), it->second.end());
  if (a + 1 >= int(begin_.size())) return 0;
  return count(face_.begin() + begin_[a], face_.begin() + begin_[a + 1]);
}

int CutMeshEditor::split_edge(int a, int b, const Eigen::Vector3d& pos,
                              std::vector<int>* opposite) {
  std::vector<int> faces;
  for (int f : faces_of(a)) {
    const auto& t = m_->F[f];
    if (t[0] == b || t[1] == b || t[2] == b) faces.push_back(f);
  }
  if (faces.empty()) return -1;
  const int mid = int(m_->V.size());
  m_->V.push_back(pos);
  m_->orig.push_back(-1);
  const Eigen::Vector3d e = m_->V[b] - m_->V[a];
  const double len2 = e.squaredNorm();
  m_->split_from.resize(m_->V.size(), {-1, -1});
  m_->split_t.resize(m_->V.size(), 0.0);
  m_->split_from[mid] = {a, b};
  m_->split_t[mid] = len2 > 0 ? (pos - m_->V[a]).dot(e) / len2 : 0.5;
  for (int f : faces) {
    auto& t = m_->F[f];
    int i = 0;
    while (t[i] != a) ++i;
    int x, y, o;
    if (t[(i + 1) % 3] == b) {
      x = a, y = b, o = t[(i + 2) % 3];
    } else {
      x = b, y = a, o = t[(i + 1) % 3];
    }
    if (opposite) opposite->push_back(o);
    const int g = int(m_->F.size());
    t = {x, mid, o};
    m_->F.push_back({mid, y, o});
    for (int& h : faces_of(y))
      if (h == f) h = g;
    faces_of(o).push_back(g);
    faces_of(mid).push_back(f);
    faces_of(mid).push_back(g);
  }
  return mid;
}

int split_boundary_chords(CutMesh* mesh, const std::vector<char>& on_boundary) {
  auto bnd = [&](int v) { return v < int(on_boundary.size()) && on_boundary[v]; };
  CutMeshEditor editor(mesh);
  std::vector<std::pair<int, int>> chords;
  for (const auto& t : mesh->F)
    for (int c = 0; c < 3; ++c) {
      const int a = t[c], b = t[(c + 1) % 3];
      if (a < b && bnd(a) && bnd(b) && editor.edge_face_count(a, b) == 2) chords.push_back({a, b});
    }
  for (auto [a, b] : chords) editor.split_edge(a, b, 0.5 * (mesh->V[a] + mesh->V[b]));
  return int(chords.size());
}

}  // namespace giv::enc
