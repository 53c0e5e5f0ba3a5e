// Resampling of a parameterized cut disk on the N x N grid of one tier: interior samples by
// rasterizing the parameter-space triangles, boundary samples once per cut path and copied
// bit-identically to both mates.
#ifndef GIV_ENC_RESAMPLE_HPP
#define GIV_ENC_RESAMPLE_HPP

#include <Eigen/Core>
#include <cstddef>  // format.h uses size_t without including it
#include <vector>

#include "cut_graph.hpp"
#include "cut_open.hpp"
#include "format.h"
#include "mesh.hpp"

namespace giv::enc {

// Point at arclength fraction f along `path` (canonical direction) on `mesh`, for sample j of a
// segment of n intervals: j == 0 and j == n give the node vertices exactly.
Eigen::Vector3d sample_path_at(const TriMesh& mesh, const CutGraph::Path& path, double f,
                               uint32_t j, uint32_t n);

// Fills xyz[(y*n + x)*3 + c] (n = tier.grid_size). `uv` are the cut-mesh vertex positions in grid
// units for this tier. Grid points the rasterizer misses (none on a valid map) take the value of
// the nearest filled one; their number is returned in *unfilled.
void resample_tier(const TriMesh& mesh, const CutGraph& cut, const CutMesh& cut_mesh,
                   const std::vector<Eigen::Vector2d>& uv, const fmt::TierLayout& tier,
                   std::vector<float>* xyz, int* unfilled);

}  // namespace giv::enc

#endif  // GIV_ENC_RESAMPLE_HPP
