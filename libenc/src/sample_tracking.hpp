// Sample tracking: a frame charted afresh (its own cut-open mesh and map) has every sample slide a
// little over its surface with respect to the frame before, because each frame's map is solved on
// its own connectivity. Tracking warps the frame's parameter domain by a smooth flow u (zero on the
// border, at most a few grid units) so that the surface at each grid point g + u(g) comes near the
// previous frame's sample at g: consecutive geometry images then differ by the motion and the
// change of shape more than by the slide, and every sample stays on the frame's surface.
#ifndef GIV_ENC_SAMPLE_TRACKING_HPP
#define GIV_ENC_SAMPLE_TRACKING_HPP

#include <Eigen/Core>
#include <vector>

#include "chart.hpp"
#include "cut_open.hpp"

namespace giv::enc {

struct TrackStats {
  int moved = 0;  // interior samples that moved
  double mean_gain =
      0;  // mean over moved samples of how much nearer their previous sample they are
};

// The flow per grid point (row-major, grid units of an n x n grid).
struct TrackFlow {
  int n = 0;
  std::vector<double> ux, uy;
};

// Warps the interior samples of `img` (resampled from the cut mesh `cm` at parameter positions
// `uv`, in grid units) toward the samples of `prev` (the same tier of the frame before, same grid
// size): the flow minimizes sum |S(g + u(g)) - prev(g)|^2 + alpha |grad u|^2 (S: the surface over
// the parameter domain, piecewise linear) by Gauss-Newton with Gauss-Seidel sweeps, each point
// kept within `radius` grid units of g per axis and inside the square. Samples on the square's
// border (the cut, written to both mates) are not touched; a point the map does not cover (a
// fold) keeps its last position.
// `init`: the flow of the same frame on another grid of the same parameter domain (a smaller
// tier), resampled and scaled to this grid as the starting point; the solve is then one short
// Gauss-Newton step instead of three. Ignored unless it is a whole n' x n' flow (n' >= 2).
// `out` (optional) receives the final flow.
void track_samples(const CutMesh& cm, const std::vector<Eigen::Vector2d>& uv,
                   const GeometryImage& prev, double radius, GeometryImage* img, TrackStats* stats,
                   const TrackFlow* init = nullptr, TrackFlow* out = nullptr);

}  // namespace giv::enc

#endif  // GIV_ENC_SAMPLE_TRACKING_HPP
