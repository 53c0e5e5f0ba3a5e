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
#include <cstdlib>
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

// Checks OpenMesh does not make on its own, before it reads the file: an OBJ's coordinates are
// finite numbers and its faces name vertices the file has (OpenMesh drops such a face silently);
// the element counts of a PLY or OFF header fit the file's size (a header claiming 4e9 vertices
// would otherwise allocate for them). The message names the file and, for OBJ, the line.
Status prescan(const std::string& path, const std::string& ext, uint64_t file_bytes) {
  auto bad = [&](const std::string& what) {
    return Status(StatusCode::kBadMesh, path + ": " + what);
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status(StatusCode::kIoError, path + ": cannot be opened for reading");
  std::string line;
  if (ext == "obj") {
    long long vertices = 0;
    while (std::getline(in, line))
      if (line.size() > 1 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) ++vertices;
    in.clear();
    in.seekg(0);
    long long seen = 0, number = 0;
    while (std::getline(in, line)) {
      ++number;
      const std::string at = path + ":" + std::to_string(number) + ": ";
      // A NUL hides the rest of the line from this scan but not from OpenMesh's reader.
      if (line.find('\0') != std::string::npos)
        return Status(StatusCode::kBadMesh, at + "NUL byte in a text OBJ file");
      // OpenMesh's reader skips leading blanks before the keyword: so does this scan.
      line.erase(0, std::min(line.size(), line.find_first_not_of(" \t\r\v\f")));
      if (line.size() < 2 || (line[1] != ' ' && line[1] != '\t')) continue;
      const char* p = line.c_str() + 2;
      if (line[0] == 'v') {
        ++seen;
        for (int k = 0; k < 3; ++k) {
          char* end = nullptr;
          const double c = std::strtod(p, &end);
          if (end == p)
            return Status(StatusCode::kBadMesh,
                          at + "vertex " + std::to_string(seen) + " has fewer than 3 coordinates");
          if (!std::isfinite(c))
            return Status(StatusCode::kBadMesh,
                          at + "vertex " + std::to_string(seen) + " coordinate '" +
                              std::string(p, size_t(end - p)).substr(p[0] == ' ' ? 1 : 0) +
                              "' is not a finite number");
          p = end;
        }
      } else if (line[0] == 'f') {
        int refs = 0;
        while (*p) {
          while (*p == ' ' || *p == '\t' || *p == '\r') ++p;
          if (!*p) break;
          char* end = nullptr;
          const long long k = std::strtoll(p, &end, 10);
          if (end == p)
            return Status(StatusCode::kBadMesh,
                          at + "face has a vertex reference that is not a number");
          const bool ok = k > 0 ? k <= vertices : (k < 0 && -k <= seen);
          if (!ok)
            return Status(StatusCode::kBadMesh, at + "face names vertex " + std::to_string(k) +
                                                    ", the file has " + std::to_string(vertices) +
                                                    " vertices");
          p = end;
          ++refs;
          while (*p && *p != ' ' && *p != '\t') ++p;  // the /vt/vn part
        }
        if (refs < 3) return Status(StatusCode::kBadMesh, at + "face with fewer than 3 vertices");
      }
    }
    return Status::ok();
  }
  if (ext == "ply") {
    std::getline(in, line);
    bool binary = false;
    struct Element {
      std::string name;
      unsigned long long count = 0;
      uint64_t min_bytes = 0;  // per element
    };
    std::vector<Element> elements;
    auto type_size = [](const std::string& t) -> int {
      if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
      if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
      if (t == "double" || t == "float64") return 8;
      return 4;
    };
    for (int n = 0; n < 10000 && std::getline(in, line); ++n) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      char a[64] = {0}, b[64] = {0}, c[64] = {0};
      const int got = std::sscanf(line.c_str(), "%63s %63s %63s", a, b, c);
      const std::string w = got > 0 ? a : "";
      if (w == "end_header") break;
      if (w == "format") binary = std::string(b) != "ascii";
      if (w == "element" && got >= 3) {
        char* end = nullptr;
        const double count = std::strtod(c, &end);
        if (end == c || !(count >= 0))
          return bad("PLY header: element " + std::string(b) + " count '" + c + "' is not a count");
        if (count > 1e12) return bad("PLY header claims " + std::string(c) + " " + b + " elements");
        elements.push_back({b, static_cast<unsigned long long>(count), 0});
      }
      if (w == "property" && !elements.empty()) {
        // A list costs at least its count byte(s); a scalar its size (ASCII: a digit and a space).
        const uint64_t sz =
            std::string(b) == "list" ? uint64_t(type_size(c)) : uint64_t(type_size(b));
        elements.back().min_bytes += binary ? sz : 2;
      }
    }
    const uint64_t header_end = in.tellg() < 0 ? file_bytes : uint64_t(in.tellg());
    const uint64_t body = file_bytes > header_end ? file_bytes - header_end : 0;
    long double need = 0;
    for (const auto& e : elements) {
      need += static_cast<long double>(e.count) * e.min_bytes;
      if (need > body)
        return bad("PLY header claims " + std::to_string(e.count) + " " + e.name +
                   " elements, more than the file's " + std::to_string(body) +
                   " bytes after the header can hold");
    }
    return Status::ok();
  }
  if (ext == "off") {
    std::getline(in, line);
    while (std::getline(in, line)) {
      if (line.empty() || line[0] == '#' || line.find_first_not_of(" \t\r") == std::string::npos)
        continue;
      double nv = 0, nf = 0;
      if (std::sscanf(line.c_str(), "%lf %lf", &nv, &nf) == 2 &&
          (!(nv >= 0) || !(nf >= 0) || nv * 6 + nf * 8 > double(file_bytes)))
        return bad("OFF header claims " + std::to_string(static_cast<long long>(nv)) +
                   " vertices and " + std::to_string(static_cast<long long>(nf)) +
                   " faces, more than the file's " + std::to_string(file_bytes) + " bytes hold");
      break;
    }
  }
  return Status::ok();
}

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
  GIV_RETURN_IF_ERROR(prescan(path, ext, uint64_t(st.st_size)));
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
