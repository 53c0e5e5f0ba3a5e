// Helpers on the indexed triangle mesh (giv/mesh.hpp) used throughout the encoder pipeline.
#ifndef GIV_ENC_MESH_HPP
#define GIV_ENC_MESH_HPP

#include "giv/mesh.hpp"

namespace giv::enc {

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
