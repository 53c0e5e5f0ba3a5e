#!/usr/bin/env bash
# giv compare against a case with a known answer: a cube of half-side 1 and one of half-side 1.01.
# Hausdorff = 0.01*sqrt(3) (a corner of the big cube to the nearest corner of the small one), relative
# to the small cube's diagonal 2*sqrt(3); RMS from the closed form below.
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
"$GIV" compare a.obj b.obj --json --samples 0 | tee v.json
"$GIV" compare a.obj b.obj --json --per-frame | tee c.json
python3 - <<'PY'
import json, math
# Vertices only: A's corners lie 0.01 inside B, B's corners 0.01*sqrt(3) from A's corners.
v = json.load(open("v.json"))
assert abs(v["hausdorff"] - 0.01 * math.sqrt(3)) < 1e-6, v
assert abs(v["rms"] - 0.01 * math.sqrt(3)) < 1e-6, v
assert abs(v["hausdorff_relative"] - 0.005) < 1e-6, v
assert v["vertices_a"] == 8 and v["vertices_b"] == 8, v
# Area samples: A -> B is 0.01 everywhere; B -> A on a face of B (|x|,|y| <= 1.01) is
# sqrt(0.01^2 + dx^2 + dy^2) with dx = max(0, |x| - 1), so its RMS is
# sqrt(1e-4 + 2 * (0.01^3 / 3) / 1.01) = 0.0100330.
c = json.load(open("c.json"))
assert abs(c["hausdorff"] - 0.01 * math.sqrt(3)) < 1e-6, c
assert abs(c["rms"] - 0.0100330) < 5e-6, c
assert abs(c["rms_relative"] - 0.0100330 / (2 * math.sqrt(3))) < 2e-6, c
assert len(c["per_frame"]) == 1 and c["worst_frame"] == 0, c
print("compare ok")
PY
expect 0 "RMS distance" -- "$GIV" compare a.obj b.obj --max-rms 0.0030
expect 1 "exceeds --max-rms" -- "$GIV" compare a.obj b.obj --max-rms 0.0028
expect 1 "exceeds --max-hausdorff" -- "$GIV" compare a.obj b.obj --max-hausdorff 0.0049
mkdir one two
cp a.obj one/ && cp a.obj two/ && cp b.obj two/
expect 2 "has 1 frames.*has 2" -- "$GIV" compare one two
finish
