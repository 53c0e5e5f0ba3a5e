#include "chart.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <string>

#include "boundary_layout.hpp"
#include "cut_open.hpp"
#include "parameterize.hpp"
#include "resample.hpp"

namespace giv::enc {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A stored allocation is usable if it was made for the same walk and still tiles every tier.
bool allocation_fits(const BoundaryAllocation& a, uint64_t key,
                     const std::vector<std::pair<int, bool>>& walk,
                     const std::vector<int>& multiplicity, const std::vector<int>& grid_sizes) {
  if (a.structure_key != key || a.walk != walk || a.intervals.size() != grid_sizes.size())
    return false;
  for (size_t t = 0; t < grid_sizes.size(); ++t) {
    if (a.intervals[t].size() != multiplicity.size()) return false;
    uint64_t sum = 0;
    for (size_t p = 0; p < multiplicity.size(); ++p) {
      if (a.intervals[t][p] < 1) return false;
      sum += uint64_t(multiplicity[p]) * a.intervals[t][p];
    }
    if (sum != 4ull * uint64_t(grid_sizes[t] - 1)) return false;
  }
  return true;
}

// ChartStats::resample_error of tier image `img` for the input vertices among cut-mesh positions
// `V` (orig >= 0): nearest samples are searched on a grid of diagonal/64 cells, two cells around.
// The samples are binned once into a dense grid (CSR over the cells): held frames run this for
// every frame, so it must cost about what their resampling does.
double resample_error(const std::vector<Eigen::Vector3d>& V, const std::vector<int>& orig,
                      const GeometryImage& img) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::max()), hi = -lo;
  for (const auto& p : V) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double diag = (hi - lo).norm();
  if (!(diag > 0)) return 0;
  const double cell = diag / 64;
  // Samples are convex combinations of the vertices, so they lie in [lo, hi]: cells 0..64.
  const long dim = long(std::floor(diag / cell)) + 2;
  auto coord = [&](double p, double l) { return long(std::floor((p - l) / cell)); };
  auto index = [&](long x, long y, long z) -> long {
    if (x < 0 || y < 0 || z < 0 || x >= dim || y >= dim || z >= dim) return -1;
    return (x * dim + y) * dim + z;
  };
  const size_t n = img.xyz.size() / 3;
  std::vector<long> cell_of(n);
  std::vector<int> begin(size_t(dim * dim * dim) + 1, 0);
  for (size_t i = 0; i < n; ++i) {
    const float* q = &img.xyz[3 * i];
    cell_of[i] = index(coord(q[0], lo.x()), coord(q[1], lo.y()), coord(q[2], lo.z()));
    if (cell_of[i] >= 0) ++begin[size_t(cell_of[i]) + 1];
  }
  for (size_t c = 1; c < begin.size(); ++c) begin[c] += begin[c - 1];
  std::vector<Eigen::Vector3d> binned(size_t(begin.back()));
  std::vector<int> fill(begin.begin(), begin.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    if (cell_of[i] < 0) continue;
    const float* q = &img.xyz[3 * i];
    binned[size_t(fill[size_t(cell_of[i])]++)] = Eigen::Vector3d(q[0], q[1], q[2]);
  }
  double worst = 0;
  for (size_t v = 0; v < V.size(); ++v) {
    if (orig[v] < 0) continue;
    const long x = coord(V[v].x(), lo.x()), y = coord(V[v].y(), lo.y()),
               z = coord(V[v].z(), lo.z());
    double best = 2 * cell;
    // The 27 cells around first: a sample two cells away along an axis is at least a cell away,
    // so the outer ring can only matter when nothing nearer than a cell was found.
    for (long r = 1; r <= 2 && best > cell * (r - 1); ++r)
      for (long dx = -r; dx <= r; ++dx)
        for (long dy = -r; dy <= r; ++dy)
          for (long dz = -r; dz <= r; ++dz) {
            if (r > 1 && std::max({std::labs(dx), std::labs(dy), std::labs(dz)}) < r) continue;
            const long c = index(x + dx, y + dy, z + dz);
            if (c < 0) continue;
            for (int k = begin[size_t(c)]; k < begin[size_t(c) + 1]; ++k)
              best = std::min(best, (binned[size_t(k)] - V[v]).norm());
          }
    worst = std::max(worst, best);
  }
  return worst / diag;
}

