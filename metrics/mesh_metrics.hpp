// Surface-to-surface distortion metrics for benchmarking GIV against other mesh codecs:
// point-to-triangle distance (BVH), deterministic area-weighted surface sampling, symmetric
// Hausdorff / mean / RMS surface distance and MPEG D1 point-to-point PSNR (METHOD.md §8).
// Self-contained (standard library only) so that the same code measures every codec's output.
#ifndef GIV_METRICS_MESH_METRICS_HPP
#define GIV_METRICS_MESH_METRICS_HPP

#include <array>
#include <cstdint>
#include <vector>

namespace giv::metrics {

using Vec3 = std::array<double, 3>;

struct Mesh {
  std::vector<Vec3> V;
  std::vector<std::array<int, 3>> F;
};

double bbox_diagonal(const Mesh& m);
double surface_area(const Mesh& m);

// Closest-point queries against a mesh's triangles (median-split AABB tree; Ericson's
// closest-point-on-triangle). Degenerate triangles are handled (they reduce to segments/points).
class TriangleBvh {
 public:
  explicit TriangleBvh(const Mesh& mesh);
  // Distance from p to the surface; +inf for a mesh without faces.
  double distance(const Vec3& p) const;

 private:
  struct Node {
    Vec3 lo, hi;
    int left = -1, right = -1, begin = 0, end = 0;
  };
  int build(int begin, int end, std::vector<Vec3>& centroids);
  std::vector<std::array<Vec3, 3>> tris_;
  std::vector<int> order_;
  std::vector<Node> nodes_;
};

// Exact nearest-neighbour queries over a point set (kd-tree).
class PointCloudIndex {
 public:
  explicit PointCloudIndex(const std::vector<Vec3>& points);
  double squared_distance(const Vec3& p) const;  // to the nearest point; +inf if empty

 private:
  int build(int begin, int end, int depth);
  void query(int node, const Vec3& p, double* best) const;
  struct Node {
    int point = -1, axis = 0, left = -1, right = -1;
  };
  std::vector<Vec3> pts_;
  std::vector<Node> nodes_;
  std::vector<int> idx_;
};

// Area-weighted samples of the surface, `total` in all: triangle i gets the samples whose
// cumulative-area rank falls in it (floor(total * A_<=i / A) - floor(total * A_<i / A)), so the
// count is exact and proportional to area. Inside a triangle they are stratified: k cells of a
// ceil(sqrt(k))^2 grid in the unit square, jittered by a generator seeded from (seed, face index),
// folded into the triangle. Deterministic for a given mesh, count and seed.
std::vector<Vec3> sample_surface(const Mesh& m, int64_t total,
                                 uint64_t seed = 0x9e3779b97f4a7c15ull);

struct OneSided {
  double max = 0, mean = 0, rms = 0;  // absolute units; mean/rms over the area samples
  int64_t samples = 0;
};
// Distances from area samples of a (and, for the maximum only, a's vertices) to the surface of b.
OneSided one_sided(const std::vector<Vec3>& area_samples_of_a,
                   const std::vector<Vec3>& vertices_of_a, const TriangleBvh& b);

struct Report {
  double diag = 0;           // reference (a) bounding-box diagonal
  double hausdorff = 0;      // symmetric, relative to diag
  double mean = 0, rms = 0;  // symmetric = max of the two directions, relative to diag
  double hausdorff_ab = 0, hausdorff_ba = 0;  // one-sided, relative
  double mean_ab = 0, mean_ba = 0, rms_ab = 0, rms_ba = 0;
  double d1_mse = 0;   // max(mse_ab, mse_ba), absolute units^2
  double d1_psnr = 0;  // 10 log10(3 p^2 / d1_mse), dB
  double peak = 0;     // p used for the PSNR
  int64_t samples_a = 0, samples_b = 0;
};

struct Options {
  int64_t samples = 200000;  // per surface (area-weighted)
  double peak = 0;           // PSNR peak; 0 = the reference's bbox diagonal
  uint64_t seed = 0x9e3779b97f4a7c15ull;
};

// a is the reference (original), b the decoded mesh.
Report compare(const Mesh& a, const Mesh& b, const Options& options = {});

// D1 point-to-point MSE between two point sets: max of the two nearest-neighbour MSEs.
double d1_mse(const std::vector<Vec3>& a, const std::vector<Vec3>& b);

// Bjøntegaard delta rate (VCEG-M33) of `test` against `anchor`, in percent (negative = test needs
// fewer bits). Each curve is (rate, quality) points; log(rate) is interpolated as a function of
// quality with a monotone piecewise-cubic Hermite (PCHIP, Fritsch–Carlson) interpolant and
// integrated over the overlapping quality interval. Returns NaN with fewer than 2 points per curve
// or no overlap.
double bd_rate(std::vector<std::pair<double, double>> anchor,
               std::vector<std::pair<double, double>> test);

}  // namespace giv::metrics

#endif  // GIV_METRICS_MESH_METRICS_HPP
