#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <numeric>
#include <random>

#include "feature_test_meshes.hpp"
#include "feature_tracker.hpp"
#include "geodesic.hpp"
#include "geodesic_integral.hpp"
#include "hungarian.hpp"
#include "mesh_refine.hpp"
#include "mesh_topology.hpp"
#include "mesh_validate.hpp"
#include "persistence.hpp"
#include "test_data.hpp"

namespace giv::enc {
namespace {

struct Prepared {
  TriMesh mesh;
  MeshTopology topo;
  std::vector<double> len;
  MuResult mu;
};

Prepared prepare(TriMesh m, int max_bases = 32) {
  Prepared p;
  p.mesh = std::move(m);
  EXPECT_TRUE(build_topology(p.mesh, &p.topo).is_ok());
  p.len = edge_lengths(p.mesh, p.topo);
  MuOptions mo;
  mo.max_bases = max_bases;
  EXPECT_TRUE(geodesic_integral(p.mesh, p.topo, p.len, mo, &p.mu).is_ok());
  return p;
}

// Index of the protrusion whose tip direction is closest to p, and the angle to it.
std::pair<int, double> nearest_tip(const Eigen::Vector3d& p) {
  const auto tips = testmesh::protrusions();
  int best = -1;
  double best_ang = 10;
  for (size_t i = 0; i < tips.size(); ++i) {
    const double a = std::acos(std::clamp(p.normalized().dot(tips[i].first), -1.0, 1.0));
    if (a < best_ang) {
      best_ang = a;
      best = static_cast<int>(i);
    }
  }
  return {best, best_ang};
}

TEST(Persistence, SimpleFunctionOnAPath) {
  // A closed strip (icosphere) is overkill: use a mesh whose edge graph we know -- a fan of a
  // single vertex ring is not enough, so test on the sphere with f = height plus two bumps.
  TriMesh m = testmesh::icosphere(4);
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  std::vector<double> f(m.V.size());
  const Eigen::Vector3d a(0, 0, 1), b = Eigen::Vector3d(1, 0, 0.2).normalized();
  for (size_t v = 0; v < m.V.size(); ++v) {
    f[v] = 1.0 * std::exp(-(m.V[v] - a).squaredNorm() / 0.1) +
           0.5 * std::exp(-(m.V[v] - b).squaredNorm() / 0.1);
  }
  const auto mx = maxima_persistence(t, f);
  ASSERT_GE(mx.size(), 2u);
  EXPECT_TRUE(std::isinf(mx[0].persistence));
  EXPECT_GT(m.V[mx[0].extremum].dot(a), 0.99);
  EXPECT_GT(m.V[mx[1].extremum].dot(b), 0.99);
  EXPECT_NEAR(mx[1].persistence, mx[1].value - f[mx[1].saddle], 1e-12);
  EXPECT_GT(mx[1].persistence, 0.4);
  if (mx.size() > 2) {
    EXPECT_LT(mx[2].persistence, 0.01);
  }
  // Minima of -f = maxima of f.
  std::vector<double> g(f.size());
  for (size_t i = 0; i < f.size(); ++i) g[i] = -f[i];
  const auto mn = minima_persistence(t, g);
  ASSERT_EQ(mn.size(), mx.size());
  EXPECT_EQ(mn[1].extremum, mx[1].extremum);
  EXPECT_NEAR(mn[1].persistence, mx[1].persistence, 1e-12);
}

TEST(Hungarian, MatchesBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 10);
  for (int trial = 0; trial < 60; ++trial) {
    const int rows = 1 + trial % 5, cols = 1 + (trial / 5) % 6;
    std::vector<double> c(rows * cols);
    for (double& x : c) x = U(rng);
    std::vector<int> r2c;
    const double got = hungarian(c, rows, cols, &r2c);
    // Brute force over injective maps from the smaller side.
    double best = 1e300;
    if (rows <= cols) {
      std::vector<int> perm(cols);
      std::iota(perm.begin(), perm.end(), 0);
      do {
        double s = 0;
        for (int i = 0; i < rows; ++i) s += c[i * cols + perm[i]];
        best = std::min(best, s);
      } while (std::next_permutation(perm.begin(), perm.end()));
    } else {
      std::vector<int> perm(rows);
      std::iota(perm.begin(), perm.end(), 0);
      do {
        double s = 0;
        for (int j = 0; j < cols; ++j) s += c[perm[j] * cols + j];
        best = std::min(best, s);
      } while (std::next_permutation(perm.begin(), perm.end()));
    }
    EXPECT_NEAR(got, best, 1e-9) << rows << "x" << cols;
    double s = 0;
    std::vector<char> used(cols, 0);
    int assigned = 0;
    for (int i = 0; i < rows; ++i) {
      if (r2c[i] < 0) continue;
      EXPECT_FALSE(used[r2c[i]]);
      used[r2c[i]] = 1;
      s += c[i * cols + r2c[i]];
      ++assigned;
    }
    EXPECT_EQ(assigned, std::min(rows, cols));
    EXPECT_NEAR(s, got, 1e-9);
  }
}

TEST(Hungarian, DummiesLeaveExpensivePairsUnmatched) {
  // Row 1 is far from everything: it must stay unmatched; column 2 too.
  const std::vector<double> c = {0.1, 5,   5,  //
                                 5,   5,   5,  //
                                 5,   0.2, 5};
  std::vector<int> r2c;
  const double total = match_with_dummies(c, 3, 3, 1.0, &r2c);
  EXPECT_EQ(r2c[0], 0);
  EXPECT_EQ(r2c[1], -1);
  EXPECT_EQ(r2c[2], 1);
  EXPECT_NEAR(total, 0.1 + 0.2 + 1.0 + 1.0, 1e-12);
}

TEST(GeodesicIntegral, ExtremitiesAreTheFiveTips) {
  for (double noise : {0.0, 0.3}) {
    TriMesh m = testmesh::protruding_sphere(5, 0.0);
    const double h = 1.1 / 32;
    if (noise > 0) testmesh::radial_noise(&m, noise * h, 3);
    const auto t0 = std::chrono::steady_clock::now();
    Prepared p = prepare(m);
    const double ms =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3;
    const auto mx = maxima_persistence(p.topo, p.mu.mu_n);
    int raw_maxima = static_cast<int>(mx.size());
    std::vector<int> tips;
    for (const auto& pp : mx) {
      if (pp.persistence > 0.05) tips.push_back(pp.extremum);
    }
    std::printf(
        "noise %.1fh: %d local maxima, persistences %.3g %.3g %.3g %.3g %.3g | next %.3g; "
        "%zu bases, %.1f ms\n",
        noise, raw_maxima, mx[0].persistence, mx[1].persistence, mx[2].persistence,
        mx[3].persistence, mx[4].persistence, mx.size() > 5 ? mx[5].persistence : 0.0,
        p.mu.bases.size(), ms);
    ASSERT_EQ(tips.size(), 5u);
    std::vector<int> hit(5, 0);
    for (int v : tips) {
      const auto [k, ang] = nearest_tip(p.mesh.V[v]);
      EXPECT_LT(ang, 0.12);
      ++hit[k];
    }
    for (int k = 0; k < 5; ++k) EXPECT_EQ(hit[k], 1) << "tip " << k;
    if (noise > 0) {
      EXPECT_GT(raw_maxima, 5);
    }
  }
}

TEST(GeodesicIntegral, FewBasesKeepTheRanking) {
  // The extremities found with 16..256 bases are the same vertices (within 2 edges).
  const TriMesh m = testmesh::protruding_sphere(4, 0.2, 5);
  std::vector<std::vector<int>> tips_by_count;
  for (int nb : {256, 64, 32, 16}) {
    Prepared p = prepare(m, nb);
    std::vector<int> tips;
    for (const auto& pp : maxima_persistence(p.topo, p.mu.mu_n)) {
      if (pp.persistence > 0.05) tips.push_back(pp.extremum);
    }
    std::sort(tips.begin(), tips.end(), [&](int a, int b) {
      return nearest_tip(p.mesh.V[a]).first < nearest_tip(p.mesh.V[b]).first;
    });
    ASSERT_EQ(tips.size(), 5u) << nb << " bases";
    tips_by_count.push_back(tips);
  }
  const double h = 1.1 / 16;
  for (size_t c = 1; c < tips_by_count.size(); ++c) {
    double worst = 0;
    for (int k = 0; k < 5; ++k) {
      worst = std::max(worst, (m.V[tips_by_count[c][k]] - m.V[tips_by_count[0][k]]).norm());
    }
    std::printf("bases config %zu: max tip displacement vs 256 bases = %.2f edges\n", c, worst / h);
    EXPECT_LT(worst, 3 * h);
  }
}

TEST(GeodesicIntegral, RejectsDisconnected) {
  TriMesh a = testmesh::icosphere(2), b = testmesh::icosphere(1);
  const int n = static_cast<int>(a.V.size());
  for (auto& p : b.V) a.V.push_back(p + Eigen::Vector3d(3, 0, 0));
  for (auto f : b.F) a.F.push_back({f[0] + n, f[1] + n, f[2] + n});
  MeshTopology t;
  ASSERT_TRUE(build_topology(a, &t).is_ok());
  MuResult r;
  EXPECT_EQ(geodesic_integral(a, t, edge_lengths(a, t), {}, &r).code(), StatusCode::kBadMesh);
}

TEST(FeatureTracker, StableIdsOverRemeshedDeformingFrames) {
  FeatureTracker tracker;
  std::vector<int> id_of_tip;  // tip index -> feature id (from frame 0)
  Eigen::Vector3d centre0 = Eigen::Vector3d::Zero();
  for (int frame = 0; frame < 8; ++frame) {
    // Different sampling each frame (jitter seed), slight articulated motion.
    Prepared p = prepare(testmesh::protruding_sphere(4, 0.3, 100 + frame, 0.03 * frame));
    FeatureFrame ff;
    ASSERT_TRUE(tracker.track(p.mesh, p.topo, p.len, p.mu, nullptr, &ff).is_ok());
    ASSERT_EQ(ff.extremities.size(), 5u) << "frame " << frame;
    EXPECT_EQ(ff.dist.size(), 6u);
    std::vector<int> ids(5, -1);
    for (const auto& e : ff.extremities) ids[nearest_tip(e.position).first] = e.id;
    if (frame == 0) {
      id_of_tip = ids;
      centre0 = ff.centre.position;
      EXPECT_TRUE(ff.first);
    } else {
      EXPECT_EQ(ids, id_of_tip) << "frame " << frame;
      EXPECT_EQ(ff.appeared, 0);
      EXPECT_EQ(ff.vanished, 0);
      EXPECT_LT((ff.centre.position - centre0).norm(), 0.3) << "centre wandered";
    }
  }
}

TEST(FeatureTracker, FeatureAppearsAndVanishes) {
  FeatureTracker tracker;
  Prepared a = prepare(testmesh::protruding_sphere(4, 0.0));
  // Same body with the head flattened: one extremity fewer.
  TriMesh flat = testmesh::icosphere(4);
  for (auto& v : flat.V) {
    double r = testmesh::protrusion_radius(v);
    const double ang = std::acos(std::clamp(v.z(), -1.0, 1.0));
    r -= 0.8 * std::exp(-(ang / 0.28) * (ang / 0.28));
    v *= r;
  }
  Prepared b = prepare(flat);
  FeatureFrame fa, fb, fc;
  ASSERT_TRUE(tracker.track(a.mesh, a.topo, a.len, a.mu, nullptr, &fa).is_ok());
  ASSERT_TRUE(tracker.track(b.mesh, b.topo, b.len, b.mu, nullptr, &fb).is_ok());
  EXPECT_EQ(fa.extremities.size(), 5u);
  EXPECT_EQ(fb.extremities.size(), 4u);
  EXPECT_EQ(fb.vanished, 1);
  EXPECT_EQ(fb.appeared, 0);
  ASSERT_TRUE(tracker.track(a.mesh, a.topo, a.len, a.mu, nullptr, &fc).is_ok());
  EXPECT_EQ(fc.extremities.size(), 5u);
  EXPECT_EQ(fc.appeared, 1);
  // The reborn head gets a fresh id, the others keep theirs.
  int max_a = 0;
  for (const auto& e : fa.extremities) max_a = std::max(max_a, e.id);
  int new_ids = 0;
  for (const auto& e : fc.extremities) new_ids += e.id > max_a;
  EXPECT_EQ(new_ids, 1);
}

// The body of FeatureAppearsAndVanishes with the head lowered by `flatten` (0: full head).
TriMesh lowered_head(double flatten) {
  TriMesh m = testmesh::icosphere(4);
  for (auto& v : m.V) {
    double r = testmesh::protrusion_radius(v);
    const double ang = std::acos(std::clamp(v.z(), -1.0, 1.0));
    r -= flatten * std::exp(-(ang / 0.28) * (ang / 0.28));
    v *= r;
  }
  return m;
}

// Persistence of the mu maximum nearest the head tip (+z), 0 if there is none near it.
double head_persistence(const Prepared& p) {
  double best = 0;
  for (const auto& q : maxima_persistence(p.topo, p.mu.mu_n)) {
    const Eigen::Vector3d& x = p.mesh.V[size_t(q.extremum)];
    if (x.normalized().z() > 0.9) best = std::max(best, q.persistence);
  }
  return best;
}

// Birth hysteresis: after the first frame, an unmatched maximum becomes an extremity only from
// persistence * birth_ratio; a weak head that a first frame would take is not born later.
TEST(FeatureTracker, WeakNewExtremityIsNotBorn) {
  const double tau = FeatureOptions().persistence, ratio = FeatureOptions().birth_ratio;
  ASSERT_GT(ratio, 1.0);
  // A head lowered until its persistence lies between tau and tau * birth_ratio.
  double flatten = -1, pers = 0;
  for (double f = 0; f <= 0.8 && flatten < 0; f += 0.02) {
    const double pr = head_persistence(prepare(lowered_head(f)));
    if (pr > 1.05 * tau && pr < 0.95 * tau * ratio) flatten = f, pers = pr;
  }
  ASSERT_GE(flatten, 0)
      << "no head persistence between tau and tau * birth_ratio: adjust the shape";
  Prepared flat = prepare(lowered_head(0.8)), weak = prepare(lowered_head(flatten));
  auto extremities = [&](double birth_ratio, bool first_weak) {
    FeatureOptions o;
    o.birth_ratio = birth_ratio;
    FeatureTracker tracker(o);
    FeatureFrame a, b;
    if (!first_weak) {
      EXPECT_TRUE(tracker.track(flat.mesh, flat.topo, flat.len, flat.mu, nullptr, &a).is_ok());
    }
    EXPECT_TRUE(tracker.track(weak.mesh, weak.topo, weak.len, weak.mu, nullptr, &b).is_ok());
    return b.extremities.size();
  };
  const size_t in_first = extremities(ratio, true), born = extremities(1.0, false),
               held = extremities(ratio, false);
  EXPECT_EQ(in_first, 5u) << "head persistence " << pers << " (tau " << tau << ")";
  EXPECT_EQ(born, 5u) << "without the hysteresis the head is born";
  EXPECT_EQ(held, 4u) << "head persistence " << pers << " < tau * birth_ratio: not born";
}

// Real data: tvmc-collision frames 0-11, largest piece, refined as the encoder does. Its corners
// are near-symmetric maxima of mu that take turns as the global one; without track_radius the
// extremity jumps between them (and the cut with it) in most frames, with it the track stays.
TEST(FeatureTracker, TrackStaysOnASymmetricShape) {
  const std::string dir = testdata::data_dir() + "/tvmc-collision";
  if (!std::filesystem::exists(dir + "/frame_0011.ply")) GTEST_SKIP() << "no data in " << dir;
  std::vector<TriMesh> raw;
  ASSERT_TRUE(testdata::read_frames(dir, 0, 12, &raw));
  std::vector<Prepared> frames;
  for (const TriMesh& m : raw) {
    ValidationOptions vo;
    vo.keep_largest_component = true;
    TriMesh piece;
    ASSERT_TRUE(validate_mesh(m, "collision", vo, &piece).is_ok());
    refine_longest_edges(&piece, 8000);
    frames.push_back(prepare(std::move(piece), 16));  // the cut graph builder's mu_max_bases
  }
  // Frames where extremity 1 moved by more than a quarter of the diagonal.
  auto jumps = [&](double track_radius) {
    FeatureOptions o;
    o.track_radius = track_radius;
    FeatureTracker tracker(o);
    int n = 0;
    Eigen::Vector3d last;
    bool have = false;
    for (const Prepared& p : frames) {
      FeatureFrame f;
      EXPECT_TRUE(tracker.track(p.mesh, p.topo, p.len, p.mu, nullptr, &f).is_ok());
      for (const Feature& e : f.extremities) {
        if (e.id != 1) continue;
        n += have && (e.position - last).norm() > 0.25 * bbox_diagonal(p.mesh);
        last = e.position, have = true;
      }
    }
    return n;
  };
  const int off = jumps(0), on = jumps(FeatureOptions().track_radius);
  ASSERT_GE(off, 5) << "the extremity no longer jumps here: pick other frames";
  EXPECT_EQ(on, 0) << off << " jumps without track_radius";
}
}  // namespace
}  // namespace giv::enc
