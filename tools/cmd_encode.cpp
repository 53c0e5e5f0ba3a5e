// giv encode: mesh frames in, a .giv file out.
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "../libenc/src/mesh_io.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "container_writer.hpp"
#include "giv/encoder.hpp"
#include "giv/giv_dec.h"
#include "giv_file.hpp"
#include "output_file.hpp"
#include "resample_watch.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv encode -o OUT.giv [options] INPUT...\n"
    "\n"
    "Encodes a 3D video: one closed triangle mesh per frame (OBJ, PLY, OFF or STL), whose vertex\n"
    "count and connectivity may change every frame. INPUT is mesh files (taken in the order\n"
    "given), a directory (its mesh files in natural order: frame2 before frame10) or a quoted\n"
    "glob such as 'frames/*.ply' (natural order too).\n"
    "\n"
    "Options:\n"
    "  -o, --output OUT.giv   output file\n"
    "  --tiers N,N,...        grid size of each resolution tier, largest first (default\n"
    "                         256,128,64; each 3..2048, largest first, at most 8 tiers)\n"
    "  --bits 10|8            sample bit depth of the geometry images (default 10)\n"
    "  --qp N[,N...]          constant quantizer 0..51 (default 20); a list gives one per tier\n"
    "  --crf N[,N...]         constant rate factor 0..51 instead of --qp (a list: per tier);\n"
    "                         x264's 8-bit scale: at 10 bits crf N is about qp N + 12\n"
    "  --bitrate KBPS[,...]   average bitrate of each tier in kbit/s instead of --qp; a list\n"
    "                         gives one per tier, largest tier first (a streaming ladder)\n"
    "  --lossless             code the geometry images bit-exactly (qp 0)\n"
    "  --gop N                frames per segment (random access interval), 1..100000 (default 30)\n"
    "  --no-temporal          fresh cut and layout every frame (no temporal coherence; baseline)\n"
    "  --largest-component    keep only the largest component of each frame instead of failing\n"
    "  --no-condition         take each frame as given: no welding of coincident boundary\n"
    "                         vertices (atlas seams), no splitting of non-manifold edges and\n"
    "                         vertices, no reorienting (default: all three, reported)\n"
    "  --weld-tolerance T     also weld boundary vertices closer than T of the bounding-box\n"
    "                         diagonal, 0..0.01 (default 0: exactly coincident ones only)\n"
    "  --no-hold-map          chart every frame, also frames with the faces of the one before\n"
    "                         (default: such frames are resampled through an earlier frame's map)\n"
    "  --track-radius R       a frame charted afresh inside a segment has its samples slide up\n"
    "                         to R units of a 128 grid (scaled per tier) toward the frame\n"
    "                         before's, 0..16 (default 4; 0 = off)\n"
    "  --fps N                frame rate, 1..1000 (default 30)\n"
    "  --threads N            1 = single-threaded, 2 = pipelined (default 2)\n"
    "  --stretch-iterations N stretch-reducing reweighting solves per frame, 0..64 (default 3;\n"
    "                         0 is faster but squeezes long limbs into a few samples)\n"
    "  --refine-vertices N    frames with fewer vertices are refined to N by splitting their\n"
    "                         longest edges (same surface), 0..1048576 (default 8000; 0 = off)\n"
    "  --preset NAME          x264 preset, ultrafast..veryslow (default veryslow)\n"
    "  --mb-offsets S         --qp mode: finer quantizer where 3D samples lie far apart (limb\n"
    "                         tips), S = 0..20 qp per doubling of the step (default 5; 0 = off)\n"
    "  -v, --verbose          one line per frame: vertices, repairs, why a new layout started\n"
    "                         (default: repairs and layout reasons summed once at the end)\n"
    "  -h, --help             this help\n"
    "\n"
    "A progress bar with frames/s and ETA is drawn on a terminal (plain lines otherwise); the\n"
    "summary gives frames, bytes per tier, seconds and frames/s.\n";
}  // namespace

