#include "mesh_io.hpp"

// OpenMesh's property vectors trip a false -Wmaybe-uninitialized (GCC 12) when inlined here.
#if defined(__GNUC__) && !defined(__clang__)  // clang has no such warning group
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <sys/stat.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>

namespace giv::enc {
namespace {

using OmMesh = OpenMesh::TriMesh_ArrayKernelT<>;

std::string lower_ext(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

// OpenMesh's reader registry and log streams are process-global: serialize reads and keep its
// diagnostics (which name no file) out of our output; our Status carries the message instead.
std::mutex& om_mutex() {
  static std::mutex m;
  return m;
}

struct FileCloser {
  void operator()(FILE* f) const { std::fclose(f); }
};

}  // namespace

Status read_mesh(const std::string& path, TriMesh* out) {
  if (out == nullptr) return Status(StatusCode::kInvalidArgument, "read_mesh: null output");
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    return Status(StatusCode::kIoError, path + ": no such file");
  }
  if (S_ISDIR(st.st_mode)) return Status(StatusCode::kIoError, path + ": is a directory");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) return Status(StatusCode::kIoError, path + ": cannot be opened for reading");
  }
  const std::string ext = lower_ext(path);
  if (ext != "obj" && ext != "ply" && ext != "off" && ext != "stl") {
    return Status(StatusCode::kBadMesh,
                  path + ": not a mesh file (extension must be .obj, .ply, .off or .stl)");
  }
  OmMesh om;
  // OpenMesh's halfedge structure cannot hold non-manifold faces: its importer re-adds each such
  // face on duplicated vertices and marks them. Status lets us find and re-weld them below, so
  // validation sees the file's real connectivity.
  om.request_vertex_status();
  bool ok;
  {
    std::lock_guard<std::mutex> lock(om_mutex());
    OpenMesh::IO::Options opt;
    omerr().disable();
    omlog().disable();
    ok = OpenMesh::IO::read_mesh(om, path, opt);
    omerr().enable();
    omlog().enable();
  }
  if (!ok) {
    return Status(StatusCode::kBadMesh, path + ": not a readable " + ext + " mesh (parse failed)");
  }
  if (om.n_vertices() == 0)
    return Status(StatusCode::kBadMesh, path + ": empty mesh (no vertices)");
  if (om.n_faces() == 0) return Status(StatusCode::kBadMesh, path + ": empty mesh (no faces)");

  TriMesh m;
  // remap[v]: the vertex of the output for OpenMesh vertex v. Duplicates made for non-manifold
  // faces map back to the first unmarked vertex at the same position.
  std::vector<int> remap(om.n_vertices(), -1);
  std::map<std::array<float, 3>, int> position_of_original;
  bool any_marked = false;
  for (const auto vh : om.vertices()) any_marked |= om.status(vh).fixed_nonmanifold();
  for (const auto vh : om.vertices()) {
    if (om.status(vh).fixed_nonmanifold()) continue;
    const auto& p = om.point(vh);
    remap[vh.idx()] = static_cast<int>(m.V.size());
    m.V.emplace_back(p[0], p[1], p[2]);
    if (any_marked)
      position_of_original.emplace(std::array<float, 3>{p[0], p[1], p[2]}, remap[vh.idx()]);
  }
  for (const auto vh : om.vertices()) {
    if (remap[vh.idx()] >= 0) continue;
    const auto& p = om.point(vh);
    const std::array<float, 3> key{p[0], p[1], p[2]};
    auto it = position_of_original.find(key);
    if (it == position_of_original.end()) {
      it = position_of_original.emplace(key, static_cast<int>(m.V.size())).first;
      m.V.emplace_back(p[0], p[1], p[2]);
    }
    remap[vh.idx()] = it->second;
  }
  m.F.reserve(om.n_faces());
  for (const auto fh : om.faces()) {
    std::array<int, 3> f{};
    int k = 0;
    for (const auto vh : om.fv_range(fh)) {
      if (k < 3) f[k] = remap[vh.idx()];
      ++k;
    }
    if (k != 3) return Status(StatusCode::kInternal, path + ": non-triangle face after import");
    m.F.push_back(f);
  }
  *out = std::move(m);
  return Status::ok();
}

Status write_ply(const TriMesh& mesh, const std::string& path, const MeshWriteOptions& options) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) return Status(StatusCode::kIoError, path + ": cannot be opened for writing");
  const char* type = options.double_precision ? "double" : "float";
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment written by giv\n";
  header += "element vertex " + std::to_string(mesh.V.size()) + "\n";
  header +=
      std::string("property ") + type + " x\nproperty " + type + " y\nproperty " + type + " z\n";
  header += "element face " + std::to_string(mesh.F.size()) + "\n";
  header += "property list uchar int vertex_indices\nend_header\n";
  std::vector<unsigned char> buf(header.begin(), header.end());
  const size_t vsize = options.double_precision ? 24 : 12;
  buf.reserve(buf.size() + mesh.V.size() * vsize + mesh.F.size() * 13);
  auto put = [&buf](const void* p, size_t n) {  // host is little-endian (x86-64, aarch64)
    const auto* c = static_cast<const unsigned char*>(p);
    buf.insert(buf.end(), c, c + n);
  };
  for (const auto& v : mesh.V) {
    for (int c = 0; c < 3; ++c) {
      if (options.double_precision) {
        const double d = v[c];
        put(&d, 8);
      } else {
        const float x = static_cast<float>(v[c]);
        put(&x, 4);
      }
    }
  }
  for (const auto& t : mesh.F) {
    const unsigned char n = 3;
    put(&n, 1);
    for (int c = 0; c < 3; ++c) {
      const int32_t i = t[c];
      put(&i, 4);
    }
  }
  if (std::fwrite(buf.data(), 1, buf.size(), f.get()) != buf.size() || std::fflush(f.get()) != 0) {
    return Status(StatusCode::kIoError, path + ": write failed");
  }
  return Status::ok();
}

Status write_obj(const TriMesh& mesh, const std::string& path) {
  std::unique_ptr<FILE, FileCloser> f(std::fopen(path.c_str(), "wb"));
  if (!f) return Status(StatusCode::kIoError, path + ": cannot be opened for writing");
  std::string s;
  s.reserve(mesh.V.size() * 40 + mesh.F.size() * 24);
  char line[128];
  for (const auto& v : mesh.V) {
    const int n = std::snprintf(line, sizeof line, "v %.9g %.9g %.9g\n", v[0], v[1], v[2]);
    s.append(line, n);
  }
  for (const auto& t : mesh.F) {
    const int n = std::snprintf(line, sizeof line, "f %d %d %d\n", t[0] + 1, t[1] + 1, t[2] + 1);
    s.append(line, n);
  }
  if (std::fwrite(s.data(), 1, s.size(), f.get()) != s.size() || std::fflush(f.get()) != 0) {
    return Status(StatusCode::kIoError, path + ": write failed");
  }
  return Status::ok();
}

Status write_mesh(const TriMesh& mesh, const std::string& path, const MeshWriteOptions& options) {
  if (lower_ext(path) == "obj") return write_obj(mesh, path);
  return write_ply(mesh, path, options);
}

}  // namespace giv::enc
