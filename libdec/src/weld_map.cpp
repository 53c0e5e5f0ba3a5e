// Weld classes of one tier layout: validation and class construction.
#include "weld_map.h"

#include <algorithm>

namespace giv::dec::weld {
namespace {

giv_status fail(std::string* message, giv_status status, const char* text) {
  if (message) *message = text;
  return status;
}

}  // namespace

giv_status WeldMap::build(const fmt::Layout& layout, const fmt::TierLayout& tier,
                          std::string* message) {
  n_ = tier.grid_size;
  l_ = n_ - 1;
  const uint32_t perimeter = 4 * l_;
  const auto& segs = tier.segments;
  if (segs.empty()) return fail(message, GIV_ERR_CORRUPT, "layout tier has no segments");
  if (segs.size() > perimeter) return fail(message, GIV_ERR_CORRUPT, "too many layout segments");

  // Tiling, path and node bounds, mates, node continuity (format.h LAYT validity).
  std::vector<uint32_t> first_use(layout.paths.size(), UINT32_MAX);
  std::vector<uint8_t> uses(layout.paths.size(), 0);
  uint64_t expect = 0;
  for (size_t k = 0; k < segs.size(); ++k) {
    const fmt::LayoutSegment& sg = segs[k];
    if (sg.start != expect || sg.length == 0 || uint64_t(sg.start) + sg.length > perimeter)
      return fail(message, GIV_ERR_CORRUPT, "layout segments do not tile the perimeter");
    expect = uint64_t(sg.start) + sg.length;
    if (sg.path >= layout.paths.size())
      return fail(message, GIV_ERR_CORRUPT, "layout segment names a missing path");
    const fmt::LayoutPath& p = layout.paths[sg.path];
    if (p.start_node >= layout.node_count || p.end_node >= layout.node_count)
      return fail(message, GIV_ERR_CORRUPT, "layout path names a missing node");
    if (uses[sg.path] == 2) return fail(message, GIV_ERR_CORRUPT, "layout path used 3 times");
    if (uses[sg.path] == 1) {
      const fmt::LayoutSegment& mate = segs[first_use[sg.path]];
      if (mate.length != sg.length || mate.reversed == sg.reversed)
        return fail(message, GIV_ERR_CORRUPT, "layout mates differ in length or direction");
    } else {
      first_use[sg.path] = uint32_t(k);
    }
    ++uses[sg.path];
  }
  if (expect != perimeter)
    return fail(message, GIV_ERR_CORRUPT, "layout segments do not tile the perimeter");
  for (size_t k = 0; k < segs.size(); ++k) {
    const fmt::LayoutSegment& a = segs[k];
    const fmt::LayoutSegment& b = segs[(k + 1) % segs.size()];
    const fmt::LayoutPath& pa = layout.paths[a.path];
    const fmt::LayoutPath& pb = layout.paths[b.path];
    const uint16_t a_end = a.reversed ? pa.start_node : pa.end_node;
    const uint16_t b_start = b.reversed ? pb.end_node : pb.start_node;
    if (a_end != b_start)
      return fail(message, GIV_ERR_CORRUPT, "layout segment does not end where the next starts");
  }

  // Key space: nodes, then the inner positions 1..n-1 of every used path.
  std::vector<uint32_t> path_offset(layout.paths.size(), 0);
  uint32_t keys = layout.node_count;
  for (size_t p = 0; p < layout.paths.size(); ++p) {
    if (!uses[p]) continue;
    path_offset[p] = keys;
    keys += segs[first_use[p]].length - 1;
  }
  key_.assign(perimeter, UINT32_MAX);
  for (const fmt::LayoutSegment& sg : segs) {
    const fmt::LayoutPath& p = layout.paths[sg.path];
    for (uint32_t j = 0; j <= sg.length; ++j) {
      const uint32_t s = (sg.start + j) % perimeter;
      const uint32_t c = sg.reversed ? sg.length - j : j;
      const uint32_t key = c == 0           ? p.start_node
                           : c == sg.length ? p.end_node
                                            : path_offset[sg.path] + c - 1;
      if (key_[s] != UINT32_MAX && key_[s] != key)
        return fail(message, GIV_ERR_INTERNAL, "weld key conflict");  // excluded by the checks
      key_[s] = key;
    }
  }
  key_rep_.assign(keys, UINT32_MAX);
  key_count_.assign(keys, 0);
  member_start_.assign(size_t(keys) + 1, 0);
  for (uint32_t s = 0; s < perimeter; ++s) {
    uint32_t x, y;
    fmt::perimeter_to_grid(s, n_, &x, &y);
    const uint32_t k = key_[s];
    key_rep_[k] = std::min(key_rep_[k], raster(x, y));
    ++key_count_[k];
    ++member_start_[k + 1];
  }
  for (uint32_t k = 0; k < keys; ++k) member_start_[k + 1] += member_start_[k];
  members_.assign(perimeter, 0);
  std::vector<uint32_t> fill(member_start_.begin(), member_start_.end() - 1);
  for (uint32_t s = 0; s < perimeter; ++s) {
    uint32_t x, y;
    fmt::perimeter_to_grid(s, n_, &x, &y);
    members_[fill[key_[s]]++] = x | y << 16;
  }
  return GIV_OK;
}

}  // namespace giv::dec::weld
