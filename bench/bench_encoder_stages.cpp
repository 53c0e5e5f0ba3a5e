// Cost of each encoder stage on real frames (GIV_DATA/samba, 9,971 vertices): validation, cut
// graph (temporal and baseline), chart (cut-open + parameterization + resampling) at N = 128 and
// 256, and H.264 coding of 10-bit 4:4:4 geometry images (a 10-frame GOP at qp 20).
// Skips when the data is absent. Frames cycle through the first kFrames of the sequence, so the
// temporal cut-graph state sees real consecutive motion (with one jump back every kFrames).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#ifdef GIV_HAVE_ENCODER
#include "../libenc/src/chart.hpp"
#include "../libenc/src/cut_graph_builder.hpp"
#include "../libenc/src/h264_encoder.hpp"
#include "../libenc/src/mesh_io.hpp"
#include "../libenc/src/mesh_validate.hpp"

namespace {

using namespace giv::enc;
constexpr int kFrames = 10;

std::string data_dir() {
  const char* env = std::getenv("GIV_DATA");
  return env ? env : "../shared/data";
}

// The first kFrames samba frames, validated; empty if the data is absent.
const std::vector<TriMesh>& frames() {
  static const std::vector<TriMesh> f = [] {
    std::vector<TriMesh> out;
    for (int i = 0; i < kFrames; ++i) {
      char name[64];
      std::snprintf(name, sizeof name, "/samba/frame_%04d.ply", i);
      TriMesh m, clean;
      if (!read_mesh(data_dir() + name, &m).is_ok()) return std::vector<TriMesh>{};
      if (!validate_mesh(m, name, {}, &clean).is_ok()) return std::vector<TriMesh>{};
      out.push_back(std::move(clean));
    }
    return out;
  }();
  return f;
}

bool have_data(benchmark::State& state) {
  if (frames().empty()) {
    state.SkipWithError("GIV_DATA/samba not found (set GIV_DATA)");
    return false;
  }
  return true;
}

void BM_Validate(benchmark::State& state) {
  if (!have_data(state)) return;
  int i = 0;
  for (auto _ : state) {
    TriMesh clean;
    benchmark::DoNotOptimize(validate_mesh(frames()[i++ % kFrames], "f", {}, &clean).is_ok());
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Validate)->Unit(benchmark::kMillisecond);

void BM_CutGraph(benchmark::State& state) {
  if (!have_data(state)) return;
  CutGraphOptions o;
  o.temporal = state.range(0) != 0;
  o.threads = 1;
  CutGraphBuilder builder(o);
  int i = 0;
  for (auto _ : state) {
    CutGraph cut;
    CutGraphStats stats;
    if (!builder.build(frames()[i++ % kFrames], &cut, &stats).is_ok()) {
      state.SkipWithError("cut graph failed");
      return;
    }
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(o.temporal ? "temporal" : "baseline");
}
BENCHMARK(BM_CutGraph)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

// Cut graphs of the bench frames (temporal), computed once.
const std::vector<CutGraph>& cuts() {
  static const std::vector<CutGraph> c = [] {
    std::vector<CutGraph> out;
    CutGraphOptions o;
    o.threads = 1;
    CutGraphBuilder builder(o);
    for (const TriMesh& m : frames()) {
      CutGraph cut;
      CutGraphStats stats;
      if (!builder.build(m, &cut, &stats).is_ok()) return std::vector<CutGraph>{};
      out.push_back(cut);
    }
    return out;
  }();
  return c;
}

// Arguments: grid size, stretch-reducing reweightings (the encoder's default is 3).
void BM_Chart(benchmark::State& state) {
  if (!have_data(state)) return;
  if (cuts().size() != frames().size()) {
    state.SkipWithError("cut graph failed");
    return;
  }
  ChartOptions o;
  o.grid_sizes = {static_cast<int>(state.range(0))};
  o.stretch_iterations = static_cast<int>(state.range(1));
  BoundaryAllocation alloc;
  int i = 0;
  for (auto _ : state) {
    ChartResult r;
    const int f = i++ % kFrames;
    if (!chart_frame(frames()[f], cuts()[f], o, alloc.empty() ? nullptr : &alloc, &r).is_ok()) {
      state.SkipWithError("chart failed");
      return;
    }
    alloc = r.allocation;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Chart)->Args({128, 0})->Args({128, 3})->Args({256, 3})->Unit(benchmark::kMillisecond);

// 10-bit planes of the bench frames' geometry images at N, quantized over their joint box.
std::vector<PlanarImage> planes(int n) {
  std::vector<GeometryImage> gi;
  BoundaryAllocation alloc;
  ChartOptions o;
  o.grid_sizes = {n};
  for (size_t f = 0; f < cuts().size(); ++f) {
    ChartResult r;
    if (!chart_frame(frames()[f], cuts()[f], o, alloc.empty() ? nullptr : &alloc, &r).is_ok())
      return {};
    alloc = r.allocation;
    gi.push_back(r.images[0]);
  }
  float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
  for (const auto& g : gi)
    for (size_t k = 0; k < g.xyz.size(); ++k)
      lo[k % 3] = std::min(lo[k % 3], g.xyz[k]), hi[k % 3] = std::max(hi[k % 3], g.xyz[k]);
  const float ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-12f});
  std::vector<PlanarImage> out;
  for (const auto& g : gi) {
    PlanarImage p;
    p.width = p.height = n;
    for (int c = 0; c < 3; ++c) p.plane[c].resize(size_t(n) * n);
    for (size_t s = 0; s < size_t(n) * n; ++s)
      for (int c = 0; c < 3; ++c)
        p.plane[c][s] =
            uint16_t(std::clamp((g.xyz[s * 3 + c] - lo[c]) / ext * 1023.0f + 0.5f, 0.0f, 1023.0f));
    out.push_back(std::move(p));
  }
  return out;
}

void BM_H264Gop(benchmark::State& state) {
  if (!have_data(state)) return;
  const int n = static_cast<int>(state.range(0));
  const std::vector<PlanarImage> imgs = planes(n);
  if (imgs.empty()) {
    state.SkipWithError("chart failed");
    return;
  }
  std::vector<const PlanarImage*> ptrs;
  for (const auto& p : imgs) ptrs.push_back(&p);
  H264Options o;
  o.width = o.height = n;
  o.bit_depth = 10;
  o.qp = 20;
  size_t bytes = 0;
  for (auto _ : state) {
    std::vector<AccessUnit> aus;
    if (!encode_gop(o, ptrs, &aus).is_ok()) {
      state.SkipWithError("x264 failed");
      return;
    }
    bytes = 0;
    for (const auto& a : aus) bytes += a.bytes.size();
  }
  state.SetItemsProcessed(state.iterations() * int64_t(ptrs.size()));
  state.counters["bytes_per_frame"] = double(bytes) / ptrs.size();
}
BENCHMARK(BM_H264Gop)->Arg(128)->Arg(256)->Unit(benchmark::kMillisecond);

}  // namespace
#endif  // GIV_HAVE_ENCODER

BENCHMARK_MAIN();
