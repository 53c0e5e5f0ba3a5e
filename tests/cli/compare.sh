#!/usr/bin/env bash
# giv compare against a case with a known answer: a cube of half-side 1 and one of half-side 1.01.
# A corner of the small cube lies 0.01 from a face of the big one; a corner of the big cube lies
# 0.01*sqrt(3) from the nearest corner of the small one. Over the 16 vertices: RMS = 0.01*sqrt(2),
# Hausdorff = 0.01*sqrt(3); relative to the small cube's diagonal 2*sqrt(3).
source "$(dirname "$0")/lib.sh" "$1" "$2"
python3 - <<'PY'
def cube(path, s):
    v = [(x, y, z) for x in (-s, s) for y in (-s, s) for z in (-s, s)]
    # Outward counter-clockwise quads split in two triangles (vertex index = 4x + 2y + z).
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    with open(path, "w") as f:
        for p in v:
            f.write("v %r %r %r\n" % p)
        for a, b, c, d in quads:
            f.write("f %d %d %d\nf %d %d %d\n" % (a + 1, b + 1, c + 1, a + 1, c + 1, d + 1))
cube("a.obj", 1.0)
cube("b.obj", 1.01)
PY
"$GIV" compare a.obj b.obj --json | tee c.json
python3 - <<'PY'
import json, math
c = json.load(open("c.json"))
assert abs(c["rms"] - 0.01 * math.sqrt(2)) < 1e-6, c
assert abs(c["hausdorff"] - 0.01 * math.sqrt(3)) < 1e-6, c
assert abs(c["rms_relative"] - 0.01 * math.sqrt(2) / (2 * math.sqrt(3))) < 1e-6, c
assert abs(c["hausdorff_relative"] - 0.005) < 1e-6, c
assert c["vertices_a"] == 8 and c["vertices_b"] == 8, c
print("compare ok")
PY
expect 0 "RMS distance" -- "$GIV" compare a.obj b.obj --max-rms 0.0041
expect 1 "exceeds --max-rms" -- "$GIV" compare a.obj b.obj --max-rms 0.004
expect 1 "exceeds --max-hausdorff" -- "$GIV" compare a.obj b.obj --max-hausdorff 0.0049
mkdir one two
cp a.obj one/ && cp a.obj two/ && cp b.obj two/
expect 1 "has 1 frames.*has 2" -- "$GIV" compare one two
finish
