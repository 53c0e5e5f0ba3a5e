#!/usr/bin/env bash
# examples/capture_encoder.cpp: a capture pipeline streaming frames whose triangulation changes
# every frame into giv::Encoder. The file must pass `giv verify` (CRCs, structure, every frame of
# both tiers decoded and watertight) and hold the frames the example reports.
# Usage: capture_encoder.sh GIV WORK_DIR CAPTURE_ENCODER
source "$(dirname "$0")/lib.sh" "$1" "$2"
ENC=$3
"$ENC" cap.giv --frames 12 --qp 24 > enc.txt
grep -q "cap.giv: 12 frames" enc.txt || { echo "FAIL: example reported: $(tail -1 enc.txt)"; exit 1; }
# Every frame has its own vertex count (a new triangulation).
[ "$(grep -c '^frame' enc.txt)" -eq 12 ] || { echo "FAIL: $(grep -c '^frame' enc.txt) progress lines"; exit 1; }
[ "$(grep '^frame' enc.txt | awk '{print $3}' | sort -u | wc -l)" -eq 12 ] ||
  { echo "FAIL: vertex counts repeat"; exit 1; }
"$GIV" verify cap.giv
"$GIV" info cap.giv | grep -q "12 frames" || { echo "FAIL: info"; exit 1; }
expect 1 "cannot open" -- "$ENC" missing-dir/cap.giv
expect 2 "unknown option" -- "$ENC" x.giv --frame 3
finish
