// giv decode: one tier of a .giv file to mesh files, through libdec and the libavcodec adapter.
#include <cstdio>
#include <string>

#include "../libenc/src/mesh_io.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "decode_util.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv decode IN.giv -o DIR [--tier N] [--format ply|obj] [--frames A:B]\n"
    "\n"
    "Decodes one tier with libdec (H.264 through the libavcodec adapter) and writes\n"
    "DIR/frame_00000.ply, frame_00001.ply, ... (binary little-endian PLY, float32), named by\n"
    "frame index.\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR   output directory (created if missing)\n"
    "  --tier N           a tier's grid size (e.g. 64) or its index 0..T-1 (default 0, the first)\n"
    "  --format ply|obj   file format (default ply)\n"
    "  --frames A:B       only frames A..B-1; A or B may be left out (\"10:\", \":5\")\n"
    "  -h, --help         this help\n";
}  // namespace

int cmd_decode(int argc, char** argv) {
  Args args(
      "decode",
      {{"--output", "DIR", "-o"}, {"--tier", "N"}, {"--format", "ply|obj"}, {"--frames", "A:B"}},
      kHelp, argc, argv);
  args.expect_positional(1, 1, "IN.giv");
  if (!args.has("--output")) args.usage_error("missing -o DIR");
  const std::string in = args.positional()[0], dir = args.str("--output");
  const std::string format = args.str("--format", "ply");
  if (format != "ply" && format != "obj")
    args.usage_error("--format: '" + format + "' is not ply or obj");
  long long a = 0, b = -1;
  if (args.has("--frames")) {
    const std::string r = args.str("--frames");
    const size_t colon = r.find(':');
    if (colon == std::string::npos) args.usage_error("--frames: '" + r + "' is not A:B");
    try {
      if (colon > 0) a = parse_integer(r.substr(0, colon), 0, 0x7FFFFFFF, "--frames start");
      if (colon + 1 < r.size())
        b = parse_integer(r.substr(colon + 1), 0, 0x7FFFFFFF, "--frames end");
    } catch (const Failure& f) {
      args.usage_error(f.message);
    }
    if (b >= 0 && b <= a) args.usage_error("--frames: '" + r + "' is an empty range");
  }

  DecodedFile file(in);
  const giv_sequence_info& info = file.info();
  const uint32_t tier = pick_tier(info, args, "--tier");
  if (b < 0 || b > static_cast<long long>(info.frame_count)) b = info.frame_count;
  if (a >= b)
    args.usage_error("--frames: the file has " + std::to_string(info.frame_count) + " frames");
  make_directory(dir);
  file.open_tier(tier);
  Progress progress("decode", long(b - a));
  long written = 0;
  uint64_t bytes = 0;
  enc::TriMesh mesh;
  uint32_t frame = 0;
  while (file.next(&mesh, &frame)) {
    if (frame < a) continue;
    if (frame >= b) break;
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05u.%s", frame, format.c_str());
    check(enc::write_mesh(mesh, dir + name));
    bytes += file_size(dir + name);
    ++written;
    progress.update(written, std::to_string(mesh.V.size()) + " vertices");
  }
  progress.finish();
  std::printf("decode: %ld frames of tier %u (%ux%u) -> %s (%s), %.1f s, %.1f frames/s\n", written,
              tier, info.tiers[tier].grid_size, info.tiers[tier].grid_size, dir.c_str(),
              human_bytes(bytes).c_str(), progress.seconds(),
              progress.seconds() > 0 ? written / progress.seconds() : 0.0);
  return kExitOk;
}

}  // namespace giv::cli
