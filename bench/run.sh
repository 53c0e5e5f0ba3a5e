#!/bin/sh
# The whole GIV benchmark in one command; writes the report into a folder.
#   bench/run.sh [OUT_DIR]        (default: bench-report-YYYYmmdd-HHMM in the current directory)
#   bench/run.sh draco-rd [OUT_DIR]   only the full-length RD against Draco (bench/draco_rd.py),
#                                     from a clean build: STAGES="build draco-rd"
#   bench/run.sh render [OUT_DIR]     only the pictures (bench/render.sh): STAGES="build render"
# Environment: GIV_DATA (default ../shared/data relative to the repo), BUILD (default build-bench),
#   RD_FRAMES (frames per sequence in the RD sweep, default 10), RD_SAMPLES (surface samples per
#   mesh, default 30000), STAGES (default "build test paper rd gbench meshlab report"; also
#   "draco-rd" and "render"), RD_MAX_FRAMES (draco-rd: cut every sequence to N frames, default 0 =
#   all frames).
# Needs: cmake, a C++17 compiler, Google Benchmark, GoogleTest, draco_encoder/draco_decoder,
#   ctmconv, zstd, meshlabserver + xvfb-run, /usr/bin/time, /usr/bin/python3 with matplotlib.
# Heavy steps run one at a time under nice; speeds are compared as ratios measured in this run.
set -eu
REPO=$(cd "$(dirname "$0")/.." && pwd)
case "${1:-}" in
  draco-rd | render)
    STAGES=${STAGES:-build $1}
    shift
    ;;
esac
OUT=${1:-bench-report-$(date +%Y%m%d-%H%M)}
mkdir -p "$OUT"
OUT=$(cd "$OUT" && pwd)
BUILD=${BUILD:-$REPO/build-bench}
export GIV_DATA=${GIV_DATA:-$REPO/../shared/data}
GIV_DATA=$(cd "$GIV_DATA" && pwd)
RD_FRAMES=${RD_FRAMES:-10}
RD_SAMPLES=${RD_SAMPLES:-30000}
STAGES=${STAGES:-build test paper rd gbench meshlab report}
PY=/usr/bin/python3
has() { case " $STAGES " in *" $1 "*) return 0 ;; *) return 1 ;; esac; }
log() { echo "[run.sh $(date +%H:%M:%S)] $*" >&2; }

if has build; then
  log "build ($BUILD)"
  cmake -S "$REPO" -B "$BUILD" -DCMAKE_BUILD_TYPE=Release >"$OUT/build.log" 2>&1
  if has paper || has rd || has gbench || has meshlab; then
    nice cmake --build "$BUILD" -j2 --target giv giv-metrics giv-bench giv_metrics_tests \
      bench_metadata bench_encoder_stages bench_reconstruct bench_zstd >>"$OUT/build.log" 2>&1
  else
    nice cmake --build "$BUILD" -j2 --target giv giv-metrics giv-bench >>"$OUT/build.log" 2>&1
  fi
fi
if has test; then
  log "metrics unit tests"
  (cd "$BUILD" && ctest -R giv_metrics --output-on-failure) >"$OUT/metrics_tests.log" 2>&1
fi
{
  echo "date: $(date -u '+%Y-%m-%d %H:%M UTC')"
  echo "commit: $(git -C "$REPO" rev-parse --short HEAD)$(git -C "$REPO" diff --quiet HEAD -- libenc libdec tools || echo ' (+ local changes)')"
  echo "cpu: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'), $(nproc) cores"
  echo "memory: $(awk '/MemTotal/ {printf "%.1f GiB", $2/1048576}' /proc/meminfo)"
  echo "os: $(. /etc/os-release && echo "$PRETTY_NAME"), kernel $(uname -r)"
  echo "load average at start: $(cut -d' ' -f1-3 /proc/loadavg)"
  echo "draco: $(dpkg-query -W -f='${Version}' draco 2>/dev/null), openctm: $(dpkg-query -W -f='${Version}' openctm-tools 2>/dev/null), zstd: $(zstd -V | head -1), meshlab: $(dpkg-query -W -f='${Version}' meshlab 2>/dev/null)"
  echo "command: bench/run.sh $* (RD_FRAMES=$RD_FRAMES RD_SAMPLES=$RD_SAMPLES)"
} >"$OUT/machine.txt"
if has paper; then
  log "paper tables (full Samba, 128 tier)"
  $PY "$REPO/bench/paper_tables.py" --build "$BUILD" --out "$OUT" 2>"$OUT/paper.log"
fi
if has rd; then
  log "rate-distortion sweep ($RD_FRAMES frames per sequence)"
  $PY "$REPO/bench/rd.py" --build "$BUILD" --out "$OUT" --frames "$RD_FRAMES" \
    --samples "$RD_SAMPLES" --retry-largest-component 2>"$OUT/rd.log"
fi
if has draco-rd; then
  if ! command -v draco_encoder >/dev/null || ! command -v draco_decoder >/dev/null; then
    echo "run.sh: draco-rd needs draco_encoder/draco_decoder: apt-get install draco" >&2
    exit 1
  fi
  log "full-length RD against Draco (every frame of every sequence; hours on a shared machine)"
  RD_SAMPLES=${RD_SAMPLES_DRACO:-10000}
  nice -n 10 $PY "$REPO/bench/draco_rd.py" --build "$BUILD" --out "$OUT" --samples "$RD_SAMPLES" \
    --max-frames "${RD_MAX_FRAMES:-0}" 2>"$OUT/draco_rd.log"
  log "draco-rd: $OUT/draco_rd.md, $OUT/plots/draco_rd_*.png"
fi
if has render; then
  log "pictures (bench/render.sh)"
  BUILD="$BUILD" sh "$REPO/bench/render.sh" "$OUT/render" >"$OUT/render.log" 2>&1
fi
if has gbench; then
  log "Google Benchmark programs"
  BENCH_FILE="$OUT/work/samba-full-256-128-64.giv"
  mkdir -p "$OUT/work"
  [ -f "$BENCH_FILE" ] || nice "$BUILD/tools/giv" encode -o "$BENCH_FILE" "$GIV_DATA/samba" \
    >"$OUT/gbench_encode.log" 2>&1
  for b in bench_metadata bench_encoder_stages bench_reconstruct bench_zstd; do
    GIV_BENCH_FILE="$BENCH_FILE" nice "$BUILD/bench/$b" --benchmark_repetitions=3 \
      --benchmark_report_aggregates_only=true --benchmark_out="$OUT/gbench_$b.json" \
      --benchmark_out_format=json >"$OUT/gbench_$b.txt" 2>&1 || log "$b failed (see gbench_$b.txt)"
  done
fi
if has meshlab; then
  log "MeshLab cross-check"
  $PY "$REPO/bench/meshlab_check.py" --build "$BUILD" --out "$OUT" 2>"$OUT/meshlab.log"
fi
if has report; then
  log "report"
  $PY "$REPO/bench/report.py" "$OUT"
fi
log "done: $OUT/report.md"
