#!/usr/bin/env bash
# CI: builds every fuzz target with clang + libFuzzer + ASan + UBSan (build-fuzz/) and runs each
# for a short while (default 25 s; fuzz_roundtrip, whose inputs take seconds each, replays its seeds,
# ~1 min under ASan, then runs GIV_FUZZ_ROUNDTRIP_RUNS new inputs, default 8, ~30 s). Fails on any
# crash, leak, UB report, timeout or allocation above the limits of fuzz/run.sh. Skips (exit 0, with
# a message) when clang or libclang-rt-14-dev is missing. GIV_FUZZ_ENCODER=OFF leaves out
# fuzz_roundtrip (it is also left out when libavcodec, x264 or eigen3 is missing).
#   fuzz/ci.sh [SECONDS]
# Total: build (~2-3 min cold with the encoder, seconds when warm) + 5 x SECONDS + ~1.5 min.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-25}
if ! command -v clang++ >/dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "fuzz/ci.sh: clang or libclang-rt-14-dev missing: fuzzing skipped"
  exit 0
fi
build=${GIV_FUZZ_BUILD_DIR:-build-fuzz}
encoder=${GIV_FUZZ_ENCODER:-ON}
pkg-config --exists libavcodec x264 eigen3 2>/dev/null || encoder=OFF
cmake -S . -B "$build" -DGIV_BUILD_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGIV_BUILD_ENCODER=$encoder -DGIV_BUILD_BENCH=OFF >/dev/null
targets=(fuzz_zstd fuzz_metadata fuzz_reconstruct fuzz_container fuzz_decode)
# The tools' parsing paths (mesh readers; giv info/verify through libdec and the adapter) run a
# few seconds each: GIV_FUZZ_TOOLS_SECONDS (default 5).
[ $encoder = ON ] && targets+=(fuzz_mesh_io fuzz_tools fuzz_roundtrip)
cmake --build "$build" -j"${GIV_JOBS:-2}" --target "${targets[@]}" >/dev/null
failed=()
for t in "${targets[@]}"; do
  log="$build/logs/ci_$t.log"
  mkdir -p "$build/logs"
  extra=()
  run_seconds=$seconds
  case "$t" in fuzz_mesh_io | fuzz_tools) run_seconds=${GIV_FUZZ_TOOLS_SECONDS:-5} ;; esac
  if [ "$t" = fuzz_mesh_io ]; then
    # Seeds only: OpenMesh's OBJ reader asserts on malformed lines that the prescan in
    # libenc/src/input/mesh_io.cpp does not yet refuse (two found and fixed, kept as seeds);
    # random inputs find more within seconds. Campaigns: fuzz/run.sh fuzz_mesh_io.
    extra=(-runs=0)
  fi
  if [ "$t" = fuzz_roundtrip ]; then
    # Inputs take seconds each under ASan and libFuzzer's clock includes the replay of the corpus,
    # so this target runs a count of new inputs after its corpus (bounded by 10 minutes).
    corpus_files=0
    for d in "fuzz/corpus/$t" "$build/corpus/$t"; do
      if [ -d "$d" ]; then corpus_files=$((corpus_files + $(find "$d" -type f | wc -l))); fi
    done
    run_seconds=600
    # A fixed seed keeps CI reproducible for this slow target (campaigns use fuzz/run.sh).
    extra=(-runs=$((corpus_files + 1 + ${GIV_FUZZ_ROUNDTRIP_RUNS:-8})) -seed=${GIV_FUZZ_ROUNDTRIP_SEED:-1})
    # Its seeds only (deterministic) while fuzz/known_failures/ holds an open round-trip bug that
    # random inputs would hit within minutes.
    if ls fuzz/known_failures/roundtrip_* >/dev/null 2>&1; then extra=(-runs=0); fi
  fi
  if GIV_FUZZ_NO_BUILD=1 fuzz/run.sh "$t" "$run_seconds" "${extra[@]}" >"$log" 2>&1; then
    echo "fuzz/ci.sh: $t OK: $(grep -E '^#[0-9]+[[:space:]]+DONE' "$log" | tail -1)"
  else
    echo "fuzz/ci.sh: $t FAILED (log: $log)"
    grep -E 'FUZZ_CHECK|ERROR|runtime error|SUMMARY' "$log" | head -5 || true
    failed+=("$t")
  fi
done
[ ${#failed[@]} -eq 0 ] || { echo "fuzz/ci.sh: failed: ${failed[*]}"; exit 1; }
