#include "mesh_validate.hpp"

#include <algorithm>
#include <cmath>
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
  for (const auto& p : mesh.V) {
    if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2]))
      ++r.nonfinite_vertices;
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

  // Pass 3: manifoldness and boundaries of what is left.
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
