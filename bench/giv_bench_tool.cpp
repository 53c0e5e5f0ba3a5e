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
//   giv-bench budget DIR [--tiers 128] [--qp 30] [--bits 10] [--frames N] [--samples N]
//       The error budget per frame (bench/README.md): the sequence is encoded in memory twice,
//       --lossless and at --qp, both decoded (tier 0), and each frame measured: sampling floor
//       (input vs lossless), quantization step of the bit depth (from the lossless samples),
//       coding term (input vs coded minus the floor; and lossless vs coded directly), with D2
//       and the normal deviation of both decodes, and the encoder's resample_error.
//   giv-bench floor DIR [--tiers 128] [--frames N] [--samples N] [--top F]
//       Where the lossless sampling floor comes from: the sequence is coded --lossless in memory
//       and decoded; per frame, area samples of the input are measured to the decoded surface and
//       the worst fraction F (default 0.01) is split by where it lies on the input: at a tip (the
//       10% of the area farthest from the area centroid), on a crease (a triangle with an edge of
//       dihedral angle > 40 degrees), at the boundary (a triangle with a boundary edge), or
//       elsewhere; with each part's share of the area, and the sample spacing there (distance to
//       the nearest decoded vertex) against the surface's median.
//   giv-bench render OUT.png SRC [SRC...] [--frame K] [--tier T] [--size W,H] [--view AZ,EL]
//       Pictures SRC side by side (one camera, fitted to the first): a mesh file, a folder of
//       frames (frame K in natural order) or a .giv file (tier T, frame K, decoded in memory).
//       Flat Lambert shading; triangles seen from behind are red. Prints pixel counts as JSON.
#include <algorithm>
#include <chrono>
#include <cmath>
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
#include "mesh_metrics.hpp"
#include "mesh_read.hpp"
#include "mesh_render.hpp"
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

std::vector<std::string> frame_files(const std::string& dir) {
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".ply" || e.path().extension() == ".obj")
      files.push_back(e.path().string());
  std::sort(files.begin(), files.end(), giv::metrics::natural_less);
  return files;
}

giv::metrics::Mesh to_metrics(const giv_avc_mesh& m) {
  giv::metrics::Mesh out;
  out.V.resize(m.vertex_count);
  for (uint32_t i = 0; i < m.vertex_count; ++i)
    out.V[i] = {m.positions[3 * i], m.positions[3 * i + 1], m.positions[3 * i + 2]};
  out.F.resize(m.triangle_count);
  for (uint32_t i = 0; i < m.triangle_count; ++i)
    out.F[i] = {int(m.indices[3 * i]), int(m.indices[3 * i + 1]), int(m.indices[3 * i + 2])};
  return out;
}

// Every frame of tier `tier` of an in-memory .giv file, in presentation order.
bool decode_all(const std::vector<uint8_t>& data, uint32_t tier,
                std::vector<giv::metrics::Mesh>* out, std::string* error) {
  giv_avc_file* file = nullptr;
  if (giv_avc_file_open_memory(data.data(), data.size(), tier, nullptr, &file) != GIV_OK) {
    *error = std::string("open failed: ") + giv_avc_open_error();
    return false;
  }
  giv_avc_mesh m;
  giv_status st;
  while ((st = giv_avc_file_next(file, &m)) == GIV_OK) out->push_back(to_metrics(m));
  if (st != GIV_END_OF_STREAM) *error = std::string("decode failed: ") + giv_avc_file_error(file);
  giv_avc_file_close(&file);
  return st == GIV_END_OF_STREAM;
}

