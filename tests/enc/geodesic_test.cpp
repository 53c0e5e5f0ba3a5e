#include "geodesic.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>

#include "feature_test_meshes.hpp"
#include "mesh_topology.hpp"

namespace giv::enc {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Errors {
  double mean_rel = 0, max_rel = 0;
};

Errors great_circle_errors(const TriMesh& m, int src, const std::vector<double>& d, double h) {
  Errors e;
  int n = 0;
  for (size_t v = 0; v < m.V.size(); ++v) {
    const double g = std::acos(std::clamp(m.V[src].dot(m.V[v]), -1.0, 1.0));
    if (g < 3 * h || g > M_PI - 3 * h)
      continue;  // near the source/antipode: relative error blows up
    const double rel = (d[v] - g) / g;
    e.mean_rel += rel;
    e.max_rel = std::max(e.max_rel, std::abs(rel));
    ++n;
  }
  e.mean_rel /= n;
  return e;
}

TEST(Geodesic, HeatAndDijkstraVsGreatCircle) {
  for (int level : {3, 5}) {
    const TriMesh m = testmesh::icosphere(level);
    MeshTopology topo;
    ASSERT_TRUE(build_topology(m, &topo).is_ok());
    const auto len = edge_lengths(m, topo);
    auto t0 = std::chrono::steady_clock::now();
    DijkstraResult dj;
    DijkstraQuery q;
    q.sources = {0};
    dijkstra(topo, len, q, &dj);
    const double t_dij = seconds_since(t0);
    HeatGeodesic heat;
    t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(heat.init(m, topo).is_ok());
    const double t_fac = seconds_since(t0);
    std::vector<double> hd;
    t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(heat.distance({0}, &hd).is_ok());
    const double t_solve = seconds_since(t0);
    const Errors ed = great_circle_errors(m, 0, dj.dist, heat.mean_edge());
    const Errors eh = great_circle_errors(m, 0, hd, heat.mean_edge());
    std::printf(
        "V=%zu dijkstra mean %+.2f%% max %.1f%% (%.2f ms) | heat mean %+.2f%% max %.1f%% "
        "(factor %.1f ms, solve %.2f ms)\n",
        m.V.size(), 100 * ed.mean_rel, 100 * ed.max_rel, 1e3 * t_dij, 100 * eh.mean_rel,
        100 * eh.max_rel, 1e3 * t_fac, 1e3 * t_solve);
    EXPECT_GT(ed.mean_rel, 0.03);  // Dijkstra is biased upward
    EXPECT_LT(std::abs(eh.mean_rel), 0.02);
    EXPECT_LT(eh.max_rel, 0.08);
    EXPECT_NEAR(heat.total_area(), 4 * M_PI, 0.05 * 4 * M_PI);
  }
}

TEST(Geodesic, DijkstraPathsTargetsAndBlocking) {
  const TriMesh m = testmesh::icosphere(3);
  MeshTopology topo;
  ASSERT_TRUE(build_topology(m, &topo).is_ok());
  const auto len = edge_lengths(m, topo);
  DijkstraResult r;
  DijkstraQuery q;
  q.sources = {0};
  dijkstra(topo, len, q, &r);
  // Antipode of vertex 0 (icosphere vertices come in antipodal pairs).
  int anti = 0;
  for (size_t v = 0; v < m.V.size(); ++v) {
    if (m.V[v].dot(m.V[0]) < m.V[anti].dot(m.V[0])) anti = static_cast<int>(v);
  }
  const auto path = r.path_to(anti);
  ASSERT_GE(path.size(), 2u);
  EXPECT_EQ(path.front(), 0);
  EXPECT_EQ(path.back(), anti);
  double plen = 0;
  for (size_t i = 1; i < path.size(); ++i) {
    const int e = topo.find_edge(path[i - 1], path[i]);
    ASSERT_GE(e, 0);
    plen += len[e];
  }
  EXPECT_NEAR(plen, r.dist[anti], 1e-12);

  // Target stop: the search ends at the nearest target.
  std::vector<char> target(m.V.size(), 0);
  target[anti] = 1;
  target[path[path.size() / 2]] = 1;
  DijkstraResult rt;
  q.target = &target;
  dijkstra(topo, len, q, &rt);
  EXPECT_EQ(rt.reached_target, path[path.size() / 2]);

  // Blocking the whole equator band (except nothing) disconnects the poles.
  std::vector<char> blocked(m.V.size(), 0);
  const Eigen::Vector3d axis = m.V[0];
  for (size_t v = 0; v < m.V.size(); ++v) blocked[v] = std::abs(m.V[v].dot(axis)) < 0.1;
  q.target = nullptr;
  q.blocked_vertex = &blocked;
  DijkstraResult rb;
  dijkstra(topo, len, q, &rb);
  EXPECT_FALSE(std::isfinite(rb.dist[anti]));
  EXPECT_TRUE(rb.path_to(anti).empty());

  // Radius limit.
  DijkstraQuery qr;
  qr.sources = {0};
  qr.max_dist = 0.5;
  DijkstraResult rr;
  dijkstra(topo, len, qr, &rr);
  for (double d : rr.dist) EXPECT_TRUE(!std::isfinite(d) || d <= 0.5);
}

TEST(Geodesic, HeatMultiSourceAndBadInput) {
  const TriMesh m = testmesh::icosphere(3);
  MeshTopology topo;
  ASSERT_TRUE(build_topology(m, &topo).is_ok());
  HeatGeodesic heat;
  std::vector<double> d;
  EXPECT_FALSE(heat.distance({0}, &d).is_ok());  // not initialized
  ASSERT_TRUE(heat.init(m, topo).is_ok());
  EXPECT_FALSE(heat.distance({-1}, &d).is_ok());
  int anti = 0;
  for (size_t v = 0; v < m.V.size(); ++v) {
    if (m.V[v].dot(m.V[0]) < m.V[anti].dot(m.V[0])) anti = static_cast<int>(v);
  }
  ASSERT_TRUE(heat.distance({0, anti}, &d).is_ok());
  // Two antipodal sources: the equator is at ~pi/2 from both, the maximum distance.
  double maxd = 0;
  for (double x : d) maxd = std::max(maxd, x);
  EXPECT_NEAR(maxd, M_PI / 2, 0.1);
  EXPECT_LT(d[0], 0.05);
  EXPECT_LT(d[anti], 0.05);

  HeatGeodesic empty;
  MeshTopology et;
  ASSERT_TRUE(build_topology(TriMesh{}, &et).is_ok());
  EXPECT_FALSE(empty.init(TriMesh{}, et).is_ok());
}

}  // namespace
}  // namespace giv::enc
