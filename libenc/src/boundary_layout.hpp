// Placement of the cut disk's boundary on the square: whole grid intervals per path (the same for
// both mates), the LAYT segment list, square corners made into mesh vertices, and the perimeter
// coordinate of every boundary vertex.
#ifndef GIV_ENC_BOUNDARY_LAYOUT_HPP
#define GIV_ENC_BOUNDARY_LAYOUT_HPP

#include <Eigen/Core>
#include <cstddef>  // format.h uses size_t without including it
#include <cstdint>
#include <utility>
#include <vector>

#include "cut_open.hpp"
#include "format.h"
#include "giv/status.hpp"

namespace giv::enc {

// n_p >= 1 intervals per path, proportional to path_length[p], largest-remainder rounding, with
// sum_p multiplicity[p] * n_p == perimeter (multiplicity: 2 for mates, 1 for a hole loop).
// kInvalidArgument if the perimeter is too small for one interval per segment.
Status allocate_intervals(const std::vector<double>& path_length,
                          const std::vector<int>& multiplicity, uint32_t perimeter,
                          std::vector<uint32_t>* intervals);

// Segments in walk order, contiguous from perimeter coordinate 0.
fmt::TierLayout make_tier_layout(int grid_size, const std::vector<std::pair<int, bool>>& walk,
                                 const std::vector<uint32_t>& intervals);

// Checks the LAYT validity rules of format.h (tiling, mates, node continuity, ranges): kInternal.
Status check_layout_rules(const fmt::Layout& layout);
// check_layout_rules, then that every tier decodes to a closed manifold of the layout's genus
// whatever the samples (check_tier_topology, layout_check.hpp; kInvalidArgument naming the tier:
// grid too small).
Status check_layout(const fmt::Layout& layout);

// When a tier of a closed layout fails check_tier_topology (layout_check.hpp), moves intervals
// between paths until it passes: each move gives one more interval to the shortest path at the
// cut node the check names (else the shortest path) and takes one from the longest path not raised
// before, if that one is longer; at most 2 moves per path per tier. Updates `layout->tiers` and
// `intervals` ([tier][path], as chart's BoundaryAllocation). Returns the check's status for the
// first tier that cannot be fixed (refused by name), else ok.
Status fit_tier_topology(fmt::Layout* layout, const std::vector<std::pair<int, bool>>& walk,
                         std::vector<std::vector<uint32_t>>* intervals);

// Boundary samples are denser towards leaf nodes of the cut (limb tips, where the walk turns back
// on the mate): tip_warp maps the canonical grid fraction t in [0, 1] of segment i's path to the
// canonical arclength fraction, g(t) = t + kTipWarp t (1 - t) with the leaf at t = 1 (mirrored for
// a leaf at t = 0), so the arclength per grid step is 1 - kTipWarp times the mean at the tip and
// 1 + kTipWarp at the other end. Mates give the same function: their samples stay identical. On
// Samba (128 tier) the lossless Hausdorff mean drops from 0.0097 to 0.0083 (0.5: 0.0087; 0.75
// folded a frame: max 0.056), and qp 32-34 need ~20% fewer bytes at equal Hausdorff distance.
constexpr double kTipWarp = 0.6;
double tip_warp(const fmt::TierLayout& tier, size_t i, double t);
double tip_unwarp(const fmt::TierLayout& tier, size_t i, double f);  // inverse of tip_warp

// Perimeter coordinate (grid intervals, any real in [0, 4(n-1)]) -> square point in grid units.
Eigen::Vector2d perimeter_point(double s, int n);

// For every tier, makes the four corners mesh vertices: a corner falling strictly inside a boundary
// edge gets a vertex inserted on that 3D edge (the adjacent face is split). `cut->segments[i]` must
// correspond to `tier.segments[i]`. Returns the number of vertices inserted.
int insert_corner_vertices(CutOpenResult* cut, const std::vector<fmt::TierLayout>& tiers);

// Square position (grid units of `tier`) of every boundary vertex, appended as (vertex, uv) in
// walk order; each boundary vertex occurs once. Cut nodes and corners land exactly on grid points.
void boundary_positions(const CutOpenResult& cut, const fmt::TierLayout& tier,
                        std::vector<std::pair<int, Eigen::Vector2d>>* out);

}  // namespace giv::enc

#endif  // GIV_ENC_BOUNDARY_LAYOUT_HPP
