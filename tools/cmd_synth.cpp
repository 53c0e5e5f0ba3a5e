// giv synth: writes the built-in synthetic 3D video as binary PLY frames.
#include <cstdio>
#include <string>

#include "../libenc/src/mesh_io.hpp"
#include "../libenc/src/synth.hpp"
#include "cli.hpp"
#include "commands.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv synth -o DIR [--frames N] [--seed S] [--genus G] [--resolution R] [--format "
    "ply|obj]\n"
    "\n"
    "Writes the built-in synthetic 3D video: an animated performer (torso, head, arms, legs) made\n"
    "of smooth implicit shapes, polygonized independently in every frame by marching tetrahedra "
    "on\n"
    "a grid jittered per frame, so every frame has its own vertex count and connectivity, like a\n"
    "multi-view reconstruction. Every frame is closed, 2-manifold, one component, of genus G.\n"
    "Output: DIR/frame_00000.ply, frame_00001.ply, ... (binary PLY, metres, y up).\n"
    "\n"
    "Options:\n"
    "  -o, --output DIR     output directory (created if missing)\n"
    "  --frames N           number of frames, 1..100000 (default 60; the motion loops over them)\n"
    "  --seed S             seed of the per-frame grid jitter and of the motion, 0..2^63 (default "
    "1)\n"
    "  --genus G            0 plain performer, 1 a ring held in the right hand, 2 one in each "
    "hand\n"
    "                       (default 0)\n"
    "  --resolution R       grid cells along the height, 48..1024 (default 56: about 7k vertices)\n"
    "  --format ply|obj     file format (default ply)\n"
    "  -h, --help           this help\n";
}  // namespace

int cmd_synth(int argc, char** argv) {
  Args args("synth",
            {{"--output", "DIR", "-o"},
             {"--frames", "N"},
             {"--seed", "S"},
             {"--genus", "G"},
             {"--resolution", "R"},
             {"--format", "ply|obj"}},
            kHelp, argc, argv);
  args.expect_positional(0, 0, "");
  if (!args.has("--output")) args.usage_error("missing -o DIR");
  const std::string dir = args.str("--output");
  enc::SynthOptions o;
  o.frames = int(args.integer("--frames", 1, 100000, o.frames));
  o.seed = uint64_t(args.integer("--seed", 0, INT64_MAX, int64_t(o.seed)));
  o.genus = int(args.integer("--genus", 0, 2, o.genus));
  o.resolution = int(args.integer("--resolution", 48, 1024, o.resolution));
  const std::string format = args.str("--format", "ply");
  if (format != "ply" && format != "obj")
    args.usage_error("--format: '" + format + "' is not ply or obj");
  if (const char* err = enc::synth_options_error(o)) args.usage_error(err);

  make_directory(dir);
  Progress progress("synth", o.frames);
  size_t vmin = SIZE_MAX, vmax = 0;
  uint64_t bytes = 0;
  for (int f = 0; f < o.frames; ++f) {
    const enc::TriMesh mesh = enc::synth_frame(o, f);
    if (mesh.V.empty()) fail(kExitInternal, "synth produced an empty frame " + std::to_string(f));
    char name[32];
    std::snprintf(name, sizeof name, "/frame_%05d.%s", f, format.c_str());
    const std::string path = dir + name;
    check(enc::write_mesh(mesh, path));
    bytes += file_size(path);
    vmin = std::min(vmin, mesh.V.size());
    vmax = std::max(vmax, mesh.V.size());
    progress.update(f + 1, std::to_string(mesh.V.size()) + " vertices");
  }
  progress.finish();
  std::printf("synth: %d frames, genus %d, %zu..%zu vertices per frame, %s in %s (%.1f s)\n",
              o.frames, o.genus, vmin, vmax, human_bytes(bytes).c_str(), dir.c_str(),
              progress.seconds());
  return kExitOk;
}

}  // namespace giv::cli
