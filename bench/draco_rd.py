#!/usr/bin/python3
"""Full-length rate-distortion of GIV against Draco on every sequence of GIV_DATA (issue 17, item 4).

Every frame of every sequence (each static/* mesh as a one-frame sequence) is coded by
  Draco    draco_encoder -cl 7 -qp 4..12, each frame on its own;
  GIV-128  giv encode --tiers 128 --qp Q (one tier; the whole file is what a client downloads),
           and --lossless at 128: the sampling floor;
  GIV-def  giv encode --qp Q with the default tiers (256,128,64), decoded at tier 0 (256): bytes
           are the whole file (what `giv encode` writes) and, separately, what a client of tier 0
           alone downloads (its H.264 bytes plus the shared metadata, from `giv info --json`);
decoded, and measured per frame by giv-metrics (area samples of both surfaces: Hausdorff, mean,
RMS, D1/D2 PSNR with both peaks, normal deviation; bench/README.md "Metrics").

Per sequence and GIV configuration: BD-rate against Draco at equal mean Hausdorff distance (mean
over frames), equal max Hausdorff distance (max over frames) and equal D2 PSNR (quality
-20 log10 H, resp. the PSNR; PCHIP, giv-metrics --bd-rate), and Draco ÷ GIV bytes at the distance
of Draco -qp 6 (GIV's bytes interpolated log-log at that distance), by mean and by max.

Writes into OUT: draco_rd.json (every operating point with its per-frame arrays), draco_rd.csv,
draco_rd_bd.csv, draco_rd.md (the tables), plots/draco_rd_*.png.
Usage: bench/draco_rd.py --build BUILD --out OUT [--samples 10000] [--sequences a,b] [--jobs 2]
       [--max-frames N (cut every sequence to N frames; the report says so)] [--analyse-only]
"""
import argparse
import concurrent.futures
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import threading
import time

DRACO_QP = list(range(4, 13))
GIV_QP_128 = [20, 28, 36, 44]
GIV_QP_DEFAULT = [24, 34]
# The costliest sequences first (fresh charts every frame), so that a run cut short by the
# machine's load has the sequences the targets name.
FIRST = ["samba-fixed1000", "samba-mixed", "samba", "pcow", "horse-gallop", "tvmc-pent",
         "tvmc-collision", "tvmc-dancer"]
NICE = ["nice", "-n", "10"]
LOCK = threading.Lock()


def natural_key(s):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


def log(*a):
    with LOCK:
        print("[draco_rd %s]" % time.strftime("%H:%M:%S"), *a, file=sys.stderr, flush=True)


def run(cmd):
    return subprocess.run(NICE + cmd, capture_output=True, text=True)


def sequences(data, only, max_frames):
    seqs = []
    for name in sorted(os.listdir(data)):
        path = os.path.join(data, name)
        if not os.path.isdir(path):
            continue
        if name == "static":
            for f in sorted(os.listdir(path)):
                if f.endswith(".ply"):
                    seqs.append(("static/" + f[:-4], [os.path.join(path, f)]))
            continue
        files = sorted((f for f in os.listdir(path) if f.endswith(".ply")), key=natural_key)
        if max_frames:
            files = files[:max_frames]
        seqs.append((name, [os.path.join(path, f) for f in files]))
    if only:
        keep = set(only.split(","))
        seqs = [s for s in seqs if s[0] in keep or s[0].split("/")[0] in keep]
    rank = {n: i for i, n in enumerate(FIRST)}
    seqs.sort(key=lambda s: (rank.get(s[0], len(FIRST)), natural_key(s[0])))
    return seqs


class Ctx:
    def __init__(self, a):
        self.a = a
        b = os.path.abspath(a.build)
        self.giv = os.path.join(b, "tools", "giv")
        self.metrics = os.path.join(b, "metrics", "giv-metrics")
        self.out = os.path.abspath(a.out)
        self.work = os.path.join(self.out, "work")


