// Minimal, permissive triangle-mesh reader for the metrics tool: PLY (ascii, binary little/big
// endian; any scalar types; x,y,z from the vertex element, the first list of the face element)
// and OBJ (v / f, polygons fanned). Faces are kept as stored — no manifold repair — so that every
// codec's output is measured as it is (OpenMesh would drop non-manifold faces).
#ifndef GIV_METRICS_MESH_READ_HPP
#define GIV_METRICS_MESH_READ_HPP

#include <string>

#include "mesh_metrics.hpp"

namespace giv::metrics {

// Returns false and sets *error on failure.
bool read_mesh(const std::string& path, Mesh* out, std::string* error);

}  // namespace giv::metrics

#endif  // GIV_METRICS_MESH_READ_HPP