// Every tier's image of `r` from the cut mesh `cm` (its input vertices: `orig`) at parameter
// positions `uv`, with r->stats.unfilled and resample_error.
void resample_tiers(const TriMesh& mesh, const CutGraph& cut, const CutMesh& cm,
                    const std::vector<int>& orig,
                    const std::vector<std::vector<Eigen::Vector2d>>& uv, ChartResult* r) {
  r->images.resize(uv.size());
  for (size_t t = 0; t < uv.size(); ++t) {
    int unfilled = 0;
    r->images[t].n = r->layout.tiers[t].grid_size;
    resample_tier(mesh, cut, cm, uv[t], r->layout.tiers[t], &r->images[t].xyz, &unfilled);
    r->stats.unfilled += unfilled;
  }
  r->stats.resample_error = resample_error(cm.V, orig, r->images[0]);
}

}  // namespace

Status chart_frame(const TriMesh& mesh, const CutGraph& cut, const ChartOptions& options,
                   const BoundaryAllocation* reuse, ChartResult* out) {
  const auto t0 = std::chrono::steady_clock::now();
  const auto& sizes = options.grid_sizes;
  if (sizes.empty() || sizes.size() > fmt::kMaxTiers)
    return Status(StatusCode::kInvalidArgument, "chart_frame: 1 to 8 grid sizes required");
  for (int n : sizes)
    if (n < int(fmt::kMinGridSize) || n > int(fmt::kMaxGridSize))
      return Status(StatusCode::kInvalidArgument, "chart_frame: grid size out of range");
  if (cut.nodes.size() > 0xFFFF || cut.paths.size() > 0xFFFF || cut.genus < 0 || cut.genus > 255)
    return Status(StatusCode::kInvalidArgument, "chart_frame: cut graph too large for LAYT");

  ChartResult r;
  CutOpenResult cr;
  GIV_RETURN_IF_ERROR(cut_open(mesh, cut, &cr));
  r.stats.cut_vertices = cr.added_vertices;

  // Walk and per-tier interval allocation (reused when the structure is unchanged).
  const int np = int(cut.paths.size());
  std::vector<int> multiplicity(np, 0);
  BoundaryAllocation& alloc = r.allocation;
  alloc.structure_key = cut.structure_key;
  for (const auto& s : cr.segments) {
    alloc.walk.emplace_back(s.path, s.reversed);
    ++multiplicity[s.path];
  }
  if (reuse && allocation_fits(*reuse, cut.structure_key, alloc.walk, multiplicity, sizes)) {
    alloc.intervals = reuse->intervals;
    r.stats.allocation_reused = true;
  } else {
    alloc.intervals.resize(sizes.size());
    for (size_t t = 0; t < sizes.size(); ++t)
      GIV_RETURN_IF_ERROR(allocate_intervals(cr.path_length, multiplicity,
                                             4u * uint32_t(sizes[t] - 1), &alloc.intervals[t]));
  }

  fmt::Layout& layout = r.layout;
  layout.id = 0;
  layout.genus = uint8_t(cut.genus);
  layout.node_count = uint16_t(cut.nodes.size());
  for (const auto& p : cut.paths)
    layout.paths.push_back({uint16_t(p.start_node), uint16_t(p.end_node)});
  for (size_t t = 0; t < sizes.size(); ++t)
    layout.tiers.push_back(make_tier_layout(sizes[t], alloc.walk, alloc.intervals[t]));
  GIV_RETURN_IF_ERROR(check_layout_rules(layout));
  // The topology check of every tier; small tiers may need 1-interval paths: move intervals until
  // the decoder's welding is safe.
  GIV_RETURN_IF_ERROR(fit_tier_topology(&layout, alloc.walk, &alloc.intervals));

  // Surgery: square corners become vertices, then no interior edge may join two boundary vertices.
  r.stats.corner_splits = insert_corner_vertices(&cr, layout.tiers);
  std::vector<char> on_boundary(cr.mesh.V.size(), 0);
  for (const auto& s : cr.segments)
    for (int v : s.verts) on_boundary[v] = 1;
  r.stats.ear_splits = split_boundary_chords(&cr.mesh, on_boundary);
  r.stats.seconds_cut = seconds_since(t0);

  const auto t1 = std::chrono::steady_clock::now();
  std::vector<std::vector<std::pair<int, Eigen::Vector2d>>> boundary(sizes.size());
  for (size_t t = 0; t < sizes.size(); ++t) boundary_positions(cr, layout.tiers[t], &boundary[t]);
  ParamOptions po;
  po.weights = options.weights == ChartOptions::Weights::kTutte ? ParamOptions::Weights::kTutte
                                                                : ParamOptions::Weights::kMeanValue;
  po.stretch_iterations = std::max(0, options.stretch_iterations);
  po.polish_tolerance = options.polish_tolerance;
  std::vector<std::vector<Eigen::Vector2d>> uv;
  ParamStats ps;
  GIV_RETURN_IF_ERROR(parameterize(cr.mesh, boundary, po, &uv, &ps));
  r.stats.flipped = ps.flipped;
  r.stats.zero_area = ps.zero_area;
  r.stats.stretch_l2 = ps.stretch_l2;
  r.stats.seconds_param = seconds_since(t1);

  const auto t2 = std::chrono::steady_clock::now();
  resample_tiers(mesh, cut, cr.mesh, cr.mesh.orig, uv, &r);
  r.stats.seconds_resample = seconds_since(t2);
  auto map = std::make_shared<FrameMap>();
  map->cut = cut;
  map->cut_mesh = std::move(cr.mesh);
  map->cut_mesh.split_from.resize(map->cut_mesh.V.size(), {-1, -1});
  map->cut_mesh.split_t.resize(map->cut_mesh.V.size(), 0.0);
  map->uv = std::move(uv);
  map->layout = r.layout;
  map->allocation = r.allocation;
  map->stretch_l2 = r.stats.stretch_l2;
  map->mesh_vertices = mesh.V.size();
  r.map = std::move(map);
  *out = std::move(r);
  return Status::ok();
}

