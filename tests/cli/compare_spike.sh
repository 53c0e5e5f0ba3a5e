#!/usr/bin/env bash
# giv compare --max-spike (a frame whose distance jumps above its neighbours') and --floor (the
# error budget: sampling floor + coding term), on cubes with known distances: the test frames are
# the reference cube scaled by 1 + e, Hausdorff e*sqrt(3) / (2*sqrt(3)) = e/2 of the diagonal.
source "$(dirname "$0")/lib.sh" "$1" "$2"
python3 - <<'PY'
import os
def cube(path, s):
    v = [(x, y, z) for x in (-s, s) for y in (-s, s) for z in (-s, s)]
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    with open(path, "w") as f:
        for p in v:
            f.write("v %r %r %r\n" % p)
        for a, b, c, d in quads:
            f.write("f %d %d %d\nf %d %d %d\n" % (a + 1, b + 1, c + 1, a + 1, c + 1, d + 1))
for d in ("ref", "calm", "spiky", "loud", "floor"):
    os.makedirs(d)
for i in range(9):
    cube("ref/f%d.obj" % i, 1.0)
    cube("calm/f%d.obj" % i, 1.002)                        # H = 0.001 every frame
    cube("spiky/f%d.obj" % i, 1.05 if i == 5 else 1.002)  # frame 5: H = 0.025
    cube("loud/f%d.obj" % i, 1.05)                         # large everywhere: no spike
    cube("floor/f%d.obj" % i, 1.001)                       # "lossless": H = 0.0005
PY
expect 0 "spikes \(--max-spike 2\): 0" -- "$GIV" compare ref calm --max-spike 2 --samples 2000
expect 1 "frame 5 .*spike above its neighbours" -- "$GIV" compare ref spiky --max-spike 2 --samples 2000
expect 0 "spikes \(--max-spike 2\): 0" -- "$GIV" compare ref loud --max-spike 2 --samples 2000
# A threshold over the whole sequence misses the spike that --max-spike sees.
expect 0 "" -- "$GIV" compare ref spiky --max-hausdorff 0.03 --samples 2000
expect 2 "" -- "$GIV" compare ref spiky --max-spike 0.5
"$GIV" compare ref spiky --max-spike 3 --json --per-frame --samples 2000 --floor floor >s.json || true
"$GIV" compare ref calm --json --per-frame --samples 2000 --floor floor >b.json
python3 - <<'PY'
import json
s = json.load(open("s.json"))
assert s["spikes"] == [5], s["spikes"]
b = json.load(open("b.json"))
for f in b["per_frame"]:
    assert abs(f["floor_hausdorff_relative"] - 0.0005) < 1e-6, f
    assert abs(f["coding_hausdorff_relative"] - 0.0005) < 1e-6, f
    # Parallel faces, same orientation: 0 but for samples near an edge of the larger cube, whose
    # closest point lies on the neighbouring face of the smaller one.
    assert f["normal_deg"] < 1 and f["normal_wrong"] == 0, f
assert abs(b["floor_hausdorff_relative_mean"] - 0.0005) < 1e-6, b
assert b["d2_psnr"] > 0, b
print("budget and spikes ok")
PY
finish