def measure(ctx, ref, dec):
    p = run([ctx.metrics, ref, dec, "--samples", str(ctx.a.samples)])
    if p.returncode != 0:
        return None, (p.stderr.strip() or "giv-metrics exit %d" % p.returncode)[-300:]
    j = json.loads(p.stdout)
    keys = ["hausdorff", "mean", "rms", "d1_psnr", "d2_psnr", "d1_psnr_mpeg", "d2_psnr_mpeg",
            "normal_deg", "normal_wrong", "normal_vertex_deg", "normal_vertex_wrong"]
    frames = {k: [f[k] for f in j["frames"]] for k in keys}
    return {"summary": j["summary"], "per_frame": frames}, ""


def link_frames(files, d):
    os.makedirs(d, exist_ok=True)
    for i, f in enumerate(files):
        dst = os.path.join(d, "frame_%05d.ply" % i)
        if not os.path.exists(dst):
            os.symlink(f, dst)


def point(seq, codec, label, nframes, nbytes, m, err="", extra=None):
    r = {"sequence": seq, "codec": codec, "point": label, "frames": nframes, "bytes": nbytes,
         "bytes_per_frame": nbytes / nframes if nframes and nbytes else None, "error": err}
    if m:
        s = m["summary"]
        r.update({"h_mean": s["hausdorff_mean"], "h_max": s["hausdorff_max"], "mean": s["mean"],
                  "rms": s["rms"], "d1_psnr": s["d1_psnr"], "d2_psnr": s["d2_psnr"],
                  "d1_psnr_mpeg": s["d1_psnr_mpeg"], "d2_psnr_mpeg": s["d2_psnr_mpeg"],
                  "normal_deg": s["normal_deg"], "normal_wrong": s["normal_wrong"],
                  "normal_vertex_deg": s["normal_vertex_deg"],
                  "normal_vertex_wrong": s["normal_vertex_wrong"], "per_frame": m["per_frame"]})
    if extra:
        r.update(extra)
    return r


def task_draco(ctx, seq, files, qp):
    sdir = os.path.join(ctx.work, seq.replace("/", "_"))
    ref = os.path.join(sdir, "ref")
    dec = os.path.join(sdir, "draco_qp%d" % qp)
    os.makedirs(dec, exist_ok=True)
    total = 0
    for i, f in enumerate(files):
        drc = os.path.join(dec, "f.drc")
        p = run(["draco_encoder", "-i", f, "-o", drc, "-qp", str(qp), "-cl", "7"])
        if p.returncode != 0:
            return [point(seq, "Draco", "qp%d" % qp, len(files), 0, None,
                          "draco_encoder failed: " + p.stderr.strip()[-200:])]
        total += os.path.getsize(drc)
        p = run(["draco_decoder", "-i", drc, "-o", os.path.join(dec, "frame_%05d.ply" % i)])
        if p.returncode != 0:
            return [point(seq, "Draco", "qp%d" % qp, len(files), 0, None, "draco_decoder failed")]
        os.remove(drc)
    m, err = measure(ctx, ref, dec)
    shutil.rmtree(dec, ignore_errors=True)
    log("%s Draco qp%d: %d B" % (seq, qp, total))
    return [point(seq, "Draco", "qp%d" % qp, len(files), total, m, err)]


def tier_bytes(ctx, path):
    p = run([ctx.giv, "info", path, "--json"])
    try:
        info = json.loads(p.stdout)
    except ValueError:
        return None
    out = []
    for t in info.get("tiers", []):
        for k in ("bytes", "video_bytes", "h264_bytes"):
            if isinstance(t, dict) and isinstance(t.get(k), (int, float)):
                out.append(t[k])
                break
    return out or None


