#!/usr/bin/env bash
# Installs what GIV needs on Debian 12 (only the missing packages), then configures and builds.
# Idempotent: a second run installs nothing and only rebuilds what changed.
# Environment: GIV_BUILD_DIR (default build), GIV_JOBS (default: number of cores).
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD_DIR=${GIV_BUILD_DIR:-build}
JOBS=${GIV_JOBS:-$(nproc)}
pkgs=(cmake make g++ clang pkg-config libgtest-dev libgmock-dev libbenchmark-dev libeigen3-dev libopenmesh-dev
      libavcodec-dev libavutil-dev libx264-dev libzstd-dev zstd ffmpeg python3 libclang-rt-14-dev
      chromium emscripten nodejs)
# npm (the browser tests install puppeteer-core with it): Debian's package, unless a nodejs that
# bundles npm (e.g. nodesource's, which conflicts with Debian's npm) is installed already.
command -v npm >/dev/null || pkgs+=(npm)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    SUDO=sudo
  fi
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
echo "setup: configuring and building in $BUILD_DIR (log: $BUILD_DIR/build.log)"
mkdir -p "$BUILD_DIR"
if ! cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo >"$BUILD_DIR/configure.log" 2>&1; then
  tail -40 "$BUILD_DIR/configure.log" >&2
  echo "setup: configure failed (full log: $BUILD_DIR/configure.log)" >&2
  exit 1
fi
if ! cmake --build "$BUILD_DIR" -j"$JOBS" >"$BUILD_DIR/build.log" 2>&1; then
  grep -E "error|Error" "$BUILD_DIR/build.log" | head -40 >&2 || true
  tail -20 "$BUILD_DIR/build.log" >&2
  echo "setup: build failed (full log: $BUILD_DIR/build.log)" >&2
  exit 1
fi
echo "setup: build ready ($BUILD_DIR/tools/giv)"
