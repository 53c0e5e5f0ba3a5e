#!/usr/bin/env bash
# giv synth | encode | info | verify | decode | compare on a short synthetic video.
# Usage: roundtrip.sh GIV WORK_DIR [GENUS]
source "$(dirname "$0")/lib.sh" "$1" "$2"
GENUS=${3:-0}
FRAMES=8

"$GIV" synth -o src --frames $FRAMES --genus "$GENUS" --seed 3
[ "$(ls src | wc -l)" -eq $FRAMES ] || { echo "FAIL: synth wrote $(ls src | wc -l) files"; exit 1; }

"$GIV" encode -o v.giv --tiers 64 --gop 4 src > encode.out 2> encode.err
cat encode.out encode.err
# Summary on stdout (frames, bytes per tier, seconds, frames/s); plain progress lines on stderr
# (not a terminal here: no carriage returns).
grep -q "encode: $FRAMES frames" encode.out || { echo "FAIL: no frame count in the summary"; exit 1; }
grep -qE "tier 0: 64x64 10-bit: [0-9]+ bytes of H.264" encode.out || { echo "FAIL: no tier bytes"; exit 1; }
grep -qE "[0-9.]+ s, [0-9.]+ frames/s" encode.out || { echo "FAIL: no timing"; exit 1; }
grep -qE "^encode $FRAMES/$FRAMES .*frames/s" encode.err || { echo "FAIL: no progress lines"; exit 1; }
! grep -q $'\r' encode.err || { echo "FAIL: progress redraws although stderr is not a terminal"; exit 1; }
"$GIV" info v.giv
"$GIV" info v.giv --json > info.json
python3 -m json.tool info.json > /dev/null
python3 - "$FRAMES" <<'PY'
import json, sys, os
frames = int(sys.argv[1])
j = json.load(open("info.json"))
assert j["frames"] == frames, j["frames"]
assert j["bytes"] == os.path.getsize("v.giv"), (j["bytes"], os.path.getsize("v.giv"))
assert [t["size"] for t in j["tiers"]] == [64], j["tiers"]
assert j["tiers"][0]["bits"] == 10
assert 0 < j["tiers"][0]["bytes"] < j["bytes"]
assert len(j["segments"]) >= 2, "gop 4 over 8 frames gives at least 2 segments"
assert j["keyframes"][0] == 0
assert j["problems"] == []
print("info --json ok:", j["frames"], "frames,", j["bytes"], "bytes")
PY

"$GIV" verify v.giv
"$GIV" decode v.giv -o dec --tier 64
[ "$(ls dec/frame_*.ply | wc -l)" -eq $FRAMES ] || { echo "FAIL: decode wrote $(ls dec | wc -l) files"; exit 1; }
# A 64x64 geometry image of a 2 m performer: the error stays well under 2% of the diagonal.
"$GIV" compare src dec --max-rms 0.02 --max-hausdorff 0.15

# --frames and --format obj
"$GIV" decode v.giv -o part --frames 2:5 --format obj
[ "$(ls part)" = "$(printf 'frame_00002.obj\nframe_00003.obj\nframe_00004.obj')" ] ||
  { echo "FAIL: --frames 2:5 wrote: $(ls part)"; exit 1; }
"$GIV" compare part/frame_00003.obj dec/frame_00003.ply --max-hausdorff 1e-6

# Natural order: in a directory f2 comes before f10. Make f10 the only genus-1 frame and check
# that it is the last frame (one frame per segment, so each has its own layout).
if [ "$GENUS" -eq 0 ]; then
  mkdir nat ring
  "$GIV" synth -o ring --frames 1 --genus 1
  for i in 0 1 2; do cp "src/frame_0000$i.ply" "nat/f$i.ply"; done
  cp ring/frame_00000.ply nat/f10.ply
  "$GIV" encode -o nat.giv --tiers 64 --gop 1 nat
  "$GIV" info nat.giv --json > nat.json
  python3 - <<'PY'
import json
j = json.load(open("nat.json"))
genus = {l["id"]: l["genus"] for l in j["layouts"]}
order = [genus[s["layout"]] for s in j["segments"]]
assert order == [0, 0, 0, 1], "natural order broken: genus per frame %s" % order
print("natural order ok")
PY
fi
echo "roundtrip ok"
