#!/usr/bin/env bash
# The compat tier profile (--profile compat: H.264 High 8-bit 4:2:0, X, Y, Z as luma tiles):
# a ladder with a 4:4:4 tier and a smaller compat tier, giv info's profile lines, verify,
# decode, the distance against the 4:4:4 tier, and the option's errors. Off by default: an encode
# with --profile 444 is the default encode byte for byte.
# Usage: compat.sh GIV WORK_DIR
source "$(dirname "$0")/lib.sh" "$1" "$2"

"$GIV" synth -o src --frames 6 --genus 0 --seed 5
"$GIV" encode -o v.giv --tiers 64,48 --profile 444,compat --qp 24,12 --gop 3 src > encode.out
cat encode.out
grep -qE "tier 1: 48x48 8-bit compat" encode.out || { echo "FAIL: no compat tier in the summary"; exit 1; }
"$GIV" info v.giv | tee info.out
grep -qE "GIV 1\.1" info.out || { echo "FAIL: a file with a compat tier is not version 1.1"; exit 1; }
grep -qE "High 4:4:4 Predictive, chroma_format 3, layout planes \(picture 64x64\), codec avc1\.F400" info.out \
  || { echo "FAIL: no 4:4:4 profile line"; exit 1; }
grep -qE "High, chroma_format 1, layout luma-tiles \(picture 144x48\), codec avc1\.64" info.out \
  || { echo "FAIL: no luma-tiles profile line"; exit 1; }
"$GIV" info v.giv --json > info.json
python3 - <<'PY'
import json
t = json.load(open("info.json"))["tiers"]
assert [x["profile_idc"] for x in t] == [244, 100], t
assert [x["picture_layout"] for x in t] == ["planes", "luma-tiles"], t
assert t[1]["bits"] == 8 and t[1]["chroma_format"] == 1 and t[1]["codec"].startswith("avc1.64"), t
print("info --json ok")
PY
"$GIV" verify v.giv
"$GIV" decode v.giv -o d444 --tier 0
"$GIV" decode v.giv -o dcompat --tier 1
"$GIV" compare src d444 --json > c444.json
"$GIV" compare src dcompat --json > ccompat.json
python3 - <<'PY'
import json
a = json.load(open("c444.json"))["hausdorff_relative_mean"]
b = json.load(open("ccompat.json"))["hausdorff_relative_mean"]
print("mean Hausdorff 4:4:4 10-bit 64 qp 24: %.5f, compat 48 qp 12: %.5f" % (a, b))
# Misplaced tiles or a wrong step would be off by the size of the shape.
assert b < 3 * a + 0.002, (a, b)
PY
"$GIV" encode -o d.giv --tiers 64 --qp 24 --gop 3 src > /dev/null
"$GIV" encode -o p.giv --tiers 64 --qp 24 --gop 3 --profile 444 src > /dev/null
cmp d.giv p.giv || { echo "FAIL: --profile 444 differs from the default output"; exit 1; }
expect 2 "profile: 'baseline' is not 444 or compat" -- "$GIV" encode -o x.giv --profile baseline src
expect 2 "one value, or one per tier" -- "$GIV" encode -o x.giv --tiers 64,32 --profile 444,compat,compat src
expect 2 "lossless excludes --profile compat" -- "$GIV" encode -o x.giv --lossless --profile compat src
finish
