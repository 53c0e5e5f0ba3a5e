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

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_HPP
