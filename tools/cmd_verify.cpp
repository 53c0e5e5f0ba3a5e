// giv verify: every chunk CRC, the structure, and a full decode of every tier with a topology
// check of each mesh (watertight where the layout has no open boundary run).
#include <cstdio>
#include <string>
#include <vector>

#include "../libenc/src/mesh_topology.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "decode_util.hpp"
#include "giv_file.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv verify IN.giv\n"
    "\n"
    "Checks the CRC-32C of every chunk and the structure (one access unit per frame and tier, an\n"
    "IDR at every segment start, a layout for every segment), then decodes every frame of every\n"
    "tier through libdec and checks each mesh: at least one triangle, finite coordinates, and —\n"
    "where the frame's layout has no open boundary run (the source was closed) — watertight:\n"
    "0 boundary edges, no non-manifold edge, Euler characteristic 2 - 2 * genus.\n"
    "Exit status 0 when everything holds; 5 for a corrupt file, 1 for a failed mesh check, each\n"
    "with the reason.\n"
    "\n"
    "Options:\n"
    "  -h, --help   this help\n";

std::string mesh_problem(const enc::TriMesh& m, int genus, bool closed) {
  if (m.F.empty() || m.V.empty()) return "empty mesh";
  for (const auto& v : m.V)
    if (!v.allFinite()) return "non-finite vertex coordinate";
  enc::MeshTopology topo;
  const Status st = enc::build_topology(m, &topo);
  if (!st.is_ok()) return st.message();
  if (!closed) return "";
  if (!topo.boundary_edges.empty())
    return std::to_string(topo.boundary_edges.size()) + " boundary edges (expected watertight)";
  if (!topo.nonmanifold_edges.empty())
    return std::to_string(topo.nonmanifold_edges.size()) + " non-manifold edges";
  if (!topo.inconsistent_edges.empty())
    return std::to_string(topo.inconsistent_edges.size()) + " inconsistently oriented edges";
  if (topo.euler() != 2 - 2 * genus)
    return "Euler characteristic " + std::to_string(topo.euler()) + ", expected " +
           std::to_string(2 - 2 * genus) + " (genus " + std::to_string(genus) + ")";
  return "";
}
}  // namespace

int cmd_verify(int argc, char** argv) {
  Args args("verify", {}, kHelp, argc, argv);
  args.expect_positional(1, 1, "IN.giv");
  const std::string path = args.positional()[0];

  // 1. Chunks and structure, independently of libdec.
  DecodedFile file(path);
  const GivFile g = parse_giv(file.bytes());
  std::vector<std::string> problems = g.problems;
  const int frames = g.frame_count();
  const size_t tiers = g.sequence.tiers.size();
  if (g.ok()) {
    if (int(g.frames.size()) != frames)
      problems.push_back("frame records cover " + std::to_string(g.frames.size()) +
                         " frames, the sequence header says " + std::to_string(frames));
    std::vector<int> per_tier(tiers, 0);
    for (const auto& u : g.units) ++per_tier[u.tier];
    for (size_t t = 0; t < tiers; ++t)
      if (per_tier[t] != frames)
        problems.push_back("tier " + std::to_string(t) + " has " + std::to_string(per_tier[t]) +
                           " access units for " + std::to_string(frames) + " frames");
    for (const auto& s : g.segments) {
      if (!g.layouts.count(s.header.layout_id))
        problems.push_back("segment " + std::to_string(s.header.segment_index) + ": layout " +
                           std::to_string(s.header.layout_id) + " is missing");
      for (size_t t = 0; t < tiers; ++t) {
        bool seen = false;
        for (const auto& u : g.units)
          if (u.segment == s.header.segment_index && u.tier == t) {
            if (!u.idr)
              problems.push_back("segment " + std::to_string(s.header.segment_index) + " tier " +
                                 std::to_string(t) + ": first access unit (frame " +
                                 std::to_string(u.frame) + ") is not an IDR");
            seen = true;
            break;
          }
        if (!seen)
          problems.push_back("segment " + std::to_string(s.header.segment_index) + " tier " +
                             std::to_string(t) + " has no access unit");
      }
    }
  }
  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += "\n  " + p;
    fail(kExitBadStream, "'" + path + "' FAILED: " + std::to_string(problems.size()) +
                             " problem(s) in the container:" + all);
  }
  std::printf("verify: %s: %d chunks, all CRCs good, %d frames, %zu tier(s), %zu segment(s)\n",
              path.c_str(), g.chunks, frames, tiers, g.segments.size());

  // 2. Decode every tier and check every mesh.
  for (uint32_t t = 0; t < tiers; ++t) {
    file.open_tier(t);
    Progress progress("verify tier " + std::to_string(t), frames);
    enc::TriMesh mesh;
    uint32_t frame = 0;
    int decoded = 0, closed_checked = 0;
    long vmin = -1, vmax = 0;
    std::vector<bool> seen(frames, false);
    while (file.next(&mesh, &frame)) {
      if (frame >= uint32_t(frames) || seen[frame])
        fail(kExitCheckFailed, "'" + path + "' FAILED: tier " + std::to_string(t) +
                                   " returned frame " + std::to_string(frame) +
                                   " twice or out of range");
      seen[frame] = true;
      const fmt::FrameRecord& rec = g.frames[frame];
      auto it = g.layouts.find(rec.layout_id);
      const bool closed = it != g.layouts.end() && t < it->second.unmated_segments.size() &&
                          it->second.unmated_segments[t] == 0;
      const int genus = it != g.layouts.end() ? it->second.layout.genus : 0;
      const std::string bad = mesh_problem(mesh, genus, closed);
      if (!bad.empty())
        fail(kExitCheckFailed, "'" + path + "' FAILED: tier " + std::to_string(t) + " (" +
                                   std::to_string(g.sequence.tiers[t].grid_size) + "x" +
                                   std::to_string(g.sequence.tiers[t].grid_size) + ") frame " +
                                   std::to_string(frame) + ": " + bad);
      closed_checked += closed;
      ++decoded;
      vmin = vmin < 0 ? long(mesh.V.size()) : std::min(vmin, long(mesh.V.size()));
      vmax = std::max(vmax, long(mesh.V.size()));
      progress.update(decoded);
    }
    progress.finish();
    if (decoded != frames)
      fail(kExitCheckFailed, "'" + path + "' FAILED: tier " + std::to_string(t) + " decoded " +
                                 std::to_string(decoded) + " of " + std::to_string(frames) +
                                 " frames");
    std::printf(
        "  tier %u (%ux%u, %u-bit): %d frames decoded, %ld..%ld vertices, %d watertight "
        "as required, %d with open boundaries (not checked)\n",
        t, unsigned(g.sequence.tiers[t].grid_size), unsigned(g.sequence.tiers[t].grid_size),
        unsigned(g.sequence.tiers[t].bit_depth), decoded, vmin, vmax, closed_checked,
        decoded - closed_checked);
  }
  std::printf("verify: OK\n");
  return kExitOk;
}

}  // namespace giv::cli
