#include "mesh_condition.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <sstream>
#include <unordered_map>

namespace giv::enc {
namespace {

// Union-find whose root is always the smallest member, so results do not depend on union order.
struct MinUnionFind {
  std::vector<int> parent;
  explicit MinUnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
  void unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

uint64_t edge_key(int a, int b) {
  const uint32_t lo = static_cast<uint32_t>(std::min(a, b)),
                 hi = static_cast<uint32_t>(std::max(a, b));
  return (uint64_t(lo) << 32) | hi;
}

// One face side: slot s of face f is the directed edge (F[f][s], F[f][(s + 1) % 3]).
struct Side {
  uint64_t key;
  int face, slot;
};

std::vector<Side> sorted_sides(const std::vector<std::array<int, 3>>& F) {
  std::vector<Side> sides;
  sides.reserve(F.size() * 3);
  for (size_t f = 0; f < F.size(); ++f)
    for (int s = 0; s < 3; ++s)
      sides.push_back({edge_key(F[f][s], F[f][(s + 1) % 3]), static_cast<int>(f), s});
  std::sort(sides.begin(), sides.end(), [](const Side& a, const Side& b) {
    return a.key != b.key ? a.key < b.key : a.face != b.face ? a.face < b.face : a.slot < b.slot;
  });
  return sides;
}

// Merges coincident (or, with tol > 0, near) boundary vertices into the smallest index; returns
// the representative of every vertex.
std::vector<int> weld_boundary(const TriMesh& m, double tol, int* welded) {
  std::vector<char> boundary(m.V.size(), 0);
  {
    const std::vector<Side> sides = sorted_sides(m.F);
    for (size_t i = 0; i < sides.size();) {
      size_t j = i;
      while (j < sides.size() && sides[j].key == sides[i].key) ++j;
      if (j - i == 1) {
        boundary[sides[i].key >> 32] = 1;
        boundary[sides[i].key & 0xffffffffu] = 1;
      }
      i = j;
    }
  }
  std::vector<int> cand;
  for (size_t v = 0; v < m.V.size(); ++v)
    if (boundary[v]) cand.push_back(static_cast<int>(v));
  MinUnionFind uf(m.V.size());
  if (tol <= 0) {
    auto less = [&](int a, int b) {
      const auto &p = m.V[a], &q = m.V[b];
      if (p[0] != q[0]) return p[0] < q[0];
      if (p[1] != q[1]) return p[1] < q[1];
      if (p[2] != q[2]) return p[2] < q[2];
      return a < b;
    };
    std::sort(cand.begin(), cand.end(), less);
    for (size_t i = 1; i < cand.size(); ++i)
      if (m.V[cand[i]] == m.V[cand[i - 1]]) uf.unite(cand[i], cand[i - 1]);
  } else {
    // Grid of cells of side tol: a pair within tol lies in the same or a neighbouring cell.
    std::unordered_map<uint64_t, std::vector<int>> cells;
    auto cell_of = [&](const Eigen::Vector3d& p, int d[3]) {
      for (int k = 0; k < 3; ++k) d[k] = static_cast<int>(std::floor(p[k] / tol));
    };
    auto key_of = [](int x, int y, int z) {
      return (uint64_t(uint32_t(x) & 0x1fffff) << 42) | (uint64_t(uint32_t(y) & 0x1fffff) << 21) |
             uint64_t(uint32_t(z) & 0x1fffff);
    };
    for (int v : cand) {
      int d[3];
      cell_of(m.V[v], d);
      cells[key_of(d[0], d[1], d[2])].push_back(v);
    }
    for (int v : cand) {
      int d[3];
      cell_of(m.V[v], d);
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            const auto it = cells.find(key_of(d[0] + dx, d[1] + dy, d[2] + dz));
            if (it == cells.end()) continue;
            for (int w : it->second)
              if (w < v && (m.V[w] - m.V[v]).norm() <= tol) uf.unite(v, w);
          }
    }
  }
  std::vector<int> rep(m.V.size());
  *welded = 0;
  for (size_t v = 0; v < m.V.size(); ++v) {
    rep[v] = uf.find(static_cast<int>(v));
    *welded += rep[v] != static_cast<int>(v);
  }
  return rep;
}

}  // namespace

std::string ConditionReport::summary() const {
  std::ostringstream s;
  const char* sep = "";
  auto item = [&](int n, const char* what) {
    if (n == 0) return;
    s << sep << n << ' ' << what;
    sep = ", ";
  };
  item(welded_vertices, "coincident boundary vertices welded");
  item(degenerate_faces, "degenerate faces removed");
  item(duplicate_faces, "duplicate faces removed");
  item(nonmanifold_edges, "non-manifold edges split");
  item(split_vertices, "vertex copies made for non-manifold vertices");
  item(flipped_faces, "faces reoriented");
  item(orientation_cuts, "edges cut open (non-orientable)");
  return s.str();
}

void ConditionReport::add(const ConditionReport& o) {
  welded_vertices += o.welded_vertices;
  degenerate_faces += o.degenerate_faces;
  duplicate_faces += o.duplicate_faces;
  nonmanifold_edges += o.nonmanifold_edges;
  split_vertices += o.split_vertices;
  flipped_faces += o.flipped_faces;
  orientation_cuts += o.orientation_cuts;
}

Status condition_mesh(const TriMesh& in, const std::string& name, const ConditionOptions& options,
                      TriMesh* out, ConditionReport* report) {
  ConditionReport local;
  ConditionReport& r = report ? *report : local;
  r = ConditionReport();
  const int V = static_cast<int>(in.V.size());
  for (const auto& p : in.V)
    if (!p.allFinite())
      return Status(StatusCode::kBadMesh, name + ": invalid mesh: non-finite vertex coordinates");
  for (const auto& f : in.F)
    for (int v : f)
      if (v < 0 || v >= V)
        return Status(StatusCode::kBadMesh, name + ": invalid mesh: face index out of range");

  // 1. Weld coincident boundary vertices (vertices keep their order; the merged ones go away).
  std::vector<int> rep(V);
  std::iota(rep.begin(), rep.end(), 0);
  if (options.weld) {
    double tol = 0;
    if (options.weld_tolerance > 0) tol = options.weld_tolerance * bbox_diagonal(in);
    rep = weld_boundary(in, tol, &r.welded_vertices);
  }
  TriMesh m;
  std::vector<int> new_id(V, -1);
  for (int v = 0; v < V; ++v) {
    if (rep[v] != v) continue;
    new_id[v] = static_cast<int>(m.V.size());
    m.V.push_back(in.V[v]);
  }
  // 2. Faces: renumber, drop degenerate and duplicate ones (the first of equal vertex sets stays).
  {
    std::vector<std::array<int, 3>> F;
    F.reserve(in.F.size());
    for (const auto& f : in.F) {
      const std::array<int, 3> g = {new_id[rep[f[0]]], new_id[rep[f[1]]], new_id[rep[f[2]]]};
      if (g[0] == g[1] || g[1] == g[2] || g[2] == g[0]) {
        ++r.degenerate_faces;
        continue;
      }
      F.push_back(g);
    }
    std::vector<std::pair<std::array<int, 3>, int>> sorted(F.size());
    for (size_t f = 0; f < F.size(); ++f) {
      auto s = F[f];
      std::sort(s.begin(), s.end());
      sorted[f] = {s, static_cast<int>(f)};
    }
    std::sort(sorted.begin(), sorted.end());
    std::vector<char> keep(F.size(), 1);
    for (size_t i = 1; i < sorted.size(); ++i) {
      if (sorted[i].first == sorted[i - 1].first) {
        keep[sorted[i].second] = 0;
        ++r.duplicate_faces;
      }
    }
    for (size_t f = 0; f < F.size(); ++f)
      if (keep[f]) m.F.push_back(F[f]);
  }
  const int nF = static_cast<int>(m.F.size());

  // 3. Glue faces pairwise along their edges: an edge of two faces glues them; an edge of more
  // keeps its first two faces glued and detaches the others.
  std::vector<int> glue(3 * size_t(nF), -1);  // side f*3+s -> side of the face glued across, or -1
  {
    const std::vector<Side> sides = sorted_sides(m.F);
    for (size_t i = 0; i < sides.size();) {
      size_t j = i;
      while (j < sides.size() && sides[j].key == sides[i].key) ++j;
      if (j - i >= 2) {
        const int a = sides[i].face * 3 + sides[i].slot,
                  b = sides[i + 1].face * 3 + sides[i + 1].slot;
        if (j - i == 2 || options.split_nonmanifold) {
          glue[a] = b;
          glue[b] = a;
        }
        r.nonmanifold_edges += j - i > 2;
      }
      i = j;
    }
  }
  auto same_direction = [&](int sa, int sb) { return m.F[sa / 3][sa % 3] == m.F[sb / 3][sb % 3]; };

  // 4. Orientation: a breadth-first walk over the glued sides gives each face the orientation of
  // the face it was reached from; a side whose faces disagree is a non-orientable loop and is cut.
  std::vector<char> flip(nF, 0);
  if (options.orient) {
    std::vector<int> comp(nF, -1), order;
    order.reserve(nF);
    for (int seed = 0; seed < nF; ++seed) {
      if (comp[seed] >= 0) continue;
      const size_t begin = order.size();
      comp[seed] = seed;
      order.push_back(seed);
      for (size_t q = begin; q < order.size(); ++q) {
        const int f = order[q];
        for (int s = 0; s < 3; ++s) {
          const int a = f * 3 + s, b = glue[a];
          if (b < 0) continue;
          const int g = b / 3;
          const char want = flip[f] ^ (same_direction(a, b) ? 1 : 0);
          if (comp[g] < 0) {
            comp[g] = seed;
            flip[g] = want;
            order.push_back(g);
          } else if (flip[g] != want) {
            glue[a] = glue[b] = -1;
            ++r.orientation_cuts;
          }
        }
      }
      // The component's majority keeps its orientation.
      size_t flipped = 0;
      for (size_t q = begin; q < order.size(); ++q) flipped += flip[order[q]];
      if (2 * flipped > order.size() - begin)
        for (size_t q = begin; q < order.size(); ++q) flip[order[q]] ^= 1;
    }
    for (int f = 0; f < nF; ++f) r.flipped_faces += flip[f];
  }

  // 5. Vertices: the corners around a vertex joined through glued sides form its fans; each fan
  // beyond the first (in face order) becomes a copy of the vertex. A face detached from an edge
  // can still meet the glued pair's fans at both ends, keeping the edge of three faces: its other
  // sides at that vertex are unglued too, and the fans recomputed.
  std::vector<int> corner_vertex(3 * size_t(nF));
  if (options.split_nonmanifold) {
    for (int round = 0;; ++round) {
      MinUnionFind uf(3 * size_t(nF));
      for (int a = 0; a < 3 * nF; ++a) {
        const int b = glue[a];
        if (b < a) continue;
        const int f = a / 3, s = a % 3, g = b / 3, t = b % 3;
        const bool same = same_direction(a, b);
        // Corner s of f holds vertex F[f][s]; the side's other end is corner (s + 1) % 3.
        uf.unite(f * 3 + s, g * 3 + (same ? t : (t + 1) % 3));
        uf.unite(f * 3 + (s + 1) % 3, g * 3 + (same ? (t + 1) % 3 : t));
      }
      std::vector<int> first_class(m.V.size(), -1);
      std::unordered_map<int, int> extra;  // corner class -> copy's vertex id
      int nV = static_cast<int>(m.V.size());
      r.split_vertices = 0;
      for (int c = 0; c < 3 * nF; ++c) {
        const int v = m.F[c / 3][c % 3], cls = uf.find(c);
        if (first_class[v] < 0) first_class[v] = cls;
        if (first_class[v] == cls) {
          corner_vertex[c] = v;
          continue;
        }
        auto it = extra.find(cls);
        if (it == extra.end()) {
          it = extra.emplace(cls, nV++).first;
          ++r.split_vertices;
        }
        corner_vertex[c] = it->second;
      }
      // Edges still shared by more than two faces: detach the faces not glued across them.
      std::vector<Side> sides;
      sides.reserve(3 * size_t(nF));
      for (int f = 0; f < nF; ++f)
        for (int s = 0; s < 3; ++s)
          sides.push_back(
              {edge_key(corner_vertex[f * 3 + s], corner_vertex[f * 3 + (s + 1) % 3]), f, s});
      std::sort(sides.begin(), sides.end(), [](const Side& a, const Side& b) {
        return a.key != b.key     ? a.key < b.key
               : a.face != b.face ? a.face < b.face
                                  : a.slot < b.slot;
      });
      bool changed = false;
      for (size_t i = 0; i < sides.size();) {
        size_t j = i;
        while (j < sides.size() && sides[j].key == sides[i].key) ++j;
        if (j - i > 2) {
          for (size_t k = i; k < j; ++k) {
            const int a = sides[k].face * 3 + sides[k].slot;
            if (glue[a] >= 0) {
              bool partner_here = false;
              for (size_t l = i; l < j; ++l)
                partner_here |= sides[l].face * 3 + sides[l].slot == glue[a];
              if (partner_here) continue;  // the glued pair keeps the edge
            }
            for (int s = 0; s < 3; ++s) {
              const int b = sides[k].face * 3 + s;
              if (b == a || glue[b] < 0) continue;
              glue[glue[b]] = -1;
              glue[b] = -1;
              changed = true;
            }
          }
        }
        i = j;
      }
      if (!changed || round >= 8) {
        m.V.resize(nV);
        for (const auto& [cls, id] : extra) m.V[id] = m.V[m.F[cls / 3][cls % 3]];
        break;
      }
    }
  } else {
    for (int c = 0; c < 3 * nF; ++c) corner_vertex[c] = m.F[c / 3][c % 3];
  }

  out->V = std::move(m.V);
  out->F.resize(nF);
  for (int f = 0; f < nF; ++f) {
    const int a = corner_vertex[f * 3], b = corner_vertex[f * 3 + 1], c = corner_vertex[f * 3 + 2];
    out->F[f] = flip[f] ? std::array<int, 3>{a, c, b} : std::array<int, 3>{a, b, c};
  }
  return Status::ok();
}

}  // namespace giv::enc
