#!/usr/bin/env python3
"""Regenerates the structured seeds of fuzz_metadata from the conformance vectors:
   python3 fuzz/make_seeds.py   (writes fuzz/corpus/fuzz_metadata/<vector>_<chunk>_<n>)
Seed layout (fuzz_metadata.cpp): selector u8 | minor u8 | tier_count-1 u8 |
per tier: grid-3 u16, depth u8 | frame_count u32 | layout_id u32 | payload."""
import glob, os, struct, subprocess

root = os.path.dirname(os.path.abspath(__file__))
out = os.path.join(root, "corpus", "fuzz_metadata")
os.makedirs(out, exist_ok=True)
SEL = {b"SEQH": 1, b"SEGM": 2, b"LAYT": 4, b"FREC": 5, b"VIDU": 6, b"INDX": 7, b"TAIL": 8}

for path in sorted(glob.glob(os.path.join(root, "..", "conformance", "vectors", "*", "stream.giv"))):
    name = os.path.basename(os.path.dirname(path))
    data = open(path, "rb").read()
    tiers, seg_frames, total, o, counts = [], 1, 0, 8, {}
    chunks = []
    while o + 12 <= len(data):
        tag, size = data[o:o + 4], struct.unpack_from("<I", data, o + 4)[0]
        chunks.append((tag, data[o + 8:o + 8 + size]))
        o += 12 + size
    for tag, p in chunks:
        if tag == b"SEQH":
            total = struct.unpack_from("<I", p, 8)[0]
            tiers = [struct.unpack_from("<HB", p, 16 + 8 * i) for i in range(p[12])]
    if len(tiers) > 3:
        tiers = tiers[:3]
        skip_layout = True
    else:
        skip_layout = False
    def header(sel, frame_count, layout_id):
        h = struct.pack("<BBB", sel, 0, len(tiers) - 1)
        for g, d in tiers:
            h += struct.pack("<HB", g - 3, 1 if d == 10 else 0)
        return h + struct.pack("<II", frame_count & 0xFFFFFFFF, layout_id)
    seeds = [(0, header(0, 0, 0) + data[:8])]
    layout_id = 0
    for tag, p in chunks:
        sel = SEL.get(tag)
        if sel is None:
            continue
        if tag == b"SEGM":
            seg_frames, layout_id = struct.unpack_from("<I", p, 8)[0], struct.unpack_from("<I", p, 12)[0]
        if tag == b"LAYT" and skip_layout:
            continue
        fc = seg_frames - 1 if tag == b"FREC" else total
        seeds.append((sel, header(sel, fc, layout_id) + (p[:40] if tag == b"VIDU" else p)))
        if tag == b"LAYT":  # also the raw body, for parse_layout_body
            raw = subprocess.run(["zstd", "-dc"], input=p[8:], capture_output=True).stdout
            seeds.append((3, header(3, fc, layout_id) + raw))
    for sel, s in seeds:
        counts[sel] = counts.get(sel, 0) + 1
        if counts[sel] > 2:
            continue
        with open(os.path.join(out, "%s_%d_%d" % (name, sel, counts[sel])), "wb") as f:
            f.write(s)
