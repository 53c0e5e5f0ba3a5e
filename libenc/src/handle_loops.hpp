// Handle loops for genus > 0 by tree-cotree (Eppstein 2003; Erickson-Whittlesey greedy system of
// loops): T = shortest-path tree from the basepoint, C* = maximum spanning tree of the dual over
// the edges not in T (weight = loop length through the edge); each of the 2g edges in neither
// gives the loop path_T(root, u) + (u, v) + path_T(v, root). Open boundaries are closed virtually
// (one dual node per hole) so only the 2g handle loops come out; boundary edges are never used.
#ifndef GIV_ENC_HANDLE_LOOPS_HPP
#define GIV_ENC_HANDLE_LOOPS_HPP

#include <vector>

#include "geodesic.hpp"
#include "mesh.hpp"
#include "mesh_topology.hpp"
#include "giv/status.hpp"

namespace giv::enc {

// loops[k] is a closed vertex sequence root, ..., root (first == last). `tree` must be a Dijkstra
// result from `root` over the interior edges (boundary edges blocked, boundary vertices best made
// terminal so no tree path runs through them). Loops avoid boundary vertices whenever the
// topology allows. Sorted by length.
Status handle_loops(const MeshTopology& topo, const std::vector<double>& edge_len, int root,
                    const DijkstraResult& tree, std::vector<std::vector<int>>* loops);

// Removes, repeatedly, cut vertices of degree 1 that are not in `keep`. cut_edge is a per-edge
// flag, updated in place.
void prune_cut(const MeshTopology& topo, const std::vector<char>& keep,
               std::vector<char>* cut_edge);

}  // namespace giv::enc

#endif  // GIV_ENC_HANDLE_LOOPS_HPP
