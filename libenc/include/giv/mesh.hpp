// The encoder's input mesh: an indexed triangle mesh, one per frame. Vertices are any finite
// 3D points; faces are vertex index triples. The encoder validates every frame (libenc's
// mesh_validate) and names the problem it finds, so a caller may pass a capture's output as is.
#ifndef GIV_MESH_HPP
#define GIV_MESH_HPP

#include <Eigen/Core>
#include <array>
#include <vector>

namespace giv::enc {

struct TriMesh {
  std::vector<Eigen::Vector3d> V;
  std::vector<std::array<int, 3>> F;  // counter-clockwise about the outward normal
};

}  // namespace giv::enc

#endif  // GIV_MESH_HPP