def task_giv(ctx, seq, files, codec, label, args):
    sdir = os.path.join(ctx.work, seq.replace("/", "_"))
    ref = os.path.join(sdir, "ref")
    name = "%s_%s" % (codec, label)
    out = os.path.join(sdir, name + ".giv")
    t0 = time.time()
    p = run([ctx.giv, "encode", "-o", out, "--fps", "30"] + args + [ref])
    wall = time.time() - t0
    if p.returncode != 0:
        msg = (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]
        log("%s %s %s: refused/failed: %s" % (seq, codec, label, msg))
        return [point(seq, codec, label, len(files), 0, None,
                      "giv encode exit %d: %s" % (p.returncode, msg))]
    total = os.path.getsize(out)
    extra = {"encode_wall_s": wall, "file_bytes": total}
    nbytes = total
    if codec == "GIV-default":
        tb = tier_bytes(ctx, out)
        if tb:
            extra["tier_bytes"] = tb
            extra["tier0_client_bytes"] = total - sum(tb) + tb[0]
    dec = os.path.join(sdir, name)
    shutil.rmtree(dec, ignore_errors=True)
    p = run([ctx.giv, "decode", out, "-o", dec, "--tier", "0"])
    if p.returncode != 0:
        return [point(seq, codec, label, len(files), 0, None,
                      "giv decode failed: " + p.stderr.strip()[-200:])]
    m, err = measure(ctx, ref, dec)
    shutil.rmtree(dec, ignore_errors=True)
    os.remove(out)
    log("%s %s %s: %d B (%.0f s encode)" % (seq, codec, label, total, wall))
    return [point(seq, codec, label, len(files), nbytes, m, err, extra)]


def interp_bytes_at(points, key, x):
    """Bytes interpolated log-log at distortion x along the points' (key, bytes) curve."""
    pts = sorted((math.log(p[key]), math.log(p["bytes"])) for p in points
                 if p.get(key) and p[key] > 0 and p.get("bytes"))
    if len(pts) < 2:
        return None
    lx = math.log(x)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= lx <= x1 and x1 > x0:
            return math.exp(y0 + (y1 - y0) * (lx - x0) / (x1 - x0))
    return None


def bd(ctx, anchor, test):
    if len(anchor) < 2 or len(test) < 2:
        return None
    a = ",".join("%r:%r" % q for q in anchor)
    t = ",".join("%r:%r" % q for q in test)
    p = subprocess.run([ctx.metrics, "--bd-rate", a, t], capture_output=True, text=True)
    try:
        return json.loads(p.stdout)["bd_rate_percent"]
    except (ValueError, KeyError):
        return None


def analyse(ctx, rows):
    out = []
    for seq in sorted({r["sequence"] for r in rows}, key=natural_key):
        dr = [r for r in rows if r["sequence"] == seq and r["codec"] == "Draco" and r.get("h_mean")]
        d6 = [r for r in dr if r["point"] == "qp6"]
        for codec in ("GIV-128", "GIV-default"):
            gr = [r for r in rows if r["sequence"] == seq and r["codec"] == codec
                  and r.get("h_mean") and r["point"] != "lossless"]
            allg = [r for r in rows if r["sequence"] == seq and r["codec"] == codec]
            res = {"sequence": seq, "giv": codec}
            if not allg:
                continue  # not run (a run cut short)
            if not gr:
                errs = [r["error"] for r in allg if r.get("error")]
                res["refused"] = errs[0] if errs else "no points"
                out.append(res)
                continue
            for key, qual in (("h_mean", lambda r: -20 * math.log10(r["h_mean"])),
                              ("h_max", lambda r: -20 * math.log10(r["h_max"])),
                              ("d2_psnr", lambda r: r["d2_psnr"]),
                              ("d2_psnr_mpeg", lambda r: r["d2_psnr_mpeg"])):
                ok = [r for r in gr if r.get(key) is not None and math.isfinite(r[key])]
                res["bd_" + key] = bd(ctx, [(r["bytes"], qual(r)) for r in dr if
                                            r.get(key) is not None and math.isfinite(r[key])],
                                      [(r["bytes"], qual(r)) for r in ok])
            lo = max(min(r["h_mean"] for r in gr), min(r["h_mean"] for r in dr)) if dr else None
            hi = min(max(r["h_mean"] for r in gr), max(r["h_mean"] for r in dr)) if dr else None
            res["overlap_h_mean"] = "%.4f-%.4f" % (lo, hi) if lo is not None and hi > lo else "none"
            best = min(gr, key=lambda r: r["h_mean"])
            d_at = interp_bytes_at(dr, "h_mean", best["h_mean"])
            res["ratio_at_giv_best_h_mean"] = d_at / best["bytes"] if d_at else None
            res["giv_best_point"] = best["point"]
            fl = [r for r in allg if r["point"] == "lossless" and r.get("h_mean")]
            if fl:
                res["floor_h_mean"], res["floor_h_max"] = fl[0]["h_mean"], fl[0]["h_max"]
            if d6:
                for key in ("h_mean", "h_max"):
                    g = interp_bytes_at(gr, key, d6[0][key])
                    res["draco_qp6_" + key] = d6[0][key]
                    res["draco_qp6_bytes"] = d6[0]["bytes"]
                    res["ratio_at_qp6_" + key] = d6[0]["bytes"] / g if g else None
                    if not g:
                        lo = min(r[key] for r in gr)
                        hi = max(r[key] for r in gr)
                        res["note_" + key] = ("GIV %s range %.4g-%.4g does not reach %.4g" %
                                              (key, lo, hi, d6[0][key]))
            out.append(res)
    return out


