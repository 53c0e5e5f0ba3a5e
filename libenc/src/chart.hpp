// Per-frame charting: cut the mesh open along its cut graph, lay the disk boundary on the square,
// parameterize the interior and resample every tier's geometry image (METHOD.md sections 3.3-5).
#ifndef GIV_ENC_CHART_HPP
#define GIV_ENC_CHART_HPP

#include <cstddef>  // format.h uses size_t without including it
#include <cstdint>
#include <memory>
#include <utility>
#include <vector>

#include "cut_graph.hpp"
#include "cut_open.hpp"
#include "format.h"
#include "mesh.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct GeometryImage {
  int n = 0;
  std::vector<float> xyz;  // xyz[(y*n + x)*3 + c], every sample filled
};

struct BoundaryAllocation {  // reused across frames while the cut structure is unchanged
  uint64_t structure_key = 0;
  std::vector<std::pair<int, bool>> walk;        // boundary walk from corner 0: (path id, reversed)
  std::vector<std::vector<uint32_t>> intervals;  // [tier][path] grid intervals
  bool empty() const { return walk.empty(); }
};

struct ChartOptions {
  std::vector<int> grid_sizes = {128};
  enum class Weights { kMeanValue, kTutte } weights = Weights::kMeanValue;
  int stretch_iterations = 0;       // optional stretch-reducing reweighting (Yoshizawa et al.)
  double polish_tolerance = 1e-13;  // ParamOptions::polish_tolerance (0 = never)
};

struct ChartStats {
  int cut_vertices = 0;  // vertices added by the cut (V' - V)
  int corner_splits = 0, ear_splits = 0, flipped = 0, zero_area = 0;
  double stretch_l2 = 0;  // normalized L2 stretch of tier 0
  bool allocation_reused = false;
  double seconds_cut = 0, seconds_param = 0, seconds_resample = 0;
  int unfilled = 0;  // grid samples filled from a neighbour (0 on a valid map), all tiers
  // Largest distance from a vertex of the input to the nearest tier-0 sample, relative to the
  // bounding-box diagonal (capped at 2/64): how much of the surface the samples miss (a squeezed
  // toe), before any coding. On Samba it follows the per-frame lossless Hausdorff distance
  // (correlation 0.93 charting every frame, 0.94 holding, every 5th frame).
  double resample_error = 0;
};

// A frame's map: its cut-open mesh and the parameter positions of every tier. Every cut-mesh
// vertex is linear in the frame's vertices (CutMesh::split_from), so a later frame with the same
// faces can be resampled through the map (chart_with_map): each grid sample then lands on the same
// point of the surface in every frame, and the frame costs a resampling instead of a cut and a
// solve.
struct FrameMap {
  CutGraph cut;  // paths in vertex ids of the mesh the map was made on
  CutMesh cut_mesh;
  std::vector<std::vector<Eigen::Vector2d>> uv;  // per tier, in grid units
  fmt::Layout layout;
  BoundaryAllocation allocation;
  double stretch_l2 = 0;     // tier 0, on the frame the map was made for
  size_t mesh_vertices = 0;  // vertex count of the mesh the map was made on
};

struct ChartResult {
  fmt::Layout layout;  // id = 0 (the caller assigns); genus, node_count, paths, tiers
  std::vector<GeometryImage> images;  // one per grid size, unquantized float coordinates
  BoundaryAllocation allocation;      // what was used (pass it back next frame)
  ChartStats stats;
  std::shared_ptr<const FrameMap> map;  // the map the images were resampled through
};

// Cuts `mesh` open along `cut`, lays the disk boundary on the square, parameterizes the interior,
// resamples every tier. If `reuse` is non-null and matches (same structure_key and same boundary
// walk), its interval allocation is used unchanged (this keeps consecutive geometry images
// aligned).
Status chart_frame(const TriMesh& mesh, const CutGraph& cut, const ChartOptions& options,
                   const BoundaryAllocation* reuse, ChartResult* out);

// Resamples every tier of a frame through `map`. `mesh` must have the faces of the mesh the map
// was made on (the caller ensures it) and its vertex count (kInvalidArgument otherwise); only its
// positions differ. The result has the map's layout and allocation, no flipped triangle (the
// parameter positions are those of a valid map) and the map's stretch on these positions.
Status chart_with_map(const std::shared_ptr<const FrameMap>& map, const TriMesh& mesh,
                      ChartResult* out);

}  // namespace giv::enc

#endif  // GIV_ENC_CHART_HPP
