// giv info: what a .giv file holds — sequence, tiers, segments, layouts, keyframes.
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "commands.hpp"
#include "giv_file.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv info IN.giv [--json]\n"
    "\n"
    "Prints the sequence (frames, frame rate), the tiers (grid size, bit depth, bytes), the\n"
    "segments (frame ranges, layout, file offset), the boundary layouts (genus, nodes, paths,\n"
    "segments per tier, open runs), the keyframes (IDR access units) and the index. The file is "
    "read\n"
    "through libdec, which checks every chunk CRC and the structure with its limits; a problem\n"
    "gives exit status 5. IN.giv may be - (standard input, read in pieces).\n"
    "\n"
    "Options:\n"
    "  --json      one JSON object: {\"file\", \"bytes\", \"version\", \"frames\", \"fps\",\n"
    "              \"tiers\": [{\"index\", \"size\", \"bits\", \"bytes\"}], \"metadata_bytes\",\n"
    "              \"segments\": [...], \"layouts\": [...], \"keyframes\": [...], \"index\",\n"
    "              \"problems\": [...]}; for a file without a readable\n"
    "              sequence header: {\"file\", \"bytes\", \"error\", \"problems\"}\n"
    "  -h, --help  this help\n";

void print_json(const std::string& path, const GivFile& g) {
  const giv_sequence_info& in = g.info;
  std::printf("{\"file\": %s, \"bytes\": %llu, ", json_string(path).c_str(),
              static_cast<unsigned long long>(g.bytes));
  if (!g.have_sequence) {  // not a GIV file, or no readable sequence header: the error alone
    std::printf("\"error\": %s, \"problems\": [",
                json_string(g.problems.empty() ? "" : g.problems[0]).c_str());
    for (size_t k = 0; k < g.problems.size(); ++k)
      std::printf("%s%s", k ? ", " : "", json_string(g.problems[k]).c_str());
    std::printf("]}\n");
    return;
  }
  std::printf("\"version\": \"%u.%u\", \"frames\": %u, ", in.version_major, in.version_minor,
              g.frame_count());
  std::printf("\"fps\": %.6g, ", in.fps_den ? double(in.fps_num) / in.fps_den : 0.0);
  std::printf("\"tiers\": [");
  for (size_t t = 0; t < in.tier_count; ++t)
    std::printf("%s{\"index\": %zu, \"size\": %u, \"bits\": %u, \"bytes\": %llu}", t ? ", " : "", t,
                unsigned(in.tiers[t].grid_size), unsigned(in.tiers[t].bit_depth),
                static_cast<unsigned long long>(g.tier_bytes[t]));
  uint64_t video = 0;
  for (uint64_t b : g.tier_bytes) video += b;
  std::printf("], \"metadata_bytes\": %llu, \"segments\": [",
              static_cast<unsigned long long>(g.bytes > video ? g.bytes - video : 0));
  for (size_t s = 0; s < g.segments.size(); ++s) {
    const auto& h = g.segments[s];
    std::printf(
        "%s{\"index\": %u, \"first_frame\": %u, \"frames\": %u, \"layout\": %u, "
        "\"offset\": %llu}",
        s ? ", " : "", h.index, h.first_frame, h.frame_count, h.layout_id,
        static_cast<unsigned long long>(h.offset));
  }
  std::printf("], \"layouts\": [");
  bool first = true;
  for (const auto& [id, ls] : g.layouts) {
    std::printf("%s{\"id\": %u, \"genus\": %u, \"nodes\": %u, \"paths\": %u, \"segments\": [",
                first ? "" : ", ", id, ls.genus, ls.nodes, ls.paths);
    for (size_t t = 0; t < ls.segments.size(); ++t)
      std::printf("%s%u", t ? ", " : "", ls.segments[t]);
    std::printf("], \"unmated\": [");
    for (size_t t = 0; t < ls.open.size(); ++t) std::printf("%s%u", t ? ", " : "", ls.open[t]);
    std::printf("]}");
    first = false;
  }
  std::printf("], \"keyframes\": [");
  for (size_t k = 0; k < g.keyframes.size(); ++k)
    std::printf("%s%u", k ? ", " : "", g.keyframes[k]);
  std::printf("], \"index\": %s, \"problems\": [", g.has_index ? "true" : "false");
  for (size_t k = 0; k < g.problems.size(); ++k)
    std::printf("%s%s", k ? ", " : "", json_string(g.problems[k]).c_str());
  std::printf("]}\n");
}

