#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include "cut_graph_builder.hpp"
#include "feature_test_meshes.hpp"
#include "geodesic.hpp"
#include "handle_loops.hpp"
#include "mesh_topology.hpp"
#include "test_data.hpp"

namespace giv::enc {
namespace {

void expect_valid(const TriMesh& m, const CutGraph& cg) {
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  const Status s = validate_cut_graph(m, t, cg);
  EXPECT_TRUE(s.is_ok()) << s.message();
}

int count_kind(const CutGraph& cg, int kind) {
  int n = 0;
  for (const auto& nd : cg.nodes) n += nd.kind == kind;
  return n;
}

TEST(CutGraph, Genus0TreeWithOnePathPerExtremity) {
  const TriMesh m = testmesh::protruding_sphere(4, 0.2, 11);
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  ASSERT_TRUE(b.build(m, &cg, &st).is_ok());
  expect_valid(m, cg);
  EXPECT_EQ(cg.genus, 0);
  EXPECT_EQ(st.extremities, 5);
  EXPECT_EQ(count_kind(cg, 0), 1);
  EXPECT_EQ(count_kind(cg, 1), 5);
  // A tree: |paths| = |nodes| - 1, every extremity is a leaf (on exactly one path).
  EXPECT_EQ(cg.paths.size() + 1, cg.nodes.size());
  std::vector<int> deg(cg.nodes.size(), 0);
  for (const auto& p : cg.paths) {
    ++deg[p.start_node];
    ++deg[p.end_node];
  }
  for (size_t i = 0; i < cg.nodes.size(); ++i) {
    if (cg.nodes[i].kind == 1) {
      EXPECT_EQ(deg[i], 1);
    }
    if (cg.nodes[i].kind == 2) {
      EXPECT_GE(deg[i], 3);
    }
  }
  ASSERT_FALSE(cg.paths.empty());
  EXPECT_EQ(cg.paths[0].start_node, 0);  // path 0 starts at the centre
  EXPECT_EQ(cg.nodes[0].kind, 0);
  EXPECT_GT(st.cut_length, 0);
  EXPECT_TRUE(st.structure_changed);  // first frame
  EXPECT_EQ(cg.structure_key, cut_graph_structure_key(cg));
}

TEST(CutGraph, TorusGivesTwoLoops) {
  const TriMesh m = testmesh::torus(48, 20);
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  const auto len = edge_lengths(m, t);
  DijkstraQuery q;
  q.sources = {0};
  DijkstraResult tree;
  dijkstra(t, len, q, &tree);
  std::vector<std::vector<int>> loops;
  ASSERT_TRUE(handle_loops(t, len, 0, tree, &loops).is_ok());
  ASSERT_EQ(loops.size(), 2u);
  for (const auto& l : loops) {
    EXPECT_EQ(l.front(), 0);
    EXPECT_EQ(l.back(), 0);
    for (size_t i = 1; i < l.size(); ++i) EXPECT_GE(t.find_edge(l[i - 1], l[i]), 0);
  }
  // Genus 2 would need 4; the full builder on the torus yields a valid genus-1 cut.
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  const Status s = b.build(m, &cg, &st);
  ASSERT_TRUE(s.is_ok()) << s.message();
  EXPECT_EQ(cg.genus, 1);
  expect_valid(m, cg);
}

TEST(CutGraph, OpenMeshHolesBecomeBoundaryPaths) {
  // Protruding sphere with two holes cut out of the torso (front and back).
  const TriMesh m =
      testmesh::remove_faces(testmesh::protruding_sphere(4, 0.1, 3), [](const Eigen::Vector3d& c) {
        return std::abs(c.y()) > 0.85 && std::abs(c.x()) < 0.3 && std::abs(c.z()) < 0.3;
      });
  MeshTopology t;
  ASSERT_TRUE(build_topology(m, &t).is_ok());
  ASSERT_EQ(t.boundary_loops.size(), 2u);
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  const Status s = b.build(m, &cg, &st);
  ASSERT_TRUE(s.is_ok()) << s.message();
  expect_valid(m, cg);
  int hole_paths = 0;
  for (const auto& p : cg.paths) {
    if (!p.is_hole_boundary) continue;
    ++hole_paths;
    EXPECT_EQ(p.start_node, p.end_node);
    EXPECT_EQ(cg.nodes[p.start_node].kind, 3);
  }
  EXPECT_EQ(hole_paths, 2);
  EXPECT_EQ(count_kind(cg, 3), 2);
  // Temporal second frame on a re-meshed copy keeps the structure.
  const TriMesh m2 =
      testmesh::remove_faces(testmesh::protruding_sphere(4, 0.1, 4), [](const Eigen::Vector3d& c) {
        return std::abs(c.y()) > 0.85 && std::abs(c.x()) < 0.3 && std::abs(c.z()) < 0.3;
      });
  CutGraph cg2;
  ASSERT_TRUE(b.build(m2, &cg2, &st).is_ok());
  expect_valid(m2, cg2);
  EXPECT_TRUE(st.temporal_used);
  EXPECT_EQ(cg2.structure_key, cg.structure_key);
}

struct SequenceResult {
  int key_changes = 0;
  double max_node_move = 0;  // in mean edge lengths, over consecutive frames with the same key
  double mean_node_move = 0;
  int temporal_frames = 0;
};

SequenceResult run_sequence(bool temporal, bool mixed) {
  CutGraphOptions o;
  o.temporal = temporal;
  CutGraphBuilder b(o);
  SequenceResult r;
  uint64_t prev_key = 0;
  std::vector<Eigen::Vector3d> prev_pos;
  int moves = 0;
  const double h = 1.1 / 16 * 1.6;  // level-4 edge length on the body (radius up to ~2.6)
  for (int f = 0; f < 10; ++f) {
    const int level = mixed ? (f % 2 ? 4 : 5) : 4;
    const TriMesh m = testmesh::protruding_sphere(level, 0.35, 200 + f, 0.02 * f);
    CutGraph cg;
    CutGraphStats st;
    const Status s = b.build(m, &cg, &st);
    EXPECT_TRUE(s.is_ok()) << s.message();
    if (!s.is_ok()) return r;
    expect_valid(m, cg);
    EXPECT_EQ(st.extremities, 5) << "frame " << f;
    r.temporal_frames += st.temporal_used;
    if (f > 0) {
      if (cg.structure_key != prev_key) {
        ++r.key_changes;
      } else {
        for (size_t i = 0; i < cg.nodes.size(); ++i) {
          const double d = (m.V[cg.nodes[i].vertex] - prev_pos[i]).norm() / h;
          r.max_node_move = std::max(r.max_node_move, d);
          r.mean_node_move += d;
          ++moves;
        }
      }
    }
    prev_key = cg.structure_key;
    prev_pos.clear();
    for (const auto& n : cg.nodes) prev_pos.push_back(m.V[n.vertex]);
  }
  if (moves) r.mean_node_move /= moves;
  return r;
}

TEST(CutGraph, TemporalModeKeepsStructureOverRemeshedFrames) {
  for (bool mixed : {false, true}) {
    const SequenceResult t = run_sequence(true, mixed);
    const SequenceResult g = run_sequence(false, mixed);
    std::printf(
        "%s: temporal key changes %d (node move mean %.2f max %.2f edges, %d temporal "
        "frames) | baseline key changes %d (node move mean %.2f max %.2f)\n",
        mixed ? "mixed levels 4/5" : "level 4", t.key_changes, t.mean_node_move, t.max_node_move,
        t.temporal_frames, g.key_changes, g.mean_node_move, g.max_node_move);
    EXPECT_EQ(t.key_changes, 0);
    EXPECT_EQ(t.temporal_frames, 9);
    EXPECT_LT(t.max_node_move, 4.0);
    EXPECT_EQ(g.temporal_frames, 0);
  }
}

TEST(CutGraph, StructureKeyChangesWithFeatureCount) {
  CutGraphBuilder b;
  CutGraph a, c;
  CutGraphStats st;
  ASSERT_TRUE(b.build(testmesh::protruding_sphere(4, 0.2, 1), &a, &st).is_ok());
  // Flatten the head: 4 extremities.
  TriMesh flat = testmesh::icosphere(4);
  for (auto& v : flat.V) {
    const double ang = std::acos(std::clamp(v.z(), -1.0, 1.0));
    v *= testmesh::protrusion_radius(v) - 0.8 * std::exp(-(ang / 0.28) * (ang / 0.28));
  }
  ASSERT_TRUE(b.build(flat, &c, &st).is_ok());
  EXPECT_EQ(st.extremities, 4);
  EXPECT_TRUE(st.structure_changed);
  EXPECT_NE(a.structure_key, c.structure_key);
  expect_valid(flat, c);
}

TEST(CutGraph, BadInputReturnsErrors) {
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  EXPECT_FALSE(b.build(TriMesh{}, &cg, &st).is_ok());
  TriMesh tiny;
  tiny.V = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  tiny.F = {{0, 1, 2}};
  EXPECT_FALSE(b.build(tiny, &cg, &st).is_ok());
  // Two components.
  TriMesh two = testmesh::icosphere(2);
  const TriMesh one = testmesh::icosphere(2);
  const int n = static_cast<int>(two.V.size());
  for (auto& p : one.V) two.V.push_back(p + Eigen::Vector3d(3, 0, 0));
  for (auto f : one.F) two.F.push_back({f[0] + n, f[1] + n, f[2] + n});
  Status s = b.build(two, &cg, &st);
  EXPECT_EQ(s.code(), StatusCode::kBadMesh);
  EXPECT_NE(s.message().find("components"), std::string::npos) << s.message();
  // Degenerate and out-of-range faces.
  TriMesh deg = testmesh::protruding_sphere(3);
  deg.F.push_back({0, 0, 1});
  EXPECT_EQ(b.build(deg, &cg, &st).code(), StatusCode::kBadMesh);
  TriMesh bad = testmesh::protruding_sphere(3);
  bad.F.push_back({0, 1, 99999});
  EXPECT_EQ(b.build(bad, &cg, &st).code(), StatusCode::kBadMesh);
  // Non-manifold (duplicated face) and flipped face.
  TriMesh dup = testmesh::protruding_sphere(3);
  dup.F.push_back(dup.F[5]);
  EXPECT_EQ(b.build(dup, &cg, &st).code(), StatusCode::kBadMesh);
  TriMesh flip = testmesh::protruding_sphere(3);
  std::swap(flip.F[7][0], flip.F[7][1]);
  EXPECT_EQ(b.build(flip, &cg, &st).code(), StatusCode::kBadMesh);
  // All vertices at one point: no area.
  TriMesh pt = testmesh::icosphere(1);
  for (auto& p : pt.V) p.setZero();
  EXPECT_FALSE(b.build(pt, &cg, &st).is_ok());
  // After the errors the builder still works.
  const TriMesh good = testmesh::protruding_sphere(3, 0.1, 2);
  ASSERT_TRUE(b.build(good, &cg, &st).is_ok());
  expect_valid(good, cg);
}

TEST(CutGraph, Timing10k) {
  const TriMesh m = testmesh::protruding_sphere(5, 0.3, 9);
  CutGraphBuilder b;
  CutGraph cg;
  CutGraphStats st;
  for (int f = 0; f < 3; ++f) {
    const TriMesh mf = testmesh::protruding_sphere(5, 0.3, 9 + f, 0.02 * f);
    ASSERT_TRUE(b.build(mf, &cg, &st).is_ok());
    std::printf(
        "V=%zu frame %d: total %.1f ms (mu %.1f [%d bases], features %.1f, match %.1f, "
        "paths %.1f) temporal=%d\n",
        mf.V.size(), f, 1e3 * st.seconds_total, 1e3 * st.seconds_mu, st.bases,
        1e3 * st.seconds_features, 1e3 * st.seconds_match, 1e3 * st.seconds_paths,
        st.temporal_used);
  }
  (void)m;
}

}  // namespace
}  // namespace giv::enc

