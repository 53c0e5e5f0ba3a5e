#!/usr/bin/env bash
# Mutation campaign of the tools (issue 23): ASan + UBSan builds of `giv` and the example player
# (build-asan/) are run on mutants of the conformance vectors and the must-reject set (random byte
# flips, insertions, deletions and chunk-size edits, half of them with every chunk CRC recomputed
# so that the damage reaches the parsers behind the CRC check): `giv info`, `giv info --json`,
# `giv verify`, `giv decode` and `giv_player`. A finding is a sanitizer report, a signal, exit 7
# (internal error) or a run over 60 s; each is kept in OUT/findings/ with its log.
#   scripts/mutate_tools.sh [SECONDS] [OUT]      (default 600 s, build-asan/mutate)
# Run it under `nice -n 10` on a shared machine. Prints the count of mutants and of findings.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_WANTED=${1:-600}
BUILD=${GIV_ASAN_BUILD_DIR:-build-asan}
OUT=${2:-$BUILD/mutate}
if [ -z "${GIV_MUTATE_NO_BUILD:-}" ]; then
  cmake -S . -B "$BUILD" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGIV_BUILD_BENCH=OFF \
    -DCMAKE_C_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    ${CMAKE_CXX_COMPILER_LAUNCHER:+-DCMAKE_CXX_COMPILER_LAUNCHER=$CMAKE_CXX_COMPILER_LAUNCHER} \
    ${CMAKE_C_COMPILER_LAUNCHER:+-DCMAKE_C_COMPILER_LAUNCHER=$CMAKE_C_COMPILER_LAUNCHER} >/dev/null
  cmake --build "$BUILD" -j"${GIV_JOBS:-2}" --target giv giv_player >/dev/null
fi
GIV=$(realpath "$BUILD/tools/giv")
PLAYER=$(realpath "$BUILD/examples/giv_player")
rm -rf "$OUT"
mkdir -p "$OUT/findings" "$OUT/batch"
export ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1:exitcode=86
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=86
seeds=(conformance/vectors/*/stream.giv conformance/must_reject/*.giv)
mutants=0 findings=0 runs=0 batch=0
start=$(date +%s)

# run NAME FILE CMD...: one run; a finding is kept with its log.
run() {
  local name=$1 file=$2 rc=0
  shift 2
  timeout 60 "$@" >"$OUT/run.log" 2>&1 || rc=$?
  runs=$((runs + 1))
  if [ $rc -eq 86 ] || [ $rc -eq 7 ] || [ $rc -eq 124 ] || [ $rc -ge 128 ] ||
    grep -qE "ERROR: AddressSanitizer|runtime error:|LeakSanitizer" "$OUT/run.log"; then
    findings=$((findings + 1))
    local keep="$OUT/findings/$(basename "$file" .giv)_$name"
    cp "$file" "$keep.giv"
    { echo "status $rc: $*"; cat "$OUT/run.log"; } >"$keep.log"
    echo "mutate_tools: FINDING ($name, status $rc): $keep.giv"
  fi
}

while [ $(($(date +%s) - start)) -lt "$SECONDS_WANTED" ]; do
  batch=$((batch + 1))
  rm -f "$OUT"/batch/*
  python3 - "$OUT/batch" "$batch" "${seeds[@]}" <<'PY'
import os, random, struct, sys
sys.path.insert(0, os.path.join(os.getcwd(), 'tests', 'cli'))
import hostile
out, seed, files = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
rng = random.Random(seed)
for k in range(20):
    src = rng.choice(files)
    data = bytearray(open(src, 'rb').read())
    for _ in range(rng.choice([1, 1, 2, 4, 16])):
        op = rng.random()
        if not data:
            break
        i = rng.randrange(len(data))
        if op < 0.6:
            data[i] ^= 1 << rng.randrange(8)
        elif op < 0.7:
            data[i] = rng.choice([0, 0xFF, 0x7F, 0x80])
        elif op < 0.8:
            del data[i:i + rng.randrange(1, 64)]
        elif op < 0.9:
            data[i:i] = bytes(rng.randrange(256) for _ in range(rng.randrange(1, 16)))
        else:  # a 32-bit field set to a boundary value
            if i + 4 <= len(data):
                struct.pack_into('<I', data, i, rng.choice([0, 1, 0x7FFFFFFF, 0xFFFFFFFF, 1 << 24]))
    if rng.random() < 0.5:  # recompute every chunk's CRC: the damage reaches the parsers
        pos = 8
        while pos + 12 <= len(data):
            n = struct.unpack_from('<I', data, pos + 4)[0]
            if pos + 12 + n > len(data):
                break
            struct.pack_into('<I', data, pos + 8 + n,
                             hostile.crc32c(bytes(data[pos + 8:pos + 8 + n]),
                                            hostile.crc32c(bytes(data[pos:pos + 4]))))
            pos += 12 + n
    name = '%s_%d_%d.giv' % (os.path.basename(os.path.dirname(src)) or 'x', seed, k)
    open(os.path.join(out, name), 'wb').write(data)
PY
  for m in "$OUT"/batch/*.giv; do
    mutants=$((mutants + 1))
    run info "$m" "$GIV" info "$m"
    run json "$m" "$GIV" info --json "$m"
    run verify "$m" "$GIV" verify "$m"
    rm -rf "$OUT/dec"
    run decode "$m" "$GIV" decode "$m" -o "$OUT/dec" --force
    rm -rf "$OUT/play"
    run player "$m" "$PLAYER" "$m" "$OUT/play"
    [ $(($(date +%s) - start)) -lt "$SECONDS_WANTED" ] || break
  done
done
echo "mutate_tools: $mutants mutants, $runs runs, $findings findings in $(($(date +%s) - start)) s"
[ "$findings" -eq 0 ]