// Encodes `frames` into memory with `o`; per-frame stats in *stats (frame order).
bool encode_memory(giv::EncoderOptions o, const std::vector<giv::enc::TriMesh>& frames,
                   const std::vector<std::string>& names, std::vector<uint8_t>* out,
                   std::vector<giv::FrameStats>* stats, std::string* error) {
  std::mutex mu;
  o.frame_count_hint = uint32_t(frames.size());
  o.progress = [&](const giv::FrameStats& s) {
    std::lock_guard<std::mutex> lock(mu);
    stats->push_back(s);
  };
  auto sink = [&](const uint8_t* d, size_t n) {
    out->insert(out->end(), d, d + n);
    return true;
  };
  auto patch = [&](uint64_t off, const uint8_t* d, size_t n) {
    if (off + n > out->size()) return false;
    std::copy(d, d + n, out->begin() + long(off));
    return true;
  };
  auto enc = giv::Encoder::create(o, sink, patch);
  if (!enc.is_ok()) {
    *error = enc.status().message();
    return false;
  }
  for (size_t i = 0; i < frames.size(); ++i) {
    const giv::Status st = enc.value()->add_frame(frames[i], names[i]);
    if (!st.is_ok()) {
      *error = st.message();
      return false;
    }
  }
  const giv::Status st = enc.value()->finish();
  if (!st.is_ok()) *error = st.message();
  std::sort(stats->begin(), stats->end(), [](auto& a, auto& b) { return a.frame < b.frame; });
  return st.is_ok();
}

