// Geodesic distances on a triangle mesh.
// - Dijkstra on the edge graph: fast, gives edge paths (parent pointers), biased ~+8% upward
//   (metrication), fine for ranking (mu) and for cut paths which must lie on edges anyway.
// - Heat method (Crane et al. 2013): unbiased to ~1%, used wherever distances are compared
//   across frames with different connectivity. One factorization per frame, then two
//   triangular solves per source set.
#ifndef GIV_ENC_GEODESIC_HPP
#define GIV_ENC_GEODESIC_HPP

#include <Eigen/SparseCholesky>
#include <limits>
#include <memory>
#include <vector>

#include "mesh.hpp"
#include "mesh_topology.hpp"
#include "giv/status.hpp"

namespace giv::enc {

constexpr double kInfDist = std::numeric_limits<double>::infinity();

// Euclidean length of every edge of `topo`.
std::vector<double> edge_lengths(const TriMesh& mesh, const MeshTopology& topo);

struct DijkstraQuery {
  std::vector<int> sources;    // all start at distance 0 (multi-source)
  double max_dist = kInfDist;  // vertices farther than this are left unreached
  const std::vector<char>* blocked_vertex = nullptr;  // never entered (sources exempt)
  const std::vector<char>* blocked_edge = nullptr;    // never traversed
  const std::vector<char>* target = nullptr;          // stop as soon as one of these is settled
  const std::vector<char>* terminal = nullptr;  // may be reached but the search does not continue
                                                // through them (e.g. other features)
  // A* with a consistent lower bound of the remaining distance to the target, times
  // heuristic_scale (e.g. the unblocked edge-graph distance field of a single target). With
  // heuristic set, stop at a target: `dist` is exact only for settled vertices.
  const std::vector<double>* heuristic = nullptr;
  double heuristic_scale = 1.0;
};

struct DijkstraResult {
  std::vector<double> dist;  // kInfDist when unreached
  std::vector<int> parent;   // previous vertex on the shortest path, -1 at sources/unreached
  std::vector<int> settled;  // vertices in settling order (a vertex may repeat on float ties)
  int reached_target = -1;   // the target that stopped the search, or -1
  // Vertices from the source to v (inclusive); empty if v is unreached.
  std::vector<int> path_to(int v) const;
};

// Dijkstra over the edge graph with lengths `len` (indexed like topo.edges). `out` buffers are
// reused when already sized.
void dijkstra(const MeshTopology& topo, const std::vector<double>& len, const DijkstraQuery& q,
              DijkstraResult* out);
// Incremental form: keeps out->dist/parent (must be sized) and lowers them with q.sources as new
// zero-distance seeds; only the region that gets closer is visited. `settled` lists the vertices
// whose distance changed.
void dijkstra_grow(const MeshTopology& topo, const std::vector<double>& len, const DijkstraQuery& q,
                   DijkstraResult* out);

// Heat-method geodesics. init() assembles the cotangent Laplacian L and lumped mass M and factors
// (M + tL) and (L + eps M) with SimplicialLDLT, t = t_scale * h^2 (h = mean edge length).
// Degenerate faces are skipped; vertices without faces get distance kInfDist.
class HeatGeodesic {
 public:
  Status init(const TriMesh& mesh, const MeshTopology& topo, double t_scale = 1.0);
  bool ready() const { return ready_; }
  // Distance from the source set (multi-source: distance to the nearest source, approx.).
  Status distance(const std::vector<int>& sources, std::vector<double>* out) const;
  // Lumped vertex areas (one third of the incident face areas).
  const Eigen::VectorXd& vertex_area() const { return mass_; }
  double total_area() const { return total_area_; }
  double mean_edge() const { return h_; }

 private:
  bool ready_ = false;
  int nv_ = 0;
  double h_ = 0, total_area_ = 0;
  Eigen::VectorXd mass_;
  // Per face: vertex ids, the 3 edge vectors opposite each corner, unit normal, cotangents of the
  // corner angles, area.
  struct FaceData {
    int v[3];
    Eigen::Vector3d e[3];  // e[i] = x[(i+2)%3] - x[(i+1)%3]
    Eigen::Vector3d n;
    double cot[3];
    double area;
  };
  std::vector<FaceData> faces_;
  std::unique_ptr<Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>>> heat_, poisson_;
};

}  // namespace giv::enc

#endif  // GIV_ENC_GEODESIC_HPP
