// Indexed triangle mesh used throughout the encoder pipeline.
#ifndef GIV_ENC_MESH_HPP
#define GIV_ENC_MESH_HPP

#include <Eigen/Core>
#include <array>
#include <vector>

namespace giv::enc {

struct TriMesh {
  std::vector<Eigen::Vector3d> V;
  std::vector<std::array<int, 3>> F;  // counter-clockwise about the outward normal
};

// Length of the diagonal of the axis-aligned bounding box of all vertices; 0 without vertices.
inline double bbox_diagonal(const TriMesh& m) {
  if (m.V.empty()) return 0;
  Eigen::Vector3d lo = m.V[0], hi = m.V[0];
  for (const auto& p : m.V) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_HPP