// Smallest positive gap between distinct coordinate values of one axis, over the three axes: the
// quantization step of a bit-exact decode (adjacent levels occur among thousands of samples).
double quantization_step(const giv::metrics::Mesh& m) {
  double best = INFINITY;
  for (int k = 0; k < 3; ++k) {
    std::vector<double> c;
    for (const auto& v : m.V) c.push_back(v[k]);
    std::sort(c.begin(), c.end());
    c.erase(std::unique(c.begin(), c.end()), c.end());
    for (size_t i = 1; i < c.size(); ++i) best = std::min(best, c[i] - c[i - 1]);
  }
  return best;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

int cmd_budget(int argc, char** argv) {
  if (argc < 3) return 2;
  if (!options_known(argc, argv, 3, {"--tiers", "--qp", "--bits", "--frames", "--samples"}, {}))
    return 2;
  std::vector<std::string> files = frame_files(argv[2]);
  const int limit = std::atoi(arg(argc, argv, "--frames", "0"));
  if (limit > 0 && int(files.size()) > limit) files.resize(size_t(limit));
  std::vector<giv::enc::TriMesh> frames(files.size());
  std::vector<giv::metrics::Mesh> inputs(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    std::string err;
    const giv::Status st = giv::enc::read_mesh(files[i], &frames[i]);
    if (!st.is_ok() || !giv::metrics::read_mesh(files[i], &inputs[i], &err)) {
      std::fprintf(stderr, "giv-bench budget: %s: %s\n", files[i].c_str(),
                   st.is_ok() ? err.c_str() : st.message().c_str());
      return 3;
    }
  }
  giv::EncoderOptions o;
  o.tiers = {std::atoi(arg(argc, argv, "--tiers", "128"))};
  o.qp = std::atoi(arg(argc, argv, "--qp", "30"));
  o.bit_depth = std::atoi(arg(argc, argv, "--bits", "10"));
  giv::EncoderOptions lossless = o;
  lossless.lossless = true;
  std::vector<uint8_t> file_l, file_c;
  std::vector<giv::FrameStats> stats_l, stats_c;
  std::vector<giv::metrics::Mesh> dec_l, dec_c;
  std::string err;
  if (!encode_memory(lossless, frames, files, &file_l, &stats_l, &err) ||
      !encode_memory(o, frames, files, &file_c, &stats_c, &err) ||
      !decode_all(file_l, 0, &dec_l, &err) || !decode_all(file_c, 0, &dec_c, &err)) {
    std::fprintf(stderr, "giv-bench budget: %s\n", err.c_str());
    return 1;
  }
  if (dec_l.size() != files.size() || dec_c.size() != files.size()) {
    std::fprintf(stderr, "giv-bench budget: %zu frames in, %zu / %zu decoded\n", files.size(),
                 dec_l.size(), dec_c.size());
    return 1;
  }
  giv::metrics::Options mo;
  mo.samples = std::atoll(arg(argc, argv, "--samples", "20000"));
  std::printf(
      "{\"tier\": %d, \"qp\": %d, \"bits\": %d, \"bytes_lossless\": %zu, \"bytes\": %zu, "
      "\"frames\": [\n",
      o.tiers[0], o.qp, o.bit_depth, file_l.size(), file_c.size());
  double s_floor = 0, s_total = 0, s_code = 0, m_floor = 0, m_total = 0;
  for (size_t i = 0; i < files.size(); ++i) {
    const giv::metrics::Report fl = giv::metrics::compare(inputs[i], dec_l[i], mo);
    const giv::metrics::Report to = giv::metrics::compare(inputs[i], dec_c[i], mo);
    giv::metrics::Report lc = giv::metrics::compare(dec_l[i], dec_c[i], mo);
    const double rel = fl.diag > 0 ? lc.diag / fl.diag : 1;  // lossless vs coded, on input's diag
    const double step = quantization_step(dec_l[i]) / fl.diag;
    std::printf(
        "  {\"frame\": %zu, \"floor_hausdorff\": %s, \"floor_rms\": %s, \"floor_d2_psnr\": %s, "
        "\"floor_normal_deg\": %s, \"floor_normal_wrong\": %s, \"quant_step\": %s, "
        "\"quant_bound\": %s, \"quant_rms\": %s, \"hausdorff\": %s, \"rms\": %s, \"d2_psnr\": %s, "
        "\"normal_deg\": %s, \"normal_wrong\": %s, \"coding_hausdorff\": %s, \"coding_rms\": %s, "
        "\"lossless_vs_coded_hausdorff\": %s, \"lossless_vs_coded_rms\": %s, "
        "\"resample_error\": %s, \"new_layout\": %d}%s\n",
        i, num(fl.hausdorff).c_str(), num(fl.rms).c_str(), num(fl.d2_psnr).c_str(),
        num(fl.normals.mean_deg).c_str(), num(fl.normals.wrong_fraction).c_str(), num(step).c_str(),
        num(step * std::sqrt(3.0) / 2).c_str(), num(step / 2).c_str(), num(to.hausdorff).c_str(),
        num(to.rms).c_str(), num(to.d2_psnr).c_str(), num(to.normals.mean_deg).c_str(),
        num(to.normals.wrong_fraction).c_str(), num(to.hausdorff - fl.hausdorff).c_str(),
        num(std::sqrt(std::max(0.0, to.rms * to.rms - fl.rms * fl.rms))).c_str(),
        num(lc.hausdorff * rel).c_str(), num(lc.rms * rel).c_str(),
        num(i < stats_c.size() ? stats_c[i].resample_error : NAN).c_str(),
        i < stats_c.size() ? int(stats_c[i].new_layout) : 0, i + 1 < files.size() ? "," : "");
    std::fflush(stdout);
    s_floor += fl.hausdorff, s_total += to.hausdorff, s_code += to.hausdorff - fl.hausdorff;
    m_floor = std::max(m_floor, fl.hausdorff), m_total = std::max(m_total, to.hausdorff);
  }
  const double n = double(files.size());
  std::printf(
      "], \"summary\": {\"floor_hausdorff_mean\": %s, \"floor_hausdorff_max\": %s, "
      "\"hausdorff_mean\": %s, \"hausdorff_max\": %s, \"coding_hausdorff_mean\": %s}}\n",
      num(s_floor / n).c_str(), num(m_floor).c_str(), num(s_total / n).c_str(),
      num(m_total).c_str(), num(s_code / n).c_str());
  return 0;
}

int cmd_floor(int argc, char** argv) {
  if (argc < 3) return 2;
  if (!options_known(argc, argv, 3, {"--tiers", "--frames", "--samples", "--top"}, {})) return 2;
  std::vector<std::string> files = frame_files(argv[2]);
  const int limit = std::atoi(arg(argc, argv, "--frames", "0"));
  if (limit > 0 && int(files.size()) > limit) files.resize(size_t(limit));
  std::vector<giv::enc::TriMesh> frames(files.size());
  std::vector<giv::metrics::Mesh> inputs(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    std::string err;
    const giv::Status st = giv::enc::read_mesh(files[i], &frames[i]);
    if (!st.is_ok() || !giv::metrics::read_mesh(files[i], &inputs[i], &err)) {
      std::fprintf(stderr, "giv-bench floor: %s: %s\n", files[i].c_str(),
                   st.is_ok() ? err.c_str() : st.message().c_str());
      return 3;
    }
  }
  giv::EncoderOptions o;
  o.tiers = {std::atoi(arg(argc, argv, "--tiers", "128"))};
  o.lossless = true;
  std::vector<uint8_t> file;
  std::vector<giv::FrameStats> stats;
  std::vector<giv::metrics::Mesh> dec;
  std::string err;
  if (!encode_memory(o, frames, files, &file, &stats, &err) || !decode_all(file, 0, &dec, &err) ||
      dec.size() != files.size()) {
    std::fprintf(stderr, "giv-bench floor: %s\n", err.empty() ? "frame count" : err.c_str());
    return 1;
  }
  const int64_t samples = std::atoll(arg(argc, argv, "--samples", "20000"));
  const double top = std::atof(arg(argc, argv, "--top", "0.01"));
  enum { kTip, kCrease, kBoundary, kOther, kParts };
  static const char* names[kParts] = {"tip", "crease", "boundary", "other"};
  double area_sum[kParts] = {}, top_sum[kParts] = {}, spacing_sum[kParts] = {};
  int max_part[kParts] = {};
  double spacing_top_sum = 0, hsum = 0;
  std::printf("{\"tier\": %d, \"frames\": [\n", o.tiers[0]);
  for (size_t f = 0; f < files.size(); ++f) {
    const giv::metrics::Mesh& in = inputs[f];
    const double diag = giv::metrics::bbox_diagonal(in);
    // Edge adjacency of the input: creases and boundary edges.
    std::map<std::pair<int, int>, std::vector<int>> edges;
    for (size_t t = 0; t < in.F.size(); ++t)
      for (int k = 0; k < 3; ++k) {
        int a = in.F[t][k], b = in.F[t][(k + 1) % 3];
        if (a > b) std::swap(a, b);
        edges[{a, b}].push_back(int(t));
      }
    const std::vector<giv::metrics::Vec3> fn = giv::metrics::face_normals(in);
    std::vector<uint8_t> crease(in.F.size(), 0), boundary(in.F.size(), 0);
    const double cos40 = std::cos(40 * M_PI / 180);
    for (const auto& [e, ts] : edges) {
      if (ts.size() == 1) boundary[size_t(ts[0])] = 1;
      if (ts.size() == 2) {
        const auto &u = fn[size_t(ts[0])], &v = fn[size_t(ts[1])];
        if (u[0] * v[0] + u[1] * v[1] + u[2] * v[2] < cos40)
          crease[size_t(ts[0])] = crease[size_t(ts[1])] = 1;
      }
    }
    std::vector<int> sf;
    const std::vector<giv::metrics::Vec3> sp =
        giv::metrics::sample_surface(in, samples, 0x9e3779b97f4a7c15ull, &sf);
    if (sp.empty()) continue;
    giv::metrics::Vec3 c{0, 0, 0};
    for (const auto& p : sp)
      for (int k = 0; k < 3; ++k) c[k] += p[k] / double(sp.size());
    std::vector<double> r(sp.size());
    for (size_t i = 0; i < sp.size(); ++i)
      r[i] = std::hypot(sp[i][0] - c[0], sp[i][1] - c[1], sp[i][2] - c[2]);
    std::vector<double> rs = r;
    std::nth_element(rs.begin(), rs.begin() + long(rs.size() * 9 / 10), rs.end());
    const double r90 = rs[rs.size() * 9 / 10];
    const giv::metrics::TriangleBvh bvh(dec[f]);
    const giv::metrics::PointCloudIndex grid(dec[f].V);
    std::vector<double> d(sp.size()), spacing(sp.size());
    std::vector<int> part(sp.size());
    for (size_t i = 0; i < sp.size(); ++i) {
      d[i] = bvh.distance(sp[i]) / diag;
      double q;
      grid.nearest(sp[i], &q);
      spacing[i] = std::sqrt(q) / diag;
      const size_t t = size_t(sf[i]);
      part[i] = r[i] >= r90 ? kTip : boundary[t] ? kBoundary : crease[t] ? kCrease : kOther;
    }
    std::vector<double> ds = d;
    const size_t k_top = std::max<size_t>(1, size_t(double(ds.size()) * top));
    std::nth_element(ds.begin(), ds.begin() + long(ds.size() - k_top), ds.end());
    const double threshold = ds[ds.size() - k_top];
    std::vector<double> sp_sorted = spacing;
    std::nth_element(sp_sorted.begin(), sp_sorted.begin() + long(sp_sorted.size() / 2),
                     sp_sorted.end());
    const double spacing_median = sp_sorted[sp_sorted.size() / 2];
    double area[kParts] = {}, in_top[kParts] = {}, spc[kParts] = {}, spacing_top = 0;
    size_t worst = 0, n_top = 0;
    for (size_t i = 0; i < sp.size(); ++i) {
      area[part[i]] += 1, spc[part[i]] += spacing[i];
      if (d[i] >= threshold) in_top[part[i]] += 1, spacing_top += spacing[i], ++n_top;
      if (d[i] > d[worst]) worst = i;
    }
    std::printf(
        "  {\"frame\": %zu, \"floor_max\": %s, \"top_threshold\": %s, \"worst_part\": \"%s\", "
        "\"spacing_median\": %s, \"spacing_top_ratio\": %s",
        f, num(d[worst]).c_str(), num(threshold).c_str(), names[part[worst]],
        num(spacing_median).c_str(), num(spacing_top / double(n_top) / spacing_median).c_str());
    for (int k = 0; k < kParts; ++k) {
      std::printf(", \"%s\": {\"area\": %s, \"top\": %s, \"spacing_ratio\": %s}", names[k],
                  num(area[k] / double(sp.size())).c_str(), num(in_top[k] / double(n_top)).c_str(),
                  num(area[k] > 0 ? spc[k] / area[k] / spacing_median : NAN).c_str());
      area_sum[k] += area[k] / double(sp.size()), top_sum[k] += in_top[k] / double(n_top);
      spacing_sum[k] += area[k] > 0 ? spc[k] / area[k] / spacing_median : 0;
    }
    ++max_part[part[worst]];
    spacing_top_sum += spacing_top / double(n_top) / spacing_median;
    hsum += d[worst];
    std::printf("}%s\n", f + 1 < files.size() ? "," : "");
    std::fflush(stdout);
  }
  const double n = double(files.size());
  std::printf("], \"summary\": {\"frames\": %zu, \"floor_max_mean\": %s, \"spacing_top_ratio\": %s",
              files.size(), num(hsum / n).c_str(), num(spacing_top_sum / n).c_str());
  for (int k = 0; k < kParts; ++k)
    std::printf(
        ", \"%s\": {\"area\": %s, \"top\": %s, \"worst_frames\": %d, \"spacing_ratio\": %s}",
        names[k], num(area_sum[k] / n).c_str(), num(top_sum[k] / n).c_str(), max_part[k],
        num(spacing_sum[k] / n).c_str());
  std::printf("}}\n");
  return 0;
}

int cmd_render(int argc, char** argv) {
  if (argc < 4) return 2;
  int first_option = 3;
  while (first_option < argc && std::string(argv[first_option]).rfind("--", 0) != 0) ++first_option;
  if (!options_known(argc, argv, first_option, {"--frame", "--tier", "--size", "--view"}, {}))
    return 2;
  const int frame = std::atoi(arg(argc, argv, "--frame", "0"));
  const uint32_t tier = uint32_t(std::atoi(arg(argc, argv, "--tier", "0")));
  giv::bench::View view;
  std::sscanf(arg(argc, argv, "--size", "320,400"), "%d,%d", &view.width, &view.height);
  std::sscanf(arg(argc, argv, "--view", "30,15"), "%lf,%lf", &view.azimuth_deg,
              &view.elevation_deg);
  if (view.width < 8 || view.height < 8 || view.width > 4096 || view.height > 4096) {
    std::fprintf(stderr, "giv-bench render: --size W,H must be 8..4096\n");
    return 2;
  }
  std::vector<giv::metrics::Mesh> meshes;
  for (int i = 3; i < first_option; ++i) {
    std::string src = argv[i], err;
    giv::metrics::Mesh m;
    if (fs::is_directory(src)) {
      const std::vector<std::string> files = frame_files(src);
      if (frame < 0 || size_t(frame) >= files.size()) {
        std::fprintf(stderr, "giv-bench render: '%s' has %zu frames, no frame %d\n", src.c_str(),
                     files.size(), frame);
        return 3;
      }
      src = files[size_t(frame)];
    } else if (fs::path(src).extension() == ".giv") {
      std::ifstream in(src, std::ios::binary);
      const std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)),
                                      std::istreambuf_iterator<char>());
      std::vector<giv::metrics::Mesh> all;
      if (!decode_all(data, tier, &all, &err) || frame < 0 || size_t(frame) >= all.size()) {
        std::fprintf(stderr, "giv-bench render: '%s': %s\n", src.c_str(),
                     err.empty() ? "no such frame" : err.c_str());
        return 3;
      }
      meshes.push_back(std::move(all[size_t(frame)]));
      continue;
    }
    if (!giv::metrics::read_mesh(src, &m, &err)) {
      std::fprintf(stderr, "giv-bench render: %s\n", err.c_str());
      return 3;
    }
    meshes.push_back(std::move(m));
  }
  const giv::bench::Camera cam = giv::bench::fit_camera(meshes[0], view);
  std::vector<giv::bench::Image> panels;
  std::string counts;
  for (const auto& m : meshes) {
    panels.push_back(giv::bench::render(m, cam));
    counts += std::string(counts.empty() ? "" : ", ") +
              "{\"front\": " + std::to_string(panels.back().front_pixels) +
              ", \"back\": " + std::to_string(panels.back().back_pixels) + "}";
  }
  const giv::bench::Image img = giv::bench::side_by_side(panels);
  if (!giv::bench::write_png(argv[2], img)) {
    std::fprintf(stderr, "giv-bench render: cannot write '%s'\n", argv[2]);
    return 3;
  }
  std::printf("{\"ok\": true, \"png\": \"%s\", \"width\": %d, \"height\": %d, \"panels\": [%s]}\n",
              argv[2], img.width, img.height, counts.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "encode") return cmd_encode(argc, argv);
  if (cmd == "decode") return cmd_decode(argc, argv);
  if (cmd == "budget") return cmd_budget(argc, argv);
  if (cmd == "render") return cmd_render(argc, argv);
  if (cmd == "floor") return cmd_floor(argc, argv);
  std::fprintf(stderr,
               "usage: giv-bench encode DIR OUT.giv [...] | decode FILE.giv [...] | budget DIR "
               "[...] | floor DIR [...] | render OUT.png SRC... [...]\n");
  return 2;
}
