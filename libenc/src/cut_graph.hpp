// The cut graph of one frame: the contract between feature analysis (geodesics, mu, extremities,
// matching, MRF-consistent paths, handle loops) and cut-open/parameterization.
#ifndef GIV_ENC_CUT_GRAPH_HPP
#define GIV_ENC_CUT_GRAPH_HPP

#include <cstdint>
#include <vector>

namespace giv::enc {

// Nodes are mesh vertices with cut degree != 2 (centre, extremities, branch points, handle
// basepoint, the attachment vertex of each hole boundary). Paths are edge paths between nodes;
// the union of paths is the cut. Ids are *stable over time*: node k and path k of frame t mean the
// same semantic thing as in frame t-1 whenever `structure_key` is unchanged, which is what lets the
// boundary layout (interval allocation) stay fixed and consecutive geometry images align.
struct CutGraph {
  struct Node {
    int vertex = -1;   // mesh vertex id
    int kind = 0;      // 0 centre, 1 extremity, 2 branch point, 3 hole attachment
    int feature = -1;  // stable feature id for centre/extremities, -1 otherwise
  };
  struct Path {
    int start_node = -1, end_node = -1;  // indices into nodes (equal for a loop)
    std::vector<int> vertices;           // mesh vertices from start to end, consecutive ones share an edge
    bool is_hole_boundary = false;       // an original open boundary loop: no mate after cutting
  };
  std::vector<Node> nodes;
  std::vector<Path> paths;  // stable order; path 0 starts at the centre
  int genus = 0;
  // Changes whenever the abstract graph (nodes, which nodes each path joins, genus, feature count)
  // changes. The encoder starts a new layout (and an IDR) when it changes.
  uint64_t structure_key = 0;
};

}  // namespace giv::enc

#endif  // GIV_ENC_CUT_GRAPH_HPP
