#!/usr/bin/env bash
# Every documented error path: its exit status and a message naming the thing.
source "$(dirname "$0")/lib.sh" "$1" "$2"

"$GIV" synth -o src --frames 2 >/dev/null 2>&1
"$GIV" encode -o good.giv --tiers 32 src >/dev/null 2>&1

# Usage (2)
expect 2 "usage" -- "$GIV"
expect 2 "unknown command 'bogus'" -- "$GIV" bogus
expect 0 "Exit status" -- "$GIV" --help
for c in encode decode info verify synth compare; do
  expect 0 "usage: giv $c" -- "$GIV" $c --help
done
expect 2 "missing -o" -- "$GIV" encode src
expect 2 "missing INPUT" -- "$GIV" encode -o x.giv
expect 2 "unknown option '--frobnicate'" -- "$GIV" encode --frobnicate -o x.giv src
expect 2 "--qp.*'99'" -- "$GIV" encode -o x.giv --qp 99 src
expect 2 "--qp.*'abc'" -- "$GIV" encode -o x.giv --qp abc src
expect 2 "--qp.*one per tier \(2 tiers\)" -- "$GIV" encode -o x.giv --tiers 64,32 --qp 20,30,40 src
expect 2 "--bitrate.*'x'" -- "$GIV" encode -o x.giv --tiers 64,32 --bitrate 100,x src
expect 2 "--bits.*'9'" -- "$GIV" encode -o x.giv --bits 9 src
expect 2 "--tiers.*'abc'" -- "$GIV" encode -o x.giv --tiers 64,abc src
expect 2 "--tiers.*'2'" -- "$GIV" encode -o x.giv --tiers 2 src
expect 2 "exclude" -- "$GIV" encode -o x.giv --qp 20 --crf 20 src
expect 2 "exclude" -- "$GIV" encode -o x.giv --lossless --qp 20 src
expect 2 "--gop.*'0'" -- "$GIV" encode -o x.giv --gop 0 src
expect 2 "--refine-vertices.*'-1'" -- "$GIV" encode -o x.giv --refine-vertices -1 src
expect 2 "needs a value" -- "$GIV" encode src -o
expect 2 "--genus.*'5'" -- "$GIV" synth -o s2 --genus 5
expect 2 "--frames.*'0'" -- "$GIV" synth -o s2 --frames 0
expect 2 "--tier.*999" -- "$GIV" decode good.giv -o d --tier 999
expect 2 "--format.*'xyz'" -- "$GIV" decode good.giv -o d --format xyz
expect 2 "--frames.*'5:2'" -- "$GIV" decode good.giv -o d --frames 5:2
expect 2 "missing IN.giv" -- "$GIV" verify
expect 2 "unexpected argument 'extra'" -- "$GIV" info good.giv extra
[ ! -e x.giv ] || { echo "FAIL: a usage error left x.giv behind"; failures=$((failures + 1)); }

# Files (3)
expect 3 "nonexistent.ply" -- "$GIV" encode -o x.giv nonexistent.ply
expect 3 "no file matches 'nomatch/\*.ply'" -- "$GIV" encode -o x.giv 'nomatch/*.ply'
mkdir empty
expect 3 "'empty' holds no mesh file" -- "$GIV" encode -o x.giv empty
expect 3 "missing.giv" -- "$GIV" info missing.giv
expect 3 "missing.giv" -- "$GIV" decode missing.giv -o d
expect 3 "missing.giv" -- "$GIV" verify missing.giv
touch afile
expect 3 "afile/sub" -- "$GIV" decode good.giv -o afile/sub
expect 3 "afile/out.giv" -- "$GIV" encode -o afile/out.giv src
[ ! -e x.giv ] || { echo "FAIL: a failed encode left x.giv behind"; failures=$((failures + 1)); }

# Meshes (4)
printf 'this is not a mesh\n' > bad.ply
expect 4 "bad.ply" -- "$GIV" encode -o x.giv bad.ply
# Two disjoint tetrahedra: several components are refused unless --largest-component.
cat > two.obj <<'OBJ'
v 0 0 0
v 1 0 0
v 0 1 0
v 0 0 1
v 5 0 0
v 6 0 0
v 5 1 0
v 5 0 1
f 1 3 2
f 1 2 4
f 2 3 4
f 1 4 3
f 5 7 6
f 5 6 8
f 6 7 8
f 5 8 7
OBJ
expect 4 "two.obj" -- "$GIV" encode -o x.giv --tiers 32 two.obj
[ ! -e x.giv ] || { echo "FAIL: a failed encode left x.giv behind"; failures=$((failures + 1)); }

# Streams (5)
printf 'not a giv file at all, just text\n' > text.giv
expect 5 "text.giv" -- "$GIV" info text.giv
expect 5 "text.giv" -- "$GIV" decode text.giv -o d
expect 5 "text.giv" -- "$GIV" verify text.giv
size=$(stat -c %s good.giv)
head -c $((size / 2)) good.giv > truncated.giv
expect 5 "truncated" -- "$GIV" info truncated.giv
expect 5 "truncated.giv" -- "$GIV" verify truncated.giv
cp good.giv corrupt.giv
# Flip one byte in the middle of the file (inside some chunk).
python3 - <<'PY'
data = bytearray(open("corrupt.giv", "rb").read())
data[len(data) // 2] ^= 0x5A
open("corrupt.giv", "wb").write(data)
PY
expect 5 "CRC" -- "$GIV" info corrupt.giv
expect 5 "CRC" -- "$GIV" verify corrupt.giv
expect 0 "verify: OK" -- "$GIV" verify good.giv

finish