int cmd_encode(int argc, char** argv) {
  Args args("encode",
            {{"--output", "OUT.giv", "-o"},
             {"--tiers", "N,N,..."},
             {"--bits", "10|8"},
             {"--qp", "N"},
             {"--crf", "N"},
             {"--bitrate", "KBPS"},
             {"--lossless", nullptr},
             {"--gop", "N"},
             {"--no-temporal", nullptr},
             {"--largest-component", nullptr},
             {"--no-condition", nullptr},
             {"--verbose", nullptr, "-v"},
             {"--weld-tolerance", "T"},
             {"--no-hold-map", nullptr},
             {"--track-radius", "R"},
             {"--fps", "N"},
             {"--threads", "N"},
             {"--stretch-iterations", "N"},
             {"--refine-vertices", "N"},
             {"--preset", "NAME"},
             {"--mb-offsets", "S"}},
            kHelp, argc, argv);
  if (!args.has("--output")) args.usage_error("missing -o OUT.giv");
  if (args.positional().empty())
    args.usage_error("missing INPUT (mesh files, a directory or a glob)");
  const std::string out = args.str("--output");

  EncoderOptions o;
  if (args.has("--tiers")) {
    o.tiers.clear();
    for (const std::string& t : args.list("--tiers")) {
      try {
        o.tiers.push_back(int(parse_integer(t, 3, 4096, "--tiers")));
      } catch (const Failure& f) {
        args.usage_error(f.message);
      }
    }
    if (o.tiers.size() > 8) args.usage_error("--tiers: at most 8 tiers");
    // What libdec decodes by default (giv_settings.max_grid_size), largest first as the format's
    // tiers are ordered: a file the decoder and `giv verify` would refuse is not written.
    giv_settings dec_defaults;
    giv_default_settings(&dec_defaults);
    const int kMaxDecodableGrid = int(dec_defaults.max_grid_size);
    for (size_t t = 0; t < o.tiers.size(); ++t) {
      if (o.tiers[t] > kMaxDecodableGrid)
        args.usage_error("--tiers: " + std::to_string(o.tiers[t]) + " exceeds " +
                         std::to_string(kMaxDecodableGrid) +
                         ", the largest grid libdec decodes by default (max_grid_size)");
      if (t > 0 && o.tiers[t] >= o.tiers[t - 1])
        args.usage_error("--tiers: " + args.str("--tiers") +
                         " is not largest first (each tier smaller than the one before)");
    }
  }
  o.bit_depth = int(args.integer("--bits", 8, 10, 10));
  if (o.bit_depth != 8 && o.bit_depth != 10)
    args.usage_error("--bits: '" + args.str("--bits") + "' is not 8 or 10");
  const int rate_options = args.has("--qp") + args.has("--crf") + args.has("--bitrate");
  if (rate_options > 1) args.usage_error("--qp, --crf and --bitrate exclude each other");
  if (rate_options && args.flag("--lossless"))
    args.usage_error("--lossless excludes --qp, --crf and --bitrate");
  // A rate option is one value for every tier or a comma list with one value per tier.
  const auto per_tier = [&](const char* name, double lo, double hi, bool integral) {
    std::vector<double> v;
    for (const std::string& t : args.list(name)) {
      try {
        v.push_back(integral ? double(parse_integer(t, static_cast<long long>(lo),
                                                    static_cast<long long>(hi), name))
                             : parse_number(t, lo, hi, name));
      } catch (const Failure& f) {
        args.usage_error(f.message);
      }
    }
    if (v.size() != 1 && v.size() != o.tiers.size()) {
      args.usage_error(std::string(name) + ": one value, or one per tier (" +
                       std::to_string(o.tiers.size()) + " tiers), not " + std::to_string(v.size()));
    }
    return v;
  };
  if (args.has("--qp")) {
    o.rate = EncoderOptions::Rate::kQp;
    const std::vector<double> v = per_tier("--qp", 0, 51, true);
    o.qp = int(v[0]);
    if (v.size() > 1) o.tier_qp.assign(v.begin(), v.end());
  }
  if (args.has("--crf")) {
    o.rate = EncoderOptions::Rate::kCrf;
    const std::vector<double> v = per_tier("--crf", 0, 51, false);
    o.crf = v[0];
    if (v.size() > 1) o.tier_crf = v;
  }
  if (args.has("--bitrate")) {
    o.rate = EncoderOptions::Rate::kBitrate;
    const std::vector<double> v = per_tier("--bitrate", 1, 10000000, true);
    o.bitrate_kbps = int(v[0]);
    if (v.size() > 1) o.tier_bitrate_kbps.assign(v.begin(), v.end());
  }
  o.lossless = args.flag("--lossless");
  o.gop = int(args.integer("--gop", 1, 100000, o.gop));
  o.temporal = !args.flag("--no-temporal");
  o.largest_component = args.flag("--largest-component");
  o.condition = !args.flag("--no-condition");
  o.weld_tolerance = args.number("--weld-tolerance", 0, 0.01, o.weld_tolerance);
  o.hold_map = !args.flag("--no-hold-map");
  o.track_radius = args.number("--track-radius", 0, 16, o.track_radius);
  o.fps_num = uint32_t(args.integer("--fps", 1, 1000, o.fps_num));
  o.fps_den = 1;
  o.threads = int(args.integer("--threads", 1, 2, o.threads));
  o.stretch_iterations = int(args.integer("--stretch-iterations", 0, 64, o.stretch_iterations));
  o.refine_vertices = int(args.integer("--refine-vertices", 0, 1 << 20, o.refine_vertices));
  o.preset = args.str("--preset", o.preset);
  o.mb_qp_offset_strength = args.number("--mb-offsets", 0, 20, o.mb_qp_offset_strength);
  static const char* const kPresets[] = {"ultrafast", "superfast", "veryfast", "faster",  "fast",
                                         "medium",    "slow",      "slower",   "veryslow"};
  bool known_preset = false;
  for (const char* p : kPresets) known_preset |= o.preset == p;
  if (!known_preset) args.usage_error("--preset: '" + o.preset + "' is not an x264 preset");

  const std::vector<std::string> inputs = expand_inputs(args.positional());
  o.frame_count_hint = uint32_t(inputs.size());
  OutputFile::refuse_input(out, inputs);

  // Read the first frame before creating the output, so a bad input leaves no file behind.
  enc::TriMesh mesh;
  check(enc::read_mesh(inputs[0], &mesh));

  // A temporary file beside OUT, renamed over it at the end: a failed, interrupted or killed
  // encode leaves an existing OUT as it was (a pipe or device is written as a stream).
  OutputFile output(out, inputs);
  writer::FileSink sink(output.file());
  Progress progress("encode", long(inputs.size()));
  std::mutex warn_mutex;
  const bool verbose = args.flag("--verbose");
  // Repairs and layout reasons are summed over the sequence and said once at the end; -v says
  // them per frame as well.
  struct Repair {
    int frames = 0;
    std::string first;  // "frame N (file): the first frame's words"
  };
  std::map<std::string, Repair> repairs;  // by the warning's words without its numbers
  std::map<std::string, int> layout_reasons;
  FrameStats::Conditioning conditioned;
  int frames_conditioned = 0;
  ResampleWatch watch;  // a frame whose samples miss far more of the surface than the last ones'
  o.progress = [&](const FrameStats& s) {
    std::lock_guard<std::mutex> lock(warn_mutex);
    const std::string spike = watch.add(s.resample_error);
    if (!spike.empty()) {
      progress.finish();
      std::fprintf(stderr, "warning: frame %d (%s): %s\n", s.frame, s.source_name.c_str(),
                   spike.c_str());
    }
    const auto& c = s.conditioning;
    const int changes = c.welded_vertices + c.degenerate_faces + c.duplicate_faces +
                        c.nonmanifold_edges + c.split_vertices + c.flipped_faces +
                        c.orientation_cuts;
    frames_conditioned += changes > 0;
    conditioned.welded_vertices += c.welded_vertices;
    conditioned.degenerate_faces += c.degenerate_faces;
    conditioned.duplicate_faces += c.duplicate_faces;
    conditioned.nonmanifold_edges += c.nonmanifold_edges;
    conditioned.split_vertices += c.split_vertices;
    conditioned.flipped_faces += c.flipped_faces;
    conditioned.orientation_cuts += c.orientation_cuts;
    if (s.new_layout) ++layout_reasons[s.layout_change];
    for (size_t b = 0; b < s.warnings.size();) {
      size_t e = s.warnings.find("; ", b);
      if (e == std::string::npos) e = s.warnings.size();
      const std::string item = s.warnings.substr(b, e - b);
      b = e + 2;
      std::string key;
      int depth = 0;
      for (char ch : item) {
        depth += ch == '(';
        if (depth == 0 && !(ch >= '0' && ch <= '9')) key += ch;
        depth -= ch == ')' && depth > 0;
      }
      std::string words;  // the key with its runs of blanks made one
      for (char ch : key)
        if (ch != ' ' || (!words.empty() && words.back() != ' ')) words += ch;
      while (!words.empty() && words.back() == ' ') words.pop_back();
      Repair& r = repairs[words];
      if (r.frames++ == 0)
        r.first = "frame " + std::to_string(s.frame) + " (" + s.source_name + "): " + item;
    }
    if (verbose) {
      progress.finish();
      std::fprintf(stderr, "frame %d: %s: %d vertices%s%s%s%s\n", s.frame, s.source_name.c_str(),
                   s.vertices, s.new_layout ? ", new layout: " : "",
                   s.new_layout ? s.layout_change.c_str() : "", s.warnings.empty() ? "" : "; ",
                   s.warnings.c_str());
    }
    progress.update(s.frame + 1,
                    std::to_string(s.vertices) + " vertices" +
                        (s.new_layout ? ", new layout (" + s.layout_change + ")" : ""));
  };
  auto created = Encoder::create(o, sink.sink(), sink.patch());
  check(created.status());
  std::unique_ptr<Encoder> encoder = std::move(created.value());
  for (size_t i = 0; i < inputs.size(); ++i) {
    if (i > 0) check(enc::read_mesh(inputs[i], &mesh));
    check(encoder->add_frame(mesh, inputs[i]));
  }
  check(encoder->finish());
  if (!sink.close()) fail(kExitIo, "cannot write '" + out + "'");
  output.commit();
  progress.finish();
  if (frames_conditioned > 0) {
    const auto& c = conditioned;
    std::fprintf(stderr,
                 "note: input conditioning changed %d of %zu frames (--no-condition to refuse "
                 "them instead): %d coincident boundary vertices welded, %d degenerate and %d "
                 "duplicate faces removed, %d non-manifold edges split, %d vertex copies for "
                 "non-manifold vertices, %d faces reoriented, %d edges cut (non-orientable)\n",
                 frames_conditioned, inputs.size(), c.welded_vertices, c.degenerate_faces,
                 c.duplicate_faces, c.nonmanifold_edges, c.split_vertices, c.flipped_faces,
                 c.orientation_cuts);
  }
  for (const auto& [key, r] : repairs)
    std::fprintf(stderr, "warning: %d of %zu frames: %s (first: %s)\n", r.frames, inputs.size(),
                 key.c_str(), r.first.c_str());

  const EncoderSummary& sum = encoder->summary();
  const uint64_t bytes = output.streaming() ? sum.total_bytes : file_size(out);
  const double secs = sum.seconds > 0 ? sum.seconds : progress.seconds();
  std::printf("encode: %d frames -> %s: %s (%llu bytes), %d segment(s), %d layout(s)\n", sum.frames,
              out.c_str(), human_bytes(bytes).c_str(), static_cast<unsigned long long>(bytes),
              sum.segments, sum.layouts);
  if (!layout_reasons.empty()) {
    std::string why;
    for (const auto& [reason, n] : layout_reasons)
      why += (why.empty() ? "" : ", ") + reason + " " + std::to_string(n);
    std::printf("  new layouts by reason: %s\n", why.c_str());
  }
  // Bytes per tier as `giv info` counts them (H.264 bytes, without chunk framing), read back
  // through libdec; a stream output cannot be read back.
  std::vector<uint64_t> tier_bytes = sum.tier_bytes;
  if (!output.streaming()) {
    const GivFile written = scan_giv(out);
    if (!written.ok())
      fail(kExitInternal, "the file written does not read back: " + written.problems[0]);
    tier_bytes = written.tier_bytes;
  }
  for (size_t t = 0; t < o.tiers.size(); ++t) {
    const uint64_t tb = t < tier_bytes.size() ? tier_bytes[t] : 0;
    std::printf("  tier %zu: %dx%d %d-bit: %llu bytes of H.264 (%.0f B/frame)\n", t, o.tiers[t],
                o.tiers[t], o.bit_depth, static_cast<unsigned long long>(tb),
                sum.frames ? double(tb) / sum.frames : 0.0);
  }
  std::printf("  %.1f s, %.2f frames/s\n", secs, secs > 0 ? sum.frames / secs : 0.0);
  if (sum.frames_held > 0)
    std::printf("  %d frames resampled through an earlier frame's map (same faces)\n",
                sum.frames_held);
  if (sum.charts_ahead > 0)
    std::printf("  %d frames charted ahead on a second thread (%d redone after a layout change)\n",
                sum.charts_ahead, sum.charts_ahead_redone);
  return kExitOk;
}

}  // namespace giv::cli
