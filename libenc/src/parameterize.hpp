// Fixed-boundary linear parameterization of the cut disk onto the square (Tutte or Floater's mean
// value weights), flip/zero-area counts and Sander's L2 stretch.
#ifndef GIV_ENC_PARAMETERIZE_HPP
#define GIV_ENC_PARAMETERIZE_HPP

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "cut_open.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct ParamOptions {
  enum class Weights { kMeanValue, kTutte } weights = Weights::kMeanValue;
  // kAuto: SimplicialLDLT for Tutte (symmetric); for mean value weights, GMRES right-preconditioned
  // by the LDLT factorization of the symmetrized weights (fastest measured; parameterize_test).
  // kBiCGSTABLDLT: the same preconditioner with BiCGSTAB (two applications per step).
  enum class Solver {
    kAuto,
    kSparseLU,
    kBiCGSTABILUT,
    kBiCGSTABLDLT,
    kGMRESLDLT,
    kLDLT
  } solver = Solver::kAuto;
  int stretch_iterations = 0;  // Yoshizawa-Belyaev-Seidel reweighting w_ij /= sigma(v_j)
  // Relative residuals of the iterative solvers. `tolerance`: a returned plain map (its long limbs
  // are squeezed exponentially towards the cut tips: 1e-8 already flips faces there on Samba).
  // `reweighted_tolerance`: a returned reweighted map (spread out; 1e-8 moves no vertex by more
  // than ~1e-3 grid units against 1e-10). `intermediate_tolerance`: maps that only feed the next
  // reweighting (1e-6: ~1e-3 grid units in the result; 1e-4 moved vertices by ~0.1 and breaks the
  // first reweighting on Samba).
  double tolerance = 1e-10;
  double reweighted_tolerance = 1e-8;
  double intermediate_tolerance = 1e-6;
  // A map with flipped triangles is solved again from where it stands down to this residual
  // (0 = never).
  double polish_tolerance = 1e-13;
};

struct ParamStats {
  int flipped = 0, zero_area = 0;  // summed over tiers, of the returned maps
  double stretch_l2 = 0;           // normalized L2 stretch (>= 1) of tier 0
  int iterations = 0;  // iterative steps (fused over right-hand sides), all solves together
  int solves = 0;      // factorizations (1 + reweighting iterations)
  int polished = 0;    // maps solved again for flipped triangles (polish_tolerance)
};

// Solves for every vertex's square position, once per tier: `boundary[t]` fixes (vertex, uv in grid
// units) for tier t, every tier fixing the same vertex set; the matrix is factored once and the
// tiers (u and v) are right-hand sides. Vertices in no face are placed at the origin. uv[t][v] out.
// The returned map is the iterate choose_iterate picks from the tier-0 stretches.
Status parameterize(const CutMesh& mesh,
                    const std::vector<std::vector<std::pair<int, Eigen::Vector2d>>>& boundary,
                    const ParamOptions& options, std::vector<std::vector<Eigen::Vector2d>>* uv,
                    ParamStats* stats);

// Which parameterization iterate (0 = plain map, k = after k reweightings) to return, given each
// one's stretch: the last, unless its stretch exceeds kStretchBlowup times the least one (the
// reweighting diverged), then the latest within that factor. Flipped faces are not a criterion:
// on Samba the last iterate has 1-6 flipped faces of ~20k on a few frames, and falling back to an
// earlier iterate for them (as before) made the geometry image jump on those frames (tMSE 160 on
// frame 126, 120 back on 127) and chose an iterate of stretch 224 on frame 59. Picking the
// least-stretch iterate every frame switches iterates as well. Non-finite stretch counts as
// infinite.
constexpr double kStretchBlowup = 2.0;
int choose_iterate(const std::vector<double>& stretch);

// Normalized L2 stretch (Sander et al. 2001) of a map: 1 for an isometry up to scale.
double l2_stretch(const CutMesh& mesh, const std::vector<Eigen::Vector2d>& uv);

// Signed-area census of a map: faces with 2A < -eps (flipped) and |2A| <= eps (zero area).
void count_flips(const CutMesh& mesh, const std::vector<Eigen::Vector2d>& uv, int* flipped,
                 int* zero_area);

}  // namespace giv::enc

#endif  // GIV_ENC_PARAMETERIZE_HPP
