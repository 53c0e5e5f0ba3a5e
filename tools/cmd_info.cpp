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
    "Prints the sequence (frames, frame rate), the tiers (grid size, bit depth, bytes; H.264\n"
    "profile, chroma format, picture layout and the avc1 codec string a web player asks for), the\n"
    "segments (frame ranges, layout, file offset), the boundary layouts (genus, nodes, paths,\n"
    "segments per tier, open runs), the keyframes (IDR access units) and the index. Every chunk's\n"
    "CRC is checked on the way; problems are listed and give exit status 5.\n"
    "\n"
    "Options:\n"
    "  --json      one JSON object: {\"file\", \"bytes\", \"version\", \"frames\", \"fps\",\n"
    "              \"tiers\": [{\"index\", \"size\", \"bits\", \"bytes\", \"profile_idc\",\n"
    "              \"chroma_format\", \"picture_layout\", \"codec\"}], \"metadata_bytes\",\n"
    "              \"segments\": [...], \"layouts\": [...], \"keyframes\": [...], \"index\",\n"
    "              \"problems\": [...]}\n"
    "  -h, --help  this help\n";

const char* layout_name(const fmt::TierInfo& t) {
  return t.picture_layout == fmt::kPictureLayoutLumaTiles ? "luma-tiles"
         : t.picture_layout == fmt::kPictureLayoutPlanes  ? "planes"
                                                          : "unknown";
}

void print_json(const std::string& path, const GivFile& g) {
  std::printf("{\"file\": %s, \"bytes\": %llu, \"version\": \"%d.%d\", \"frames\": %d, ",
              json_string(path).c_str(), static_cast<unsigned long long>(g.bytes), g.version_major,
              g.version_minor, g.frame_count());
  std::printf("\"fps\": %.6g, ",
              g.sequence.fps_den ? double(g.sequence.fps_num) / g.sequence.fps_den : 0.0);
  std::printf("\"tiers\": [");
  for (size_t t = 0; t < g.sequence.tiers.size(); ++t)
    std::printf(
        "%s{\"index\": %zu, \"size\": %u, \"bits\": %u, \"bytes\": %llu, \"profile_idc\": %u, "
        "\"chroma_format\": %u, \"picture_layout\": \"%s\", \"codec\": %s}",
        t ? ", " : "", t, unsigned(g.sequence.tiers[t].grid_size),
        unsigned(g.sequence.tiers[t].bit_depth), static_cast<unsigned long long>(g.tier_bytes[t]),
        unsigned(g.sequence.tiers[t].profile_idc), unsigned(g.sequence.tiers[t].chroma_format),
        layout_name(g.sequence.tiers[t]), json_string(g.tier_codec[t]).c_str());
  uint64_t video = 0;
  for (uint64_t b : g.tier_bytes) video += b;
  std::printf("], \"metadata_bytes\": %llu, \"segments\": [",
              static_cast<unsigned long long>(g.bytes - video));
  for (size_t s = 0; s < g.segments.size(); ++s) {
    const auto& h = g.segments[s].header;
    std::printf(
        "%s{\"index\": %u, \"first_frame\": %u, \"frames\": %u, \"layout\": %u, "
        "\"offset\": %llu}",
        s ? ", " : "", h.segment_index, h.first_frame, h.frame_count, h.layout_id,
        static_cast<unsigned long long>(g.segments[s].offset));
  }
  std::printf("], \"layouts\": [");
  bool first = true;
  for (const auto& [id, ls] : g.layouts) {
    std::printf("%s{\"id\": %u, \"genus\": %u, \"nodes\": %u, \"paths\": %zu, \"segments\": [",
                first ? "" : ", ", id, unsigned(ls.layout.genus), unsigned(ls.layout.node_count),
                ls.layout.paths.size());
    for (size_t t = 0; t < ls.layout.tiers.size(); ++t)
      std::printf("%s%zu", t ? ", " : "", ls.layout.tiers[t].segments.size());
    std::printf("], \"unmated\": [");
    for (size_t t = 0; t < ls.unmated_segments.size(); ++t)
      std::printf("%s%d", t ? ", " : "", ls.unmated_segments[t]);
    std::printf("]}");
    first = false;
  }
  std::printf("], \"keyframes\": [");
  first = true;
  for (const auto& u : g.units)
    if (u.tier == 0 && u.idr) {
      std::printf("%s%u", first ? "" : ", ", u.frame);
      first = false;
    }
  std::printf("], \"index\": %s, \"problems\": [", g.has_index ? "true" : "false");
  for (size_t k = 0; k < g.problems.size(); ++k)
    std::printf("%s%s", k ? ", " : "", json_string(g.problems[k]).c_str());
  std::printf("]}\n");
}