Status chart_with_map(const std::shared_ptr<const FrameMap>& map, const TriMesh& mesh,
                      ChartResult* out) {
  const auto t0 = std::chrono::steady_clock::now();
  const FrameMap& m = *map;
  const CutMesh& src = m.cut_mesh;
  if (mesh.V.size() != m.mesh_vertices)
    return Status(StatusCode::kInvalidArgument,
                  "chart_with_map: vertex count differs from the map's");
  CutMesh cm;
  cm.F = src.F;
  cm.V.resize(src.V.size());
  for (size_t v = 0; v < src.V.size(); ++v) {
    if (src.orig[v] >= 0) {
      cm.V[v] = mesh.V[size_t(src.orig[v])];
    } else {
      const auto [a, b] = src.split_from[v];
      if (a < 0 || b < 0 || size_t(a) >= v || size_t(b) >= v)
        return Status(StatusCode::kInternal, "chart_with_map: inserted vertex without parents");
      const double t = src.split_t[v];
      cm.V[v] = (1 - t) * cm.V[size_t(a)] + t * cm.V[size_t(b)];
    }
  }
  ChartResult r;
  r.layout = m.layout;
  r.allocation = m.allocation;
  r.stats.allocation_reused = true;
  r.stats.stretch_l2 = l2_stretch(cm, m.uv[0]);
  resample_tiers(mesh, m.cut, cm, src.orig, m.uv, &r);
  r.stats.seconds_resample = seconds_since(t0);
  r.map = map;
  *out = std::move(r);
  return Status::ok();
}

}  // namespace giv::enc
