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
double bbox_max_side(const Mesh& m);  // largest side of the axis-aligned bounding box
double surface_area(const Mesh& m);
// Unit normal of every face by the right-hand rule over (v0, v1, v2); {0,0,0} for a face of zero
// area.
std::vector<Vec3> face_normals(const Mesh& m);
// Unit area-weighted vertex normals (sum of the incident faces' cross products); {0,0,0} where
// that sum vanishes.
std::vector<Vec3> vertex_normals(const Mesh& m);

// Closest-point queries against a mesh's triangles (median-split AABB tree; Ericson's
// closest-point-on-triangle). Degenerate triangles are handled (they reduce to segments/points).
class TriangleBvh {
 public:
  explicit TriangleBvh(const Mesh& mesh);
  // Distance from p to the surface; +inf for a mesh without faces.
  double distance(const Vec3& p) const;
  // As distance(), and the index (into the mesh's faces) of a triangle holding the closest point
  // (-1 for a mesh without faces).
  double closest_face(const Vec3& p, int* face) const;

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
  // Index of the nearest point (-1 if empty), its squared distance in *d2.
  int nearest(const Vec3& p, double* d2) const;

 private:
  int build(int begin, int end, int depth);
  void query(int node, const Vec3& p, double* best, int* best_index) const;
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
// The same samples, with the index of the face each one lies on in *faces.
std::vector<Vec3> sample_surface(const Mesh& m, int64_t total, uint64_t seed,
                                 std::vector<int>* faces);

struct OneSided {
  double max = 0, mean = 0, rms = 0;  // absolute units; mean/rms over the area samples
  int64_t samples = 0;
};
// Distances from area samples of a (and, for the maximum only, a's vertices) to the surface of b.
// closest_faces (optional): per area sample, the face of b holding its closest point.
OneSided one_sided(const std::vector<Vec3>& area_samples_of_a,
                   const std::vector<Vec3>& vertices_of_a, const TriangleBvh& b,
                   std::vector<int>* closest_faces = nullptr);

// Normal deviation of a test surface b from a reference a (bench/README.md, "Normals"): over
// area samples of b, the angle between the normal of b's triangle under the sample and a's
// normal at the matched point. Sample-weighted = area-weighted (the samples are proportional to
// area). Samples whose either normal is zero (a degenerate triangle) are left out.
struct NormalDeviation {
  double mean_deg = 0;        // mean angle, degrees
  double wrong_fraction = 0;  // fraction of b's area whose angle exceeds 90 degrees
  int64_t samples = 0;        // samples that entered the mean
};

struct Report {
  double diag = 0;           // reference (a) bounding-box diagonal
  double hausdorff = 0;      // symmetric, relative to diag
  double mean = 0, rms = 0;  // symmetric = max of the two directions, relative to diag
  double hausdorff_ab = 0, hausdorff_ba = 0;  // one-sided, relative
  double mean_ab = 0, mean_ba = 0, rms_ab = 0, rms_ba = 0;
  double d1_mse = 0;   // max(mse_ab, mse_ba), absolute units^2
  double d1_psnr = 0;  // 10 log10(3 p^2 / d1_mse), dB
  double peak = 0;     // p used for the PSNR
  // D2 (MPEG point-to-plane, pc_error's definition on the two sample sets): direction X->Y sums
  // ((x - y) . n_y)^2 over the samples x of X, y the nearest sample of Y (kd-tree) and n_y the
  // unit normal of the triangle y lies on; symmetric = max of the two directions' means.
  double d2_mse = 0;
  double d2_psnr = 0;  // 10 log10(3 p^2 / d2_mse) with p = peak (default: a's bbox diagonal)
  // The same PSNRs with MPEG's peak: the largest side of a's bounding box (the "resolution" of
  // pc_error is 2^b - 1 for coordinates quantized to b bits over that side).
  double peak_mpeg = 0, d1_psnr_mpeg = 0, d2_psnr_mpeg = 0;
  // Normals of b against a: `normals` at the closest point of a's surface (its face normal; 0 for
  // a against itself), `normals_vertex` against the area-weighted normal of a's nearest vertex
  // (the issue 17 measurement's method: a against itself is not 0).
  NormalDeviation normals, normals_vertex;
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

// D1 and D2 between two point sets with unit normals (one per point; see Report::d2_mse).
struct PointErrors {
  double d1_ab = 0, d1_ba = 0, d2_ab = 0, d2_ba = 0;  // mean squared, absolute units^2
  double d1() const { return d1_ab > d1_ba ? d1_ab : d1_ba; }
  double d2() const { return d2_ab > d2_ba ? d2_ab : d2_ba; }
};
PointErrors point_errors(const std::vector<Vec3>& a, const std::vector<Vec3>& normals_a,
                         const std::vector<Vec3>& b, const std::vector<Vec3>& normals_b);

// Bjøntegaard delta rate (VCEG-M33) of `test` against `anchor`, in percent (negative = test needs
// fewer bits). Each curve is (rate, quality) points; log(rate) is interpolated as a function of
// quality with a monotone piecewise-cubic Hermite (PCHIP, Fritsch–Carlson) interpolant and
// integrated over the overlapping quality interval. Returns NaN with fewer than 2 points per curve
// or no overlap.
double bd_rate(std::vector<std::pair<double, double>> anchor,
               std::vector<std::pair<double, double>> test);

}  // namespace giv::metrics

#endif  // GIV_METRICS_MESH_METRICS_HPP
