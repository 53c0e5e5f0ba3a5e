#!/usr/bin/python3
"""The seed paper's Samba tables (Tung & Matsuyama 2012) reproduced with GIV, plus issue 3's targets.

Full sequences (175 frames) of samba, samba-fixed1000 and samba-mixed at one 128x128 tier, with
temporal priors and with --no-temporal (the paper's GIS-like baseline). Per run: file size (KB),
Hausdorff distance relative to the original's bbox diagonal (giv-metrics, decoded vs original),
mean MSE between consecutive geometry images in 8-bit pixel units (the encoder's FrameStats through
giv-bench), encode frames/s (wall, and per CPU second), peak resident memory of encoding and of
decoding (/usr/bin/time -v). A qp sweep on samba finds the qp meeting <= 87 KB.
Writes OUT/paper.json and OUT/paper.csv.
Usage: bench/paper_tables.py --build BUILD --out OUT [--qps 20,24,28,32] [--samples 30000]
"""
import argparse
import csv
import json
import os
import re
import shutil
import subprocess
import sys
import time

PAPER = {  # Tung & Matsuyama 2012, Samba (Tables 1-3)
    "size_kb": 173.2, "hausdorff": 0.0237,
    "temporal_mse_fixed": 2886, "temporal_mse_mixed": 3282, "temporal_mse_gis": 35302,
}
TARGET_KB, TARGET_H, TARGET_FPS = 87.0, 0.012, 10.0


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def timed(cmd):
    """Runs cmd under nice and /usr/bin/time -v: (stdout, stderr, rc, wall, cpu_s, max_rss_kb)."""
    t0 = time.perf_counter()
    p = subprocess.run(["/usr/bin/time", "-v", "nice", "-n", "5"] + cmd, capture_output=True,
                       text=True)
    wall = time.perf_counter() - t0

    def grab(key):
        m = re.search(re.escape(key) + r":\s*([\d.]+)", p.stderr)
        return float(m.group(1)) if m else None
    cpu = (grab("User time (seconds)") or 0) + (grab("System time (seconds)") or 0)
    return p.stdout, p.stderr, p.returncode, wall, cpu, grab("Maximum resident set size (kbytes)")


def one_run(ctx, seq, qp, temporal):
    name = "%s_qp%d_%s" % (seq, qp, "temporal" if temporal else "baseline")
    cache = os.path.join(ctx.work, name + ".json")
    if os.path.exists(cache):  # finished earlier (an interrupted run resumes here)
        with open(cache) as fh:
            return json.load(fh)
    r = measure_run(ctx, seq, qp, temporal, name)
    if r["ok"]:
        with open(cache, "w") as fh:
            json.dump(r, fh)
    return r


