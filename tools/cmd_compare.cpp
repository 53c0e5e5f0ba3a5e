// giv compare: geometric distance between two meshes or two folders of frames (e.g. the source
// frames and the decoded ones), measured with the same metrics library as the benchmarks
// (metrics/mesh_metrics.hpp), so CLI figures and bench figures are one definition.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "../libenc/src/mesh_io.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "mesh_metrics.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv compare A B [--samples N] [--per-frame] [--json] [--max-rms R] [--max-hausdorff "
    "H]\n"
    "                   [--max-spike F] [--floor L]\n"
    "\n"
    "A is the reference, B the test: two mesh files, or two directories (or quoted globs) of\n"
    "frames paired in natural order. Per frame, N area-weighted samples of each surface plus "
    "every\n"
    "vertex are measured to the other surface (point to triangle). Symmetric Hausdorff = largest\n"
    "distance either way; RMS = the larger of the two one-sided RMS over the area samples.\n"
    "Distances are relative to A's bounding-box diagonal. Over several frames: Hausdorff is\n"
    "reported as the mean and the maximum over frames, RMS as the root of the mean square.\n"
    "Also per frame: D2 (MPEG point-to-plane) PSNR with peak = A's diagonal, and the normal\n"
    "deviation: mean angle between B's triangle normals and A's at the closest point, over B's\n"
    "area, and the fraction of B's area facing the wrong way (> 90 degrees; bench/README.md).\n"
    "\n"
    "Options:\n"
    "  --samples N          area samples per surface and frame (default 20000; 0 = vertices only,\n"
    "                       then RMS is over the vertices)\n"
    "  --per-frame          also print one line per frame (JSON: a \"per_frame\" array)\n"
    "  --json               one JSON object instead of text\n"
    "  --max-rms R          fail (exit 1) if the relative RMS distance exceeds R (e.g. 0.002)\n"
    "  --max-hausdorff H    fail (exit 1) if the largest relative Hausdorff distance exceeds H\n"
    "  --max-spike F        fail (exit 1) if a frame's Hausdorff distance exceeds F times the\n"
    "                       median of its neighbours' (3 frames either side) and that median by\n"
    "                       0.002 of the diagonal: a spike (e.g. feet turned into spikes), which\n"
    "                       a threshold for the whole sequence can miss. F > 1, e.g. 2\n"
    "  --floor L            error budget: L holds the same frames coded --lossless (decoded); per\n"
    "                       frame, the sampling floor (A vs L) and the coding term (A vs B minus\n"
    "                       the floor) are reported\n"
    "  -h, --help           this help\n";

metrics::Mesh load(const std::string& path) {
  enc::TriMesh m;
  check(enc::read_mesh(path, &m));
  metrics::Mesh out;
  out.V.reserve(m.V.size());
  for (const auto& v : m.V) out.V.push_back({v.x(), v.y(), v.z()});
  out.F = m.F;
  return out;
}

struct FrameResult {
  double diag = 0, hausdorff = 0, rms = 0, mean = 0;  // relative to diag
  double d2_psnr = NAN, normal_deg = NAN, normal_wrong = NAN;
  double floor_hausdorff = NAN, floor_rms = NAN;  // --floor: A vs the lossless frames
};

// Vertices-only variant (--samples 0): RMS over the vertices of both meshes, both ways.
FrameResult vertices_only(const metrics::Mesh& a, const metrics::Mesh& b) {
  FrameResult r;
  r.diag = metrics::bbox_diagonal(a);
  const metrics::TriangleBvh ta(a), tb(b);
  const metrics::OneSided ab = metrics::one_sided(a.V, {}, tb),
                          ba = metrics::one_sided(b.V, {}, ta);
  const double s = r.diag > 0 ? 1 / r.diag : 1;
  r.hausdorff = std::max(ab.max, ba.max) * s;
  r.rms = std::max(ab.rms, ba.rms) * s;
  r.mean = std::max(ab.mean, ba.mean) * s;
  return r;
}

FrameResult measure(const metrics::Mesh& ma, const metrics::Mesh& mb, long long samples) {
  if (samples == 0) return vertices_only(ma, mb);
  metrics::Options o;
  o.samples = samples;
  const metrics::Report rep = metrics::compare(ma, mb, o);
  FrameResult r;
  r.diag = rep.diag, r.hausdorff = rep.hausdorff, r.rms = rep.rms, r.mean = rep.mean;
  r.d2_psnr = rep.d2_psnr, r.normal_deg = rep.normals.mean_deg;
  r.normal_wrong = rep.normals.wrong_fraction;
  return r;
}

// Frames whose Hausdorff distance exceeds `factor` times the median of their neighbours' (up to
// 3 frames either side) and that median by 0.002 of the diagonal.
std::vector<size_t> spikes(const std::vector<FrameResult>& f, double factor) {
  std::vector<size_t> out;
  for (size_t i = 0; i < f.size(); ++i) {
    std::vector<double> nb;
    for (size_t j = i >= 3 ? i - 3 : 0; j <= i + 3 && j < f.size(); ++j)
      if (j != i) nb.push_back(f[j].hausdorff);
    if (nb.empty()) continue;
    std::sort(nb.begin(), nb.end());
    const double med =
        nb.size() % 2 ? nb[nb.size() / 2] : (nb[nb.size() / 2 - 1] + nb[nb.size() / 2]) / 2;
    if (f[i].hausdorff > factor * med && f[i].hausdorff > med + 0.002) out.push_back(i);
  }
  return out;
}
}  // namespace

