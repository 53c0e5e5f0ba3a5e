// Cutting a mesh open along its cut graph (corner-table rewrite), the labelled boundary walk of the
// resulting disk, and the small amount of surgery the square map needs (edge splits).
#ifndef GIV_ENC_CUT_OPEN_HPP
#define GIV_ENC_CUT_OPEN_HPP

#include <Eigen/Core>
#include <array>
#include <unordered_map>
#include <utility>
#include <vector>

#include "cut_graph.hpp"
#include "mesh.hpp"
#include "giv/status.hpp"

namespace giv::enc {

// The cut disk. Vertices [0, V) keep their original ids (the first wedge of every vertex keeps the
// id); copies made by the cut and vertices inserted later are appended.
struct CutMesh {
  std::vector<Eigen::Vector3d> V;
  std::vector<std::array<int, 3>> F;
  std::vector<int> orig;  // original mesh vertex of each vertex, -1 for inserted vertices
  // Inserted vertex v lies at (1 - split_t[v]) * V[a] + split_t[v] * V[b] with {a, b} =
  // split_from[v], both lower than v (CutMeshEditor::split_edge fills them; unused entries of
  // copied vertices are {-1, -1}). Every vertex is thus linear in the original ones: a later
  // frame with the same faces places it at the same point of its surface (HeldMap).
  std::vector<std::array<int, 2>> split_from;
  std::vector<double> split_t;
};

// One run of the boundary loop along one cut path, in walk order (face orientation, so the disk
// interior is on the left). verts[0] and verts.back() are copies of the segment's start and end
// nodes; frac[i] is the arclength fraction of verts[i] along the path's canonical direction (start
// node -> end node), so it decreases along a reversed segment.
struct BoundarySegment {
  int path = -1;
  bool reversed = false;
  std::vector<int> verts;
  std::vector<double> frac;
};

struct CutOpenResult {
  CutMesh mesh;
  std::vector<BoundarySegment> segments;  // the whole loop, starting at corner 0 (see cut_open)
  std::vector<double> path_length;        // 3D length of each path
  int cut_edges = 0;                      // |E_C| over non-hole paths
  int added_vertices = 0;                 // V' - V
};

// Cuts `mesh` open along the non-hole paths of `cut` (hole-boundary paths are already boundary and
// get no mate) and walks the single boundary loop of the disk. The walk starts at the copy of path
// 0's start node where the forward mate of path 0 begins, so that corner 0 of the square is
// semantically fixed. Errors: kInvalidArgument for a cut graph that does not match the mesh or does
// not open it to one disk, kBadMesh for non-manifold or inconsistently oriented input.
Status cut_open(const TriMesh& mesh, const CutGraph& cut, CutOpenResult* out);

// Local surgery on a CutMesh: splits edges while keeping the face orientation.
class CutMeshEditor {
 public:
  explicit CutMeshEditor(CutMesh* mesh);
  // Inserts a vertex at `pos` on edge (a, b) and splits each face containing the edge in two.
  // Returns the new vertex id, or -1 if (a, b) is not an edge. `opposite` (optional) receives the
  // third vertex of each split face.
  int split_edge(int a, int b, const Eigen::Vector3d& pos, std::vector<int>* opposite = nullptr);
  // Number of faces containing edge (a, b).
  int edge_face_count(int a, int b) const;

 private:
  std::vector<int>& faces_of(int v);

  CutMesh* m_;
  // Faces around each vertex: CSR as built, copied out to `touched_` once a vertex is edited.
  std::vector<int> begin_, face_;
  std::unordered_map<int, std::vector<int>> touched_;
};

// Splits, at its midpoint, every interior edge whose two endpoints are both boundary vertices
// (`on_boundary[v]`). This removes ears (faces with three boundary vertices), which a fixed convex
// boundary map would flatten to zero area, and chords, which would squash whatever lies between
// them and the boundary. New vertices are interior. Returns the number of splits.
int split_boundary_chords(CutMesh* mesh, const std::vector<char>& on_boundary);

}  // namespace giv::enc

#endif  // GIV_ENC_CUT_OPEN_HPP
