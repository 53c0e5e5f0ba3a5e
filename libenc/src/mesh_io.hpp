// Mesh file input/output for the encoder and tools.
// Reading goes through OpenMesh (OBJ, PLY ascii/binary, OFF, STL; polygons are triangulated by
// OpenMesh). Writing uses small local writers: binary little-endian PLY (default) and OBJ.
// Every error message names the file.
#ifndef GIV_ENC_MESH_IO_HPP
#define GIV_ENC_MESH_IO_HPP

#include <string>

#include "mesh.hpp"
#include "giv/status.hpp"

namespace giv::enc {

// Reads `path` into `*out` (replaced). Errors: kIoError (missing, unreadable), kBadMesh (not a
// mesh in a known format, no vertices or no faces).
Status read_mesh(const std::string& path, TriMesh* out);

struct MeshWriteOptions {
  // PLY only: store coordinates as float64 instead of float32 (float32 is what the data sets use).
  bool double_precision = false;
};

// Writes by extension: ".obj" (case-insensitive) -> OBJ, anything else -> binary little-endian PLY.
Status write_mesh(const TriMesh& mesh, const std::string& path,
                  const MeshWriteOptions& options = {});
Status write_ply(const TriMesh& mesh, const std::string& path,
                 const MeshWriteOptions& options = {});
// OBJ with 9 significant digits (float32 values round-trip exactly).
Status write_obj(const TriMesh& mesh, const std::string& path);

}  // namespace giv::enc

#endif  // GIV_ENC_MESH_IO_HPP
