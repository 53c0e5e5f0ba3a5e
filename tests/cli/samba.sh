#!/usr/bin/env bash
# The real Samba capture (first 10 frames, tier 64): encode, verify, decode, compare.
# Skips (exit 77) when the data set is absent. Usage: samba.sh GIV WORK_DIR SOURCE_DIR
SRC_DIR=$3
DATA=${GIV_DATA:-$SRC_DIR/../shared/data}
if [ ! -d "$DATA/samba" ]; then
  echo "SKIP: no samba data at $DATA/samba (set GIV_DATA)"
  exit 77
fi
source "$(dirname "$0")/lib.sh" "$1" "$2"
mkdir frames
# Link (never copy) the first 10 frames.
for f in $(ls "$DATA/samba" | grep -E '^frame_[0-9]+\.ply$' | sort | head -10); do
  ln -s "$DATA/samba/$f" "frames/$f"
done
"$GIV" encode -o samba.giv --tiers 64 frames
"$GIV" info samba.giv
"$GIV" verify samba.giv
"$GIV" decode samba.giv -o dec
"$GIV" compare frames dec --max-rms 0.02 --max-hausdorff 0.2
echo "samba ok"
