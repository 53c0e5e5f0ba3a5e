#!/usr/bin/env bash
# Runs every GIV test: builds first (installing missing Debian packages), then ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
export GIV_DATA=${GIV_DATA:-$(cd .. && pwd)/shared/data}
ctest --test-dir "${GIV_BUILD_DIR:-build}" --output-on-failure -j"$(nproc)"
