// giv compare: geometric distance between two meshes or two folders of frames (e.g. the source
// frames and the decoded ones), as vertex-to-surface distances measured both ways.
#include <cstdio>
#include <string>
#include <vector>

#include "../libenc/src/mesh_io.hpp"
#include "cli.hpp"
#include "commands.hpp"
#include "distance.hpp"

namespace giv::cli {

namespace {
const char kHelp[] =
    "Usage: giv compare A B [--json] [--max-rms R] [--max-hausdorff H]\n"
    "\n"
    "A and B are two mesh files, or two directories (or quoted globs) of frames paired in natural\n"
    "order. For every frame, every vertex of A is measured to the surface of B and every vertex "
    "of\n"
    "B to the surface of A. Reported: RMS and maximum (vertex-sampled Hausdorff) distance, in the\n"
    "meshes' units and relative to the bounding-box diagonal of A.\n"
    "\n"
    "Options:\n"
    "  --json               one JSON object instead of text\n"
    "  --max-rms R          fail (exit 1) if the relative RMS distance exceeds R (e.g. 0.002)\n"
    "  --max-hausdorff H    fail (exit 1) if the relative Hausdorff distance exceeds H\n"
    "  -h, --help           this help\n";

enc::TriMesh load(const std::string& path) {
  enc::TriMesh m;
  check(enc::read_mesh(path, &m));
  return m;
}
}  // namespace

int cmd_compare(int argc, char** argv) {
  Args args("compare", {{"--json", nullptr}, {"--max-rms", "R"}, {"--max-hausdorff", "H"}}, kHelp,
            argc, argv);
  args.expect_positional(2, 2, "A and B (two meshes or two frame directories)");
  const double max_rms = args.number("--max-rms", 0, 1e9, -1);
  const double max_h = args.number("--max-hausdorff", 0, 1e9, -1);
  const std::vector<std::string> a = expand_inputs({args.positional()[0]});
  const std::vector<std::string> b = expand_inputs({args.positional()[1]});
  if (a.size() != b.size())
    fail(kExitCheckFailed, "'" + args.positional()[0] + "' has " + std::to_string(a.size()) +
                               " frames, '" + args.positional()[1] + "' has " +
                               std::to_string(b.size()));
  MeshDistance abs_total, rel_total;
  double diag_sum = 0;
  long va = 0, vb = 0;
  Progress progress("compare", long(a.size()));
  for (size_t i = 0; i < a.size(); ++i) {
    const enc::TriMesh ma = load(a[i]), mb = load(b[i]);
    const MeshDistance d = symmetric_distance(ma, mb);
    const double diag = bbox_diagonal(ma);
    if (!(diag > 0)) fail(kExitBadMesh, "'" + a[i] + "' has an empty bounding box");
    abs_total.add(d);
    MeshDistance rel = d;
    rel.sum_sq /= diag * diag;
    rel.max /= diag;
    rel_total.add(rel);
    diag_sum += diag;
    va += long(ma.V.size()), vb += long(mb.V.size());
    if (a.size() > 1) progress.update(long(i + 1));
  }
  progress.finish();
  const double mean_diag = diag_sum / double(a.size());
  if (args.flag("--json")) {
    std::printf(
        "{\"frames\": %zu, \"vertices_a\": %ld, \"vertices_b\": %ld, \"bbox_diagonal\": %.9g, "
        "\"rms\": %.9g, \"hausdorff\": %.9g, \"rms_relative\": %.9g, "
        "\"hausdorff_relative\": %.9g}\n",
        a.size(), va, vb, mean_diag, abs_total.rms(), abs_total.max, rel_total.rms(),
        rel_total.max);
  } else {
    std::printf("compare: %zu frame(s), %ld vs %ld vertices, bbox diagonal %.4g\n", a.size(), va,
                vb, mean_diag);
    std::printf("  RMS distance        %.4g  (%.4f%% of the diagonal)\n", abs_total.rms(),
                100 * rel_total.rms());
    std::printf("  Hausdorff distance  %.4g  (%.4f%% of the diagonal)\n", abs_total.max,
                100 * rel_total.max);
  }
  if (max_rms >= 0 && rel_total.rms() > max_rms)
    fail(kExitCheckFailed, "relative RMS distance " + std::to_string(rel_total.rms()) +
                               " exceeds --max-rms " + args.str("--max-rms"));
  if (max_h >= 0 && rel_total.max > max_h)
    fail(kExitCheckFailed, "relative Hausdorff distance " + std::to_string(rel_total.max) +
                               " exceeds --max-hausdorff " + args.str("--max-hausdorff"));
  return kExitOk;
}

}  // namespace giv::cli
