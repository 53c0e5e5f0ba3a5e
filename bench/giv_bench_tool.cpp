// giv-bench: measurements the benchmark scripts need from inside the process, as JSON.
//   giv-bench encode DIR OUT.giv [--tiers 128] [--qp N] [--bits 8|10] [--frames N] [--gop N]
//                    [--no-temporal] [--largest-component] [--threads N] [--preset P]
//                    [--no-hold-map] [--track-radius R] [--refine N] [--stretch-iterations N]
//                    [--fresh-cut-stretch S] [--fresh-cut-flips N]
//       Unknown options are refused (exit 2).
//       Encodes through giv::Encoder and reports bytes, wall seconds, frames/s and the per-frame
//       temporal MSE between consecutive tier-0 geometry images (8-bit pixel units, FrameStats).
//   giv-bench decode FILE.giv [--tier T] [--repeat R]
//       Decodes every frame of one tier in memory (libdec + libavcodec adapter, reconstruction
//       included, no file output) and reports frames/s (best of R runs).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "../libenc/src/mesh_io.hpp"
#include "giv/encoder.hpp"
#include "giv_dec_avcodec.h"
#include "natural_order.hpp"

namespace fs = std::filesystem;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

const char* arg(int argc, char** argv, const char* name, const char* fallback) {
  for (int i = 0; i + 1 < argc; ++i)
    if (std::string(argv[i]) == name) return argv[i + 1];
  return fallback;
}
bool flag(int argc, char** argv, const char* name) {
  for (int i = 0; i < argc; ++i)
    if (std::string(argv[i]) == name) return true;
  return false;
}

// Every argument from argv[first] on must be a known option (valued ones take the next argument):
// a mistyped option must not silently measure the defaults.
bool options_known(int argc, char** argv, int first, std::initializer_list<const char*> valued,
                   std::initializer_list<const char*> flags) {
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    bool known = false;
    for (const char* v : valued)
      if (a == v && i + 1 < argc) known = true, ++i;
    for (const char* f : flags) known |= a == f;
    if (!known) {
      std::fprintf(stderr, "giv-bench %s: unknown option or missing value: '%s'\n", argv[1],
                   a.c_str());
      return false;
    }
  }
  return true;
}

