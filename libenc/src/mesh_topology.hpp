// Combinatorial topology of an indexed triangle mesh: unique edges with their incident faces,
// corner-table face adjacency, vertex one-rings, boundary loops, components, Euler characteristic,
// genus and the usual defects (non-manifold edges/vertices, duplicate and degenerate faces).
// Built once per frame; everything is index based so callers (validation, geodesics, cut-open)
// can share it without copying the mesh.
#ifndef GIV_ENC_MESH_TOPOLOGY_HPP
#define GIV_ENC_MESH_TOPOLOGY_HPP

#include <array>
#include <vector>

#include "mesh.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct MeshTopology {
  struct Edge {
    int v0 = -1, v1 = -1;  // v0 < v1
    int f0 = -1, f1 = -1;  // first two incident faces (-1 if absent)
    int num_faces = 0;     // 1 boundary, 2 interior, > 2 non-manifold
  };
  // One connected component (faces joined through shared edges, any number of faces per edge).
  struct Component {
    int num_vertices = 0, num_edges = 0, num_faces = 0;
    int num_boundary_loops = 0;
    int euler = 0;         // V - E + F
    int genus = 0;         // (2 - euler - boundary loops) / 2; meaningful only if `manifold`
    bool manifold = true;  // no non-manifold edge/vertex and consistent orientation in it
  };

  int num_vertices = 0;  // == mesh.V.size() (including unreferenced vertices)
  std::vector<Edge> edges;

  // Corner table: for face f and corner i (vertex F[f][i]), the edge opposite that corner is
  // (F[f][(i+1)%3], F[f][(i+2)%3]). face_edge[f][i] is its edge id and face_adj[f][i] the face on
  // the other side (-1 on a boundary, a non-manifold edge, or for a degenerate face).
  std::vector<std::array<int, 3>> face_edge;
  std::vector<std::array<int, 3>> face_adj;

  // Vertex one-rings in CSR form, neighbours sorted by vertex id (not in angular order: the mesh
  // may be non-manifold). Neighbours of v: ring_vertex[ring_begin[v] .. ring_begin[v+1]), and the
  // edge to each of them in ring_edge at the same position.
  std::vector<int> ring_begin, ring_vertex, ring_edge;
  // Incident faces per vertex (CSR, ascending face id); degenerate faces excluded.
  std::vector<int> vf_begin, vf_face;

  std::vector<int> boundary_edges;  // edges with exactly one face
  // Ordered boundary loops: vertex sequences following the face orientation (interior on the left),
  // the first vertex is not repeated at the end. boundary_loop_edges[k][i] joins vertex i and i+1.
  std::vector<std::vector<int>> boundary_loops;
  std::vector<std::vector<int>> boundary_loop_edges;

  std::vector<int> face_component;  // component id per face (-1 for degenerate faces)
  std::vector<Component> components;

  std::vector<int> nonmanifold_edges;     // > 2 incident faces
  std::vector<int> nonmanifold_vertices;  // incident faces form more than one fan (or touch a
                                          // non-manifold edge)
  std::vector<int> inconsistent_edges;    // two faces traverse the edge in the same direction
  std::vector<int> duplicate_faces;       // same vertex set as an earlier face (later ones listed)
  std::vector<int> degenerate_faces;      // repeated vertex index (excluded from edges)
  std::vector<int> zero_area_faces;       // distinct indices but area <= 1e-14 * bbox diagonal^2
  std::vector<int> isolated_vertices;     // referenced by no (non-degenerate) face

  int euler() const;  // V - E + F over referenced vertices and non-degenerate faces
  // Genus of a single closed-or-open manifold component mesh, -1 if the mesh is not one
  // connected manifold component.
  int genus() const;
  bool is_manifold() const {
    return nonmanifold_edges.empty() && nonmanifold_vertices.empty() && inconsistent_edges.empty();
  }
  bool is_closed() const { return boundary_edges.empty(); }

  int degree(int v) const { return ring_begin[v + 1] - ring_begin[v]; }
  // Edge id joining a and b, or -1. O(log degree).
  int find_edge(int a, int b) const;
  // The vertex of edge e that is not v.
  int other(int e, int v) const { return edges[e].v0 == v ? edges[e].v1 : edges[e].v0; }
};

// Builds the topology. Fails (kBadMesh) only on out-of-range face indices or non-finite
// coordinates; all other defects are reported in the structure for the caller to judge.
Status build_topology(const TriMesh& mesh, MeshTopology* out);

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_TOPOLOGY_HPP
