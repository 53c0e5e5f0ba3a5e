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
    "\n"
    "A is the reference, B the test: two mesh files, or two directories (or quoted globs) of\n"
    "frames paired in natural order. Per frame, N area-weighted samples of each surface plus "
    "every\n"
    "vertex are measured to the other surface (point to triangle). Symmetric Hausdorff = largest\n"
    "distance either way; RMS = the larger of the two one-sided RMS over the area samples.\n"
    "Distances are relative to A's bounding-box diagonal. Over several frames: Hausdorff is\n"
    "reported as the mean and the maximum over frames, RMS as the root of the mean square.\n"
    "\n"
    "Options:\n"
    "  --samples N          area samples per surface and frame (default 20000; 0 = vertices only,\n"
    "                       then RMS is over the vertices)\n"
    "  --per-frame          also print one line per frame (JSON: a \"per_frame\" array)\n"
    "  --json               one JSON object instead of text\n"
    "  --max-rms R          fail (exit 1) if the relative RMS distance exceeds R (e.g. 0.002)\n"
    "  --max-hausdorff H    fail (exit 1) if the largest relative Hausdorff distance exceeds H\n"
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
}  // namespace

int cmd_compare(int argc, char** argv) {
  Args args("compare",
            {{"--json", nullptr},
             {"--per-frame", nullptr},
             {"--samples", "N"},
             {"--max-rms", "R"},
             {"--max-hausdorff", "H"}},
            kHelp, argc, argv);
  args.expect_positional(2, 2, "A and B (two meshes or two frame directories)");
  const double max_rms = args.number("--max-rms", 0, 1e9, -1);
  const double max_h = args.number("--max-hausdorff", 0, 1e9, -1);
  const long long samples = args.integer("--samples", 0, 100000000, 20000);
  const bool per_frame = args.flag("--per-frame"), json = args.flag("--json");
  const std::vector<std::string> a = expand_inputs({args.positional()[0]});
  const std::vector<std::string> b = expand_inputs({args.positional()[1]});
  if (a.size() != b.size())  // nothing to compare pair by pair: a usage error, not a failed check
    fail(kExitUsage, "'" + args.positional()[0] + "' has " + std::to_string(a.size()) +
                         " frames, '" + args.positional()[1] + "' has " + std::to_string(b.size()));
  std::vector<FrameResult> frames;
  long va = 0, vb = 0;
  Progress progress("compare", long(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    const metrics::Mesh ma = load(a[i]), mb = load(b[i]);
    if (!(metrics::bbox_diagonal(ma) > 0))
      fail(kExitBadMesh, "'" + a[i] + "' has an empty bounding box");
    if (mb.F.empty()) fail(kExitBadMesh, "'" + b[i] + "' has no faces");
    FrameResult r;
    if (samples == 0) {
      r = vertices_only(ma, mb);
    } else {
      metrics::Options o;
      o.samples = samples;
      const metrics::Report rep = metrics::compare(ma, mb, o);
      r.diag = rep.diag, r.hausdorff = rep.hausdorff, r.rms = rep.rms, r.mean = rep.mean;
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
  if (json) {
    std::printf(
        "{\"frames\": %zu, \"samples\": %lld, \"vertices_a\": %ld, \"vertices_b\": %ld, "
        "\"bbox_diagonal\": %.9g, \"rms\": %.9g, \"hausdorff\": %.9g, \"rms_relative\": %.9g, "
        "\"hausdorff_relative\": %.9g, \"hausdorff_relative_mean\": %.9g, \"worst_frame\": %zu",
        frames.size(), samples, va, vb, diag_sum / n, std::sqrt(ms_abs_sum / n), h_abs_max, rms,
        h_max, h_mean, worst);
    if (per_frame) {
      std::printf(", \"per_frame\": [");
      for (size_t i = 0; i < frames.size(); ++i)
        std::printf("%s{\"hausdorff_relative\": %.9g, \"rms_relative\": %.9g}", i ? ", " : "",
                    frames[i].hausdorff, frames[i].rms);
      std::printf("]");
    }
    std::printf("}\n");
  } else {
    if (per_frame)
      for (size_t i = 0; i < frames.size(); ++i)
        std::printf("  frame %zu: Hausdorff %.4f%%  RMS %.4f%%  (%s)\n", i,
                    100 * frames[i].hausdorff, 100 * frames[i].rms, b[i].c_str());
    std::printf("compare: %zu frame(s), %ld vs %ld vertices, bbox diagonal %.4g, %lld samples\n",
                frames.size(), va, vb, diag_sum / n, samples);
    std::printf("  RMS distance        %.4f%% of the diagonal\n", 100 * rms);
    std::printf(
        "  Hausdorff distance  %.4f%% of the diagonal (mean over frames), %.4f%% (max: %s)\n",
        100 * h_mean, 100 * h_max, b[worst].c_str());
  }
  if (max_rms >= 0 && rms > max_rms)
    fail(kExitCheckFailed, "relative RMS distance " + std::to_string(rms) + " exceeds --max-rms " +
                               args.str("--max-rms"));
  if (max_h >= 0 && h_max > max_h)
    fail(kExitCheckFailed, "relative Hausdorff distance " + std::to_string(h_max) + " (" +
                               b[worst] + ") exceeds --max-hausdorff " +
                               args.str("--max-hausdorff"));
  return kExitOk;
}

}  // namespace giv::cli
