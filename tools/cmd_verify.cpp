// giv verify: every chunk CRC, the structure, and a full decode of every tier with a topology
// check of each mesh (watertight where the layout has no open boundary run).
#include <algorithm>
#include <cstdio>
#include <memory>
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
    "Reads the file once through libdec, one decoder per tier: every chunk's CRC-32C and the\n"
    "structure (one access unit per frame and tier, an IDR at every segment start, a layout for\n"
    "every segment, the index against every chunk it names), and decodes every frame of every\n"
    "tier, checking each mesh: at least one triangle, finite coordinates, and —\n"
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

  // One pass over the file, one decoder per tier (libdec checks every chunk, CRC, limit and
  // the structure; with the index loaded first, every index entry against the chunk it names).
  GivInput in(path);
  std::vector<uint8_t> head;
  const giv_sequence_info info = probe_input(&in, &head);
  if (!in.regular())
    fail(kExitIo, "'" + path + "' is not a regular file: verify reads its index first");
  std::vector<uint8_t> indx;
  uint64_t index_offset = 0;
  const bool has_index = in.read_index(&indx, &index_offset);
  const uint32_t tiers = info.tier_count;
  const uint32_t frames = info.frame_count;
  std::vector<std::unique_ptr<TierDecoder>> decs;
  std::vector<TierDecoder*> ptrs;
  std::vector<std::string> problems;
  struct TierCheck {
    std::vector<bool> seen;
    uint32_t decoded = 0, closed = 0;
    long vmin = -1, vmax = 0;
  };
  std::vector<TierCheck> checks(tiers);
  std::string mesh_failure;
  uint64_t from = 0;
  Progress progress("verify", frames == GIV_UNKNOWN_COUNT ? -1 : long(frames));
  for (uint32_t t = 0; t < tiers; ++t) {
    decs.push_back(std::make_unique<TierDecoder>("tier " + std::to_string(t), t, true, false));
    TierDecoder* d = decs.back().get();
    ptrs.push_back(d);
    enc::TriMesh mesh;
    d->on_mesh = [&, t, d, mesh](uint32_t frame, const giv_avc_mesh& m) mutable {
      TierCheck& c = checks[t];
      const std::string where =
          "tier " + std::to_string(t) + " (" + std::to_string(info.tiers[t].grid_size) + "x" +
          std::to_string(info.tiers[t].grid_size) + ") frame " + std::to_string(frame) + ": ";
      if (frame >= c.seen.size()) c.seen.resize(size_t(frame) + 1, false);
      if (c.seen[frame]) {
        if (mesh_failure.empty()) mesh_failure = where + "decoded twice";
        return;
      }
      c.seen[frame] = true;
      giv_frame_info fi;
      const bool known = giv_decoder_get_frame_info(d->dec(), frame, &fi) == GIV_OK;
      const bool closed = known && t < fi.tier_count && fi.open_segments[t] == 0;
      to_trimesh(m, &mesh);
      const std::string bad = mesh_problem(mesh, known ? int(fi.genus) : 0, closed);
      if (!bad.empty() && mesh_failure.empty()) mesh_failure = where + bad;
      c.closed += closed;
      ++c.decoded;
      c.vmin = c.vmin < 0 ? long(mesh.V.size()) : std::min(c.vmin, long(mesh.V.size()));
      c.vmax = std::max(c.vmax, long(mesh.V.size()));
      if (t == 0) progress.update(c.decoded);
    };
    if (!d->start(head.data(), head.size())) {
      problems.push_back(d->error());
      continue;
    }
    if (has_index) {
      d->load_index(indx);
      if (t == 0)  // the same index for every tier: its problem once
        for (const std::string& w : d->warnings()) problems.push_back(w);
    }
    from = d->seek(0);
  }
  feed_all(&in, ptrs, from);
  progress.finish();
  for (TierDecoder* d : ptrs)
    if (d->failed()) problems.push_back(d->error());
  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += "\n  " + p;
    fail(kExitBadStream, "'" + path + "' FAILED: " + std::to_string(problems.size()) +
                             " problem(s) in the container:" + all);
  }
  if (!mesh_failure.empty()) fail(kExitCheckFailed, "'" + path + "' FAILED: " + mesh_failure);
  for (uint32_t t = 0; t < tiers; ++t)
    if (frames != GIV_UNKNOWN_COUNT && checks[t].decoded != frames)
      fail(kExitCheckFailed, "'" + path + "' FAILED: tier " + std::to_string(t) + " decoded " +
                                 std::to_string(checks[t].decoded) + " of " +
                                 std::to_string(frames) + " frames");
  std::printf("verify: %s: all CRCs good, %u frames, %u tier(s)%s\n", path.c_str(),
              checks.empty() ? 0 : checks[0].decoded, tiers,
              has_index ? ", index matches every chunk" : ", no index");
  for (uint32_t t = 0; t < tiers; ++t)
    std::printf(
        "  tier %u (%ux%u, %u-bit): %u frames decoded, %ld..%ld vertices, %u watertight "
        "as required, %u with open boundaries (not checked)\n",
        t, unsigned(info.tiers[t].grid_size), unsigned(info.tiers[t].grid_size),
        unsigned(info.tiers[t].bit_depth), checks[t].decoded, checks[t].vmin, checks[t].vmax,
        checks[t].closed, checks[t].decoded - checks[t].closed);
  std::printf("verify: OK\n");
  return kExitOk;
}

}  // namespace giv::cli
