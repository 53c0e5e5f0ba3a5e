#!/usr/bin/env bash
# Builds one fuzz target with clang + libFuzzer + ASan + UBSan (in build-fuzz/) and runs it.
#   fuzz/run.sh TARGET SECONDS [extra libFuzzer flags...]
# New inputs go to build-fuzz/corpus/TARGET (the committed seeds in fuzz/corpus/TARGET are read),
# crashes to build-fuzz/artifacts/TARGET/. Replay a crash: build-fuzz/fuzz/TARGET FILE.
# Env: GIV_FUZZ_BUILD_DIR (default build-fuzz), GIV_JOBS (default 2), GIV_FUZZ_NO_BUILD=1.
set -euo pipefail
cd "$(dirname "$0")/.."
if [ $# -lt 2 ]; then echo "usage: fuzz/run.sh TARGET SECONDS [libFuzzer flags]" >&2; exit 2; fi
target=$1 seconds=$2
shift 2
build=${GIV_FUZZ_BUILD_DIR:-build-fuzz}
encoder=OFF
case "$target" in fuzz_roundtrip | fuzz_mesh_io | fuzz_tools) encoder=ON ;; esac
if [ -z "${GIV_FUZZ_NO_BUILD:-}" ]; then
  if [ ! -f "$build/CMakeCache.txt" ] || { [ $encoder = ON ] && ! grep -q 'GIV_BUILD_ENCODER:BOOL=ON' "$build/CMakeCache.txt"; }; then
    cmake -S . -B "$build" -DGIV_BUILD_FUZZ=ON -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
      -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGIV_BUILD_ENCODER=$encoder -DGIV_BUILD_BENCH=OFF >/dev/null
  fi
  cmake --build "$build" -j"${GIV_JOBS:-2}" --target "$target" >/dev/null
fi
work="$build/corpus/$target"
art="$build/artifacts/$target/"
mkdir -p "$work" "$art"
seeds=()
[ -d "fuzz/corpus/$target" ] && seeds+=("fuzz/corpus/$target")
# Limits: OSS-Fuzz's 2.5 GB RSS; any single allocation above 512 MB is a bug (the targets set
# decoder limits far below it).
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
timeout=30
[ "$target" = fuzz_roundtrip ] && timeout=180  # each input encodes three times (seconds under ASan)
exec nice -n 10 "$build/fuzz/$target" -max_total_time="$seconds" -rss_limit_mb=2560 \
  -malloc_limit_mb=512 -timeout=$timeout -dict=fuzz/giv.dict -artifact_prefix="$art" \
  -print_final_stats=1 "$@" "$work" "${seeds[@]}"
