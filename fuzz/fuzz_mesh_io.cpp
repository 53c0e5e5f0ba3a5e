// Fuzz target: the encoder's mesh readers as `giv encode` runs them (OBJ, PLY, OFF, STL through
// enc::read_mesh, then the validation every frame goes through). Input: format u8 | file bytes.
// A reader must return a Status for any file: never crash, never allocate for what the file
// does not hold (a header claiming 4e9 vertices), never accept non-finite coordinates.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>

#include "giv/mesh.hpp"
#include "mesh_io.hpp"
#include "mesh_validate.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  static const char* const kExt[] = {"obj", "ply", "off", "stl"};
  const std::string path =
      "/tmp/giv_fuzz_mesh_" + std::to_string(::getpid()) + "." + kExt[data[0] % 4];
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) return 0;
  std::fwrite(data + 1, 1, size - 1, f);
  std::fclose(f);
  giv::enc::TriMesh mesh;
  const giv::Status st = giv::enc::read_mesh(path, &mesh);
  std::remove(path.c_str());
  if (!st.is_ok()) return 0;
  giv::enc::TriMesh clean;
  giv::enc::ValidationOptions o;
  const giv::Status v = giv::enc::validate_mesh(mesh, path, o, &clean, nullptr);
  if (v.is_ok())
    for (const auto& p : clean.V)
      if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) __builtin_trap();
  return 0;
}
