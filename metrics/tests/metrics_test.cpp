// Known answers for the benchmark metrics: translated cubes, concentric spheres, a point above a
// triangle, D1 of shifted point sets, BD-rate of scaled curves.
#include <gtest/gtest.h>

#include <cmath>

#include "mesh_metrics.hpp"

using namespace giv::metrics;

namespace {

Mesh cube(double s, Vec3 t) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.V.push_back({t[0] + s * (i & 1), t[1] + s * ((i >> 1) & 1), t[2] + s * ((i >> 2) & 1)});
  m.F = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
         {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// Geodesic-style sphere: subdivided octahedron projected to radius r.
Mesh sphere(double r, int n) {
  Mesh m;
  const Vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  const int oct[8][3] = {{0, 2, 4}, {2, 1, 4}, {1, 3, 4}, {3, 0, 4},
                         {2, 0, 5}, {1, 2, 5}, {3, 1, 5}, {0, 3, 5}};
  for (const auto& f : oct) {
    const Vec3 &a = axes[f[0]], &b = axes[f[1]], &c = axes[f[2]];
    const int base = static_cast<int>(m.V.size());
    auto id = [&](int i, int j) { return base + i * (n + 1) - i * (i - 1) / 2 + j; };
    for (int i = 0; i <= n; ++i)
      for (int j = 0; j <= n - i; ++j) {
        const double u = double(i) / n, v = double(j) / n, w = 1 - u - v;
        Vec3 p{w * a[0] + u * b[0] + v * c[0], w * a[1] + u * b[1] + v * c[1],
               w * a[2] + u * b[2] + v * c[2]};
        const double l = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        m.V.push_back({r * p[0] / l, r * p[1] / l, r * p[2] / l});
      }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n - i; ++j) {
        m.F.push_back({id(i, j), id(i + 1, j), id(i, j + 1)});
        if (j + 1 < n - i) m.F.push_back({id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
      }
  }
  return m;  // vertices on octant seams are duplicated: irrelevant for distances
}

}  // namespace

TEST(PointTriangle, Regions) {
  Mesh t;
  t.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  t.F = {{0, 1, 2}};
  const TriangleBvh bvh(t);
  EXPECT_NEAR(bvh.distance({0.2, 0.2, 0.5}), 0.5, 1e-12);          // face interior
  EXPECT_NEAR(bvh.distance({-1, -1, 0}), std::sqrt(2.0), 1e-12);   // vertex region
  EXPECT_NEAR(bvh.distance({1, 1, 0}), std::sqrt(0.5), 1e-12);     // hypotenuse edge
  EXPECT_NEAR(bvh.distance({0.5, -2, 1}), std::sqrt(5.0), 1e-12);  // edge y = 0
}

TEST(PointTriangle, DegenerateTriangle) {
  Mesh t;
  t.V = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  t.F = {{0, 1, 2}};
  EXPECT_NEAR(TriangleBvh(t).distance({1.5, 1, 0}), 1.0, 1e-12);
}

TEST(Sampling, CountAreaAndDeterminism) {
  const Mesh c = cube(2, {0, 0, 0});
  EXPECT_NEAR(surface_area(c), 24, 1e-12);
  const auto s1 = sample_surface(c, 12345), s2 = sample_surface(c, 12345);
  ASSERT_EQ(s1.size(), 12345u);
  EXPECT_EQ(s1, s2);
  // Every sample lies on the surface and each of the 6 faces gets about 1/6 of them.
  const TriangleBvh bvh(c);
  int on_top = 0;
  for (const Vec3& p : s1) {
    EXPECT_LT(bvh.distance(p), 1e-12);
    if (std::fabs(p[2] - 2) < 1e-12) ++on_top;
  }
  EXPECT_NEAR(on_top, 12345 / 6.0, 2);
}

TEST(Compare, IdenticalMeshesAreZero) {
  const Mesh s = sphere(1, 8);
  const Report r = compare(s, s, {20000});
  EXPECT_LT(r.hausdorff, 1e-12);
  EXPECT_LT(r.rms, 1e-12);
  EXPECT_EQ(r.d1_mse, 0);
}

TEST(Compare, TranslatedCube) {
  // Unit cube vs the same cube moved by t along x (t < 1). B->A: the face x = 1+t is t from A;
  // the far corners are also t away; so h(B,A) = t, and by symmetry h(A,B) = t.
  const double t = 0.1;
  const Mesh a = cube(1, {0, 0, 0}), b = cube(1, {t, 0, 0});
  const Report r = compare(a, b, {100000});
  const double diag = std::sqrt(3.0);
  EXPECT_NEAR(r.diag, diag, 1e-12);
  EXPECT_NEAR(r.hausdorff * diag, t, 1e-9);
  // Mean over A->B, per face of A (area 1 each, 6 in all):
  // - x = 0: t from B's face x = t;
  // - x = 1: inside B, min(t, distance to the square's border m): E = int_0^t (1-2s)^2 ds;
  // - the 4 sides: 0 except the strip x in [0, t), at distance t - x.
  const double mean_x1 = t - 2 * t * t + 4 * t * t * t / 3;
  const double ms_x1 = t * t - 8 * t * t * t / 3 + 2 * t * t * t * t;
  const double expected_mean = (t + mean_x1 + 4 * (t * t / 2)) / 6;
  const double expected_ms = (t * t + ms_x1 + 4 * (t * t * t / 3)) / 6;
  EXPECT_NEAR(r.mean_ab * diag, expected_mean, 3e-3 * t);
  EXPECT_NEAR(r.rms_ab * diag, std::sqrt(expected_ms), 3e-3 * t);
  // The cubes are congruent, so B->A gives the same figures.
  EXPECT_NEAR(r.mean_ba * diag, expected_mean, 3e-3 * t);
}

TEST(Compare, ScaledSphere) {
  // Concentric spheres of radius 1 and 1.05: every distance is 0.05 up to the polygonal
  // approximation error of the mesh (chord sag <= r (1 - cos(h/2r)) with n = 32).
  const Mesh a = sphere(1, 32), b = sphere(1.05, 32);
  const Report r = compare(a, b, {50000});
  const double sag = 1.05 * (1 - std::cos(M_PI / 2 / 32));
  EXPECT_NEAR(r.hausdorff * r.diag, 0.05, sag + 1e-3);
  EXPECT_NEAR(r.mean * r.diag, 0.05, sag + 1e-3);
  EXPECT_NEAR(r.rms * r.diag, 0.05, sag + 1e-3);
  EXPECT_GT(r.d1_psnr, 0);
}

TEST(Compare, AnalyticHausdorffIsOneSidedMax) {
  // A unit square (two triangles) vs the same square plus a thin spike triangle rising to z = h:
  // h(B, A) = h (the spike tip), h(A, B) = 0, so the symmetric Hausdorff is h.
  Mesh a;
  a.V = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  a.F = {{0, 1, 2}, {0, 2, 3}};
  Mesh b = a;
  b.V.push_back({0.5, 0.5, 0.3});
  b.F.push_back({0, 1, 4});
  const Report r = compare(a, b, {20000});
  EXPECT_NEAR(r.hausdorff_ba * r.diag, 0.3, 1e-12);  // the tip is a vertex: measured exactly
  EXPECT_LT(r.hausdorff_ab, 1e-12);
  EXPECT_NEAR(r.hausdorff * r.diag, 0.3, 1e-12);
}

TEST(D1, ShiftedPointSets) {
  // Grid with spacing 1 shifted by 0.25 along x: every nearest neighbour is 0.25 away.
  std::vector<Vec3> a, b;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j)
      a.push_back({double(i), double(j), 0}), b.push_back({i + 0.25, double(j), 0});
  EXPECT_NEAR(d1_mse(a, b), 0.0625, 1e-12);
  // PointCloudIndex against brute force on an irregular set.
  std::vector<Vec3> c;
  for (int i = 0; i < 500; ++i)
    c.push_back({std::sin(i * 1.7), std::cos(i * 0.37), std::sin(i * 0.11)});
  const PointCloudIndex idx(c);
  for (int q = 0; q < 50; ++q) {
    const Vec3 p{std::cos(q * 0.9), std::sin(q * 2.3), std::cos(q * 0.5)};
    double best = 1e300;
    for (const Vec3& x : c)
      best = std::min(best, (x[0] - p[0]) * (x[0] - p[0]) + (x[1] - p[1]) * (x[1] - p[1]) +
                                (x[2] - p[2]) * (x[2] - p[2]));
    EXPECT_DOUBLE_EQ(idx.squared_distance(p), best);
  }
}

TEST(BdRate, ScaledRateIsConstantPercent) {
  // The test curve needs 20% fewer bits at every quality: BD-rate = -20%, whatever the shape.
  std::vector<std::pair<double, double>> anchor, test;
  const double q[] = {30, 34, 37, 41, 45};
  const double r[] = {100, 180, 260, 500, 900};
  for (int i = 0; i < 5; ++i) anchor.push_back({r[i], q[i]}), test.push_back({0.8 * r[i], q[i]});
  EXPECT_NEAR(bd_rate(anchor, test), -20, 1e-9);
  EXPECT_NEAR(bd_rate(test, anchor), 25, 1e-9);
  // Exponential rate-quality (ln R linear in q): shifting quality by +1 dB at slope k is a rate
  // factor exp(-k) over the overlap.
  std::vector<std::pair<double, double>> a2, t2;
  const double k = 0.2;
  for (int i = 0; i < 6; ++i) {
    const double qq = 30 + 3 * i;
    a2.push_back({std::exp(k * qq), qq});
    t2.push_back({std::exp(k * qq), qq + 1});
  }
  EXPECT_NEAR(bd_rate(a2, t2), (std::exp(-k) - 1) * 100, 1e-6);
  EXPECT_TRUE(std::isnan(bd_rate({{1, 1}}, t2)));
}

namespace {
// Square plate [0,s]^2 at height z, n x n quads.
Mesh plate(double s, int n, Vec3 t) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.V.push_back({t[0] + s * i / n, t[1] + s * j / n, t[2]});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int v = j * (n + 1) + i;
      m.F.push_back({v, v + 1, v + n + 2});
      m.F.push_back({v, v + n + 2, v + n + 1});
    }
  return m;
}
}  // namespace