def fmt(v, f="%.3g"):
    return "–" if v is None or (isinstance(v, float) and not math.isfinite(v)) else f % v


def write_outputs(ctx, rows, seqs, meta):
    analysis = analyse(ctx, rows)
    with open(os.path.join(ctx.out, "draco_rd.json"), "w") as f:
        json.dump({"meta": meta, "rows": rows, "analysis": analysis,
                   "sequences": [[s, n] for s, n in seqs]}, f, indent=1)
    keys = ["sequence", "codec", "point", "frames", "bytes", "bytes_per_frame", "h_mean", "h_max",
            "mean", "rms", "d1_psnr", "d2_psnr", "d1_psnr_mpeg", "d2_psnr_mpeg", "normal_deg",
            "normal_wrong", "normal_vertex_deg", "normal_vertex_wrong", "tier0_client_bytes",
            "encode_wall_s", "error"]
    with open(os.path.join(ctx.out, "draco_rd.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    ks = sorted({k for a in analysis for k in a}, key=lambda k: (k != "sequence", k != "giv", k))
    with open(os.path.join(ctx.out, "draco_rd_bd.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=ks)
        w.writeheader()
        w.writerows(analysis)
    md = ["# Full-length RD: GIV against Draco (bench/draco_rd.py)", "",
          "frames: %s; samples per surface: %d; %s" % (meta.get("frames_note", "all"),
                                                      meta["samples"], meta.get("date", "")), "",
          "BD-rate of GIV against Draco (negative = GIV needs fewer bytes), and Draco ÷ GIV bytes "
          "at the distance of Draco -qp 6 (mean / max Hausdorff over frames):", "",
          "| sequence | frames | GIV | BD mean H | BD max H | BD D2 (diag) | BD D2 (MPEG) | "
          "mean-H overlap | GIV-128 lossless H mean / max | Draco qp6 mean H | "
          "Draco÷GIV @qp6 mean | Draco÷GIV @qp6 max | Draco÷GIV @GIV's lowest mean H |",
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    nf = dict(seqs)
    for a in analysis:
        if a.get("refused"):
            md.append("| %s | %s | %s | refused: %s | | | | | | | | | |" % (
                a["sequence"], nf.get(a["sequence"], ""), a["giv"], a["refused"][:90]))
            continue
        pct = lambda v: "–" if v is None else "%+.1f%%" % v
        md.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s / %s | %s | %s | %s | %s |" % (
            a["sequence"], nf.get(a["sequence"], ""), a["giv"], pct(a.get("bd_h_mean")),
            pct(a.get("bd_h_max")), pct(a.get("bd_d2_psnr")), pct(a.get("bd_d2_psnr_mpeg")),
            a.get("overlap_h_mean", ""), fmt(a.get("floor_h_mean"), "%.4f"),
            fmt(a.get("floor_h_max"), "%.4f"), fmt(a.get("draco_qp6_h_mean"), "%.4f"), fmt(a.get("ratio_at_qp6_h_mean"), "%.2f"),
            fmt(a.get("ratio_at_qp6_h_max"), "%.2f"),
            fmt(a.get("ratio_at_giv_best_h_mean"), "%.2f") + " (" + a.get("giv_best_point", "") + ")"))
    # Geometric means over the video sequences (not static), where defined.
    for codec in ("GIV-128", "GIV-default"):
        for key in ("ratio_at_qp6_h_mean", "ratio_at_qp6_h_max"):
            v = [a[key] for a in analysis if a["giv"] == codec and not a["sequence"].startswith(
                "static/") and a.get(key)]
            if v:
                md.append("")
                md.append("%s, %s: geometric mean over %d video sequences %.3f" % (
                    codec, key, len(v), math.exp(sum(map(math.log, v)) / len(v))))
    md += ["", "Operating points (bytes for the whole sequence; H = Hausdorff / bbox diagonal, "
           "mean and max over frames; D2 PSNR with peak = diagonal; normals: mean angle / "
           "fraction of area > 90°):", "",
           "| sequence | codec | point | bytes | B/frame | H mean | H max | RMS | D2 PSNR | "
           "D2 PSNR (MPEG peak) | normals |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r.get("error"):
            md.append("| %s | %s | %s | – | – | %s | | | | | |" % (r["sequence"], r["codec"],
                                                                 r["point"], r["error"][:80]))
            continue
        md.append("| %s | %s | %s | %d | %.0f | %.4f | %.4f | %.5f | %.2f | %.2f | %.1f° / %.2f%% |"
                  % (r["sequence"], r["codec"], r["point"], r["bytes"], r["bytes_per_frame"],
                     r["h_mean"], r["h_max"], r["rms"], r["d2_psnr"], r["d2_psnr_mpeg"],
                     r["normal_deg"], 100 * r["normal_wrong"]))
    with open(os.path.join(ctx.out, "draco_rd.md"), "w") as f:
        f.write("\n".join(md) + "\n")
    plot(ctx, rows, seqs)


def plot(ctx, rows, seqs):
    try:
        import matplotlib
    except ImportError:
        log("matplotlib not installed (apt-get install python3-matplotlib): no plots")
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pdir = os.path.join(ctx.out, "plots")
    os.makedirs(pdir, exist_ok=True)
    names = [s for s, _ in seqs]
    styles = {"Draco": ("tab:blue", "^"), "GIV-128": ("tab:orange", "s"),
              "GIV-default": ("tab:red", "o")}
    cols = 4
    nrows = (len(names) + cols - 1) // cols
    for key, label, logx in (("h_mean", "Hausdorff / diagonal, mean over frames", True),
                             ("h_max", "Hausdorff / diagonal, max over frames", True),
                             ("d2_psnr", "D2 PSNR, dB (peak = diagonal)", False)):
        fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.2 * nrows), squeeze=False)
        for ax, seq in zip(axes.flat, names):
            for codec, (color, marker) in styles.items():
                rs = [r for r in rows if r["sequence"] == seq and r["codec"] == codec
                      and r.get(key) is not None and r["point"] != "lossless" and r.get("bytes")
                      and math.isfinite(r[key]) and r[key] > 0]
                rs.sort(key=lambda r: r[key])
                if rs:
                    ax.plot([r[key] for r in rs], [r["bytes_per_frame"] for r in rs],
                            color=color, marker=marker, ms=4, lw=1.2, label=codec)
            fl = [r for r in rows if r["sequence"] == seq and r["codec"] == "GIV-128"
                  and r["point"] == "lossless" and r.get(key)]
            if fl and key != "d2_psnr":
                ax.axvline(fl[0][key], color="tab:orange", ls=":", lw=1, label="GIV-128 lossless")
            if logx:
                ax.set_xscale("log")
            ax.set_yscale("log")
            ax.set_title(seq, fontsize=9)
            ax.grid(True, which="both", alpha=0.3)
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[len(names):]:
            ax.axis("off")
        seen = {}
        for ax in axes.flat:
            for hh, ll in zip(*ax.get_legend_handles_labels()):
                seen.setdefault(ll, hh)
        fig.legend(list(seen.values()), list(seen.keys()), loc="lower right", fontsize=9)
        fig.supxlabel(label)
        fig.supylabel("bytes per frame (log)")
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, "draco_rd_%s.png" % key), dpi=80)
        plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--data", default=os.environ.get("GIV_DATA", os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")))
    ap.add_argument("--samples", type=int, default=10000)
    ap.add_argument("--sequences", default="")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--max-frames", type=int, default=0)
    ap.add_argument("--no-default-tiers", action="store_true")
    ap.add_argument("--analyse-only", action="store_true")
    ap.add_argument("--from-partial", action="store_true",
                    help="write the outputs from OUT/draco_rd.partial.jsonl (a run cut short)")
    a = ap.parse_args()
    ctx = Ctx(a)
    if a.from_partial:
        rows = [json.loads(l) for l in open(os.path.join(ctx.out, "draco_rd.partial.jsonl"))]
        seqs = sequences(a.data, a.sequences, a.max_frames)
        done = {r["sequence"] for r in rows}
        seqs = [(s, len(f)) for s, f in seqs if s in done]
        order = {s: i for i, (s, _) in enumerate(seqs)}
        codec_order = {"GIV-128": 0, "GIV-default": 1, "Draco": 2}
        rows.sort(key=lambda r: (order[r["sequence"]], codec_order[r["codec"]],
                                 natural_key(r["point"])))
        meta = {"samples": a.samples, "frames_note": ("first %d frames of each sequence" %
                                                      a.max_frames) if a.max_frames else "all frames",
                "date": "run cut short; outputs from the partial results",
                "command": " ".join(sys.argv)}
        write_outputs(ctx, rows, seqs, meta)
        return
    if a.analyse_only:
        with open(os.path.join(ctx.out, "draco_rd.json")) as f:
            old = json.load(f)
        write_outputs(ctx, old["rows"], [tuple(s) for s in old["sequences"]], old["meta"])
        return
    if not shutil.which("draco_encoder") or not shutil.which("draco_decoder"):
        sys.exit("draco_rd: draco_encoder/draco_decoder not found: apt-get install draco")
    os.makedirs(ctx.work, exist_ok=True)
    seqs = sequences(a.data, a.sequences, a.max_frames)
    for seq, files in seqs:
        link_frames(files, os.path.join(ctx.work, seq.replace("/", "_"), "ref"))
    tasks = []
    for seq, files in seqs:
        tasks.append((task_giv, (ctx, seq, files, "GIV-128", "lossless",
                                 ["--tiers", "128", "--lossless"])))
        for qp in GIV_QP_128:
            tasks.append((task_giv, (ctx, seq, files, "GIV-128", "qp%d" % qp,
                                     ["--tiers", "128", "--qp", str(qp)])))
        for qp in DRACO_QP:
            tasks.append((task_draco, (ctx, seq, files, qp)))
    if not a.no_default_tiers:
        for seq, files in seqs:
            for qp in GIV_QP_DEFAULT:
                tasks.append((task_giv, (ctx, seq, files, "GIV-default", "qp%d" % qp,
                                         ["--qp", str(qp)])))
    meta = {"samples": a.samples, "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
            "frames_note": ("first %d frames of each sequence" % a.max_frames) if a.max_frames
            else "all frames", "draco_qp": DRACO_QP, "giv_qp_128": GIV_QP_128,
            "giv_qp_default": GIV_QP_DEFAULT, "command": " ".join(sys.argv)}
    rows = []
    part = os.path.join(ctx.out, "draco_rd.partial.jsonl")
    with concurrent.futures.ThreadPoolExecutor(max_workers=max(1, a.jobs)) as ex:
        futs = [ex.submit(fn, *args) for fn, args in tasks]
        for fut in concurrent.futures.as_completed(futs):
            try:
                got = fut.result()
            except Exception as e:  # a failed task is a row with its error, not a lost run
                log("task failed: %r" % e)
                continue
            with LOCK:
                rows += got
                with open(part, "a") as f:
                    for r in got:
                        f.write(json.dumps(r) + "\n")
    order = {s: i for i, (s, _) in enumerate(seqs)}
    codec_order = {"GIV-128": 0, "GIV-default": 1, "Draco": 2}
    rows.sort(key=lambda r: (order[r["sequence"]], codec_order[r["codec"]],
                             natural_key(r["point"])))
    meta["finished"] = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    write_outputs(ctx, rows, [(s, len(f)) for s, f in seqs], meta)
    log("wrote", ctx.out)


if __name__ == "__main__":
    main()
