// 0-dimensional persistence of a vertex function over the mesh edge graph (elder rule):
// maxima from super-level sets, minima from sub-level sets. Used to keep the extremities of mu
// that are real protrusions and drop the hundreds of noise maxima (METHOD.md 2.1).
#ifndef GIV_ENC_PERSISTENCE_HPP
#define GIV_ENC_PERSISTENCE_HPP

#include <vector>

#include "mesh_topology.hpp"

namespace giv::enc {

struct PersistencePair {
  int extremum = -1;       // the local maximum (minimum) vertex
  int saddle = -1;         // vertex where its component merged into an older one (-1: never dies)
  double value = 0;        // f(extremum)
  double persistence = 0;  // |f(extremum) - f(saddle)|, +infinity for the one per component
};

// All local maxima of f (vertices with no neighbour ranked above them; ties broken by vertex id),
// sorted by decreasing persistence, then decreasing value. Isolated vertices are ignored.
std::vector<PersistencePair> maxima_persistence(const MeshTopology& topo,
                                                const std::vector<double>& f);
// Same for the minima (sub-level sets), sorted by decreasing persistence, then increasing value.
std::vector<PersistencePair> minima_persistence(const MeshTopology& topo,
                                                const std::vector<double>& f);

}  // namespace giv::enc

#endif  // GIV_ENC_PERSISTENCE_HPP