void print_text(const std::string& path, const GivFile& g) {
  const giv_sequence_info& in = g.info;
  if (!g.have_sequence) return;
  std::printf("%s: GIV %u.%u, %s (%llu bytes)\n", path.c_str(), in.version_major, in.version_minor,
              human_bytes(g.bytes).c_str(), static_cast<unsigned long long>(g.bytes));
  const uint32_t frames = g.frame_count();
  std::printf("sequence: %u frames at %u/%u fps%s, %u tier(s)\n", frames, in.fps_num, in.fps_den,
              in.frame_count == GIV_UNKNOWN_COUNT ? " (count not in header: live)" : "",
              unsigned(in.tier_count));
  for (size_t t = 0; t < in.tier_count; ++t) {
    const auto& ti = in.tiers[t];
    std::printf(
        "  tier %zu: %ux%u, %u-bit, H.264 profile %u: %llu bytes (%.1f%% of the file, %.0f "
        "B/frame)\n",
        t, unsigned(ti.grid_size), unsigned(ti.grid_size), unsigned(ti.bit_depth),
        unsigned(ti.profile_idc), static_cast<unsigned long long>(g.tier_bytes[t]),
        g.bytes ? 100.0 * g.tier_bytes[t] / double(g.bytes) : 0.0,
        frames ? g.tier_bytes[t] / double(frames) : 0.0);
  }
  uint64_t video = 0;
  for (uint64_t b : g.tier_bytes) video += b;
  std::printf("  metadata and chunk framing: %llu bytes\n",
              static_cast<unsigned long long>(g.bytes > video ? g.bytes - video : 0));
  std::printf("segments: %zu\n", g.segments.size());
  for (const auto& s : g.segments)
    std::printf("  segment %u: frames %u..%u (%u), layout %u, at byte %llu\n", s.index,
                s.first_frame, s.first_frame + s.frame_count - 1, s.frame_count, s.layout_id,
                static_cast<unsigned long long>(s.offset));
  std::printf("layouts: %zu\n", g.layouts.size());
  for (const auto& [id, ls] : g.layouts) {
    std::printf("  layout %u: genus %u, %u nodes, %u paths, boundary segments per tier", id,
                ls.genus, ls.nodes, ls.paths);
    for (size_t t = 0; t < ls.segments.size(); ++t)
      std::printf("%s%u", t ? "/" : " ", ls.segments[t]);
    uint32_t open = 0;
    for (uint32_t u : ls.open) open += u;
    std::printf(open ? ", open boundary runs" : ", closed (every segment has a mate)");
    if (open)
      for (size_t t = 0; t < ls.open.size(); ++t) std::printf("%s%u", t ? "/" : " ", ls.open[t]);
    std::printf("\n");
  }
  std::printf("keyframes (IDR, tier 0):");
  size_t shown = 0;
  for (; shown < g.keyframes.size() && shown < 32; ++shown) std::printf(" %u", g.keyframes[shown]);
  if (g.keyframes.size() > shown) std::printf(" ... (%zu in all)", g.keyframes.size());
  std::printf("\nindex: %s\n",
              g.has_index ? (g.index_offset ? "yes, at byte " + std::to_string(g.index_offset)
                                            : std::string("yes"))
                                .c_str()
                          : "no (not seekable without a scan)");
}
}  // namespace

int cmd_info(int argc, char** argv) {
  Args args("info", {{"--json", nullptr}}, kHelp, argc, argv);
  args.expect_positional(1, 1, "IN.giv");
  const std::string path = args.positional()[0];
  const GivFile g = scan_giv(path);
  if (args.flag("--json"))
    print_json(path, g);
  else
    print_text(path, g);
  if (!g.ok()) {
    if (!g.have_sequence) fail(kExitBadStream, g.problems[0]);
    std::string all;
    for (const auto& p : g.problems) all += "\n  " + p;
    fail(kExitBadStream,
         "'" + path + "' has " + std::to_string(g.problems.size()) + " problem(s):" + all);
  }
  return kExitOk;
}

}  // namespace giv::cli
