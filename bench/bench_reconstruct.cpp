// Reconstructor::run() throughput: frames/s and vertices/s at N = 64, 128, 256, with and without
// normals, for a meridian-cut sphere (noisy mates) and a 5-node tree layout.
// Target (docs): >= 5000 frames/s at N = 128 without normals on one core.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "reconstruct.h"

namespace {

namespace fmt = giv::fmt;
using giv::dec::MeshOut;
using giv::dec::Picture;
using giv::dec::Reconstructor;

fmt::Layout bench_layout(uint32_t n, bool tree) {
  fmt::Layout layout;
  layout.id = 1;
  fmt::TierLayout tier;
  tier.grid_size = uint16_t(n);
  struct Step {
    uint16_t path;
    bool reversed;
  };
  const uint32_t half = 2 * (n - 1);
  // Tree: centre 0, branch 1, extremities 2, 3, 4.
  const std::vector<Step> steps =
      tree ? std::vector<Step>{{0, false}, {1, false}, {1, true},  {2, false},
                               {2, true},  {0, true},  {3, false}, {3, true}}
           : std::vector<Step>{{0, false}, {0, true}};
  const std::vector<uint32_t> lengths =
      tree ? std::vector<uint32_t>{half / 4 + 1, half / 4, half / 4 - 1, half - 3 * (half / 4)}
           : std::vector<uint32_t>{half};
  layout.node_count = tree ? 5 : 2;
  if (tree) {
    layout.paths = {{0, 1}, {1, 2}, {1, 3}, {0, 4}};
  } else {
    layout.paths = {{0, 1}};
  }
  uint32_t s = 0;
  for (const Step& st : steps) {
    tier.segments.push_back({s, lengths[st.path], st.path, st.reversed});
    s += lengths[st.path];
  }
  layout.tiers.push_back(tier);
  return layout;
}

// Meridian sphere samples (see tests/dec/reconstruct_test.cpp), 10-bit, +-2 LSB noise on the
// border so that mates differ as after lossy coding.
std::vector<uint16_t> sphere_planes(uint32_t n) {
  std::vector<uint16_t> q(size_t(3) * n * n);
  std::mt19937 rng(1);
  const double l = n - 1, pi = std::acos(-1.0);
  for (uint32_t y = 0; y < n; ++y) {
    for (uint32_t x = 0; x < n; ++x) {
      const double u = (x + y) / (2 * l);
      const double span = (x + y) <= l ? double(x + y) : 2 * l - (x + y);
      const double t = span == 0 ? 0 : (double(y) - double(x)) / span;
      const double lat = pi / 2 - pi * u, lon = pi * (t + 1);
      const double p[3] = {std::cos(lat) * std::cos(lon), std::cos(lat) * std::sin(lon),
                           std::sin(lat)};
      const bool border = x == 0 || y == 0 || x == n - 1 || y == n - 1;
      for (int c = 0; c < 3; ++c) {
        int v = int(std::lround((p[c] + 1) / 2 * 1023)) + (border ? int(rng() % 5) - 2 : 0);
        q[(size_t(c) * n + y) * n + x] = uint16_t(std::min(1023, std::max(0, v)));
      }
    }
  }
  return q;
}

void BM_Run(benchmark::State& state) {
  const uint32_t n = uint32_t(state.range(0));
  const bool normals = state.range(1) != 0;
  const bool tree = state.range(2) != 0;
  const fmt::Layout layout = bench_layout(n, tree);
  fmt::TierInfo tier;
  tier.grid_size = uint16_t(n);
  tier.bit_depth = 10;
  Reconstructor rec;
  std::string msg;
  if (rec.prepare(layout, 0, tier, &msg) != GIV_OK) {
    state.SkipWithError(msg.c_str());
    return;
  }
  const std::vector<uint16_t> q = sphere_planes(n);
  Picture pic;
  pic.width = pic.height = n;
  pic.bit_depth = 10;
  for (int c = 0; c < 3; ++c) {
    pic.planes[c] = q.data() + size_t(c) * n * n;
    pic.stride_bytes[c] = size_t(n) * 2;
  }
  fmt::FrameRecord record;
  record.layout_id = layout.id;
  record.origin[0] = record.origin[1] = record.origin[2] = -1.0f;
  record.extent = 2.0f;
  std::vector<float> pos(size_t(Reconstructor::max_vertices(n)) * 3), nrm(pos.size());
  std::vector<uint32_t> idx(size_t(Reconstructor::max_triangles(n)) * 3);
  MeshOut out;
  out.positions = pos.data();
  out.vertex_capacity = Reconstructor::max_vertices(n);
  out.indices = idx.data();
  out.triangle_capacity = Reconstructor::max_triangles(n);
  out.normals = normals ? nrm.data() : nullptr;
  for (auto _ : state) {
    if (rec.run(pic, record, &out, nullptr) != GIV_OK) {
      state.SkipWithError("run failed");
      return;
    }
    benchmark::DoNotOptimize(out.vertex_count);
    benchmark::ClobberMemory();
  }
  const double frames = double(state.iterations());
  state.counters["frames/s"] = benchmark::Counter(frames, benchmark::Counter::kIsRate);
  state.counters["vertices/s"] =
      benchmark::Counter(frames * out.vertex_count, benchmark::Counter::kIsRate);
  state.counters["V"] = out.vertex_count;
  state.counters["T"] = out.triangle_count;
}
BENCHMARK(BM_Run)
    ->ArgNames({"N", "normals", "tree"})
    ->ArgsProduct({{64, 128, 256}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMicrosecond)
    // On a shared machine, run with --benchmark_repetitions=N: "min" is the least disturbed time
    // (read the rates from "max").
    ->ComputeStatistics("min", [](const std::vector<double>& v) {
      return *std::min_element(v.begin(), v.end());
    })
    ->ComputeStatistics("max", [](const std::vector<double>& v) {
      return *std::max_element(v.begin(), v.end());
    });

void BM_Prepare(benchmark::State& state) {
  const uint32_t n = uint32_t(state.range(0));
  const fmt::Layout layout = bench_layout(n, true);
  fmt::TierInfo tier;
  tier.grid_size = uint16_t(n);
  for (auto _ : state) {
    Reconstructor rec;
    benchmark::DoNotOptimize(rec.prepare(layout, 0, tier, nullptr));
  }
}
BENCHMARK(BM_Prepare)->Arg(128)->Arg(1024)->Arg(4096)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