int cmd_compare(int argc, char** argv) {
  Args args("compare",
            {{"--json", nullptr},
             {"--per-frame", nullptr},
             {"--samples", "N"},
             {"--max-rms", "R"},
             {"--max-hausdorff", "H"},
             {"--max-spike", "F"},
             {"--floor", "L"}},
            kHelp, argc, argv);
  args.expect_positional(2, 2, "A and B (two meshes or two frame directories)");
  const double max_rms = args.number("--max-rms", 0, 1e9, -1);
  const double max_h = args.number("--max-hausdorff", 0, 1e9, -1);
  const double max_spike = args.number("--max-spike", 1, 1e9, -1);
  const long long samples = args.integer("--samples", 0, 100000000, 20000);
  const bool per_frame = args.flag("--per-frame"), json = args.flag("--json");
  const std::vector<std::string> a = expand_inputs({args.positional()[0]});
  const std::vector<std::string> b = expand_inputs({args.positional()[1]});
  if (a.size() != b.size())  // nothing to compare pair by pair: a usage error, not a failed check
    fail(kExitUsage, "'" + args.positional()[0] + "' has " + std::to_string(a.size()) +
                         " frames, '" + args.positional()[1] + "' has " + std::to_string(b.size()));
  std::vector<std::string> floor_frames;
  if (args.has("--floor")) {
    floor_frames = expand_inputs({args.str("--floor")});
    if (floor_frames.size() != a.size())
      fail(kExitUsage, "'" + args.str("--floor") + "' has " + std::to_string(floor_frames.size()) +
                           " frames, '" + args.positional()[0] + "' has " +
                           std::to_string(a.size()));
  }
  std::vector<FrameResult> frames;
  long va = 0, vb = 0;
  Progress progress("compare", long(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    const metrics::Mesh ma = load(a[i]), mb = load(b[i]);
    if (!(metrics::bbox_diagonal(ma) > 0))
      fail(kExitBadMesh, "'" + a[i] + "' has an empty bounding box");
    if (mb.F.empty()) fail(kExitBadMesh, "'" + b[i] + "' has no faces");
    FrameResult r = measure(ma, mb, samples);
    if (!floor_frames.empty()) {
      const metrics::Mesh ml = load(floor_frames[i]);
      if (ml.F.empty()) fail(kExitBadMesh, "'" + floor_frames[i] + "' has no faces");
      const FrameResult fl = measure(ma, ml, samples);
      r.floor_hausdorff = fl.hausdorff, r.floor_rms = fl.rms;
    }
    frames.push_back(r);
    va += long(ma.V.size()), vb += long(mb.V.size());
    if (a.size() > 1 && !per_frame) progress.update(long(i + 1));
  }
  progress.finish();
  double h_max = 0, h_sum = 0, ms_sum = 0, diag_sum = 0, h_abs_max = 0, ms_abs_sum = 0;
  size_t worst = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    const FrameResult& r = frames[i];
    if (r.hausdorff > h_max) h_max = r.hausdorff, worst = i;
    h_sum += r.hausdorff, ms_sum += r.rms * r.rms, diag_sum += r.diag;
    h_abs_max = std::max(h_abs_max, r.hausdorff * r.diag);
    ms_abs_sum += r.rms * r.diag * r.rms * r.diag;
  }
  const double n = double(frames.size());
  const double rms = std::sqrt(ms_sum / n), h_mean = h_sum / n;
  // Means over frames of the per-frame D2 PSNR and normal deviation (NaN with --samples 0), and
  // of the budget's floor (--floor).
  auto frame_mean = [&](double FrameResult::*field) {
    double s = 0;
    for (const FrameResult& r : frames) s += r.*field;
    return s / n;
  };
  const double d2 = frame_mean(&FrameResult::d2_psnr), ndeg = frame_mean(&FrameResult::normal_deg),
               nwrong = frame_mean(&FrameResult::normal_wrong),
               floor_h = frame_mean(&FrameResult::floor_hausdorff);
  const bool has_floor = !floor_frames.empty();
  const std::vector<size_t> spiked =
      max_spike > 0 ? spikes(frames, max_spike) : std::vector<size_t>{};
  auto jnum = [](double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return std::isfinite(v) ? std::string(buf) : std::string("null");
  };
  if (json) {
    std::printf(
        "{\"frames\": %zu, \"samples\": %lld, \"vertices_a\": %ld, \"vertices_b\": %ld, "
        "\"bbox_diagonal\": %.9g, \"rms\": %.9g, \"hausdorff\": %.9g, \"rms_relative\": %.9g, "
        "\"hausdorff_relative\": %.9g, \"hausdorff_relative_mean\": %.9g, \"worst_frame\": %zu",
        frames.size(), samples, va, vb, diag_sum / n, std::sqrt(ms_abs_sum / n), h_abs_max, rms,
        h_max, h_mean, worst);
    std::printf(", \"d2_psnr\": %s, \"normal_deg\": %s, \"normal_wrong\": %s", jnum(d2).c_str(),
                jnum(ndeg).c_str(), jnum(nwrong).c_str());
    if (has_floor)
      std::printf(", \"floor_hausdorff_relative_mean\": %s, \"coding_hausdorff_relative_mean\": %s",
                  jnum(floor_h).c_str(), jnum(h_mean - floor_h).c_str());
    if (max_spike > 0) {
      std::printf(", \"spikes\": [");
      for (size_t k = 0; k < spiked.size(); ++k) std::printf("%s%zu", k ? ", " : "", spiked[k]);
      std::printf("]");
    }
    if (per_frame) {
      std::printf(", \"per_frame\": [");
      for (size_t i = 0; i < frames.size(); ++i) {
        const FrameResult& r = frames[i];
        std::printf(
            "%s{\"hausdorff_relative\": %.9g, \"rms_relative\": %.9g, \"d2_psnr\": %s, "
            "\"normal_deg\": %s, \"normal_wrong\": %s",
            i ? ", " : "", r.hausdorff, r.rms, jnum(r.d2_psnr).c_str(), jnum(r.normal_deg).c_str(),
            jnum(r.normal_wrong).c_str());
        if (has_floor)
          std::printf(
              ", \"floor_hausdorff_relative\": %s, \"floor_rms_relative\": %s, "
              "\"coding_hausdorff_relative\": %s",
              jnum(r.floor_hausdorff).c_str(), jnum(r.floor_rms).c_str(),
              jnum(r.hausdorff - r.floor_hausdorff).c_str());
        std::printf("}");
      }
      std::printf("]");
    }
    std::printf("}\n");
  } else {
    if (per_frame)
      for (size_t i = 0; i < frames.size(); ++i) {
        const FrameResult& r = frames[i];
        std::printf(
            "  frame %zu: Hausdorff %.4f%%  RMS %.4f%%  D2 %.2f dB  normals %.1f deg / "
            "%.2f%% wrong",
            i, 100 * r.hausdorff, 100 * r.rms, r.d2_psnr, r.normal_deg, 100 * r.normal_wrong);
        if (has_floor)
          std::printf("  floor %.4f%% + coding %.4f%%", 100 * r.floor_hausdorff,
                      100 * (r.hausdorff - r.floor_hausdorff));
        std::printf("  (%s)\n", b[i].c_str());
      }
    std::printf("compare: %zu frame(s), %ld vs %ld vertices, bbox diagonal %.4g, %lld samples\n",
                frames.size(), va, vb, diag_sum / n, samples);
    std::printf("  RMS distance        %.4f%% of the diagonal\n", 100 * rms);
    std::printf(
        "  Hausdorff distance  %.4f%% of the diagonal (mean over frames), %.4f%% (max: %s)\n",
        100 * h_mean, 100 * h_max, b[worst].c_str());
    if (samples > 0) {
      std::printf("  D2 PSNR             %.2f dB (peak = diagonal; mean over frames)\n", d2);
      std::printf(
          "  normals             %.2f deg mean angle, %.3f%% of the area facing the wrong "
          "way\n",
          ndeg, 100 * nwrong);
    }
    if (has_floor)
      std::printf(
          "  budget (Hausdorff, mean over frames): sampling floor %.4f%% + coding "
          "%.4f%%\n",
          100 * floor_h, 100 * (h_mean - floor_h));
    if (max_spike > 0) {
      std::printf("  spikes (--max-spike %s): %zu", args.str("--max-spike").c_str(), spiked.size());
      for (size_t k = 0; k < spiked.size() && k < 20; ++k)
        std::printf("%s frame %zu (%.4f%%)", k ? "," : "", spiked[k],
                    100 * frames[spiked[k]].hausdorff);
      std::printf("\n");
    }
  }
  if (max_rms >= 0 && rms > max_rms)
    fail(kExitCheckFailed, "relative RMS distance " + std::to_string(rms) + " exceeds --max-rms " +
                               args.str("--max-rms"));
  if (max_h >= 0 && h_max > max_h)
    fail(kExitCheckFailed, "relative Hausdorff distance " + std::to_string(h_max) + " (" +
                               b[worst] + ") exceeds --max-hausdorff " +
                               args.str("--max-hausdorff"));
  if (!spiked.empty())
    fail(kExitCheckFailed,
         "frame " + std::to_string(spiked[0]) + " ('" + b[spiked[0]] + "'): Hausdorff distance " +
             std::to_string(frames[spiked[0]].hausdorff) +
             " is a spike above its neighbours' (--max-spike " + args.str("--max-spike") + "; " +
             std::to_string(spiked.size()) + " frame(s) in all)");
  return kExitOk;
}

}  // namespace giv::cli
