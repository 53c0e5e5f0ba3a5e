#include "sample_tracking.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "chart_test_util.hpp"

namespace giv::enc {
namespace {

using namespace charttest;

// A flat k x k vertex grid over [0, n-1]^2 whose parameter positions are its own x, y: on it a
// sample's position tells its parameter point.
void flat_disk(int k, int n, CutMesh* cm, std::vector<Eigen::Vector2d>* uv) {
  const double h = double(n - 1) / (k - 1);
  for (int y = 0; y < k; ++y)
    for (int x = 0; x < k; ++x) {
      cm->V.emplace_back(x * h, y * h, 0.0);
      cm->orig.push_back(int(cm->V.size()) - 1);
      uv->emplace_back(x * h, y * h);
    }
  for (int y = 0; y + 1 < k; ++y)
    for (int x = 0; x + 1 < k; ++x) {
      const int a = y * k + x, b = a + 1, c = a + k, d = c + 1;
      cm->F.push_back({a, b, d});
      cm->F.push_back({a, d, c});
    }
}

GeometryImage grid_image(int n, Eigen::Vector2d (*offset)(double, double, int)) {
  GeometryImage img;
  img.n = n;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const Eigen::Vector2d p = Eigen::Vector2d(x, y) + offset(x, y, n);
      img.xyz.insert(img.xyz.end(), {float(p.x()), float(p.y()), 0.f});
    }
  return img;
}

Eigen::Vector2d no_offset(double, double, int) {
  return Eigen::Vector2d::Zero();
}

// A smooth slide, zero on the border, at most 1.2 grid units in the middle.
Eigen::Vector2d bump(double x, double y, int n) {
  const double s = std::sin(M_PI * x / (n - 1)) * std::sin(M_PI * y / (n - 1));
  return 1.2 * s * s * Eigen::Vector2d(1.0, -0.5);
}

TEST(SampleTracking, FollowsASmoothSlideOnAPlane) {
  const int n = 33;
  CutMesh cm;
  std::vector<Eigen::Vector2d> uv;
  flat_disk(9, n, &cm, &uv);
  const GeometryImage prev = grid_image(n, bump);
  GeometryImage img = grid_image(n, no_offset);
  const GeometryImage fresh = img;
  TrackStats ts;
  track_samples(cm, uv, prev, 2.0, &img, &ts);
  EXPECT_GT(ts.moved, (n - 2) * (n - 2) / 2);
  double before = 0, after = 0;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = 3 * (size_t(y) * n + x);
      const Eigen::Vector3d p(img.xyz[i], img.xyz[i + 1], img.xyz[i + 2]);
      const Eigen::Vector3d q(prev.xyz[i], prev.xyz[i + 1], prev.xyz[i + 2]);
      const Eigen::Vector3d f(fresh.xyz[i], fresh.xyz[i + 1], fresh.xyz[i + 2]);
      EXPECT_EQ(p.z(), 0.f);  // on the surface
      // Within the window of its grid point, inside the square.
      EXPECT_LE(std::abs(p.x() - x), 2.0 + 1e-4);
      EXPECT_LE(std::abs(p.y() - y), 2.0 + 1e-4);
      EXPECT_GE(p.x(), -1e-6);
      EXPECT_LE(p.x(), n - 1 + 1e-4);
      if (x == 0 || y == 0 || x == n - 1 || y == n - 1) {
        EXPECT_EQ(p, f);  // the cut: untouched
      }
      before += (f - q).squaredNorm();
      after += (p - q).squaredNorm();
    }
  // The slide is smooth, so the regularized flow removes most of it (the smoothness term keeps
  // the flow below the slide: about 77% of the squared distance goes).
  EXPECT_LT(after, 0.3 * before) << after << " vs " << before;
}

// The same slide of the parameter domain on a 65 and a 129 grid (in grid units it doubles).
Eigen::Vector2d domain_bump(double x, double y, int n) {
  return bump(x, y, n) * ((n - 1) / 64.0);
}

// Squared distance of img's interior samples to prev's.
double distance2(const GeometryImage& img, const GeometryImage& prev) {
  double d = 0;
  for (size_t i = 0; i < img.xyz.size(); ++i) d += std::pow(double(img.xyz[i]) - prev.xyz[i], 2);
  return d;
}

