#include "mesh_validate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <sstream>

#include "mesh_topology.hpp"

namespace giv::enc {
namespace {

// Keeps faces with keep[f] and the vertices they reference (renumbered in increasing old order).
TriMesh subset(const TriMesh& m, const std::vector<char>& keep_face, int* dropped_vertices) {
  std::vector<int> remap(m.V.size(), -1);
  TriMesh out;
  for (size_t f = 0; f < m.F.size(); ++f) {
    if (!keep_face[f]) continue;
    for (int v : m.F[f]) remap[v] = 0;
  }
  for (size_t v = 0; v < m.V.size(); ++v) {
    if (remap[v] < 0) continue;
    remap[v] = static_cast<int>(out.V.size());
    out.V.push_back(m.V[v]);
  }
  for (size_t f = 0; f < m.F.size(); ++f) {
    if (!keep_face[f]) continue;
    out.F.push_back({remap[m.F[f][0]], remap[m.F[f][1]], remap[m.F[f][2]]});
  }
  if (dropped_vertices) *dropped_vertices = static_cast<int>(m.V.size() - out.V.size());
  return out;
}

struct Shape {
  int euler, boundary_loops, components;
  bool manifold;
  bool operator==(const Shape& o) const {
    return euler == o.euler && boundary_loops == o.boundary_loops && components == o.components &&
           manifold == o.manifold;
  }
};
Shape shape_of(const MeshTopology& t) {
  return {t.euler(), static_cast<int>(t.boundary_loops.size()),
          static_cast<int>(t.components.size()), t.is_manifold() && t.duplicate_faces.empty()};
}

// Merges every cluster of vertices joined by edges of length <= tol into its lowest-index vertex
// and drops the faces that become degenerate. Returns the number of short edges.
int collapse_short_edges(const TriMesh& m, const MeshTopology& topo, double tol, TriMesh* out,
                         int* merged, int* removed_faces) {
  std::vector<int> parent(m.V.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  int short_edges = 0;
  for (const auto& e : topo.edges) {
    if ((m.V[e.v0] - m.V[e.v1]).norm() > tol) continue;
    ++short_edges;
    const int a = find(e.v0), b = find(e.v1);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
  *merged = 0;
  *removed_faces = 0;
  if (short_edges == 0) return 0;
  for (size_t v = 0; v < m.V.size(); ++v) *merged += find(static_cast<int>(v)) != int(v);
  TriMesh c;
  c.V = m.V;
  for (const auto& f : m.F) {
    const std::array<int, 3> g = {find(f[0]), find(f[1]), find(f[2])};
    if (g[0] == g[1] || g[1] == g[2] || g[2] == g[0]) {
      ++*removed_faces;
      continue;
    }
    c.F.push_back(g);
  }
  *out = subset(c, std::vector<char>(c.F.size(), 1), nullptr);
  return short_edges;
}

// Splits every interior edge whose endpoints both lie on an open boundary at its midpoint; each
// face is re-triangulated by how many of its edges were split (1 -> 2 faces, 2 -> 3, 3 -> 4).
// Returns the number of split edges.
int split_chords(const MeshTopology& topo, TriMesh* m) {
  std::vector<char> on_boundary(m->V.size(), 0);
  for (int e : topo.boundary_edges)
    on_boundary[topo.edges[e].v0] = on_boundary[topo.edges[e].v1] = 1;
  std::vector<int> mid(topo.edges.size(), -1);
  int count = 0;
  for (size_t e = 0; e < topo.edges.size(); ++e) {
    const auto& E = topo.edges[e];
    if (E.num_faces != 2 || !on_boundary[E.v0] || !on_boundary[E.v1]) continue;
    mid[e] = static_cast<int>(m->V.size());
    m->V.push_back(0.5 * (m->V[E.v0] + m->V[E.v1]));
    ++count;
  }
  if (count == 0) return 0;
  std::vector<std::array<int, 3>> F;
  F.reserve(m->F.size() + 2 * count);
  for (size_t f = 0; f < m->F.size(); ++f) {
    const auto& t = m->F[f];
    // s[i]: midpoint on edge (t[i], t[i+1]) or -1; face_edge[f][c] is the edge opposite corner c.
    int s[3];
    for (int i = 0; i < 3; ++i) s[i] = mid[topo.face_edge[f][(i + 2) % 3]];
    const int n = (s[0] >= 0) + (s[1] >= 0) + (s[2] >= 0);
    if (n == 0) {
      F.push_back(t);
    } else if (n == 3) {
      F.push_back({t[0], s[0], s[2]});
      F.push_back({t[1], s[1], s[0]});
      F.push_back({t[2], s[2], s[1]});
      F.push_back({s[0], s[1], s[2]});
    } else {
      // Rotate so that edge (a, b) is split; with two splits, (b, c) is the other one.
      int r = 0;
      while (!(s[r] >= 0 && (n == 1 || s[(r + 1) % 3] >= 0))) ++r;
      const int a = t[r], b = t[(r + 1) % 3], c = t[(r + 2) % 3];
      const int mab = s[r], mbc = s[(r + 1) % 3];
      if (n == 1) {
        F.push_back({a, mab, c});
        F.push_back({mab, b, c});
      } else {
        F.push_back({a, mab, c});
        F.push_back({mab, b, mbc});
        F.push_back({mab, mbc, c});
      }
    }
  }
  m->F = std::move(F);
  return count;
}

std::string join_sizes(const std::vector<int>& v, size_t max_items) {
  std::ostringstream s;
  for (size_t i = 0; i < v.size() && i < max_items; ++i) s << (i ? ", " : "") << v[i];
  if (v.size() > max_items) s << ", ...";
  return s.str();
}

}  // namespace

std::string ValidationReport::summary(const std::string& name) const {
  std::ostringstream s;
  s << name << ": V=" << vertices << " F=" << faces;
  if (genus >= 0) s << " genus " << genus;
  for (const auto& e : errors) s << "; error: " << e;
  for (const auto& w : warnings) s << "; warning: " << w;
  return s.str();
}

Status validate_mesh(const TriMesh& mesh, const std::string& name, const ValidationOptions& options,
                     TriMesh* out, ValidationReport* report_out) {
  ValidationReport local;
  ValidationReport& r = report_out ? *report_out : local;
  r = ValidationReport();
  r.vertices = static_cast<int>(mesh.V.size());
  r.faces = static_cast<int>(mesh.F.size());
  auto fail = [&]() {
    std::string msg = name + ": invalid mesh";
    for (size_t i = 0; i < r.errors.size(); ++i) msg += (i ? "; " : ": ") + r.errors[i];
    return Status(StatusCode::kBadMesh, msg);
  };

  if (mesh.V.empty() || mesh.F.empty()) {
    r.errors.push_back(std::string("empty mesh (") + (mesh.V.empty() ? "no vertices" : "no faces") +
                       ")");
    return fail();
  }
  // Beyond kMaxCoordinate the frame's extent (a float in the file) and the encoder's float
  // geometry lose the mesh: refused, naming the first such vertex, instead of coded wrong.
  constexpr double kMaxCoordinate = 1e15;
  int far_vertices = 0, first_far = -1;
  for (size_t i = 0; i < mesh.V.size(); ++i) {
    const auto& p = mesh.V[i];
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) {
      ++r.nonfinite_vertices;
    } else if (std::fabs(p[0]) > kMaxCoordinate || std::fabs(p[1]) > kMaxCoordinate ||
               std::fabs(p[2]) > kMaxCoordinate) {
      if (first_far < 0) first_far = int(i);
      ++far_vertices;
    }
  }
  if (far_vertices) {
    const auto& p = mesh.V[first_far];
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "%d vertices with a coordinate beyond +-1e15 (vertex %d: %g %g %g); rescale "
                  "the mesh",
                  far_vertices, first_far, p[0], p[1], p[2]);
    r.errors.push_back(buf);
  }
  for (const auto& f : mesh.F) {
    for (int v : f) {
      if (v < 0 || v >= r.vertices) {
        ++r.bad_indices;
        break;
      }
    }
  }
  if (r.nonfinite_vertices) {
    r.errors.push_back(std::to_string(r.nonfinite_vertices) + " vertices with NaN/inf coordinates");
  }
  if (r.bad_indices) {
    r.errors.push_back(std::to_string(r.bad_indices) + " faces with out-of-range vertex indices");
  }
  if (!r.errors.empty()) return fail();

