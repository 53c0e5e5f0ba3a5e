// libdec's zstd decoder vs libzstd's ZSTD_decompress on the same frames (bytes/s = decoded bytes).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "zstd_decoder.h"

#if __has_include(<zstd.h>)
#include <zstd.h>

namespace {

using Bytes = std::vector<uint8_t>;

// Mixed structured data: text-like tokens, FREC-like records, smooth floats, a little noise.
Bytes make_input(size_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  static const char* kWords[] = {"mesh", "vertex", "layout", "segment", "tier", "grid", "path"};
  Bytes b;
  for (uint32_t k = 0; b.size() < n; ++k) {
    switch (k % 4) {
      case 0:
        for (int i = 0; i < 300; ++i) {
          const char* w = kWords[rng() % 7];
          b.insert(b.end(), w, w + std::strlen(w));
          b.push_back(' ');
        }
        break;
      case 1:
        for (uint32_t i = 0; i < 100; ++i) {
          const float rec[6] = {float(k / 8), 0, std::sin(i * 0.01f), std::cos(i * 0.02f), 0.5f,
                                1.0f + float(rng() % 4)};
          const uint8_t* r = reinterpret_cast<const uint8_t*>(rec);
          b.insert(b.end(), r, r + sizeof rec);
        }
        break;
      case 2:
        for (int i = 0; i < 600; ++i) {
          const float v = std::sin(float(b.size()) * 1e-3f) * 100.0f + float(rng() % 16) * 1e-4f;
          const uint8_t* r = reinterpret_cast<const uint8_t*>(&v);
          b.insert(b.end(), r, r + 4);
        }
        break;
      default:
        for (int i = 0; i < 200; ++i) b.push_back(uint8_t(rng()));
    }
  }
  b.resize(n);
  return b;
}

// (size, level) -> (original, compressed), built once.
const std::pair<Bytes, Bytes>& input(size_t size, int level) {
  static std::map<std::pair<size_t, int>, std::pair<Bytes, Bytes>> cache;
  auto& e = cache[{size, level}];
  if (e.first.empty()) {
    e.first = make_input(size, uint32_t(size) + 1);
    e.second.resize(ZSTD_compressBound(size));
    ZSTD_CCtx* c = ZSTD_createCCtx();
    ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, level);
    ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, 1);
    const size_t n = ZSTD_compress2(c, e.second.data(), e.second.size(), e.first.data(), size);
    ZSTD_freeCCtx(c);
    e.second.resize(ZSTD_isError(n) ? 0 : n);
  }
  return e;
}

void BM_Giv(benchmark::State& state) {
  const auto& [raw, z] = input(size_t(state.range(0)), int(state.range(1)));
  std::vector<uint8_t> out;
  for (auto _ : state) {
    const giv_status s = giv::dec::zstd_decompress(z.data(), z.size(), raw.size(), &out, nullptr);
    if (s != GIV_OK || out.size() != raw.size()) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(out.data());
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(raw.size()));
  state.counters["ratio"] = double(raw.size()) / double(z.size());
}

void BM_Libzstd(benchmark::State& state) {
  const auto& [raw, z] = input(size_t(state.range(0)), int(state.range(1)));
  std::vector<uint8_t> out(raw.size());
  ZSTD_DCtx* d = ZSTD_createDCtx();
  for (auto _ : state) {
    const size_t n = ZSTD_decompressDCtx(d, out.data(), out.size(), z.data(), z.size());
    if (n != raw.size()) state.SkipWithError("decode failed");
    benchmark::DoNotOptimize(out.data());
  }
  ZSTD_freeDCtx(d);
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(raw.size()));
}

void Args(benchmark::internal::Benchmark* b) {
  for (int level : {3, 19}) {
    b->Args({1 << 20, level});
    b->Args({1024, level});
    b->Args({4096, level});
  }
}

}  // namespace

BENCHMARK(BM_Giv)->Apply(Args);
BENCHMARK(BM_Libzstd)->Apply(Args);

#else
static void BM_NoLibzstd(benchmark::State& state) {
  for (auto _ : state) {
  }
  state.SkipWithError("built without <zstd.h>");
}
BENCHMARK(BM_NoLibzstd);
#endif

BENCHMARK_MAIN();
