#!/usr/bin/python3
"""Cross-checks giv-metrics' Hausdorff / mean / RMS against MeshLab's "Hausdorff Distance" filter
(meshlabserver under xvfb-run) on a few real frame pairs: GIV-decoded and Draco-decoded frames
against their originals. Both tools sample vertices + faces (MeshLab: SampleNum face samples +
every vertex; giv-metrics: the same count, stratified, + every vertex for the maximum).
Writes OUT/meshlab_check.json and OUT/meshlab_check.csv.
Usage: bench/meshlab_check.py --build BUILD --out OUT [--samples 200000]
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys

MLX = """<!DOCTYPE FilterScript>
<FilterScript>
%s
</FilterScript>
"""
FILTER = """ <filter name="Hausdorff Distance">
  <Param type="RichMesh" value="%d" name="SampledMesh"/>
  <Param type="RichMesh" value="%d" name="TargetMesh"/>
  <Param type="RichBool" value="false" name="SaveSample"/>
  <Param type="RichBool" value="true" name="SampleVert"/>
  <Param type="RichBool" value="false" name="SampleEdge"/>
  <Param type="RichBool" value="false" name="SampleFauxEdge"/>
  <Param type="RichBool" value="true" name="SampleFace"/>
  <Param type="RichInt" value="%d" name="SampleNum"/>
  <Param type="RichAbsPerc" value="%g" min="0" max="%g" name="MaxDist"/>
 </filter>"""


def meshlab(a, b, samples, work, diag):
    script = os.path.join(work, "hausdorff.mlx")
    maxd = diag  # search radius: the whole box (else far points are clipped)
    with open(script, "w") as f:
        f.write(MLX % (FILTER % (0, 1, samples, maxd, maxd) + "\n" + FILTER % (1, 0, samples, maxd, maxd)))
    p = subprocess.run(["nice", "xvfb-run", "-a", "meshlabserver", "-i", a, "-i", b, "-s", script],
                       capture_output=True, text=True, timeout=600)
    txt = p.stdout + p.stderr
    vals = re.findall(r"LOG: \d+\s+min : ([\d.e+-]+)\s+max ([\d.e+-]+)\s+mean : ([\d.e+-]+)\s+RMS : ([\d.e+-]+)", txt)
    # Each filter logs its figures twice: absolute, then relative to the bbox diagonal.
    if len(vals) < 4:
        return None
    (_, mab, meab, rab), (_, mba, meba, rba) = [tuple(map(float, v)) for v in (vals[0], vals[2])]
    return {"hausdorff_ab": mab, "hausdorff_ba": mba, "mean_ab": meab, "mean_ba": meba,
            "rms_ab": rab, "rms_ba": rba}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--data", default=os.environ.get("GIV_DATA", "../shared/data"))
    ap.add_argument("--samples", type=int, default=200000)
    args = ap.parse_args()
    b = os.path.abspath(args.build)
    giv, metrics = os.path.join(b, "tools", "giv"), os.path.join(b, "metrics", "giv-metrics")
    work = os.path.join(os.path.abspath(args.out), "work_meshlab")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    data = os.path.abspath(args.data)
    pairs = []
    # GIV: 3 Samba frames, one 128 tier, qp 24.
    src = os.path.join(work, "samba3")
    os.makedirs(src)
    for i in range(3):
        os.symlink(os.path.join(data, "samba", "frame_%04d.ply" % i), os.path.join(src, "frame_%04d.ply" % i))
    subprocess.run(["nice", giv, "encode", "-o", os.path.join(work, "s.giv"), "--tiers", "128",
                    "--qp", "24", src], check=True, capture_output=True)
    subprocess.run(["nice", giv, "decode", os.path.join(work, "s.giv"), "-o", os.path.join(work, "sdec")],
                   check=True, capture_output=True)
    for i in range(3):
        pairs.append(("samba frame %d vs GIV-128 qp24" % i, os.path.join(src, "frame_%04d.ply" % i),
                      os.path.join(work, "sdec", "frame_%05d.ply" % i)))
    # Draco qp 8 on samba and pcow frame 0.
    for seq in ("samba", "pcow"):
        ref = os.path.join(data, seq, "frame_0000.ply")
        drc, dec = os.path.join(work, seq + ".drc"), os.path.join(work, seq + "_draco.ply")
        subprocess.run(["draco_encoder", "-i", ref, "-o", drc, "-qp", "8"], check=True, capture_output=True)
        subprocess.run(["draco_decoder", "-i", drc, "-o", dec], check=True, capture_output=True)
        pairs.append(("%s frame 0 vs Draco qp8" % seq, ref, dec))
    rows = []
    for label, a, bb in pairs:
        p = subprocess.run([metrics, a, bb, "--samples", str(args.samples)], capture_output=True, text=True)
        ours = json.loads(p.stdout)["frames"][0]
        diag = ours["diag"]
        ml = meshlab(a, bb, args.samples, work, diag)
        r = {"pair": label, "diag": diag}
        for k in ("hausdorff_ab", "hausdorff_ba", "rms_ab", "rms_ba"):
            r["ours_" + k] = ours[k] * diag
            r["meshlab_" + k] = ml[k] if ml else None
        r["ours_mean"] = ours["mean"] * diag
        r["meshlab_mean_ab"] = ml["mean_ab"] if ml else None
        r["meshlab_mean_ba"] = ml["mean_ba"] if ml else None
        if ml:
            h_ours = max(ours["hausdorff_ab"], ours["hausdorff_ba"]) * diag
            h_ml = max(ml["hausdorff_ab"], ml["hausdorff_ba"])
            r["hausdorff_rel_diff"] = (h_ours - h_ml) / h_ml if h_ml else None
            rms_ours = max(ours["rms_ab"], ours["rms_ba"]) * diag
            rms_ml = max(ml["rms_ab"], ml["rms_ba"])
            r["rms_rel_diff"] = (rms_ours - rms_ml) / rms_ml if rms_ml else None
        rows.append(r)
        print(label, r.get("hausdorff_rel_diff"), r.get("rms_rel_diff"), file=sys.stderr, flush=True)
    out = os.path.abspath(args.out)
    with open(os.path.join(out, "meshlab_check.json"), "w") as f:
        json.dump({"samples": args.samples, "rows": rows}, f, indent=1)
    with open(os.path.join(out, "meshlab_check.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