def measure_run(ctx, seq, qp, temporal, name):
    out = os.path.join(ctx.work, name + ".giv")
    cmd = [ctx.bench, "encode", os.path.join(ctx.data, seq), out, "--tiers", "128", "--qp",
           str(qp), "--bits", "10"]
    if not temporal:
        cmd.append("--no-temporal")
    so, se, rc, wall, cpu, rss = timed(cmd)
    try:
        enc = json.loads(so)
    except ValueError:
        enc = {"ok": False, "error": se.strip()[-300:]}
    r = {"sequence": seq, "qp": qp, "mode": "temporal" if temporal else "baseline",
         "ok": enc.get("ok", False), "error": enc.get("error", ""),
         "frames": enc.get("frames_encoded"), "bytes": enc.get("bytes"),
         "size_kb": enc["bytes"] / 1000.0 if enc.get("bytes") else None,
         "temporal_mse_8bit": enc.get("temporal_mse_8bit_mean"),
         "new_layouts": enc.get("new_layouts"),
         "temporal_mse_8bit_frames": enc.get("temporal_mse_8bit"),
         "encode_fps_wall": enc.get("fps"),
         "encode_fps_cpu": (enc.get("frames_encoded") or 0) / cpu if cpu else None,
         "encode_peak_rss_mb": rss / 1024 if rss else None}
    if not r["ok"]:
        log("  %s: FAILED %s" % (name, r["error"]))
        return r
    # Median too: the mean is dominated by the few frames where the layout changes (a new cut
    # structure re-arranges the whole image).
    fr = sorted(v for v in (r["temporal_mse_8bit_frames"] or []) if v is not None and v >= 0)
    if fr:
        r["temporal_mse_8bit_median"] = fr[len(fr) // 2]
    dec = os.path.join(ctx.work, name + "_dec")
    shutil.rmtree(dec, ignore_errors=True)
    so, se, rc, wall, cpu, rss = timed([ctx.giv, "decode", out, "-o", dec])
    r["decode_peak_rss_mb"] = rss / 1024 if rss else None
    r["decode_cli_fps_wall"] = r["frames"] / wall if wall else None
    so, se, rc, _, _, _ = timed([ctx.bench, "decode", out, "--repeat", "2"])
    try:
        r["decode_fps_inprocess"] = json.loads(so)["fps"]
    except (ValueError, KeyError):
        pass
    so, se, rc, _, _, _ = timed([ctx.metrics, os.path.join(ctx.data, seq), dec, "--samples",
                                 str(ctx.samples), "--every", str(ctx.every)])
    try:
        m = json.loads(so)["summary"]
        r["hausdorff_mean"], r["hausdorff_max"] = m["hausdorff_mean"], m["hausdorff_max"]
        r["rms"], r["d1_psnr"] = m["rms"], m["d1_psnr"]
    except (ValueError, KeyError):
        r["error"] = "metrics failed: " + se.strip()[-200:]
    shutil.rmtree(dec, ignore_errors=True)
    log("  %s: %.1f KB, H %.4g, tMSE %.4g, %.2f fps" % (
        name, r["size_kb"], r.get("hausdorff_mean") or -1, r["temporal_mse_8bit"] or -1,
        r["encode_fps_wall"] or 0))
    return r


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--data", default=os.environ.get("GIV_DATA", os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")))
    ap.add_argument("--qps", default="20,24,28,32,36")
    ap.add_argument("--samples", type=int, default=30000)
    ap.add_argument("--table-qp", type=int, default=0,
                    help="qp of the tables (default: the lowest swept qp within 87 KB, else the largest)")
    ap.add_argument("--every", type=int, default=1,
                    help="distortion on frames 0, K, 2K, ... (default every frame, as the targets are stated)")
    args = ap.parse_args()

    class Ctx:
        pass
    ctx = Ctx()
    b = os.path.abspath(args.build)
    ctx.giv, ctx.bench = os.path.join(b, "tools", "giv"), os.path.join(b, "bench", "giv-bench")
    ctx.metrics = os.path.join(b, "metrics", "giv-metrics")
    ctx.data, ctx.samples, ctx.every = os.path.abspath(args.data), args.samples, args.every
    ctx.work = os.path.join(os.path.abspath(args.out), "work_paper")
    os.makedirs(ctx.work, exist_ok=True)

    runs = []
    sweep = [int(q) for q in args.qps.split(",")]
    log("[paper] qp sweep on samba (temporal):", sweep)
    for qp in sweep:
        runs.append(one_run(ctx, "samba", qp, True))
    ok = [r for r in runs if r["ok"] and r["size_kb"] is not None]
    meeting = [r for r in ok if r["size_kb"] <= TARGET_KB]
    # Table qp: the lowest (best-quality) qp of the sweep within the size target, else the largest.
    qp_table = min(r["qp"] for r in meeting) if meeting else max(sweep)
    if args.table_qp:
        qp_table = args.table_qp
    log("[paper] table qp:", qp_table)
    for seq in ("samba", "samba-fixed1000", "samba-mixed"):
        for temporal in (True, False):
            if seq == "samba" and temporal and any(r["qp"] == qp_table for r in runs):
                continue
            runs.append(one_run(ctx, seq, qp_table, temporal))

    def find(seq, mode):
        for r in runs:
            if r["sequence"] == seq and r["mode"] == mode and r["qp"] == qp_table:
                return r
        return {}
    checks = {}
    st = find("samba", "temporal")
    best = [r for r in meeting if (r.get("hausdorff_mean") or 1) <= TARGET_H]
    first_within = min(meeting, key=lambda r: r["qp"]) if meeting else {}
    checks["size_and_hausdorff"] = {
        "target": "<= %g KB for 175 Samba frames at Hausdorff <= %g of the diagonal" % (TARGET_KB, TARGET_H),
        "qp": st.get("qp"), "size_kb": st.get("size_kb"), "hausdorff_mean": st.get("hausdorff_mean"),
        "hausdorff_max": st.get("hausdorff_max"),
        "met_by_qps": [r["qp"] for r in best], "pass": bool(best),
        "lowest_qp_within_size": first_within.get("qp"),
        "lowest_qp_within_size_kb": first_within.get("size_kb"),
        "lowest_qp_within_size_hausdorff": first_within.get("hausdorff_mean")}
    tm = {}
    for seq in ("samba", "samba-fixed1000", "samba-mixed"):
        t, bl = find(seq, "temporal"), find(seq, "baseline")
        if t.get("temporal_mse_8bit") and bl.get("temporal_mse_8bit"):
            tm[seq] = {"temporal": t["temporal_mse_8bit"], "baseline": bl["temporal_mse_8bit"],
                       "ratio": t["temporal_mse_8bit"] / bl["temporal_mse_8bit"],
                       "temporal_median": t.get("temporal_mse_8bit_median"),
                       "baseline_median": bl.get("temporal_mse_8bit_median"),
                       "pass": t["temporal_mse_8bit"] <= bl["temporal_mse_8bit"] / 10}
    checks["temporal_mse_tenth_of_baseline"] = tm
    fx, mx = find("samba-fixed1000", "temporal"), find("samba-mixed", "temporal")
    # Issue 3 states this target for the file size; the temporal MSE ratio is kept beside it because
    # the paper's mixed/fixed comparison (3282 / 2886) is in MSE.
    if fx.get("size_kb") and mx.get("size_kb"):
        checks["mixed_vs_fixed"] = {"fixed_kb": fx["size_kb"], "mixed_kb": mx["size_kb"],
                                    "ratio": mx["size_kb"] / fx["size_kb"],
                                    "pass": mx["size_kb"] <= 1.2 * fx["size_kb"]}
        if fx.get("temporal_mse_8bit") and mx.get("temporal_mse_8bit"):
            checks["mixed_vs_fixed"].update({
                "fixed_mse": fx["temporal_mse_8bit"], "mixed_mse": mx["temporal_mse_8bit"],
                "mse_ratio": mx["temporal_mse_8bit"] / fx["temporal_mse_8bit"]})
    checks["encode_fps"] = {"target": ">= %g frames/s at one 128 tier" % TARGET_FPS,
                            "fps_wall": st.get("encode_fps_wall"), "fps_cpu": st.get("encode_fps_cpu"),
                            "pass_wall": (st.get("encode_fps_wall") or 0) >= TARGET_FPS,
                            "pass_cpu": (st.get("encode_fps_cpu") or 0) >= TARGET_FPS}
    out = os.path.abspath(args.out)
    with open(os.path.join(out, "paper.json"), "w") as f:
        json.dump({"paper": PAPER, "qp_table": qp_table, "runs": runs, "checks": checks,
                   "samples": args.samples, "every": args.every}, f, indent=1)
    keys = sorted({k for r in runs for k in r}, key=lambda k: (k not in ("sequence", "qp", "mode"), k))
    with open(os.path.join(out, "paper.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(runs)
    log("[paper] done")


if __name__ == "__main__":
    main()