// A larger tier seeded with a smaller tier's flow does as well with its short solve as the full
// solve from zero, and better than the short solve from zero; a flow that is not a whole grid is
// ignored.
TEST(SampleTracking, SeededFromASmallerTier) {
  CutMesh cm_small, cm_large;
  std::vector<Eigen::Vector2d> uv_small, uv_large;
  flat_disk(9, 65, &cm_small, &uv_small);
  flat_disk(9, 129, &cm_large, &uv_large);
  GeometryImage small = grid_image(65, no_offset);
  TrackStats ts;
  TrackFlow flow;
  track_samples(cm_small, uv_small, grid_image(65, domain_bump), 4.0, &small, &ts, nullptr, &flow);
  ASSERT_EQ(flow.n, 65);
  ASSERT_EQ(flow.ux.size(), 65u * 65u);
  ASSERT_EQ(flow.uy.size(), 65u * 65u);

  const GeometryImage prev = grid_image(129, domain_bump);
  const GeometryImage fresh = grid_image(129, no_offset);
  GeometryImage full = fresh, seeded = fresh, bad_seed = fresh;
  track_samples(cm_large, uv_large, prev, 8.0, &full, &ts);
  TrackFlow out;
  track_samples(cm_large, uv_large, prev, 8.0, &seeded, &ts, &flow, &out);
  EXPECT_EQ(out.n, 129);
  const double before = distance2(fresh, prev);
  EXPECT_LT(distance2(full, prev), 0.3 * before);
  // Measured: 86.6 against 86.0 (a seed not scaled to the grid: 89.8; a zero seed: 93.1).
  EXPECT_LT(distance2(seeded, prev), 1.02 * distance2(full, prev))
      << distance2(seeded, prev) << " vs " << distance2(full, prev);

  // The short solve alone (a zero seed) does not get there: the seed carries the flow.
  TrackFlow zero = flow;
  std::fill(zero.ux.begin(), zero.ux.end(), 0.0);
  std::fill(zero.uy.begin(), zero.uy.end(), 0.0);
  GeometryImage from_zero = fresh;
  track_samples(cm_large, uv_large, prev, 8.0, &from_zero, &ts, &zero);
  EXPECT_GT(distance2(from_zero, prev), 1.05 * distance2(seeded, prev));
  TrackFlow partial = flow;
  partial.uy.pop_back();
  track_samples(cm_large, uv_large, prev, 8.0, &bad_seed, &ts, &partial);
  EXPECT_EQ(bad_seed.xyz, full.xyz);
}

TEST(SampleTracking, SlideBeyondTheWindowIsClamped) {
  const int n = 17;
  CutMesh cm;
  std::vector<Eigen::Vector2d> uv;
  flat_disk(5, n, &cm, &uv);
  const GeometryImage prev = grid_image(n, [](double, double, int) {
    return Eigen::Vector2d(3.0, 0.0);  // a rigid slide of 3 units (the border too)
  });
  GeometryImage img = grid_image(n, no_offset);
  TrackStats ts;
  track_samples(cm, uv, prev, 0.75, &img, &ts);
  EXPECT_GT(ts.moved, 0);
  for (int y = 1; y < n - 1; ++y)
    for (int x = 1; x < n - 1; ++x) {
      const size_t i = 3 * (size_t(y) * n + x);
      EXPECT_LE(img.xyz[i] - x, 0.75 + 1e-4);
      EXPECT_GE(img.xyz[i] - x, -1e-4);  // toward the previous samples, never away
      EXPECT_NEAR(img.xyz[i + 1], y, 1e-4);
    }
}

TEST(SampleTracking, SameImageStays) {
  const int n = 17;
  CutMesh cm;
  std::vector<Eigen::Vector2d> uv;
  flat_disk(6, n, &cm, &uv);
  GeometryImage img = grid_image(n, no_offset);
  const GeometryImage prev = img;
  TrackStats ts;
  track_samples(cm, uv, prev, 2.0, &img, &ts);
  EXPECT_EQ(ts.moved, 0);
  EXPECT_EQ(img.xyz, prev.xyz);
  // Another grid size: nothing is done.
  GeometryImage other = grid_image(9, no_offset);
  track_samples(cm, uv, other, 2.0, &img, &ts);
  EXPECT_EQ(ts.moved, 0);
}