  // Pass 1: face-level defects on the input.
  MeshTopology topo;
  GIV_RETURN_IF_ERROR(build_topology(mesh, &topo));
  r.degenerate_faces = static_cast<int>(topo.degenerate_faces.size());
  r.duplicate_faces = static_cast<int>(topo.duplicate_faces.size());
  r.isolated_vertices = static_cast<int>(topo.isolated_vertices.size());
  std::vector<char> keep(mesh.F.size(), 1);
  if (r.degenerate_faces || r.duplicate_faces) {
    const std::string what = std::to_string(r.degenerate_faces) +
                             " degenerate faces (repeated vertex), " +
                             std::to_string(r.duplicate_faces) + " duplicate faces";
    if (!options.drop_degenerate_faces) {
      r.errors.push_back(what);
    } else {
      r.warnings.push_back(what + " removed");
      for (int f : topo.degenerate_faces) keep[f] = 0;
      for (int f : topo.duplicate_faces) keep[f] = 0;
    }
  }
  if (r.isolated_vertices) {
    r.warnings.push_back(std::to_string(r.isolated_vertices) + " unreferenced vertices removed");
  }
  TriMesh clean = subset(mesh, keep, nullptr);
  if (clean.F.empty()) {
    r.errors.push_back("empty mesh after removing degenerate faces");
    return fail();
  }
  if (clean.F.size() != mesh.F.size() || clean.V.size() != mesh.V.size()) {
    GIV_RETURN_IF_ERROR(build_topology(clean, &topo));
  }

