#!/usr/bin/env bash
# Regenerates the conformance vectors and must_reject files from their fixed recipes.
#   conformance/generate.sh            regenerate into build-conf/regen and compare (no changes)
#   conformance/generate.sh --update   regenerate and overwrite conformance/{vectors,must_reject}
# Recipes: conformance/make_vectors.cpp (analytic surfaces, container writer, libx264 with fixed QP
# and one thread). Encoder-made vectors (`giv synth` + `giv encode`) are added by
# conformance/encoder_vectors.sh when the giv CLI is built.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${GIV_CONF_BUILD_DIR:-build-conf}
[ -f "$build/CMakeCache.txt" ] || cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGIV_BUILD_BENCH=OFF >/dev/null
targets=(giv_conformance_gen giv_conformance)
# The encoder-made vectors need the current giv CLI, not a stale one.
cmake --build "$build" --target help | grep -qE '^\.\.\. giv$' && targets+=(giv)
cmake --build "$build" -j"${GIV_JOBS:-2}" --target "${targets[@]}" >/dev/null
out="$build/regen"
rm -rf "$out"
"$build/conformance/giv_conformance_gen" "$out"
if [ -x conformance/encoder_vectors.sh ] && [ -x "$build/tools/giv" ]; then
  conformance/encoder_vectors.sh "$build/tools/giv" "$out"
fi
"$build/conformance/giv_conformance" --vectors "$out/vectors" --must-reject "$out/must_reject" >/dev/null \
  || { echo "generate: the fresh vectors do not pass the runner" >&2; exit 1; }
if [ "${1:-}" = --update ]; then
  rm -rf conformance/vectors conformance/must_reject
  cp -r "$out/vectors" "$out/must_reject" conformance/
  echo "generate: conformance/vectors and conformance/must_reject updated"
else
  diff -r "$out/vectors" conformance/vectors >/dev/null && diff -r "$out/must_reject" conformance/must_reject >/dev/null \
    && echo "generate: committed vectors match their recipes" \
    || { echo "generate: vectors differ from their recipes (run with --update if intended)"; exit 1; }
fi
