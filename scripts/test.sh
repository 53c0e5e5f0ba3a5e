#!/usr/bin/env bash
# Runs every GIV test: sets up and builds first (installing missing Debian packages), then ctest.
# Tests that need the real data read GIV_DATA (default: ../shared/data next to the repository) and
# are reported as skipped, with the reason, when it is absent.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
if [ -z "${GIV_DATA:-}" ] && [ -d ../shared/data ]; then
  GIV_DATA=$(cd ../shared/data && pwd)
fi
export GIV_DATA=${GIV_DATA:-$(pwd)/../shared/data}
[ -d "$GIV_DATA" ] || echo "test: no data at $GIV_DATA: tests that need it will be skipped"
# Short sanitizer fuzzing of every decoder-side target (libFuzzer + ASan + UBSan, ~20 s each). The
# encoder round trip is replayed over its corpus by ctest below (label fuzz_replay). Runs before
# ctest so that ctest's summary is the closing line.
GIV_FUZZ_ENCODER=${GIV_FUZZ_ENCODER:-OFF} bash fuzz/ci.sh "${GIV_FUZZ_SECONDS:-20}"
ctest --test-dir "${GIV_BUILD_DIR:-build}" --output-on-failure -j"${GIV_JOBS:-$(nproc)}" "$@"