TEST(D2, NormalOffsetCountsTangentialDoesNot) {
  // Parallel plates 0.01 apart: every sample's error is along the normal, D2 = D1 = 0.01^2 up to
  // the in-plane part of D1 (sample spacing), D2 exactly.
  const Mesh a = plate(1, 4, {0, 0, 0}), up = plate(1, 4, {0, 0, 0.01});
  Options o;
  o.samples = 20000;
  const Report r = compare(a, up, o);
  EXPECT_NEAR(r.d2_mse, 1e-4, 1e-12);
  EXPECT_GE(r.d1_mse, r.d2_mse);
  // The same plate slid within its plane: D2 ~ 0 (only where the plates do not overlap, near
  // the rim, may the nearest sample be off the plane: still in the plane, projection 0), D1 > 0.
  const Mesh slid = plate(1, 4, {0.003, 0, 0});
  const Report s = compare(a, slid, o);
  EXPECT_LT(s.d2_mse, 1e-20);
  EXPECT_GT(s.d1_mse, 1e-7);
  // PSNR with the two peaks: the diagonal (sqrt 2 for the unit plate, z extent 0) and MPEG's
  // largest bounding-box side (1).
  EXPECT_NEAR(r.d2_psnr, 10 * std::log10(3 * 2.0 / 1e-4), 1e-6);
  EXPECT_NEAR(r.d2_psnr_mpeg, 10 * std::log10(3 * 1.0 / 1e-4), 1e-6);
}

