// Per-frame input validation: finds the defects the geometry-image pipeline cannot take (or should
// warn about), optionally repairs the benign ones, and reports everything naming the source file.
#ifndef GIV_ENC_MESH_VALIDATE_HPP
#define GIV_ENC_MESH_VALIDATE_HPP

#include <string>
#include <vector>

#include "mesh.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct ValidationOptions {
  // Several components are an error unless this is set; then all but the largest (by face count,
  // ties: the one with the lowest face id) are dropped and reported.
  bool keep_largest_component = false;
  // Faces with a repeated vertex index and exact duplicates (same vertex set) are removed and
  // reported; when false they are errors.
  bool drop_degenerate_faces = true;
  // Open boundaries are accepted (the cut graph treats each loop as a hole); when false they are
  // errors.
  bool allow_open = true;
  // Vertices joined by an edge no longer than this fraction of the bounding-box diagonal are merged
  // (the faces on the edge vanish) when that keeps the topology; otherwise such edges are errors.
  // A zero-length edge gives its faces zero area, so cotangent / mean value weights are infinite.
  double zero_edge_tolerance = 1e-8;
  // On open meshes, interior edges joining two boundary vertices are split at their midpoint (the
  // surface is unchanged). Cut paths may not run through boundary vertices, so without this a
  // strip of faces whose vertices all lie on the boundary separates the mesh for the cut graph.
  bool split_open_chords = true;
};

struct ValidationReport {
  int vertices = 0, faces = 0;  // of the input
  int nonfinite_vertices = 0;   // NaN or infinite coordinates
  int bad_indices = 0;          // face indices outside [0, V)
  int degenerate_faces = 0;     // repeated vertex index
  int duplicate_faces = 0;      // same vertex set as an earlier face
  int zero_area_faces = 0;      // distinct indices, (near) zero area: warning only (after merging)
  int zero_edges = 0;           // edges of (near) zero length in the input (after face removal)
  int merged_vertices = 0;      // vertices merged away by collapsing them
  int collapsed_faces = 0;      // faces that vanished with them
  int split_chords = 0;         // interior edges between two boundary vertices split
  int isolated_vertices = 0;    // referenced by no face (removed in the output)
  int nonmanifold_edges = 0, nonmanifold_vertices = 0, inconsistent_edges = 0;
  int boundary_edges = 0, boundary_loops = 0;
  std::vector<int> component_faces;  // face count per component, largest first
  int genus = -1;                    // of the output mesh; -1 if not one manifold component
  int euler = 0;                     // of the output mesh
  // What keep_largest_component dropped.
  int dropped_components = 0, dropped_faces = 0, dropped_vertices = 0;
  std::vector<std::string> errors;    // fatal defects
  std::vector<std::string> warnings;  // accepted or repaired defects

  bool ok() const { return errors.empty(); }
  // One line: "<name>: V=.. F=.. genus .. ; <errors and warnings>".
  std::string summary(const std::string& name) const;
};

// Validates `mesh`. On success (no fatal defect) writes the cleaned mesh (degenerate/duplicate
// faces and unreferenced vertices removed, other components dropped if asked) to `*out` when
// non-null. Returns kBadMesh naming `name` and every fatal defect otherwise; `*report` (optional)
// is filled in both cases.
Status validate_mesh(const TriMesh& mesh, const std::string& name, const ValidationOptions& options,
                     TriMesh* out, ValidationReport* report = nullptr);

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_VALIDATE_HPP
