#!/bin/sh
# Pictures of input vs decoded frames for bench/RESULTS.md (giv-bench render; bench/README.md).
#   bench/render.sh OUT_DIR        BUILD (default build-bench), GIV_DATA (default ../shared/data)
# Writes OUT_DIR/synth-g{0,1,2}.png: `giv synth` (12 frames, genus 0/1/2), frame 6, four panels:
# input | --lossless at 128 | qp 30 at 128 | qp 30 at 256 (the committed pictures in
# bench/results/render/ are these). With GIV_DATA present also OUT_DIR/<sequence>.png for the
# first 25 frames of samba-fixed1000, samba-mixed, tvmc-pent and horse-gallop, frame 12, the same
# panels: derived from the shared data, they stay out of git.
# Red = a triangle seen from behind (facing the wrong way).
set -eu
REPO=$(cd "$(dirname "$0")/.." && pwd)
OUT=${1:?usage: bench/render.sh OUT_DIR}
BUILD=${BUILD:-$REPO/build-bench}
GIV_DATA=${GIV_DATA:-$REPO/../shared/data}
GIV=$BUILD/tools/giv
BENCH=$BUILD/bench/giv-bench
mkdir -p "$OUT/work"
panels() {  # NAME FRAMES_DIR FRAME
  w=$OUT/work/$1
  nice -n 10 "$GIV" encode -o "$w-l128.giv" --tiers 128 --lossless "$2" >/dev/null 2>&1
  nice -n 10 "$GIV" encode -o "$w-q128.giv" --tiers 128 --qp 30 "$2" >/dev/null 2>&1
  nice -n 10 "$GIV" encode -o "$w-q256.giv" --tiers 256 --qp 30 "$2" >/dev/null 2>&1
  "$BENCH" render "$OUT/$1.png" "$2" "$w-l128.giv" "$w-q128.giv" "$w-q256.giv" --frame "$3" \
    --size 200,260
}
for g in 0 1 2; do
  "$GIV" synth -o "$OUT/work/synth-g$g" --frames 12 --genus $g >/dev/null
  panels synth-g$g "$OUT/work/synth-g$g" 6
done
if [ -d "$GIV_DATA" ]; then
  for s in samba-fixed1000 samba-mixed tvmc-pent horse-gallop; do
    [ -d "$GIV_DATA/$s" ] || continue
    mkdir -p "$OUT/work/$s-in"
    for f in $(ls "$GIV_DATA/$s" | sort | head -25); do ln -sf "$GIV_DATA/$s/$f" "$OUT/work/$s-in/$f"; done
    panels "$s" "$OUT/work/$s-in" 12
  done
fi
rm -rf "$OUT/work"
