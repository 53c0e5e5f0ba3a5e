#include "boundary_layout.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "layout_check.hpp"

namespace giv::enc {
namespace {

// Perimeter coordinates within this many grid intervals of an integer are that integer: it puts
// nodes and corners exactly on grid points.
constexpr double kSnap = 1e-6;

double snap(double s) {
  const double r = std::round(s);
  return std::abs(s - r) < kSnap ? r : s;
}

// Which canonical ends of segment i's path are leaves (the walk turns back on the mate there).
void leaf_ends(const fmt::TierLayout& tier, size_t i, bool* start, bool* end) {
  const size_t n = tier.segments.size();
  const auto& seg = tier.segments[i];
  const bool walk_end = n > 1 && tier.segments[(i + 1) % n].path == seg.path;
  const bool walk_start = n > 1 && tier.segments[(i + n - 1) % n].path == seg.path;
  *start = seg.reversed ? walk_end : walk_start;
  *end = seg.reversed ? walk_start : walk_end;
}

// The warp of a path with a leaf at its canonical start (s) and/or end (e).
double warp(double t, bool s, bool e) {
  const double a = kTipWarp;
  if (t <= 0 || t >= 1) return t;
  if (s && e) return t - a * t * (1 - t) * (1 - 2 * t);
  if (e) return t + a * t * (1 - t);
  if (s) return t - a * t * (1 - t);
  return t;
}
}  // namespace

double tip_warp(const fmt::TierLayout& tier, size_t i, double t) {
  bool s, e;
  leaf_ends(tier, i, &s, &e);
  return warp(t, s, e);
}

double tip_unwarp(const fmt::TierLayout& tier, size_t i, double f) {
  if (f <= 0 || f >= 1) return f;
  bool s, e;
  leaf_ends(tier, i, &s, &e);
  double lo = 0, hi = 1;  // warp is increasing (kTipWarp < 1)
  for (int it = 0; it < 64; ++it) {
    const double mid = 0.5 * (lo + hi);
    (warp(mid, s, e) < f ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

Status allocate_intervals(const std::vector<double>& path_length,
                          const std::vector<int>& multiplicity, uint32_t perimeter,
                          std::vector<uint32_t>* intervals) {
  const size_t np = path_length.size();
  if (multiplicity.size() != np || np == 0)
    return Status(StatusCode::kInvalidArgument, "allocate_intervals: bad path list");
  int64_t min_total = 0;
  double total = 0;
  for (size_t p = 0; p < np; ++p) {
    if (multiplicity[p] < 1)
      return Status(StatusCode::kInvalidArgument, "allocate_intervals: bad multiplicity");
    min_total += multiplicity[p];
    total += multiplicity[p] * std::max(0.0, path_length[p]);
  }
  if (min_total > int64_t(perimeter))
    return Status(StatusCode::kInvalidArgument, "allocate_intervals: grid too small for " +
                                                    std::to_string(min_total) + " segments");
  // At least 2 intervals per path when the perimeter allows: with 1-interval paths the decoder's
  // clean-up can leave a non-manifold edge (spec/reconstruction.md, informative notes).
  const int64_t min_n = 2 * min_total <= int64_t(perimeter) ? 2 : 1;
  std::vector<int64_t> n(np);
  std::vector<double> rem(np);
  for (size_t p = 0; p < np; ++p) {
    const double ideal = total > 0 ? perimeter * std::max(0.0, path_length[p]) / total
                                   : double(perimeter) / min_total;
    n[p] = std::max<int64_t>(min_n, int64_t(std::floor(ideal)));
    rem[p] = ideal - double(n[p]);
  }
  int64_t left = perimeter;
  for (size_t p = 0; p < np; ++p) left -= multiplicity[p] * n[p];
  std::vector<size_t> order(np);
  for (int guard = 0; left != 0 && guard < 4 * int(perimeter) + 8; ++guard) {
    std::iota(order.begin(), order.end(), 0);
    if (left > 0) {
      // Largest remainder first; one interval per path per pass.
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return rem[a] > rem[b]; });
      for (size_t p : order)
        if (left > 0 && multiplicity[p] <= left) ++n[p], rem[p] -= 1, left -= multiplicity[p];
    } else {
      std::stable_sort(order.begin(), order.end(),
                       [&](size_t a, size_t b) { return rem[a] < rem[b]; });
      bool any = false;
      for (size_t p : order)
        if (left < 0 && n[p] > min_n && (multiplicity[p] <= -left || !any)) {
          --n[p], rem[p] += 1, left += multiplicity[p], any = true;
        }
    }
  }
  if (left != 0) return Status(StatusCode::kInternal, "allocate_intervals: no exact allocation");
  intervals->assign(n.begin(), n.end());
  return Status::ok();
}

fmt::TierLayout make_tier_layout(int grid_size, const std::vector<std::pair<int, bool>>& walk,
                                 const std::vector<uint32_t>& intervals) {
  fmt::TierLayout t;
  t.grid_size = uint16_t(grid_size);
  uint32_t s = 0;
  for (const auto& [path, reversed] : walk) {
    fmt::LayoutSegment seg;
    seg.start = s;
    seg.length = intervals[path];
    seg.path = uint16_t(path);
    seg.reversed = reversed;
    s += seg.length;
    t.segments.push_back(seg);
  }
  return t;
}

Status check_layout_rules(const fmt::Layout& layout) {
  auto bad = [](const std::string& m) { return Status(StatusCode::kInternal, "layout: " + m); };
  const size_t np = layout.paths.size();
  for (const auto& p : layout.paths)
    if (p.start_node >= layout.node_count || p.end_node >= layout.node_count)
      return bad("path node out of range");
  if (layout.tiers.empty()) return bad("no tiers");
  for (const auto& t : layout.tiers) {
    if (t.grid_size < fmt::kMinGridSize || t.grid_size > fmt::kMaxGridSize) return bad("grid size");
    const uint32_t perimeter = 4u * (t.grid_size - 1u);
    uint32_t s = 0;
    std::vector<int> count(np, 0), length(np, 0), reversed(np, 0);
    for (const auto& seg : t.segments) {
      if (seg.start != s) return bad("segments do not tile the perimeter");
      if (seg.length < 1) return bad("empty segment");
      if (seg.path >= np) return bad("path id out of range");
      if (count[seg.path] == 1 &&
          (uint32_t(length[seg.path]) != seg.length || reversed[seg.path] == int(seg.reversed)))
        return bad("mates differ in length or direction");
      if (++count[seg.path] > 2) return bad("path used more than twice");
      length[seg.path] = int(seg.length);
      reversed[seg.path] = seg.reversed;
      s += seg.length;
    }
    if (s != perimeter) return bad("segments do not cover the perimeter");
    for (size_t i = 0; i < t.segments.size(); ++i) {
      const auto& a = t.segments[i];
      const auto& b = t.segments[(i + 1) % t.segments.size()];
      const auto& pa = layout.paths[a.path];
      const auto& pb = layout.paths[b.path];
      const int end_a = a.reversed ? pa.start_node : pa.end_node;
      const int start_b = b.reversed ? pb.end_node : pb.start_node;
      if (end_a != start_b) return bad("segment end node is not the next start node");
    }
  }
  return Status::ok();
}

Status check_layout(const fmt::Layout& layout) {
  GIV_RETURN_IF_ERROR(check_layout_rules(layout));
  for (size_t t = 0; t < layout.tiers.size(); ++t)
    GIV_RETURN_IF_ERROR(check_tier_topology(layout, t));
  return Status::ok();
}

Status fit_tier_topology(fmt::Layout* layout, const std::vector<std::pair<int, bool>>& walk,
                         std::vector<std::vector<uint32_t>>* intervals) {
  const size_t np = layout->paths.size();  // open layouts pass check_tier_topology unchecked
  for (size_t t = 0; t < layout->tiers.size() && t < intervals->size(); ++t) {
    std::vector<uint32_t>& iv = (*intervals)[t];
    std::vector<char> raised(np, 0);
    int node = -1;
    Status st = check_tier_topology(*layout, t, &node);
    for (size_t move = 0; !st.is_ok() && st.code() == StatusCode::kInvalidArgument && move < 2 * np;
         ++move) {
      // The shortest path at the node at fault (short loops through it weld badly, with 2
      // intervals too), else the shortest path; the donor is the longest path not raised yet.
      size_t up = np;
      for (size_t p = 0; p < np; ++p)
        if ((int(layout->paths[p].start_node) == node || int(layout->paths[p].end_node) == node) &&
            (up == np || iv[p] < iv[up]))
          up = p;
      for (size_t p = 0; p < np && up == np; ++p)
        if (up == np || iv[p] < iv[up]) up = p;
      size_t down = np;
      for (size_t p = 0; p < np; ++p)
        if (!raised[p] && p != up && (down == np || iv[p] > iv[down])) down = p;
      if (up != np && down != np && (iv[down] < 2 || iv[down] <= iv[up])) down = np;
      if (up == np || down == np) break;
      ++iv[up], --iv[down], raised[up] = 1;
      layout->tiers[t] = make_tier_layout(layout->tiers[t].grid_size, walk, iv);
      st = check_tier_topology(*layout, t, &node);
    }
    GIV_RETURN_IF_ERROR(st);
  }
  return Status::ok();
}

Eigen::Vector2d perimeter_point(double s, int n) {
  const double l = n - 1, perimeter = 4 * l;
  if (s >= perimeter) s -= perimeter;
  if (s < 0) s += perimeter;
  const int side = std::min(3, int(std::floor(s / l)));
  const double t = s - side * l;
  switch (side) {
    case 0:
      return {t, 0};
    case 1:
      return {l, t};
    case 2:
      return {l - t, l};
    default:
      return {0, l - t};
  }
}

int insert_corner_vertices(CutOpenResult* cut, const std::vector<fmt::TierLayout>& tiers) {
  CutMeshEditor editor(&cut->mesh);
  int inserted = 0;
  for (const auto& tier : tiers) {
    const uint32_t l = tier.grid_size - 1u;
    for (size_t i = 0; i < tier.segments.size(); ++i) {
      const auto& seg = tier.segments[i];
      BoundarySegment& bs = cut->segments[i];
      const double n = seg.length;
      for (uint32_t corner = 0; corner < 4 * l; corner += l) {
        if (corner <= seg.start || corner >= seg.start + seg.length) continue;
        const uint32_t j = corner - seg.start;
        const double f = tip_warp(tier, i, double(seg.reversed ? seg.length - j : j) / n);
        // Boundary edge of the segment whose canonical fractions bracket f.
        size_t k = 0;
        const size_t last = bs.verts.size() - 1;
        while (k + 1 < last && (seg.reversed ? bs.frac[k + 1] > f : bs.frac[k + 1] < f)) ++k;
        const double fa = bs.frac[k], fb = bs.frac[k + 1];
        if (std::abs(fa - f) * n < kSnap || std::abs(fb - f) * n < kSnap) continue;
        const double t = (f - fa) / (fb - fa);
        const int a = bs.verts[k], b = bs.verts[k + 1];
        const Eigen::Vector3d pos = cut->mesh.V[a] + t * (cut->mesh.V[b] - cut->mesh.V[a]);
        const int v = editor.split_edge(a, b, pos);
        if (v < 0) continue;
        bs.verts.insert(bs.verts.begin() + k + 1, v);
        bs.frac.insert(bs.frac.begin() + k + 1, f);
        ++inserted;
      }
    }
  }
  return inserted;
}

void boundary_positions(const CutOpenResult& cut, const fmt::TierLayout& tier,
                        std::vector<std::pair<int, Eigen::Vector2d>>* out) {
  const int n = tier.grid_size;
  for (size_t i = 0; i < tier.segments.size(); ++i) {
    const auto& seg = tier.segments[i];
    const BoundarySegment& bs = cut.segments[i];
    for (size_t k = 0; k + 1 < bs.verts.size(); ++k) {
      const double c = tip_unwarp(tier, i, bs.frac[k]);
      const double along = seg.reversed ? 1.0 - c : c;
      const double s = k == 0 ? double(seg.start) : snap(seg.start + seg.length * along);
      out->emplace_back(bs.verts[k], perimeter_point(s, n));
    }
  }
}

}  // namespace giv::enc
