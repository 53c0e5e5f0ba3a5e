// Hilaga's geodesic integral mu(v) = integral over S of g(v, p) dp (seed paper Eq. 1),
// approximated with base vertices: mu(v) = sum_b area(b) * g(v, b), one edge-graph Dijkstra per
// base. Normalized mu_n = (mu - min mu) / max mu is scale invariant (Bespalov's normalization).
#ifndef GIV_ENC_GEODESIC_INTEGRAL_HPP
#define GIV_ENC_GEODESIC_INTEGRAL_HPP

#include <vector>

#include "mesh.hpp"
#include "mesh_topology.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct MuOptions {
  // Base spacing r = sqrt(base_coeff * Area) (Hilaga: 0.005, ~170-300 bases).
  double base_coeff = 0.005;
  // Cap on the number of bases: the spacing grows until at most this many remain. mu only has to
  // rank vertices consistently; 32 bases keep the extremities of a body (see features_test) at a
  // fraction of the cost (each base is one full Dijkstra).
  int max_bases = 32;
  int threads = 2;  // per-base Dijkstras are independent
};

struct MuResult {
  std::vector<double> mu;    // raw integral (length x area units)
  std::vector<double> mu_n;  // (mu - min) / max, in [0, 1)
  std::vector<int> bases;    // base vertices
  std::vector<double> base_area;
  std::vector<double> vertex_area;  // lumped (1/3 of incident face areas)
  double area = 0;                  // total surface area
  double spacing = 0;               // base grid spacing actually used
};

// Bases are picked on a world-aligned voxel grid of the spacing (one per occupied cell: the vertex
// nearest the cell's area-weighted centroid; its weight is the cell's area), so they do not depend
// on vertex order and barely move when the surface is re-meshed. Requires a single connected
// component (unreachable vertices would get a meaningless mu): kBadMesh otherwise.
Status geodesic_integral(const TriMesh& mesh, const MeshTopology& topo,
                         const std::vector<double>& edge_len, const MuOptions& options,
                         MuResult* out);

}  // namespace giv::enc

#endif  // GIV_ENC_GEODESIC_INTEGRAL_HPP
