// Metadata parsing through libdec's C API on a real encoded file (GIV_BENCH_FILE, written by
// bench/run.sh: Samba, 175 frames, tiers 256/128/64): probe the headers, read the tail + load the
// index (the player's open path), and walk every chunk of one tier (segment, layout and VIDU
// chunk parsing with CRC checks; the H.264 payload is not decoded). Skips when the file is absent.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "giv/giv_dec.h"

namespace {

const std::vector<uint8_t>& file() {
  static const std::vector<uint8_t> data = [] {
    std::vector<uint8_t> d;
    const char* path = std::getenv("GIV_BENCH_FILE");
    if (!path) return d;
    FILE* f = std::fopen(path, "rb");
    if (!f) return d;
    uint8_t buf[1 << 16];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) d.insert(d.end(), buf, buf + n);
    std::fclose(f);
    return d;
  }();
  return data;
}

bool have_file(benchmark::State& state) {
  if (file().empty()) {
    state.SkipWithError("set GIV_BENCH_FILE to a .giv file (bench/run.sh does)");
    return false;
  }
  return true;
}

void BM_Probe(benchmark::State& state) {
  if (!have_file(state)) return;
  for (auto _ : state) {
    giv_sequence_info info;
    benchmark::DoNotOptimize(giv_probe(file().data(), file().size(), &info));
  }
}
BENCHMARK(BM_Probe);

// What a player does on open: headers, TAIL, INDX, then the segment table.
void BM_OpenWithIndex(benchmark::State& state) {
  if (!have_file(state)) return;
  const std::vector<uint8_t>& d = file();
  uint32_t segments = 0;
  for (auto _ : state) {
    uint64_t index_offset = 0;
    if (giv_read_tail(d.data() + d.size() - 20, 20, &index_offset) != GIV_OK ||
        index_offset == GIV_NO_INDEX) {
      state.SkipWithError("no index in the file");
      return;
    }
    giv_decoder* dec = nullptr;
    if (giv_decoder_create(nullptr, &dec) != GIV_OK) return;
    giv_sequence_info info;
    if (giv_decoder_push(dec, d.data(), 64, nullptr) != GIV_OK ||
        giv_decoder_get_info(dec, &info) != GIV_OK ||
        giv_decoder_load_index(dec, d.data() + index_offset, d.size() - index_offset) != GIV_OK ||
        giv_decoder_get_info(dec, &info) != GIV_OK) {
      state.SkipWithError(giv_decoder_last_error(dec));
      giv_decoder_destroy(&dec);
      return;
    }
    segments = info.known_segment_count;
    for (uint32_t i = 0; i < segments; ++i) {
      giv_segment_info s;
      benchmark::DoNotOptimize(giv_decoder_get_segment(dec, i, &s));
    }
    giv_decoder_destroy(&dec);
  }
  state.counters["segments"] = segments;
}
BENCHMARK(BM_OpenWithIndex);

// Every chunk of the file, access units of tier range(0) handed out (no H.264 decoding).
void BM_WalkAllChunks(benchmark::State& state) {
  if (!have_file(state)) return;
  const std::vector<uint8_t>& d = file();
  uint32_t units = 0;
  for (auto _ : state) {
    giv_decoder* dec = nullptr;
    if (giv_decoder_create(nullptr, &dec) != GIV_OK) return;
    if (giv_decoder_push(dec, d.data(), d.size(), nullptr) != GIV_OK ||
        giv_decoder_end_of_input(dec) != GIV_OK ||
        giv_decoder_select_tier(dec, static_cast<uint32_t>(state.range(0))) != GIV_OK) {
      state.SkipWithError(giv_decoder_last_error(dec));
      giv_decoder_destroy(&dec);
      return;
    }
    giv_access_unit au;
    giv_status st;
    units = 0;
    while ((st = giv_decoder_next_access_unit(dec, &au)) == GIV_OK) ++units;
    if (st != GIV_END_OF_STREAM) {
      state.SkipWithError(giv_decoder_last_error(dec));
      giv_decoder_destroy(&dec);
      return;
    }
    giv_decoder_destroy(&dec);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(d.size()));
  state.counters["access_units"] = units;
  state.counters["frames_per_s"] =
      benchmark::Counter(double(units) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WalkAllChunks)->Arg(0)->Arg(2);

}  // namespace

BENCHMARK_MAIN();