int cmd_encode(int argc, char** argv) {
  if (argc < 4) return 2;
  if (!options_known(argc, argv, 4,
                     {"--frames", "--tiers", "--qp", "--bits", "--threads", "--preset", "--gop",
                      "--fresh-cut-stretch", "--fresh-cut-flips", "--stretch-iterations",
                      "--track-radius", "--refine"},
                     {"--no-temporal", "--largest-component", "--no-hold-map"}))
    return 2;
  const std::string dir = argv[2], out = argv[3];
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".ply" || e.path().extension() == ".obj")
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end(), giv::metrics::natural_less);
  const int limit = std::atoi(arg(argc, argv, "--frames", "0"));
  if (limit > 0 && static_cast<int>(files.size()) > limit) files.resize(limit);

  giv::EncoderOptions o;
  o.tiers.clear();
  std::string tiers = arg(argc, argv, "--tiers", "128");
  for (size_t p = 0; p < tiers.size();) {
    size_t c = tiers.find(',', p);
    if (c == std::string::npos) c = tiers.size();
    o.tiers.push_back(std::atoi(tiers.substr(p, c - p).c_str()));
    p = c + 1;
  }
  o.qp = std::atoi(arg(argc, argv, "--qp", "20"));
  o.gop = std::atoi(arg(argc, argv, "--gop", std::to_string(o.gop).c_str()));
  o.bit_depth = std::atoi(arg(argc, argv, "--bits", "10"));
  o.temporal = !flag(argc, argv, "--no-temporal");
  o.largest_component = flag(argc, argv, "--largest-component");
  o.threads = std::atoi(arg(argc, argv, "--threads", "2"));
  o.preset = arg(argc, argv, "--preset", o.preset.c_str());
  o.fresh_cut_stretch = std::atof(
      arg(argc, argv, "--fresh-cut-stretch", std::to_string(o.fresh_cut_stretch).c_str()));
  o.fresh_cut_flips =
      std::atoi(arg(argc, argv, "--fresh-cut-flips", std::to_string(o.fresh_cut_flips).c_str()));
  o.stretch_iterations = std::atoi(
      arg(argc, argv, "--stretch-iterations", std::to_string(o.stretch_iterations).c_str()));
  o.hold_map = !flag(argc, argv, "--no-hold-map");
  o.track_radius =
      std::atof(arg(argc, argv, "--track-radius", std::to_string(o.track_radius).c_str()));
  o.refine_vertices =
      std::atoi(arg(argc, argv, "--refine", std::to_string(o.refine_vertices).c_str()));
  o.frame_count_hint = static_cast<uint32_t>(files.size());
  std::mutex mu;
  std::vector<giv::FrameStats> stats;
  o.progress = [&](const giv::FrameStats& s) {
    std::lock_guard<std::mutex> lock(mu);
    stats.push_back(s);
  };
  FILE* f = std::fopen(out.c_str(), "wb");
  if (!f) return 3;
  uint64_t bytes = 0;
  auto sink = [&](const uint8_t* d, size_t n) {
    bytes += n;
    return std::fwrite(d, 1, n, f) == n;
  };
  auto patch = [&](uint64_t off, const uint8_t* d, size_t n) {
    const long pos = std::ftell(f);
    bool ok = std::fseek(f, static_cast<long>(off), SEEK_SET) == 0 && std::fwrite(d, 1, n, f) == n;
    return std::fseek(f, pos, SEEK_SET) == 0 && ok;
  };
  const double t0 = now();
  double read_seconds = 0;
  auto enc = giv::Encoder::create(o, sink, patch);
  std::string error;
  if (!enc.is_ok()) {
    error = enc.status().message();
  } else {
    for (const std::string& path : files) {
      giv::enc::TriMesh m;
      const double r0 = now();
      giv::Status st = giv::enc::read_mesh(path, &m);
      read_seconds += now() - r0;
      if (st.is_ok()) st = enc.value()->add_frame(m, path);
      if (!st.is_ok()) {
        error = st.message();
        break;
      }
    }
    if (error.empty()) {
      const giv::Status st = enc.value()->finish();
      if (!st.is_ok()) error = st.message();
    }
  }
  const double seconds = now() - t0;
  std::fclose(f);
  std::sort(stats.begin(), stats.end(), [](auto& a, auto& b) { return a.frame < b.frame; });
  double mse_sum = 0;
  int mse_n = 0, layouts = 0;
  std::map<std::string, int> changes;  // new layouts by FrameStats::layout_change
  for (const auto& s : stats) {
    if (s.temporal_mse_8bit >= 0) mse_sum += s.temporal_mse_8bit, ++mse_n;
    layouts += s.new_layout;
    if (s.new_layout) ++changes[s.layout_change];
  }
  std::string change_json;
  for (const auto& [why, n] : changes)
    change_json += (change_json.empty() ? "\"" : ", \"") + why + "\": " + std::to_string(n);
  std::string esc;
  for (char c : error)
    esc += (c == '"' || c == '\\') ? std::string("\\") + c
                                   : (c == '\n' ? std::string(" ") : std::string(1, c));
  std::printf(
      "{\"ok\": %s, \"error\": \"%s\", \"frames_in\": %zu, \"frames_encoded\": %zu, \"bytes\": "
      "%llu, "
      "\"seconds\": %.4f, \"read_seconds\": %.4f, \"fps\": %.4f, \"temporal_mse_8bit_mean\": %.6g, "
      "\"new_layouts\": %d, \"layout_changes\": {%s}, \"temporal_mse_8bit\": [",
      error.empty() ? "true" : "false", esc.c_str(), files.size(), stats.size(),
      static_cast<unsigned long long>(bytes), seconds, read_seconds,
      stats.empty() ? 0.0 : stats.size() / (seconds - read_seconds), mse_n ? mse_sum / mse_n : -1.0,
      layouts, change_json.c_str());
  // Per-frame arrays: temporal MSE, then the chart diagnostics (stretch, flipped triangles,
  // features, cut length, filled-in samples, layout changes).
  auto array = [&](const char* name, const char* fmt, auto get) {
    if (name) std::printf("], \"%s\": [", name);
    for (size_t i = 0; i < stats.size(); ++i) {
      if (i) std::printf(", ");
      std::printf(fmt, get(stats[i]));
    }
  };
  array(nullptr, "%.6g", [](const giv::FrameStats& s) { return s.temporal_mse_8bit; });
  array("stretch", "%.6g", [](const giv::FrameStats& s) { return s.stretch; });
  array("flipped", "%d", [](const giv::FrameStats& s) { return s.flipped; });
  array("extremities", "%d", [](const giv::FrameStats& s) { return s.extremities; });
  array("cut_length", "%.5g", [](const giv::FrameStats& s) { return s.cut_length; });
  array("unfilled", "%d", [](const giv::FrameStats& s) { return s.unfilled; });
  array("resample_error", "%.5g", [](const giv::FrameStats& s) { return s.resample_error; });
  array("map_held", "%d", [](const giv::FrameStats& s) { return int(s.map_held); });
  array("samples_tracked", "%d", [](const giv::FrameStats& s) { return s.samples_tracked; });
  array("seconds_chart", "%.4f", [](const giv::FrameStats& s) { return s.seconds_chart; });
  array("seconds_cut", "%.4f",
        [](const giv::FrameStats& s) { return s.seconds_features + s.seconds_cut_graph; });
  // Why a new layout started at the frame ("" where none did).
  array("layout_change", "\"%s\"",
        [](const giv::FrameStats& s) { return s.new_layout ? s.layout_change.c_str() : ""; });
  std::printf("]}\n");
  return error.empty() ? 0 : 1;
}

