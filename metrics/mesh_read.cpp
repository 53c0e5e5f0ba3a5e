#include "mesh_read.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

namespace giv::metrics {
namespace {

enum class Type { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64, kBad };

Type parse_type(const std::string& s) {
  if (s == "char" || s == "int8") return Type::kI8;
  if (s == "uchar" || s == "uint8") return Type::kU8;
  if (s == "short" || s == "int16") return Type::kI16;
  if (s == "ushort" || s == "uint16") return Type::kU16;
  if (s == "int" || s == "int32") return Type::kI32;
  if (s == "uint" || s == "uint32") return Type::kU32;
  if (s == "float" || s == "float32") return Type::kF32;
  if (s == "double" || s == "float64") return Type::kF64;
  return Type::kBad;
}

int type_size(Type t) {
  switch (t) {
    case Type::kI8:
    case Type::kU8:
      return 1;
    case Type::kI16:
    case Type::kU16:
      return 2;
    case Type::kI32:
    case Type::kU32:
    case Type::kF32:
      return 4;
    case Type::kF64:
      return 8;
    default:
      return 0;
  }
}

struct Property {
  std::string name;
  Type type = Type::kBad;
  bool list = false;
  Type count_type = Type::kBad;
};
struct Element {
  std::string name;
  long count = 0;
  std::vector<Property> props;
};

class Reader {
 public:
  Reader(std::istream& in, int format) : in_(in), format_(format) {}
  bool read(Type t, double* v) {
    if (format_ == 0) return static_cast<bool>(in_ >> *v);
    unsigned char b[8];
    const int n = type_size(t);
    if (!in_.read(reinterpret_cast<char*>(b), n)) return false;
    if (format_ == 2) std::reverse(b, b + n);
    switch (t) {
      case Type::kI8:
        *v = static_cast<int8_t>(b[0]);
        break;
      case Type::kU8:
        *v = b[0];
        break;
      case Type::kI16: {
        int16_t x;
        std::memcpy(&x, b, 2);
        *v = x;
        break;
      }
      case Type::kU16: {
        uint16_t x;
        std::memcpy(&x, b, 2);
        *v = x;
        break;
      }
      case Type::kI32: {
        int32_t x;
        std::memcpy(&x, b, 4);
        *v = x;
        break;
      }
      case Type::kU32: {
        uint32_t x;
        std::memcpy(&x, b, 4);
        *v = x;
        break;
      }
      case Type::kF32: {
        float x;
        std::memcpy(&x, b, 4);
        *v = x;
        break;
      }
      case Type::kF64: {
        double x;
        std::memcpy(&x, b, 8);
        *v = x;
        break;
      }
      default:
        return false;
    }
    return true;
  }

 private:
  std::istream& in_;
  int format_;  // 0 ascii, 1 binary LE, 2 binary BE (host assumed little endian)
};

bool read_ply(std::ifstream& in, Mesh* out, std::string* error) {
  std::string line;
  int format = -1;
  std::vector<Element> elements;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "format") {
      std::string f;
      ls >> f;
      format = f == "ascii"                  ? 0
               : f == "binary_little_endian" ? 1
               : f == "binary_big_endian"    ? 2
                                             : -1;
    } else if (kw == "element") {
      Element e;
      ls >> e.name >> e.count;
      elements.push_back(e);
    } else if (kw == "property" && !elements.empty()) {
      Property p;
      std::string t;
      ls >> t;
      if (t == "list") {
        std::string ct, it;
        ls >> ct >> it >> p.name;
        p.list = true, p.count_type = parse_type(ct), p.type = parse_type(it);
      } else {
        p.type = parse_type(t);
        ls >> p.name;
      }
      if (p.type == Type::kBad || (p.list && p.count_type == Type::kBad)) {
        *error = "unsupported PLY property type in: " + line;
        return false;
      }
      elements.back().props.push_back(p);
    } else if (kw == "end_header") {
      break;
    }
  }
  if (format < 0) {
    *error = "not a PLY file or unknown PLY format";
    return false;
  }
  Reader r(in, format);
  for (const Element& e : elements) {
    if (e.count < 0 || e.count > (1L << 28)) {
      *error = "implausible element count";
      return false;
    }
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    int ix = -1, iy = -1, iz = -1, ilist = -1;
    for (size_t k = 0; k < e.props.size(); ++k) {
      if (e.props[k].name == "x") ix = static_cast<int>(k);
      if (e.props[k].name == "y") iy = static_cast<int>(k);
      if (e.props[k].name == "z") iz = static_cast<int>(k);
      if (e.props[k].list && ilist < 0) ilist = static_cast<int>(k);
    }
    for (long i = 0; i < e.count; ++i) {
      Vec3 v{0, 0, 0};
      std::vector<int> poly;
      for (size_t k = 0; k < e.props.size(); ++k) {
        const Property& p = e.props[k];
        double val;
        if (p.list) {
          double n;
          if (!r.read(p.count_type, &n) || n < 0 || n > 1024) {
            *error = "truncated or bad PLY list";
            return false;
          }
          for (int j = 0; j < static_cast<int>(n); ++j) {
            if (!r.read(p.type, &val)) {
              *error = "truncated PLY";
              return false;
            }
            if (static_cast<int>(k) == ilist) poly.push_back(static_cast<int>(val));
          }
          continue;
        }
        if (!r.read(p.type, &val)) {
          *error = "truncated PLY";
          return false;
        }
        if (static_cast<int>(k) == ix) v[0] = val;
        if (static_cast<int>(k) == iy) v[1] = val;
        if (static_cast<int>(k) == iz) v[2] = val;
      }
      if (is_vertex) out->V.push_back(v);
      if (is_face)
        for (size_t j = 2; j < poly.size(); ++j) out->F.push_back({poly[0], poly[j - 1], poly[j]});
    }
  }
  return true;
}

bool read_obj(std::ifstream& in, Mesh* out) {
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string kw;
    ls >> kw;
    if (kw == "v") {
      Vec3 v{0, 0, 0};
      ls >> v[0] >> v[1] >> v[2];
      out->V.push_back(v);
    } else if (kw == "f") {
      std::vector<int> poly;
      std::string tok;
      while (ls >> tok) {
        int idx = std::atoi(tok.c_str());
        if (idx < 0) idx = static_cast<int>(out->V.size()) + idx + 1;
        poly.push_back(idx - 1);
      }
      for (size_t j = 2; j < poly.size(); ++j) out->F.push_back({poly[0], poly[j - 1], poly[j]});
    }
  }
  return true;
}

}  // namespace

bool read_mesh(const std::string& path, Mesh* out, std::string* error) {
  *out = Mesh{};
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open";
    return false;
  }
  char magic[4] = {0, 0, 0, 0};
  in.read(magic, 3);
  in.seekg(0);
  bool ok;
  if (std::strncmp(magic, "ply", 3) == 0) {
    ok = read_ply(in, out, error);
  } else {
    ok = read_obj(in, out);
  }
  if (ok) {
    const long nv = static_cast<long>(out->V.size());
    for (const auto& f : out->F)
      for (int k : f)
        if (k < 0 || k >= nv) {
          *error = "face index out of range";
          ok = false;
        }
  }
  if (ok && (out->V.empty() || out->F.empty())) *error = "no vertices or no faces", ok = false;
  if (!ok) *error = path + ": " + *error;
  return ok;
}

}  // namespace giv::metrics
