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
# Short sanitizer fuzzing of every fuzz target (libFuzzer + ASan + UBSan, 30 s each; the encoder
# round trip replays its seeds and runs 8 new inputs, ~1.5 min; the cold ASan build of the encoder
# adds ~3 min). Runs before ctest so that ctest's summary is the closing line.
GIV_FUZZ_ENCODER=${GIV_FUZZ_ENCODER:-ON} bash fuzz/ci.sh "${GIV_FUZZ_SECONDS:-30}"
ctest --test-dir "${GIV_BUILD_DIR:-build}" --output-on-failure -j"${GIV_JOBS:-$(nproc)}" "$@"
