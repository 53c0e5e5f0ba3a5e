// Input conditioning: turns a capture's triangle soup into a manifold, consistently oriented mesh
// without moving the surface. Runs before validation (mesh_validate), on by default; every step is
// counted so that nothing changes the mesh silently. A mesh that is already manifold, consistently
// oriented and has no coincident boundary vertices comes out unchanged (same vertices, same faces,
// same order), so clean inputs encode exactly as without it.
#ifndef GIV_ENC_MESH_CONDITION_HPP
#define GIV_ENC_MESH_CONDITION_HPP

#include <string>

#include "giv/status.hpp"
#include "mesh.hpp"

namespace giv::enc {

struct ConditionOptions {
  // Boundary vertices at the same position (or within weld_tolerance of the bounding-box diagonal)
  // are merged: texture atlases duplicate the vertices of their seams, so an atlased capture comes
  // as islands. Interior vertices are never welded (that would pinch the surface).
  bool weld = true;
  double weld_tolerance = 0;  // fraction of the diagonal; 0 = exact coincidence only
  // Edges with more than two faces keep two of them (the first two by face order) and the others
  // are detached along it; vertices whose faces form several fans get one copy per fan.
  bool split_nonmanifold = true;
  // Faces are flipped to agree with their neighbours (the majority of each component keeps its
  // orientation); a non-orientable component is cut open where the orientation conflicts.
  bool orient = true;
};

struct ConditionReport {
  int welded_vertices = 0;   // boundary vertices merged into a coincident one
  int degenerate_faces = 0;  // faces with a repeated vertex after welding (removed)
  int duplicate_faces = 0;   // faces with the vertex set of an earlier face after welding (removed)
  int nonmanifold_edges = 0;  // edges with more than two faces (extra faces detached)
  int split_vertices = 0;     // vertex copies added so that every vertex has one fan
  int flipped_faces = 0;      // faces reoriented
  int orientation_cuts = 0;   // edges cut open because their component is not orientable

  bool changed() const {
    return welded_vertices || degenerate_faces || duplicate_faces || nonmanifold_edges ||
           split_vertices || flipped_faces || orientation_cuts;
  }
  // "welded 999 seam vertices, ..." or "" when nothing changed.
  std::string summary() const;
  void add(const ConditionReport& o);
};

// Conditions `in` into `*out` (may not alias). Vertex indices must be valid and coordinates finite
// (validation reports those); otherwise returns kBadMesh naming `name`.
Status condition_mesh(const TriMesh& in, const std::string& name, const ConditionOptions& options,
                      TriMesh* out, ConditionReport* report);

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_CONDITION_HPP
