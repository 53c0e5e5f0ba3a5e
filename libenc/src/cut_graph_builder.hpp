// Builds the per-frame cut graph of the seed paper (Tung & Matsuyama 2012, Sec. 3.3):
// - first frame (or after reset(), or when the feature set / genus / holes change): greedy Eq. 4,
//   starting from the centre (genus 0) or the tree-cotree handle loops through the centre, each
//   step adding the shortest edge path from the unlinked feature (or hole) closest to the graph;
// - later frames (temporal mode): the same additions in the same order, each attachment node
//   chosen on the same host path by Eq. 9 (lambda-weighted between the point geodesically
//   consistent with the previous node and the current shortest-path intersection, keeping the
//   previous order along the host), and each path the MAP of the MRF of Eqs. 5-8 (Viterbi over
//   `mrf_nodes` nodes), so the abstract graph and structure_key stay the same;
// - baseline (temporal = false): a fresh greedy cut every frame ("GIS"-like comparison).
// Output paths are simple, meet only at nodes and never run along an open boundary (except the
// hole loops themselves, flagged is_hole_boundary).
#ifndef GIV_ENC_CUT_GRAPH_BUILDER_HPP
#define GIV_ENC_CUT_GRAPH_BUILDER_HPP

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "cut_graph.hpp"
#include "mesh.hpp"
#include "mesh_topology.hpp"
#include "giv/status.hpp"

namespace giv::enc {

struct CutGraphOptions {
  bool temporal = true;  // temporal priors (false: greedy every frame, lambda ignored)
  double lambda = 0.5;   // Eq. 9 and MRF weight of the t-1 prior vs the current shortest path
  // Temporal mode: each path leaves its attachment node in the previous frame's sector (between
  // the same neighbouring cut edges), so the rotation at nodes and the boundary walk repeat.
  bool keep_rotation = true;
  // A path kept in its sector may be up to 1.05x longer than the free one, or up to this much
  // when at most one of its vertices runs alongside the graph: what squeezes the map is running
  // alongside, not the length. 128 tier qp 32, against 1.05 alone: samba-mixed 37 -> 33 layouts,
  // samba-fixed1000 13 -> 11 (Hausdorff mean -0.0005 on both), horse-gallop 18 -> 9 (-22% bytes),
  // pcow 66 -> 53 (-6.5%, mean -0.0003; with 0 vertices alongside: 57 layouts, samba-mixed 39).
  double max_clean_detour = 1.25;
  // > 0: after this many frames with the same structure and rotation, one frame is built with a
  // free rotation. The encoder passes its GOP, where the segment restarts with an IDR anyway: the
  // rotation kept since then may no longer be the natural one (Samba frames 100-160: Hausdorff
  // 0.2-0.5% of the diagonal higher than with the rotation a free cut takes).
  int rotation_period = 0;
  double persistence = 0.05;     // extremity threshold on normalized mu
  double mu_base_coeff = 0.005;  // base spacing r = sqrt(coeff * area)
  int mu_max_bases = 16;  // cap on mu bases (each is one Dijkstra); 12-256 give the same tips
  int max_extremities = 16;
  double nms_radius = 0.05;  // geodesic non-maximum suppression (fraction of sqrt(area)), 0 = off
  int mrf_nodes = 8;         // K: MRF nodes per path at fractions k/K of its length
  int mrf_labels = 40;       // max candidate vertices per MRF node
  double mrf_radius = 0.04;  // label search radius (fraction of sqrt(area)), at least 3 edges
  // Heat-method distance fields (signatures, MRF unaries) up to this many vertices, edge-graph
  // Dijkstra above. Heat is unbiased across re-meshings (samba-mixed, 125-1000 vertices: 2
  // instead of 5 structure changes in 175 frames) but its factorization costs ~40-80 ms at 10k
  // vertices, and it degrades on strongly anisotropic triangles. 0 = never.
  int heat_max_vertices = 2000;
  // While the face array repeats, mu is reused for this many frames before being recomputed
  // (mu is intrinsic: near-isometric motion barely changes it). 0 = recompute every frame.
  int mu_reuse_frames = 1;
  // On open meshes, path searches count edges within `moat_rings` rings of an open boundary this
  // many times their length. A cut path (or handle loop) running alongside a hole at one or two
  // edges leaves a strip whose vertices all map to the same side of the square, where the
  // parameterization collapses (flipped / zero-area triangles). 1 = off.
  double moat_penalty = 2.0;
  int moat_rings = 2;
  // Only around loops at least this long (fraction of sqrt(area)): a path cannot run far along a
  // small hole (horse-gallop's two holes, 0.15 and 0.01, do better without).
  double moat_min_loop = 0.25;
  int threads = 2;
};

struct CutGraphStats {
  int extremities = 0;
  int bases = 0;
  double cut_length = 0;
  bool structure_changed = false;  // structure_key differs from the previous frame's
  // Why the previous frame's additions were not repeated (set when structure_changed): "first",
  // "genus", "holes", "features a->b" (extremity count; "features" if only ids differ),
  // "attach:<what>" (temporal construction failed), "graph" (repeated, yet another key).
  std::string change;
  bool temporal_used = false;  // this frame followed the previous one's additions
  bool mu_reused = false;      // mu taken from an earlier frame with the same connectivity
  double seconds_mu = 0, seconds_features = 0, seconds_match = 0, seconds_paths = 0;
  double seconds_total = 0;
};

class CutGraphBuilder {
 public:
  explicit CutGraphBuilder(CutGraphOptions options = {});
  ~CutGraphBuilder();
  CutGraphBuilder(CutGraphBuilder&&) noexcept;
  CutGraphBuilder& operator=(CutGraphBuilder&&) noexcept;
  // Builds the cut graph of `mesh` (one connected, manifold, oriented component with at least 4
  // faces). Uses the previous frame's state when temporal. On error `out` is left unchanged and
  // the temporal state is kept (the next good frame continues from the last good one).
  Status build(const TriMesh& mesh, CutGraph* out, CutGraphStats* stats);
  void reset();  // forget temporal state
  const CutGraphOptions& options() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Checks a cut graph against its mesh: vertex ids, consecutive path vertices share an edge,
// paths are simple, interior path vertices belong to no other path and are no node, only hole
// paths use boundary edges (and all of a hole loop's edges), the cut is connected and
// chi(cut) = 1 - 2*genus - holes (cutting yields one disk). Returns kInternal naming the problem.
Status validate_cut_graph(const TriMesh& mesh, const MeshTopology& topo, const CutGraph& cut);

// FNV-1a hash of the abstract structure (genus, node kinds/feature ids, path ends, hole flags).
uint64_t cut_graph_structure_key(const CutGraph& cut);

}  // namespace giv::enc

#endif  // GIV_ENC_CUT_GRAPH_BUILDER_HPP
