#!/usr/bin/env bash
# examples/player.c against `giv decode`: same frames after a seek, read in small chunks.
# Usage: player.sh GIV WORK_DIR PLAYER
source "$(dirname "$0")/lib.sh" "$1" "$2"
PLAYER=$3
"$GIV" synth -o src --frames 10 --seed 5
"$GIV" encode -o v.giv --tiers 64,32 --gop 4 src
"$GIV" decode v.giv -o ref --tier 32
# Frames 5..8 of tier 32: the seek lands on the segment starting at frame 4 (decode and discard 4).
"$PLAYER" v.giv out --tier 32 --from 5 --count 4 --chunk 1000
[ "$(ls out)" = "$(printf 'frame_00005.ply\nframe_00006.ply\nframe_00007.ply\nframe_00008.ply')" ] ||
  { echo "FAIL: player wrote: $(ls out)"; exit 1; }
for f in 5 6 7 8; do
  "$GIV" compare out/frame_0000$f.ply ref/frame_0000$f.ply --samples 0 --max-hausdorff 0
done
# Whole file, default tier, big chunks.
"$PLAYER" v.giv all
[ "$(ls all | wc -l)" -eq 10 ] || { echo "FAIL: player wrote $(ls all | wc -l) frames"; exit 1; }
expect 1 "missing.giv" -- "$PLAYER" missing.giv x
finish