namespace giv::enc {
namespace {

// Minimal reader for the data set's PLY files (binary little endian, float x y z, uchar-counted
// int triangle lists). Returns false on anything else.
bool read_samba_ply(const std::string& path, TriMesh* m) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  std::string line;
  long nv = -1, nf = -1;
  while (std::getline(in, line)) {
    if (line.rfind("element vertex", 0) == 0) nv = std::stol(line.substr(15));
    if (line.rfind("element face", 0) == 0) nf = std::stol(line.substr(13));
    if (line.rfind("format", 0) == 0 && line.find("binary_little_endian") == std::string::npos) {
      return false;
    }
    if (line == "end_header") break;
  }
  if (nv <= 0 || nf <= 0 || nv > 10000000 || nf > 20000000) return false;
  m->V.resize(nv);
  for (long i = 0; i < nv; ++i) {
    float p[3];
    if (!in.read(reinterpret_cast<char*>(p), sizeof(p))) return false;
    m->V[i] = Eigen::Vector3d(p[0], p[1], p[2]);
  }
  m->F.resize(nf);
  for (long i = 0; i < nf; ++i) {
    unsigned char n = 0;
    int idx[3];
    if (!in.read(reinterpret_cast<char*>(&n), 1) || n != 3) return false;
    if (!in.read(reinterpret_cast<char*>(idx), sizeof(idx))) return false;
    m->F[i] = {idx[0], idx[1], idx[2]};
  }
  return true;
}

using testdata::data_dir;

struct SambaRun {
  int frames = 0, key_changes = 0, min_ext = 1000, max_ext = 0, temporal_frames = 0;
  double mean_node_move = 0, max_node_move = 0;  // metres, frames with an unchanged key
  double t_total = 0, t_mu = 0, t_feat = 0, t_match = 0, t_paths = 0;
};

SambaRun run_samba(const std::string& dir, bool temporal, int frames) {
  CutGraphOptions o;
  o.temporal = temporal;
  CutGraphBuilder b(o);
  SambaRun r;
  uint64_t prev_key = 0;
  std::vector<Eigen::Vector3d> prev_pos;
  int moves = 0;
  for (int f = 0; f < frames; ++f) {
    char name[64];
    std::snprintf(name, sizeof(name), "/frame_%04d.ply", f);
    TriMesh m;
    if (!read_samba_ply(dir + name, &m)) break;
    CutGraph cg;
    CutGraphStats st;
    const Status s = b.build(m, &cg, &st);
    EXPECT_TRUE(s.is_ok()) << s.message();
    if (!s.is_ok()) break;
    expect_valid(m, cg);
    ++r.frames;
    r.min_ext = std::min(r.min_ext, st.extremities);
    r.max_ext = std::max(r.max_ext, st.extremities);
    r.temporal_frames += st.temporal_used;
    r.t_total += st.seconds_total;
    r.t_mu += st.seconds_mu;
    r.t_feat += st.seconds_features;
    r.t_match += st.seconds_match;
    r.t_paths += st.seconds_paths;
    if (f > 0) {
      if (cg.structure_key != prev_key) {
        ++r.key_changes;
      } else {
        for (size_t i = 0; i < cg.nodes.size(); ++i) {
          const double d = (m.V[cg.nodes[i].vertex] - prev_pos[i]).norm();
          r.mean_node_move += d;
          r.max_node_move = std::max(r.max_node_move, d);
          ++moves;
        }
      }
    }
    prev_key = cg.structure_key;
    prev_pos.clear();
    for (const auto& n : cg.nodes) prev_pos.push_back(m.V[n.vertex]);
  }
  if (moves) r.mean_node_move /= moves;
  return r;
}

void print_run(const char* what, const SambaRun& r) {
  const double n = std::max(r.frames, 1);
  std::printf(
      "%s: %d frames, extremities %d..%d, key changes %d, temporal frames %d, node move "
      "mean %.3f max %.3f m | per frame: total %.1f ms (mu %.1f, features %.1f, match "
      "%.1f, paths %.1f)\n",
      what, r.frames, r.min_ext, r.max_ext, r.key_changes, r.temporal_frames, r.mean_node_move,
      r.max_node_move, 1e3 * r.t_total / n, 1e3 * r.t_mu / n, 1e3 * r.t_feat / n,
      1e3 * r.t_match / n, 1e3 * r.t_paths / n);
}

TEST(CutGraph, SambaStructureIsStable) {
  const std::string dir = data_dir() + "/samba";
  TriMesh probe;
  if (!read_samba_ply(dir + "/frame_0000.ply", &probe)) GTEST_SKIP() << "no samba data in " << dir;
  const SambaRun t = run_samba(dir, true, 20);
  const SambaRun g = run_samba(dir, false, 20);
  print_run("samba temporal", t);
  print_run("samba baseline", g);
  EXPECT_EQ(t.frames, 20);
  EXPECT_GE(t.min_ext, 5);
  EXPECT_LE(t.max_ext, 6);
  EXPECT_EQ(t.key_changes, 0);
}

TEST(CutGraph, SambaMixedResolutionStructure) {
  // Independently decimated frames (different connectivity every frame): the paper's setting.
  for (const char* sub : {"/samba-fixed1000", "/samba-mixed"}) {
    const std::string dir = data_dir() + sub;
    TriMesh probe;
    if (!read_samba_ply(dir + "/frame_0000.ply", &probe)) GTEST_SKIP() << "no data in " << dir;
    const SambaRun t = run_samba(dir, true, 20);
    const SambaRun g = run_samba(dir, false, 20);
    print_run((std::string(sub + 1) + " temporal").c_str(), t);
    print_run((std::string(sub + 1) + " baseline").c_str(), g);
    EXPECT_EQ(t.frames, 20);
    EXPECT_LE(t.key_changes, g.key_changes);
  }
}

}  // namespace
}  // namespace giv::enc
