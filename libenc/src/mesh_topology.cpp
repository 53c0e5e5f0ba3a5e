#include "mesh_topology.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <string>

namespace giv::enc {
namespace {

int uf_find(std::vector<int>& p, int x) {
  while (p[x] != x) {
    p[x] = p[p[x]];
    x = p[x];
  }
  return x;
}

void uf_union(std::vector<int>& p, int a, int b) {
  a = uf_find(p, a);
  b = uf_find(p, b);
  if (a != b) p[std::max(a, b)] = std::min(a, b);
}

bool is_degenerate(const std::array<int, 3>& f) {
  return f[0] == f[1] || f[1] == f[2] || f[0] == f[2];
}

}  // namespace

int MeshTopology::euler() const {
  int nf = 0;
  for (int c : face_component) nf += c >= 0;
  return (num_vertices - static_cast<int>(isolated_vertices.size())) -
         static_cast<int>(edges.size()) + nf;
}

int MeshTopology::genus() const {
  if (components.size() != 1 || !components[0].manifold) return -1;
  return components[0].genus;
}

int MeshTopology::find_edge(int a, int b) const {
  if (a < 0 || b < 0 || a >= num_vertices || b >= num_vertices) return -1;
  auto first = ring_vertex.begin() + ring_begin[a];
  auto last = ring_vertex.begin() + ring_begin[a + 1];
  auto it = std::lower_bound(first, last, b);
  if (it == last || *it != b) return -1;
  return ring_edge[it - ring_vertex.begin()];
}

Status build_topology(const TriMesh& mesh, MeshTopology* out) {
  if (out == nullptr) return Status(StatusCode::kInvalidArgument, "build_topology: null output");
  MeshTopology t;
  const int nv = static_cast<int>(mesh.V.size());
  const int nf = static_cast<int>(mesh.F.size());
  t.num_vertices = nv;
  for (int v = 0; v < nv; ++v) {
    if (!mesh.V[v].allFinite()) {
      return Status(StatusCode::kBadMesh, "vertex " + std::to_string(v) + " is not finite");
    }
  }
  for (int f = 0; f < nf; ++f) {
    for (int i = 0; i < 3; ++i) {
      if (mesh.F[f][i] < 0 || mesh.F[f][i] >= nv) {
        return Status(StatusCode::kBadMesh, "face " + std::to_string(f) + " has vertex index " +
                                                std::to_string(mesh.F[f][i]) + " out of range");
      }
    }
  }

  // Half-edges keyed by (min, max) vertex; sorting groups the copies of each undirected edge.
  struct HalfEdge {
    uint64_t key;
    int face, corner;
  };
  std::vector<HalfEdge> he;
  he.reserve(static_cast<size_t>(nf) * 3);
  t.face_edge.assign(nf, {-1, -1, -1});
  t.face_adj.assign(nf, {-1, -1, -1});
  t.face_component.assign(nf, -1);
  for (int f = 0; f < nf; ++f) {
    if (is_degenerate(mesh.F[f])) {
      t.degenerate_faces.push_back(f);
      continue;
    }
    for (int i = 0; i < 3; ++i) {
      const uint32_t a = mesh.F[f][(i + 1) % 3], b = mesh.F[f][(i + 2) % 3];
      const uint64_t key = (static_cast<uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      he.push_back({key, f, i});
    }
  }
  // Counting sort by the smaller vertex (faces stay in ascending order inside a bucket), then an
  // insertion sort of each small bucket by the larger vertex: O(n), unlike a full sort.
  {
    std::vector<int> start(nv + 1, 0);
    for (const auto& h : he) ++start[(h.key >> 32) + 1];
    for (int v = 0; v < nv; ++v) start[v + 1] += start[v];
    std::vector<HalfEdge> sorted(he.size());
    std::vector<int> fill(start.begin(), start.end() - 1);
    for (const auto& h : he) sorted[fill[h.key >> 32]++] = h;
    for (int v = 0; v < nv; ++v) {
      for (int i = start[v] + 1; i < start[v + 1]; ++i) {
        const HalfEdge x = sorted[i];
        int k = i - 1;
        while (k >= start[v] &&
               (sorted[k].key > x.key || (sorted[k].key == x.key && sorted[k].face > x.face))) {
          sorted[k + 1] = sorted[k];
          --k;
        }
        sorted[k + 1] = x;
      }
    }
    he.swap(sorted);
  }
  auto sorted_face = [&](int f) {
    auto s = mesh.F[f];
    std::sort(s.begin(), s.end());
    return s;
  };
  for (size_t i = 0; i < he.size();) {
    size_t j = i;
    while (j < he.size() && he[j].key == he[i].key) ++j;
    MeshTopology::Edge e;
    e.v0 = static_cast<int>(he[i].key >> 32);
    e.v1 = static_cast<int>(he[i].key & 0xffffffffu);
    e.num_faces = static_cast<int>(j - i);
    e.f0 = he[i].face;
    if (j - i >= 2) e.f1 = he[i + 1].face;
    const int id = static_cast<int>(t.edges.size());
    for (size_t k = i; k < j; ++k) t.face_edge[he[k].face][he[k].corner] = id;
    if (e.num_faces == 1) t.boundary_edges.push_back(id);
    if (e.num_faces > 2) t.nonmanifold_edges.push_back(id);
    // Duplicate faces share all their edges: comparing the faces of each edge finds them all.
    for (size_t a = i; a + 1 < j && a < i + 8; ++a) {
      for (size_t b = a + 1; b < j && b < i + 8; ++b) {
        if (sorted_face(he[a].face) == sorted_face(he[b].face)) {
          t.duplicate_faces.push_back(std::max(he[a].face, he[b].face));
        }
      }
    }
    if (e.num_faces == 2) {
      t.face_adj[he[i].face][he[i].corner] = he[i + 1].face;
      t.face_adj[he[i + 1].face][he[i + 1].corner] = he[i].face;
      // Consistent orientation: the two faces traverse the edge in opposite directions.
      const auto& fa = mesh.F[he[i].face];
      const auto& fb = mesh.F[he[i + 1].face];
      const bool da = fa[(he[i].corner + 1) % 3] == e.v0;
      const bool db = fb[(he[i + 1].corner + 1) % 3] == e.v0;
      if (da == db) t.inconsistent_edges.push_back(id);
    }
    t.edges.push_back(e);
    i = j;
  }
  const int ne = static_cast<int>(t.edges.size());

  // One-rings. Edges are sorted by (v0, v1), so appending in edge order yields sorted rings.
  t.ring_begin.assign(nv + 1, 0);
  for (const auto& e : t.edges) {
    ++t.ring_begin[e.v0 + 1];
    ++t.ring_begin[e.v1 + 1];
  }
  for (int v = 0; v < nv; ++v) t.ring_begin[v + 1] += t.ring_begin[v];
  t.ring_vertex.resize(t.ring_begin[nv]);
  t.ring_edge.resize(t.ring_begin[nv]);
  {
    std::vector<int> fill(t.ring_begin.begin(), t.ring_begin.end() - 1);
    for (int id = 0; id < ne; ++id) {
      const auto& e = t.edges[id];
      t.ring_vertex[fill[e.v0]] = e.v1;
      t.ring_edge[fill[e.v0]++] = id;
      t.ring_vertex[fill[e.v1]] = e.v0;
      t.ring_edge[fill[e.v1]++] = id;
    }
  }

  // Vertex -> faces.
  t.vf_begin.assign(nv + 1, 0);
  for (int f = 0; f < nf; ++f) {
    if (t.face_edge[f][0] < 0) continue;
    for (int v : mesh.F[f]) ++t.vf_begin[v + 1];
  }
  for (int v = 0; v < nv; ++v) t.vf_begin[v + 1] += t.vf_begin[v];
  t.vf_face.resize(t.vf_begin[nv]);
  {
    std::vector<int> fill(t.vf_begin.begin(), t.vf_begin.end() - 1);
    for (int f = 0; f < nf; ++f) {
      if (t.face_edge[f][0] < 0) continue;
      for (int v : mesh.F[f]) t.vf_face[fill[v]++] = f;
    }
  }

  std::sort(t.duplicate_faces.begin(), t.duplicate_faces.end());
  t.duplicate_faces.erase(std::unique(t.duplicate_faces.begin(), t.duplicate_faces.end()),
                          t.duplicate_faces.end());

  // Zero-area faces, relative to the bounding box of the referenced vertices.
  {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
    for (int v = 0; v < nv; ++v) {
      if (t.vf_begin[v + 1] == t.vf_begin[v]) {
        t.isolated_vertices.push_back(v);
        continue;
      }
      lo = lo.cwiseMin(mesh.V[v]);
      hi = hi.cwiseMax(mesh.V[v]);
    }
    const double diag2 =
        t.isolated_vertices.size() == static_cast<size_t>(nv) ? 0.0 : (hi - lo).squaredNorm();
    for (int f = 0; f < nf; ++f) {
      if (t.face_edge[f][0] < 0) continue;
      const auto& F = mesh.F[f];
      const double a2 = (mesh.V[F[1]] - mesh.V[F[0]]).cross(mesh.V[F[2]] - mesh.V[F[0]]).norm();
      if (a2 <= 1e-14 * diag2) t.zero_area_faces.push_back(f);
    }
  }

  // Non-manifold vertices: incident faces must form a single fan through 2-face edges at v.
  {
    std::vector<char> on_nm_edge(nv, 0);
    for (int id : t.nonmanifold_edges) on_nm_edge[t.edges[id].v0] = on_nm_edge[t.edges[id].v1] = 1;
    std::vector<int> local;
    for (int v = 0; v < nv; ++v) {
      const int b = t.vf_begin[v], n = t.vf_begin[v + 1] - b;
      if (n == 0) continue;
      if (on_nm_edge[v]) {
        t.nonmanifold_vertices.push_back(v);
        continue;
      }
      local.resize(n);
      std::iota(local.begin(), local.end(), 0);
      int fans = n;
      for (int k = t.ring_begin[v]; k < t.ring_begin[v + 1]; ++k) {
        const auto& e = t.edges[t.ring_edge[k]];
        if (e.num_faces != 2) continue;
        const auto ia = std::lower_bound(t.vf_face.begin() + b, t.vf_face.begin() + b + n, e.f0) -
                        (t.vf_face.begin() + b);
        const auto ib = std::lower_bound(t.vf_face.begin() + b, t.vf_face.begin() + b + n, e.f1) -
                        (t.vf_face.begin() + b);
        const int ra = uf_find(local, static_cast<int>(ia));
        const int rb = uf_find(local, static_cast<int>(ib));
        if (ra != rb) {
          uf_union(local, ra, rb);
          --fans;
        }
      }
      if (fans > 1) t.nonmanifold_vertices.push_back(v);
    }
  }

  // Ordered boundary loops from directed boundary half-edges (a -> b as traversed by the face).
  {
    const int nb = static_cast<int>(t.boundary_edges.size());
    std::vector<int> from(nb), to(nb);
    for (int k = 0; k < nb; ++k) {
      const auto& e = t.edges[t.boundary_edges[k]];
      const auto& F = mesh.F[e.f0];
      int corner = 0;
      while (t.face_edge[e.f0][corner] != t.boundary_edges[k]) ++corner;
      from[k] = F[(corner + 1) % 3];
      to[k] = F[(corner + 2) % 3];
    }
    std::vector<int> out_begin(nv + 1, 0), out_he(nb);
    for (int k = 0; k < nb; ++k) ++out_begin[from[k] + 1];
    for (int v = 0; v < nv; ++v) out_begin[v + 1] += out_begin[v];
    {
      std::vector<int> fill(out_begin.begin(), out_begin.end() - 1);
      for (int k = 0; k < nb; ++k) out_he[fill[from[k]]++] = k;
    }
    std::vector<char> used(nb, 0);
    for (int s = 0; s < nb; ++s) {
      if (used[s]) continue;
      std::vector<int> loop, loop_edges;
      int k = s;
      const int start = from[s];
      for (int guard = 0; guard <= nb && k >= 0; ++guard) {
        used[k] = 1;
        loop.push_back(from[k]);
        loop_edges.push_back(t.boundary_edges[k]);
        const int v = to[k];
        if (v == start) break;
        k = -1;
        for (int i = out_begin[v]; i < out_begin[v + 1]; ++i) {
          if (!used[out_he[i]]) {
            k = out_he[i];
            break;
          }
        }
      }
      t.boundary_loops.push_back(std::move(loop));
      t.boundary_loop_edges.push_back(std::move(loop_edges));
    }
  }

  // Components by faces (joined through any shared edge).
  {
    std::vector<int> p(nf);
    std::iota(p.begin(), p.end(), 0);
    // Faces beyond the first two of a non-manifold edge: join through the half-edge list.
    for (size_t i = 0, j; i < he.size(); i = j) {
      for (j = i + 1; j < he.size() && he[j].key == he[i].key; ++j)
        uf_union(p, he[i].face, he[j].face);
    }
    std::vector<int> root_to_comp(nf, -1);
    for (int f = 0; f < nf; ++f) {
      if (t.face_edge[f][0] < 0) continue;
      const int r = uf_find(p, f);
      if (root_to_comp[r] < 0) {
        root_to_comp[r] = static_cast<int>(t.components.size());
        t.components.emplace_back();
      }
      t.face_component[f] = root_to_comp[r];
      ++t.components[root_to_comp[r]].num_faces;
    }
    for (int v = 0; v < nv; ++v) {
      if (t.vf_begin[v + 1] > t.vf_begin[v]) {
        ++t.components[t.face_component[t.vf_face[t.vf_begin[v]]]].num_vertices;
      }
    }
    for (const auto& e : t.edges) ++t.components[t.face_component[e.f0]].num_edges;
    for (const auto& le : t.boundary_loop_edges) {
      ++t.components[t.face_component[t.edges[le[0]].f0]].num_boundary_loops;
    }
    for (int id : t.nonmanifold_edges)
      t.components[t.face_component[t.edges[id].f0]].manifold = false;
    for (int id : t.inconsistent_edges)
      t.components[t.face_component[t.edges[id].f0]].manifold = false;
    for (int v : t.nonmanifold_vertices) {
      t.components[t.face_component[t.vf_face[t.vf_begin[v]]]].manifold = false;
    }
    for (auto& c : t.components) {
      c.euler = c.num_vertices - c.num_edges + c.num_faces;
      c.genus = (2 - c.euler - c.num_boundary_loops) / 2;
    }
  }

  *out = std::move(t);
  return Status::ok();
}

}  // namespace giv::enc