void print_text(const std::string& path, const GivFile& g) {
  std::printf("%s: GIV %d.%d, %s (%llu bytes), %d chunks\n", path.c_str(), g.version_major,
              g.version_minor, human_bytes(g.bytes).c_str(),
              static_cast<unsigned long long>(g.bytes), g.chunks);
  if (!g.have_sequence) return;
  const int frames = g.frame_count();
  std::printf("sequence: %d frames at %u/%u fps%s, %zu tier(s)\n", frames, g.sequence.fps_num,
              g.sequence.fps_den,
              g.sequence.frame_count == fmt::kUnknownCount ? " (count not in header: live)" : "",
              g.sequence.tiers.size());
  for (size_t t = 0; t < g.sequence.tiers.size(); ++t) {
    const auto& ti = g.sequence.tiers[t];
    std::printf(
        "  tier %zu: %ux%u, %u-bit, H.264 profile %u: %llu bytes (%.1f%% of the file, %.0f "
        "B/frame)\n",
        t, unsigned(ti.grid_size), unsigned(ti.grid_size), unsigned(ti.bit_depth),
        unsigned(ti.profile_idc), static_cast<unsigned long long>(g.tier_bytes[t]),
        g.bytes ? 100.0 * g.tier_chunk_bytes[t] / double(g.bytes) : 0.0,
        frames ? g.tier_bytes[t] / double(frames) : 0.0);
    const bool tiles = ti.picture_layout == fmt::kPictureLayoutLumaTiles;
    std::printf("    %s, chroma_format %u, layout %s (picture %ux%u), codec %s\n",
                ti.profile_idc == fmt::kProfileHigh      ? "High"
                : ti.profile_idc == fmt::kProfileHigh444 ? "High 4:4:4 Predictive"
                                                         : "unknown profile",
                unsigned(ti.chroma_format), layout_name(ti),
                tiles ? fmt::luma_tiles_width(ti.grid_size) : unsigned(ti.grid_size),
                tiles ? fmt::luma_tiles_height(ti.grid_size) : unsigned(ti.grid_size),
                g.tier_codec[t].empty() ? "unknown (no SPS)" : g.tier_codec[t].c_str());
  }
  uint64_t video = 0;
  for (uint64_t b : g.tier_bytes) video += b;
  std::printf("  metadata and chunk framing: %llu bytes\n",
              static_cast<unsigned long long>(g.bytes - video));
  std::printf("segments: %zu\n", g.segments.size());
  for (const auto& s : g.segments)
    std::printf("  segment %u: frames %u..%u (%u), layout %u, at byte %llu\n",
                s.header.segment_index, s.header.first_frame,
                s.header.first_frame + s.header.frame_count - 1, s.header.frame_count,
                s.header.layout_id, static_cast<unsigned long long>(s.offset));
  std::printf("layouts: %zu\n", g.layouts.size());
  for (const auto& [id, ls] : g.layouts) {
    std::printf("  layout %u: genus %u, %u nodes, %zu paths, boundary segments per tier", id,
                unsigned(ls.layout.genus), unsigned(ls.layout.node_count), ls.layout.paths.size());
    for (size_t t = 0; t < ls.layout.tiers.size(); ++t)
      std::printf("%s%zu", t ? "/" : " ", ls.layout.tiers[t].segments.size());
    int open = 0;
    for (int u : ls.unmated_segments) open += u;
    std::printf(open ? ", open boundary runs" : ", closed (every segment has a mate)");
    if (open)
      for (size_t t = 0; t < ls.unmated_segments.size(); ++t)
        std::printf("%s%d", t ? "/" : " ", ls.unmated_segments[t]);
    std::printf("\n");
  }
  std::printf("keyframes (IDR, tier 0):");
  int shown = 0, total = 0;
  for (const auto& u : g.units)
    if (u.tier == 0 && u.idr) {
      if (shown < 32) std::printf(" %u", u.frame), ++shown;
      ++total;
    }
  if (total > shown) std::printf(" ... (%d in all)", total);
  std::printf("\nindex: %s\n", g.has_index
                                   ? ("yes, at byte " + std::to_string(g.index_offset)).c_str()
                                   : "no (not seekable without a scan)");
  if (g.ancillary_chunks) std::printf("ancillary chunks: %d\n", g.ancillary_chunks);
}
}  // namespace

int cmd_info(int argc, char** argv) {
  Args args("info", {{"--json", nullptr}}, kHelp, argc, argv);
  args.expect_positional(1, 1, "IN.giv");
  const std::string path = args.positional()[0];
  const GivFile g = parse_giv(read_file(path));
  if (g.version_major < 0)  // not even a GIV header
    fail(kExitBadStream, "'" + path + "' is not a GIV file");
  if (args.flag("--json"))
    print_json(path, g);
  else
    print_text(path, g);
  if (!g.ok()) {
    std::string all;
    for (const auto& p : g.problems) all += "\n  " + p;
    fail(kExitBadStream,
         "'" + path + "' has " + std::to_string(g.problems.size()) + " problem(s):" + all);
  }
  return kExitOk;
}

}  // namespace giv::cli
