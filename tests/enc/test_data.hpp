// Real data for tests: the folder of ../shared/data (GIV_DATA overrides), and reading frames.
// Tests that use it GTEST_SKIP() when the data is absent.
#ifndef GIV_TESTS_ENC_TEST_DATA_HPP
#define GIV_TESTS_ENC_TEST_DATA_HPP

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "mesh.hpp"
#include "mesh_io.hpp"

namespace giv::enc::testdata {

inline std::string data_dir() {
  if (const char* d = std::getenv("GIV_DATA")) return d;
  // Default: ../shared/data relative to the repository (this file is tests/enc/ in it).
  const auto repo = std::filesystem::path(__FILE__).parent_path().parent_path().parent_path();
  return (repo / ".." / "shared" / "data").string();
}

// Frames first .. first + count - 1 of a data folder (frame_NNNN.ply); false if one does not read.
inline bool read_frames(const std::string& dir, int first, int count, std::vector<TriMesh>* out) {
  out->assign(size_t(count), TriMesh());
  for (int t = 0; t < count; ++t) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%04d.ply", first + t);
    if (!read_mesh(dir + name, &(*out)[size_t(t)]).is_ok()) return false;
  }
  return true;
}

}  // namespace giv::enc::testdata

#endif  // GIV_TESTS_ENC_TEST_DATA_HPP
