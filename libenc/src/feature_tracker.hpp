// Per-frame shape features and their tracking over time (seed paper Sec. 3.1 / step 1 of the
// temporal construction): extremities = persistent maxima of mu_n, centre = minimum of mu (first
// frame) then the vertex geodesically consistent with the previous centre (METHOD.md 2.2 (b)).
// Extremities are matched to the previous frame with the Hungarian algorithm on signature +
// 3D-position costs, padded with dummies so features can appear and vanish; ids are stable.
#ifndef GIV_ENC_FEATURE_TRACKER_HPP
#define GIV_ENC_FEATURE_TRACKER_HPP

#include <Eigen/Core>
#include <vector>

#include "geodesic.hpp"
#include "geodesic_integral.hpp"
#include "mesh.hpp"
#include "mesh_topology.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct Feature {
  int id = -1;  // stable over time: 0 is the centre, extremities get 1, 2, ... in order of birth
  int vertex = -1;  // mesh vertex of this frame
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double mu_n = 0;
  double persistence = 0;  // of the maximum (extremity) / minimum (centre) of mu_n
};

struct FeatureFrame {
  Feature centre;
  std::vector<Feature> extremities;  // sorted by id
  // dist[0] = distance field from the centre, dist[1 + k] from extremities[k], divided by
  // `scale` (= sqrt(area)) so they are comparable across frames.
  std::vector<std::vector<double>> dist;
  double scale = 1;
  bool heat = false;  // dist fields from the heat method (else edge-graph Dijkstra)
  int appeared = 0;   // extremities with no match in the previous frame
  int vanished = 0;   // previous extremities with no match now
  bool first = true;  // no previous frame was used
};

struct FeatureOptions {
  double persistence = 0.05;  // tau on the mu_n scale
  // Temporal hysteresis: an extremity matched to a previous one survives down to
  // persistence * keep_ratio.
  double keep_ratio = 0.5;
  // ... and an unmatched one is born only from persistence * birth_ratio up (not in the first
  // frame): pcow's weak extremities (0.05-0.09) were born and lost again and again (128 tier qp 32:
  // 53 layouts instead of 73, -18% bytes, Hausdorff mean 0.0181 instead of 0.0230; the Samba
  // sequences have no births after frame 0).
  double birth_ratio = 1.5;
  int max_extremities = 16;
  // A previous extremity with no candidate within this fraction of the bounding-box diagonal
  // continues at the highest local maximum there when that maximum merged into the global one
  // less than persistence * birth_ratio below it (a near-symmetric shape: the corners of
  // tvmc-collision's largest piece, refined, took turns as the global maximum and the cut jumped
  // between them: 96.1 -> 79.9 KB at 128 tier qp 32; the other data sets are byte-identical at
  // 0.2, while 0.1 and 0.05 moved pcow's bytes by -2.5% and +8%). 0 = off.
  double track_radius = 0.2;
  // Geodesic non-maximum suppression radius (fraction of sqrt(area)); 0 disables it.
  double nms_radius = 0.05;
  // Matching cost: |d mu_n| + w_geo * |d g(e, c)| + w_pos * |dx| / bbox diagonal.
  double w_geo = 1.0;
  double w_pos = 1.0;
  double unmatched_cost = 0.3;  // dummy cost (per side)
  // Centre consistency: mean |g(v, e_k) - g_prev(c, e_k)| + w_pos_centre * |dx| / diag
  // + w_mu_centre * (mu_n(v) - min mu_n).
  double w_pos_centre = 0.5;
  double w_mu_centre = 0.5;
  bool temporal = true;  // false: no matching to the previous frame (ids renumbered each frame)
  int threads = 2;
};

class FeatureTracker {
 public:
  explicit FeatureTracker(FeatureOptions options = {}) : opt_(options) {}
  // heat: optional (nullptr or not ready -> Dijkstra distance fields).
  Status track(const TriMesh& mesh, const MeshTopology& topo, const std::vector<double>& edge_len,
               const MuResult& mu, const HeatGeodesic* heat, FeatureFrame* out);
  void reset();
  const FeatureOptions& options() const { return opt_; }

 private:
  FeatureOptions opt_;
  bool have_prev_ = false;
  FeatureFrame prev_;
  double prev_diag_ = 1;
  int next_id_ = 1;
};

// Distance fields from each source (one field per source), Dijkstra or heat, on `threads`.
Status distance_fields(const MeshTopology& topo, const std::vector<double>& edge_len,
                       const HeatGeodesic* heat, const std::vector<int>& sources, int threads,
                       std::vector<std::vector<double>>* out);

}  // namespace giv::enc

#endif  // GIV_ENC_FEATURE_TRACKER_HPP
