// giv decode: one tier of a .giv file to mesh files, through libdec and the libavcodec adapter.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "../libenc/src/mesh_io.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "decode_util.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv decode IN.giv -o DIR [--tier N] [--format ply|obj] [--frames A:B] [--force]\n"
    "\n"
    "Decodes one tier with libdec (H.264 through the libavcodec adapter) and writes\n"
    "DIR/frame_00000.ply, frame_00001.ply, ... (binary little-endian PLY, float32), named by\n"
    "frame index. DIR must be empty or new, so that frames of an earlier run are never mixed in;\n"
    "--force first removes the frame_NNNNN.ply/.obj files an earlier decode left there (and\n"
    "nothing else). Each frame file appears whole (written beside, then renamed).\n"
    "Damage (a bad chunk, a bad picture) loses the frames up to the next segment: decoding\n"
    "resumes there, as a player would; the lost frames are reported and the exit status is 5.\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR   output directory (created if missing)\n"
    "  --tier N           a tier's grid size (e.g. 64) or its index 0..T-1 (default 0, the first)\n"
    "  --format ply|obj   file format (default ply)\n"
    "  --frames A:B       only frames A..B-1; A or B may be left out (\"10:\", \":5\"); with an\n"
    "                     index, decoding starts at the segment holding A\n"
    "  --force            decode into a directory holding an earlier decode's frames\n"
    "  -h, --help         this help\n";

bool is_frame_file(const std::string& name) {
  // frame_ + digits + .ply/.obj: what this command writes.
  if (name.rfind("frame_", 0) != 0) return false;
  const size_t dot = name.rfind('.');
  if (dot == std::string::npos || dot <= 6) return false;
  for (size_t i = 6; i < dot; ++i)
    if (name[i] < '0' || name[i] > '9') return false;
  const std::string ext = name.substr(dot);
  return ext == ".ply" || ext == ".obj";
}

// DIR empty or new; with --force, earlier frame files are removed. Anything else: refused.
void prepare_directory(const std::string& dir, bool force) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(dir, ec) && fs::is_directory(dir, ec)) {
    std::vector<fs::path> frames;
    std::string other;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      const std::string name = e.path().filename().string();
      if (is_frame_file(name) && e.is_regular_file(ec))
        frames.push_back(e.path());
      else if (other.empty())
        other = name;
    }
    if (ec) fail(kExitIo, "cannot list '" + dir + "': " + ec.message());
    if (!other.empty())
      fail(kExitIo, "'" + dir + "' holds '" + other +
                        "', which is not a frame of an earlier decode: give an empty or new "
                        "directory");
    if (!frames.empty() && !force)
      fail(kExitIo, "'" + dir + "' holds " + std::to_string(frames.size()) +
                        " frame(s) of an earlier decode: give an empty or new directory, or "
                        "--force to replace them");
    for (const auto& f : frames)
      if (!fs::remove(f, ec) || ec) fail(kExitIo, "cannot remove '" + f.string() + "'");
  }
  make_directory(dir);
}
}  // namespace

int cmd_decode(int argc, char** argv) {
  Args args("decode",
            {{"--output", "DIR", "-o"},
             {"--tier", "N"},
             {"--format", "ply|obj"},
             {"--frames", "A:B"},
             {"--force", nullptr}},
            kHelp, argc, argv);
  args.expect_positional(1, 1, "IN.giv");
  if (!args.has("--output")) args.usage_error("missing -o DIR");
  const std::string path = args.positional()[0], dir = args.str("--output");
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

  GivInput in(path);
  std::vector<uint8_t> head;
  const giv_sequence_info info = probe_input(&in, &head);
  if (!in.regular()) fail(kExitIo, "'" + path + "' is not a regular file");
  const uint32_t tier = pick_tier(info, args, "--tier");
  const bool live = info.frame_count == GIV_UNKNOWN_COUNT;
  if (!live && (b < 0 || b > static_cast<long long>(info.frame_count))) b = info.frame_count;
  if (b >= 0 && a >= b)
    args.usage_error("--frames: the file has " + std::to_string(info.frame_count) + " frames");
  prepare_directory(dir, args.flag("--force"));

  TierDecoder d("tier " + std::to_string(tier), tier, true, true);
  Progress progress("decode", b < 0 ? -1 : long(b - a));
  long written = 0;
  uint64_t bytes = 0;
  uint32_t last = 0;
  enc::TriMesh mesh;
  d.on_mesh = [&](uint32_t frame, const giv_avc_mesh& m) {
    if (frame < a || (b >= 0 && frame >= b)) return;
    char name[40];
    std::snprintf(name, sizeof name, "/frame_%05u.%s", frame, format.c_str());
    const std::string final_path = dir + name, tmp = dir + "/.tmp" + (name + 1);
    to_trimesh(m, &mesh);
    const Status st = enc::write_mesh(mesh, tmp);
    std::error_code ec;
    if (!st.is_ok()) {
      std::filesystem::remove(tmp, ec);
      check(st);
    }
    std::filesystem::rename(tmp, final_path, ec);
    if (ec) fail(kExitIo, "cannot write '" + final_path + "': " + ec.message());
    bytes += file_size(final_path);
    ++written;
    last = std::max(last, frame);
    progress.update(written, std::to_string(m.vertex_count) + " vertices");
    if (b >= 0 && frame + 1 >= b) d.stop();
  };
  uint64_t from = 0;
  if (!d.start(head.data(), head.size())) fail(exit_for_dec(d.status()), d.error());
  std::vector<uint8_t> indx;
  uint64_t index_offset = 0;
  if (in.read_index(&indx, &index_offset)) d.load_index(indx);
  from = d.seek(uint32_t(a));
  feed_all(&in, {&d}, from);
  progress.finish();
  for (const std::string& w : d.warnings()) std::fprintf(stderr, "warning: %s\n", w.c_str());
  if (d.failed()) fail(exit_for_dec(d.status()), "'" + path + "' " + d.error());
  std::printf("decode: %ld frames of tier %u (%ux%u) -> %s (%s), %.1f s, %.1f frames/s\n", written,
              tier, info.tiers[tier].grid_size, info.tiers[tier].grid_size, dir.c_str(),
              human_bytes(bytes).c_str(), progress.seconds(),
              progress.seconds() > 0 ? written / progress.seconds() : 0.0);
  // Damage is reported; it fails the decode only when it cost frames (a damaged index, or a bad
  // chunk after the last frame wanted, costs nothing).
  const long wanted = b >= 0 ? long(b - a) : written;
  std::string all;
  for (const auto& l : d.losses())
    all += "\n  " + l.what +
           (l.resumed_frame >= 0 ? "; resumed at frame " + std::to_string(l.resumed_frame)
                                 : std::string("; no segment after it"));
  if (written != wanted)
    fail(kExitBadStream, "'" + path + "': " + std::to_string(wanted - written) + " of " +
                             std::to_string(wanted) + " frame(s) lost to damage" + all);
  if (!all.empty())
    std::fprintf(stderr, "warning: '%s': damage that cost no frame:%s\n", path.c_str(),
                 all.c_str());
  return kExitOk;
}

}  // namespace giv::cli