// A broken map (non-finite parameter positions or samples; the encoder rejects such a frame after
// tracking) must not crash nor spread: the border stays, finite samples stay finite.
TEST(SampleTracking, NonFiniteMapIsSurvived) {
  const int n = 17;
  CutMesh cm;
  std::vector<Eigen::Vector2d> uv;
  flat_disk(6, n, &cm, &uv);
  uv[14] = Eigen::Vector2d(std::nan(""), 3.0);
  uv[20] = Eigen::Vector2d(1e300, -1e300);
  const GeometryImage prev = grid_image(n, bump);
  GeometryImage img = grid_image(n, no_offset);
  img.xyz[3 * (5 * n + 5)] = std::nanf("");
  const GeometryImage fresh = img;
  TrackStats ts;
  track_samples(cm, uv, prev, 2.0, &img, &ts);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = 3 * (size_t(y) * n + x);
      for (int c = 0; c < 3; ++c) {
        if (x == 0 || y == 0 || x == n - 1 || y == n - 1) {
          EXPECT_EQ(img.xyz[i + c], fresh.xyz[i + c]);
        }
        if (std::isfinite(fresh.xyz[i + c])) {
          EXPECT_TRUE(std::isfinite(img.xyz[i + c])) << x << "," << y;
        }
      }
    }
}

// The case it is for: the same shape triangulated another way (another frame's connectivity) is
// charted with its own map; tracking brings its samples nearer the first chart's, on its surface.
TEST(SampleTracking, RetriangulatedShapeNearsThePreviousChart) {
  TriMesh a = icosphere(4), b = cube_sphere(20);
  add_protrusions(&a);
  add_protrusions(&b);
  auto cut_of = [](const TriMesh& m) {
    std::vector<int> leaves;
    for (const auto& d : protrusion_dirs()) leaves.push_back(extreme_vertex(m, d));
    return tree_cut(m, extreme_vertex(m, Eigen::Vector3d(0, -0.3, 1).normalized()), leaves);
  };
  ChartOptions o;
  o.grid_sizes = {33};
  ChartResult ra, rb;
  ASSERT_TRUE(chart_frame(a, cut_of(a), o, nullptr, &ra).is_ok());
  ASSERT_TRUE(chart_frame(b, cut_of(b), o, &ra.allocation, &rb).is_ok());
  ASSERT_TRUE(rb.stats.allocation_reused);
  GeometryImage img = rb.images[0];
  TrackStats ts;
  track_samples(rb.map->cut_mesh, rb.map->uv[0], ra.images[0], 2.0, &img, &ts);
  EXPECT_GT(ts.moved, 0);
  EXPECT_GT(ts.mean_gain, 0);
  const int n = img.n;
  double before = 0, after = 0;
  std::vector<Eigen::Vector3d> moved;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      const size_t i = 3 * (size_t(y) * n + x);
      const Eigen::Vector3d p(img.xyz[i], img.xyz[i + 1], img.xyz[i + 2]);
      const Eigen::Vector3d f(rb.images[0].xyz[i], rb.images[0].xyz[i + 1],
                              rb.images[0].xyz[i + 2]);
      const Eigen::Vector3d q(ra.images[0].xyz[i], ra.images[0].xyz[i + 1],
                              ra.images[0].xyz[i + 2]);
      if (x == 0 || y == 0 || x == n - 1 || y == n - 1) {
        EXPECT_EQ(p, f);
      }
      if (p != f) moved.push_back(p);
      before += (f - q).squaredNorm();
      after += (p - q).squaredNorm();
    }
  EXPECT_LT(after, 0.95 * before) << after << " vs " << before;  // 0.89 at 33 x 33
  EXPECT_LT(max_distance(moved, b), 1e-5);  // every moved sample is on b's surface
}

}  // namespace
}  // namespace giv::enc
