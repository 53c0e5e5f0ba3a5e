// Unsigned distance from points to a triangle mesh surface (an AABB tree over the faces), and the
// symmetric vertex-to-surface distance between two meshes used by `giv compare` and the demo.
#ifndef GIV_TOOLS_DISTANCE_HPP
#define GIV_TOOLS_DISTANCE_HPP

#include <algorithm>
#include <vector>

#include "../libenc/src/mesh.hpp"

namespace giv::cli {

class SurfaceDistance {
 public:
  explicit SurfaceDistance(const enc::TriMesh& mesh);
  // Distance from p to the closest point of any face (infinite for a mesh without faces).
  double operator()(const Eigen::Vector3d& p) const;

 private:
  struct Node {
    Eigen::Vector3d lo, hi;
    int left = -1, right = -1;  // children, or -1 for a leaf
    int begin = 0, end = 0;     // leaf: range in faces_
  };
  int build(int begin, int end);
  const enc::TriMesh& mesh_;
  std::vector<int> faces_;
  std::vector<Node> nodes_;
};

struct MeshDistance {
  double sum_sq = 0;  // sum of squared vertex-to-surface distances, both directions
  long samples = 0;   // vertices measured
  double max = 0;     // largest of them: the (vertex-sampled) Hausdorff distance
  void add(const MeshDistance& o) {
    sum_sq += o.sum_sq, samples += o.samples;
    max = std::max(max, o.max);
  }
  double rms() const;
};

// Every vertex of a to the surface of b and every vertex of b to the surface of a.
MeshDistance symmetric_distance(const enc::TriMesh& a, const enc::TriMesh& b);
double bbox_diagonal(const enc::TriMesh& m);

}  // namespace giv::cli

#endif  // GIV_TOOLS_DISTANCE_HPP
