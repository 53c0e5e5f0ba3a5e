#!/usr/bin/env bash
# giv-bench render: a synthetic frame and its decode side by side; the PNG must be valid (zlib
# stream, CRCs, size) and show the mesh (front pixels), and a mesh with its faces reversed must
# show as back faces.
set -euo pipefail
BENCH=$(realpath "$1")
GIV=$(realpath "$2")
WORK=$3
rm -rf "$WORK" && mkdir -p "$WORK" && cd "$WORK"
"$GIV" synth -o syn --frames 2 >/dev/null
"$GIV" encode -o syn.giv --tiers 64 --qp 30 syn >/dev/null 2>&1
"$BENCH" render r.png syn syn.giv --frame 1 --size 120,160 | tee r.json
python3 - <<'PY'
import json, struct, zlib
d = open("r.png", "rb").read()
assert d[:8] == b"\x89PNG\r\n\x1a\n"
i, raw, w, h = 8, b"", 0, 0
while i < len(d):
    n, = struct.unpack(">I", d[i:i + 4])
    t, body = d[i + 4:i + 8], d[i + 8:i + 8 + n]
    assert zlib.crc32(t + body) == struct.unpack(">I", d[i + 8 + n:i + 12 + n])[0], t
    if t == b"IHDR":
        w, h = struct.unpack(">II", body[:8])
    if t == b"IDAT":
        raw += zlib.decompress(body)
    i += 12 + n
assert (w, h) == (2 * 120 + 4, 160), (w, h)
assert len(raw) == h * (3 * w + 1), len(raw)
j = json.load(open("r.json"))
assert all(p["front"] > 1000 for p in j["panels"]), j
print("png ok", w, h, len(d), "bytes")
PY
# Reverse every face of frame 0 (PLY -> OBJ by the tool's reader is not needed: write an OBJ).
python3 - <<'PY'
import struct
with open("syn/frame_00000.ply", "rb") as f:
    data = f.read()
end = data.index(b"end_header\n") + len(b"end_header\n")
head = data[:end].decode().split("\n")
nv = int([l for l in head if l.startswith("element vertex")][0].split()[2])
nf = int([l for l in head if l.startswith("element face")][0].split()[2])
pos, v = end, []
for k in range(nv):
    v.append(struct.unpack_from("<3f", data, pos))
    pos += 12
with open("flipped.obj", "w") as o:
    for p in v:
        o.write("v %r %r %r\n" % p)
    for k in range(nf):
        c = data[pos]
        a, b, cc = struct.unpack_from("<3i", data, pos + 1)
        pos += 1 + 4 * c
        o.write("f %d %d %d\n" % (a + 1, cc + 1, b + 1))
PY
"$BENCH" render f.png flipped.obj --size 120,160 | tee f.json
python3 -c "
import json; j = json.load(open('f.json'))['panels'][0]
assert j['back'] > 1000 and j['front'] < j['back'] / 20, j
print('flipped faces show as back faces')"