TEST(Normals, SelfIsZeroFlippedIsWrong) {
  const Mesh s = sphere(1, 12);
  Options o;
  o.samples = 20000;
  const Report self = compare(s, s, o);
  EXPECT_LT(self.normals.mean_deg, 1e-6);
  EXPECT_EQ(self.normals.wrong_fraction, 0);
  // Nearest-vertex normals differ from the face normals by the faceting: small but not 0.
  EXPECT_GT(self.normals_vertex.mean_deg, 0.1);
  EXPECT_LT(self.normals_vertex.mean_deg, 10);
  EXPECT_EQ(self.normals_vertex.wrong_fraction, 0);
  // Every face reversed: 180 degrees everywhere, all the area faces the wrong way.
  Mesh flipped = s;
  for (auto& f : flipped.F) std::swap(f[1], f[2]);
  const Report all = compare(s, flipped, o);
  EXPECT_NEAR(all.normals.mean_deg, 180, 1e-6);
  EXPECT_EQ(all.normals.wrong_fraction, 1);
  // One octant of eight reversed: an eighth of the area (by symmetry of the octahedron).
  Mesh part = s;
  for (size_t i = 0; i < part.F.size() / 8; ++i) std::swap(part.F[i][1], part.F[i][2]);
  const Report some = compare(s, part, o);
  EXPECT_NEAR(some.normals.wrong_fraction, 0.125, 0.01);
  EXPECT_NEAR(some.normals.mean_deg, 180 * 0.125, 2);
  // A squashed copy tilts every normal off the pole-to-equator band: a mean angle, no flips.
  Mesh squashed = s;
  for (auto& v : squashed.V) v[2] *= 0.5;
  const Report sq = compare(s, squashed, o);
  EXPECT_GT(sq.normals.mean_deg, 5);
  EXPECT_EQ(sq.normals.wrong_fraction, 0);
}

TEST(D2, PointErrorsMatchD1) {
  std::vector<Vec3> a, b, n;
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      a.push_back({double(i), double(j), 0}), b.push_back({i + 0.25, double(j), 0.1});
      n.push_back({0, 0, 1});
    }
  const PointErrors e = point_errors(a, n, b, n);
  EXPECT_NEAR(e.d1(), d1_mse(a, b), 1e-12);
  EXPECT_NEAR(e.d2(), 0.01, 1e-12);
}