int cmd_decode(int argc, char** argv) {
  if (argc < 3) return 2;
  if (!options_known(argc, argv, 3, {"--tier", "--repeat"}, {})) return 2;
  std::ifstream in(argv[2], std::ios::binary);
  std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const uint32_t tier = static_cast<uint32_t>(std::atoi(arg(argc, argv, "--tier", "0")));
  const int repeat = std::max(1, std::atoi(arg(argc, argv, "--repeat", "3")));
  double best = 1e300;
  uint32_t frames = 0;
  uint64_t vertices = 0;
  for (int r = 0; r < repeat; ++r) {
    const double t0 = now();
    giv_avc_file* file = nullptr;
    if (giv_avc_file_open_memory(data.data(), data.size(), tier, nullptr, &file) != GIV_OK) {
      std::printf("{\"ok\": false, \"error\": \"open failed\"}\n");
      return 1;
    }
    giv_avc_mesh m;
    frames = 0, vertices = 0;
    giv_status st;
    while ((st = giv_avc_file_next(file, &m)) == GIV_OK) ++frames, vertices += m.vertex_count;
    giv_avc_file_close(&file);
    if (st != GIV_END_OF_STREAM) {
      std::printf("{\"ok\": false, \"error\": \"decode failed\"}\n");
      return 1;
    }
    best = std::min(best, now() - t0);
  }
  std::printf(
      "{\"ok\": true, \"frames\": %u, \"vertices\": %llu, \"seconds\": %.6f, \"fps\": %.4f}\n",
      frames, static_cast<unsigned long long>(vertices), best, frames / best);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "encode") return cmd_encode(argc, argv);
  if (cmd == "decode") return cmd_decode(argc, argv);
  std::fprintf(stderr,
               "usage: giv-bench encode DIR OUT.giv [...] | giv-bench decode FILE.giv [...]\n");
  return 2;
}