  // Pass 2: components; optionally keep the largest.
  for (const auto& c : topo.components) r.component_faces.push_back(c.num_faces);
  std::sort(r.component_faces.begin(), r.component_faces.end(), std::greater<int>());
  if (topo.components.size() > 1) {
    const std::string what = std::to_string(topo.components.size()) +
                             " components (faces: " + join_sizes(r.component_faces, 8) + ")";
    if (!options.keep_largest_component) {
      r.errors.push_back(what);
    } else {
      int best = 0;
      for (size_t c = 1; c < topo.components.size(); ++c) {
        if (topo.components[c].num_faces > topo.components[best].num_faces)
          best = static_cast<int>(c);
      }
      std::vector<char> k(clean.F.size(), 0);
      for (size_t f = 0; f < clean.F.size(); ++f) k[f] = topo.face_component[f] == best;
      r.dropped_components = static_cast<int>(topo.components.size()) - 1;
      r.dropped_faces = static_cast<int>(clean.F.size()) - topo.components[best].num_faces;
      clean = subset(clean, k, &r.dropped_vertices);
      r.warnings.push_back(what + ": kept the largest, dropped " +
                           std::to_string(r.dropped_components) + " components (" +
                           std::to_string(r.dropped_faces) + " faces, " +
                           std::to_string(r.dropped_vertices) + " vertices)");
      GIV_RETURN_IF_ERROR(build_topology(clean, &topo));
    }
  }

  // Pass 3: zero-length edges (coincident vertices joined by an edge; tvmc-pent frame 0 has 237,
  // leaving 23 vertices with no incident area) are collapsed when that keeps the topology.
  {
    const double diag = bbox_diagonal(clean);
    TriMesh collapsed;
    r.zero_edges = collapse_short_edges(clean, topo, options.zero_edge_tolerance * diag, &collapsed,
                                        &r.merged_vertices, &r.collapsed_faces);
    if (r.zero_edges > 0) {
      MeshTopology ct;
      GIV_RETURN_IF_ERROR(build_topology(collapsed, &ct));
      const std::string what = std::to_string(r.zero_edges) + " zero-length edges";
      if (!collapsed.F.empty() && shape_of(ct) == shape_of(topo)) {
        r.warnings.push_back(what + " collapsed (" + std::to_string(r.merged_vertices) +
                             " vertices merged, " + std::to_string(r.collapsed_faces) +
                             " faces removed)");
        clean = std::move(collapsed);
        topo = std::move(ct);
      } else {
        r.errors.push_back(what +
                           " (coincident vertices) that cannot be collapsed without "
                           "changing the topology");
      }
    }
  }

  if (options.split_open_chords && !topo.boundary_edges.empty() && topo.is_manifold()) {
    r.split_chords = split_chords(topo, &clean);
    if (r.split_chords > 0) {
      r.warnings.push_back(std::to_string(r.split_chords) +
                           " interior edges between boundary vertices split");
      GIV_RETURN_IF_ERROR(build_topology(clean, &topo));
    }
  }

  // Pass 4: manifoldness and boundaries of what is left.
  r.nonmanifold_edges = static_cast<int>(topo.nonmanifold_edges.size());
  r.nonmanifold_vertices = static_cast<int>(topo.nonmanifold_vertices.size());
  r.inconsistent_edges = static_cast<int>(topo.inconsistent_edges.size());
  r.zero_area_faces = static_cast<int>(topo.zero_area_faces.size());
  r.boundary_edges = static_cast<int>(topo.boundary_edges.size());
  r.boundary_loops = static_cast<int>(topo.boundary_loops.size());
  if (r.nonmanifold_edges) {
    r.errors.push_back(std::to_string(r.nonmanifold_edges) + " non-manifold edges (> 2 faces)");
  }
  if (r.nonmanifold_vertices) {
    r.errors.push_back(std::to_string(r.nonmanifold_vertices) + " non-manifold vertices");
  }
  if (r.inconsistent_edges) {
    r.errors.push_back(std::to_string(r.inconsistent_edges) +
                       " edges with inconsistent face orientation");
  }
  if (r.zero_area_faces) {
    r.warnings.push_back(std::to_string(r.zero_area_faces) + " zero-area faces");
  }
  if (r.boundary_loops) {
    const std::string what = "open: " + std::to_string(r.boundary_loops) + " boundary loops (" +
                             std::to_string(r.boundary_edges) + " boundary edges)";
    (options.allow_open ? r.warnings : r.errors).push_back(what);
  }
  r.euler = topo.euler();
  r.genus = topo.genus();
  if (!r.errors.empty()) return fail();
  if (out) *out = std::move(clean);
  return Status::ok();
}

}  // namespace giv::enc
