// Refinement of coarse frames by longest-edge bisection. A split puts a vertex at an edge's
// midpoint and splits the one or two faces on it: the surface, its topology and its orientation
// stay exactly the same, only the cut paths and the map get more vertices to work with.
#ifndef GIV_ENC_MESH_REFINE_HPP
#define GIV_ENC_MESH_REFINE_HPP

#include <array>
#include <vector>

#include "mesh.hpp"

namespace giv::enc {

// Splits the longest edge (ties: the lowest vertex pair) until the mesh has at least
// `min_vertices` vertices. Meshes that already have as many are left alone. The mesh must be
// edge-manifold (each edge in one or two faces), as validate_mesh's output is. Returns the number
// of splits. Deterministic. `midpoint_of` (optional) receives, for each added vertex in order
// (ids from the input's vertex count on), the two vertices whose midpoint it is.
int refine_longest_edges(TriMesh* mesh, int min_vertices,
                         std::vector<std::array<int, 2>>* midpoint_of = nullptr);

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_REFINE_HPP
