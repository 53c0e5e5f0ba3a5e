// Topology check of a tier layout under the decoder's own weld and clean-up rules
// (spec/reconstruction.md rules 3, 5, 6; the weld classes come from libdec's WeldMap), before the
// encoder emits it. The decoded samples only choose each quad's diagonal, so the check covers every
// choice: a layout that passes cannot decode to a non-manifold or pinched mesh whatever H.264 does
// to the samples.
#ifndef GIV_ENC_LAYOUT_CHECK_HPP
#define GIV_ENC_LAYOUT_CHECK_HPP

#include <cstddef>  // format.h uses size_t without including it
#include <cstdint>

#include "format.h"
#include "giv/status.hpp"

namespace giv::enc {

// For a closed tier (every segment has a mate; tiers with open boundaries are not checked):
//  - exact: for every weld class and every diagonal choice of the quads around it, the kept
//    triangles around the class form one consistently oriented fan (or none: the class folds
//    away). Hence every choice gives a closed, consistently oriented 2-manifold;
//  - on four reference choices (every quad a-c, every quad b-d, two checkerboards): the mesh is
//    connected with V - E + F = 2 - 2 * layout.genus.
// kInvalidArgument naming the tier, its grid size and the offending node or path when it fails
// (the grid is too small for the cut graph), kInternal if the layout breaks the LAYT rules.
// `node` (optional) receives the cut node at fault, or -1 when the failure names none.
Status check_tier_topology(const fmt::Layout& layout, size_t tier, int* node = nullptr);

}  // namespace giv::enc

#endif  // GIV_ENC_LAYOUT_CHECK_HPP
