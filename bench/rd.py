#!/usr/bin/python3
"""Rate-distortion and decode-speed benchmark: GIV against Draco, OpenCTM MG2 and PLY + zstd.

For every sequence under GIV_DATA (every folder of frames, and every mesh in static/ as a one-frame
sequence) the first --frames frames are coded by each codec at several operating points, decoded,
and measured with giv-metrics (area-weighted sampling of both surfaces, point-to-triangle
distances, D1 PSNR; see metrics/mesh_metrics.hpp). Writes into OUT:
  rd.csv          one row per (sequence, codec, operating point)
  speed.csv       decode frames/s per codec and sequence, measured in this run
  bdrate.csv      BD-rate of GIV (each tier) against Draco
  plots/*.png     size vs distortion, one line per codec
  rd.json         everything above, for report.py
Usage: bench/rd.py --build BUILD_DIR --out OUT [--frames 20] [--samples 50000] [--sequences a,b]
"""
import argparse
import csv
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

FPS = 30.0
# qp 8-14 is Draco's useful range; 4-7 are added so that its error reaches GIV's (resampling-bound).
DRACO_QP = [4, 6, 8, 10, 11, 12, 14]
CTM_VPRECREL = [0.03, 0.01, 0.003]
GIV_QP = [12, 20, 32]  # qp 20 also gives the decode-speed file
GIV_TIERS = [256, 128]
GIV_BITS = 10


def natural_key(s):
    return [int(t) if t.isdigit() else t for t in re.split(r"(\d+)", s)]


def run(cmd, **kw):
    """Runs cmd (list) under nice; returns (CompletedProcess, wall seconds)."""
    t0 = time.perf_counter()
    p = subprocess.run(["nice", "-n", "5"] + cmd, capture_output=True, text=True, **kw)
    return p, time.perf_counter() - t0


def log(*a):
    print(*a, file=sys.stderr, flush=True)


class Ctx:
    def __init__(self, args):
        self.args = args
        self.build = os.path.abspath(args.build)
        self.giv = os.path.join(self.build, "tools", "giv")
        self.metrics = os.path.join(self.build, "metrics", "giv-metrics")
        self.bench = os.path.join(self.build, "bench", "giv-bench")
        self.out = os.path.abspath(args.out)
        self.work = os.path.join(self.out, "work")


def sequences(data, frames, only):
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
        seqs.append((name, [os.path.join(path, f) for f in files[:frames]]))
    if only:
        keep = set(only.split(","))
        seqs = [s for s in seqs if s[0] in keep or s[0].split("/")[0] in keep]
    return seqs


def measure(ctx, ref_dir, dec_dir):
    p, _ = run([ctx.metrics, ref_dir, dec_dir, "--samples", str(ctx.args.samples)])
    if p.returncode != 0:
        return None, p.stderr.strip()
    return json.loads(p.stdout)["summary"], ""


def link_frames(files, d):
    os.makedirs(d, exist_ok=True)
    for i, f in enumerate(files):
        dst = os.path.join(d, "frame_%05d.ply" % i)
        if not os.path.exists(dst):
            os.symlink(f, dst)


def row(seq, codec, point, nframes, total_bytes, summary, err="", extra=None):
    r = {"sequence": seq, "codec": codec, "point": point, "frames": nframes,
         "bytes_total": total_bytes,
         "bytes_per_frame": total_bytes / nframes if nframes else None,
         "kbps_30fps": total_bytes * 8 * FPS / 1000.0 / nframes if nframes else None,
         "hausdorff": None, "mean": None, "rms": None, "d1_psnr": None, "error": err}
    if summary:
        r["hausdorff"] = summary["hausdorff_max"]
        r["mean"] = summary["mean"]
        r["rms"] = summary["rms"]
        r["d1_psnr"] = summary["d1_psnr"]
    if extra:
        r.update(extra)
    return r


def giv_points(ctx, seq, files, sdir, ref, speeds):
    rows = []
    nf = len(files)
    extra_args = ["--largest-component"] if ctx.args.largest_component_for and \
        seq in ctx.args.largest_component_for.split(",") else []
    for qp in GIV_QP:
        out = os.path.join(sdir, "giv_qp%d.giv" % qp)
        p, wall = run([ctx.giv, "encode", "-o", out, "--tiers", ",".join(map(str, GIV_TIERS)),
                       "--qp", str(qp), "--bits", str(GIV_BITS), "--fps", "30", ref] + extra_args)
        if p.returncode != 0:
            msg = (p.stderr.strip().splitlines() or ["exit %d" % p.returncode])[-1]
            log("  giv qp%d: FAILED: %s" % (qp, msg))
            for t in GIV_TIERS:
                rows.append(row(seq, "GIV-%d" % t, "qp%d" % qp, nf, 0, None,
                                "encode failed (exit %d): %s" % (p.returncode, msg)))
            continue
        info = json.loads(run([ctx.giv, "info", out, "--json"])[0].stdout or "{}")
        total = os.path.getsize(out)
        tier_bytes = tier_sizes(info, len(GIV_TIERS))
        for ti, t in enumerate(GIV_TIERS):
            dec = os.path.join(sdir, "giv_qp%d_t%d" % (qp, t))
            shutil.rmtree(dec, ignore_errors=True)
            p2, dwall = run([ctx.giv, "decode", out, "-o", dec, "--tier", str(ti)])
            if p2.returncode != 0:
                rows.append(row(seq, "GIV-%d" % t, "qp%d" % qp, nf, 0, None,
                                "decode failed: " + p2.stderr.strip()[-200:]))
                continue
            # Bytes a client of this tier alone downloads: its H.264 bytes plus the shared
            # metadata (file size minus every tier's video).
            if tier_bytes:
                b = total - sum(tier_bytes) + tier_bytes[ti]
            else:
                b = total
            summ, err = measure(ctx, ref, dec)
            ndec = len(os.listdir(dec))
            rows.append(row(seq, "GIV-%d" % t, "qp%d" % qp, nf, b, summ, err,
                            {"file_bytes_all_tiers": total, "decoded_frames": ndec,
                             "decode_wall_s_per_frame": dwall / max(ndec, 1),
                             "encode_wall_s_per_frame_all_tiers": wall / nf}))
            if qp == 20 and t == 128:
                speeds.append(("GIV-128 (libdec+avcodec, in-process)", seq, out, ti))
        log("  giv qp%d: %d B" % (qp, total))
    return rows


def tier_sizes(info, ntiers):
    """Per-tier H.264 byte counts from `giv info --json`, if it reports them."""
    tiers = info.get("tiers") if isinstance(info, dict) else None
    if not isinstance(tiers, list) or len(tiers) != ntiers:
        return None
    out = []
    for t in tiers:
        b = None
        for k in ("bytes", "video_bytes", "h264_bytes"):
            if isinstance(t, dict) and isinstance(t.get(k), (int, float)):
                b = t[k]
                break
        if b is None:
            return None
        out.append(b)
    return out


def draco_points(ctx, seq, files, sdir, ref):
    rows, decode = [], {}
    nf = len(files)
    for qp in DRACO_QP:
        dec = os.path.join(sdir, "draco_qp%d" % qp)
        os.makedirs(dec, exist_ok=True)
        total, ms, wall_sum = 0, 0.0, 0.0
        for i, f in enumerate(files):
            drc = os.path.join(sdir, "d.drc")
            p, _ = run(["draco_encoder", "-i", f, "-o", drc, "-qp", str(qp), "-cl", "7"])
            if p.returncode != 0:
                raise RuntimeError("draco_encoder: " + p.stderr)
            total += os.path.getsize(drc)
            out = os.path.join(dec, "frame_%05d.ply" % i)
            p, wall = run(["draco_decoder", "-i", drc, "-o", out])
            m = re.search(r"\((\d+) ms to decode\)", p.stdout + p.stderr)
            ms += float(m.group(1)) if m else float("nan")
            wall_sum += wall
        summ, err = measure(ctx, ref, dec)
        rows.append(row(seq, "Draco", "qp%d" % qp, nf, total, summ, err,
                        {"decode_ms_per_frame_reported": ms / nf,
                         "decode_wall_s_per_frame": wall_sum / nf}))
        decode[qp] = (ms / nf, wall_sum / nf)
    return rows, decode


def ctm_points(ctx, seq, files, sdir, ref):
    rows = []
    nf = len(files)
    for prec in CTM_VPRECREL:
        dec = os.path.join(sdir, "ctm_%g" % prec)
        os.makedirs(dec, exist_ok=True)
        total, wall_sum = 0, 0.0
        ok = True
        for i, f in enumerate(files):
            ctm = os.path.join(sdir, "c.ctm")
            p, _ = run(["ctmconv", f, ctm, "--method", "MG2", "--vprecrel", str(prec),
                        "--no-normals", "--level", "9"])
            if p.returncode != 0:
                ok = False
                break
            total += os.path.getsize(ctm)
            p, wall = run(["ctmconv", ctm, os.path.join(dec, "frame_%05d.ply" % i)])
            wall_sum += wall
        summ, err = measure(ctx, ref, dec) if ok else (None, "ctmconv failed")
        rows.append(row(seq, "OpenCTM-MG2", "vprecrel%g" % prec, nf, total, summ, err,
                        {"decode_wall_s_per_frame": wall_sum / nf}))
    return rows


def zstd_point(ctx, seq, files, sdir):
    total, wall_sum = 0, 0.0
    for f in files:
        z = os.path.join(sdir, "z.zst")
        run(["zstd", "-19", "-q", "-f", f, "-o", z])
        total += os.path.getsize(z)
        _, wall = run(["zstd", "-d", "-q", "-f", z, "-o", os.path.join(sdir, "z.ply")])
        wall_sum += wall
    nf = len(files)
    r = row(seq, "PLY+zstd", "zstd-19", nf, total, None, "",
            {"decode_wall_s_per_frame": wall_sum / nf})
    r.update({"hausdorff": 0.0, "mean": 0.0, "rms": 0.0, "d1_psnr": float("inf")})
    return r


def giv_decode_speed(ctx, out_giv, tier):
    p, _ = run([ctx.bench, "decode", out_giv, "--tier", str(tier), "--repeat", "3"])
    try:
        return json.loads(p.stdout)
    except ValueError:
        return {"ok": False}


def interp_loglog(xs, ys, x):
    """Piecewise-linear interpolation of log y against log x; None outside the range."""
    pts = sorted((math.log(a), math.log(b)) for a, b in zip(xs, ys) if a and b and a > 0 and b > 0)
    if len(pts) < 2:
        return None
    lx = math.log(x)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if x0 <= lx <= x1 and x1 > x0:
            return math.exp(y0 + (y1 - y0) * (lx - x0) / (x1 - x0))
    return None


def bd_rate(ctx, anchor, test):
    if len(anchor) < 2 or len(test) < 2:
        return None
    a = ",".join("%r:%r" % p for p in anchor)
    t = ",".join("%r:%r" % p for p in test)
    p, _ = run([ctx.metrics, "--bd-rate", a, t])
    try:
        return json.loads(p.stdout)["bd_rate_percent"]
    except (ValueError, KeyError):
        return None


def analyse(ctx, rows):
    """BD-rates and size ratios at equal RMS of each GIV tier against Draco, per sequence."""
    out = []
    for seq in sorted({r["sequence"] for r in rows}):
        dr = [r for r in rows if r["sequence"] == seq and r["codec"] == "Draco" and r["rms"]]
        for name in ["GIV-%d%s" % (t, sfx) for sfx in ("", "-largest-component") for t in GIV_TIERS]:
            gr = [r for r in rows if r["sequence"] == seq and r["codec"] == name and r["rms"]]
            if name.endswith("-largest-component") and not gr:
                continue
            res = {"sequence": seq, "giv": name, "bd_rate_d1_psnr": None,
                   "bd_rate_rms_psnr": None, "size_ratio_equal_rms": None, "ratio_points": 0}
            if gr and dr:
                res["bd_rate_d1_psnr"] = bd_rate(
                    ctx, [(r["bytes_per_frame"], r["d1_psnr"]) for r in dr],
                    [(r["bytes_per_frame"], r["d1_psnr"]) for r in gr])
                res["bd_rate_rms_psnr"] = bd_rate(
                    ctx, [(r["bytes_per_frame"], -20 * math.log10(r["rms"])) for r in dr],
                    [(r["bytes_per_frame"], -20 * math.log10(r["rms"])) for r in gr])
                ratios = []
                for g in gr:
                    d = interp_loglog([r["rms"] for r in dr], [r["bytes_per_frame"] for r in dr],
                                      g["rms"])
                    if d:
                        ratios.append(g["bytes_per_frame"] / d)
                if ratios:
                    res["size_ratio_equal_rms"] = math.exp(sum(map(math.log, ratios)) / len(ratios))
                    res["ratio_points"] = len(ratios)
                else:
                    # No overlap in RMS: say on which side GIV lies.
                    gmin = min(r["rms"] for r in gr)
                    dmax = max(r["rms"] for r in dr)
                    res["note"] = ("GIV RMS never reaches Draco's range (best GIV %.3g vs worst "
                                   "Draco %.3g)" % (gmin, dmax)) if gmin > dmax else "no overlap"
            out.append(res)
    return out


def plot(ctx, rows, seqs):
    try:
        import matplotlib
    except ImportError:  # plots are optional: the CSV/JSON outputs are complete without them
        log("[rd] matplotlib not installed (python3-matplotlib): no plots")
        return
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    pdir = os.path.join(ctx.out, "plots")
    os.makedirs(pdir, exist_ok=True)
    styles = {"GIV-256": ("tab:red", "o"), "GIV-128": ("tab:orange", "s"),
              "GIV-256-largest-component": ("tab:purple", "o"),
              "GIV-128-largest-component": ("tab:pink", "s"),
              "Draco": ("tab:blue", "^"), "OpenCTM-MG2": ("tab:green", "v"),
              "PLY+zstd": ("tab:gray", None)}
    names = [s for s, _ in seqs]
    cols = 4
    nrows = (len(names) + cols - 1) // cols
    for metric, label, fname in (("rms", "RMS surface distance / bbox diagonal", "rd_rms"),
                                 ("d1_psnr", "D1 PSNR (dB, peak = bbox diagonal)", "rd_d1psnr")):
        fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.3 * nrows), squeeze=False)
        for ax, seq in zip(axes.flat, names):
            for codec, (color, marker) in styles.items():
                rs = [r for r in rows if r["sequence"] == seq and r["codec"] == codec and r["bytes_total"]]
                if codec == "PLY+zstd":
                    for r in rs:
                        ax.axhline(r["kbps_30fps"], color=color, ls="--", lw=1, label="PLY+zstd (lossless)")
                    continue
                rs = [r for r in rs if r[metric] is not None and math.isfinite(r[metric]) and r[metric] > 0]
                rs.sort(key=lambda r: r[metric])
                if rs:
                    ax.plot([r[metric] for r in rs], [r["kbps_30fps"] for r in rs], color=color,
                            marker=marker, ms=4, lw=1.3, label=codec)
            if metric == "rms":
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
        fig.supylabel("kbit/s at 30 frames/s (log)")
        fig.tight_layout()
        fig.savefig(os.path.join(pdir, fname + ".png"), dpi=90)
        plt.close(fig)
    # Decode speed bar chart.
    return pdir


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--data", default=os.environ.get("GIV_DATA", os.path.join(
        os.path.dirname(os.path.abspath(__file__)), "..", "..", "shared", "data")))
    ap.add_argument("--frames", type=int, default=20)
    ap.add_argument("--samples", type=int, default=50000)
    ap.add_argument("--sequences", default="")
    ap.add_argument("--largest-component-for", default="",
                    help="sequences encoded with --largest-component (others fail honestly)")
    ap.add_argument("--retry-largest-component", action="store_true",
                    help="when GIV fails on a sequence, also report a --largest-component run")
    ap.add_argument("--analyse-only", action="store_true",
                    help="recompute analysis, CSVs and plots from OUT/rd.json")
    args = ap.parse_args()
    ctx = Ctx(args)
    if args.analyse_only:
        with open(os.path.join(ctx.out, "rd.json")) as fh:
            old = json.load(fh)
        write_outputs(ctx, old["rows"], old["speed"], [tuple(s) for s in old["sequences"]],
                      old["frames"], old["samples"])
        return
    os.makedirs(ctx.work, exist_ok=True)
    seqs = sequences(args.data, args.frames, args.sequences)
    rows, speeds, draco_speed = [], [], {}
    for seq, files in seqs:
        log("[%s] %d frames" % (seq, len(files)))
        sdir = os.path.join(ctx.work, seq.replace("/", "_"))
        ref = os.path.join(sdir, "ref")
        link_frames(files, ref)
        grows = giv_points(ctx, seq, files, sdir, ref, speeds)
        rows += grows
        if args.retry_largest_component and all(r["error"] for r in grows):
            log("  retrying with --largest-component")
            saved = args.largest_component_for
            args.largest_component_for = seq
            lrows = giv_points(ctx, seq, files, sdir, ref, speeds)
            args.largest_component_for = saved
            for r in lrows:
                r["codec"] += "-largest-component"
            rows += lrows
        drows, dspeed = draco_points(ctx, seq, files, sdir, ref)
        rows += drows
        draco_speed[seq] = dspeed
        rows += ctm_points(ctx, seq, files, sdir, ref)
        rows.append(zstd_point(ctx, seq, files, sdir))
        # Keep only what the report needs (decoded PLYs are large).
        for d in os.listdir(sdir):
            p = os.path.join(sdir, d)
            if os.path.isdir(p) and d != "ref":
                shutil.rmtree(p)
    # Decode speed: GIV in-process vs Draco's own decode timer, same frames, same run.
    speed_rows = []
    for label, seq, path, tier in speeds:
        g = giv_decode_speed(ctx, path, tier)
        d_ms, d_wall = draco_speed.get(seq, {}).get(11, (None, None))
        giv_rows = [r for r in rows if r["sequence"] == seq and r["codec"] == "GIV-128" and r["point"] == "qp20"]
        dr = [r for r in rows if r["sequence"] == seq and r["codec"] == "Draco" and r["point"] == "qp11"]
        sr = {"sequence": seq, "giv_fps_inprocess": g.get("fps"),
              "draco_fps_reported": 1000.0 / d_ms if d_ms else None,
              "giv_cli_wall_s_per_frame": giv_rows[0].get("decode_wall_s_per_frame") if giv_rows else None,
              "draco_cli_wall_s_per_frame": dr[0].get("decode_wall_s_per_frame") if dr else None}
        if sr["giv_fps_inprocess"] and sr["draco_fps_reported"]:
            sr["ratio_inprocess"] = sr["giv_fps_inprocess"] / sr["draco_fps_reported"]
        if sr["giv_cli_wall_s_per_frame"] and sr["draco_cli_wall_s_per_frame"]:
            sr["ratio_cli_wall"] = sr["draco_cli_wall_s_per_frame"] / sr["giv_cli_wall_s_per_frame"]
        speed_rows.append(sr)
    write_outputs(ctx, rows, speed_rows, [(s, len(fl)) for s, fl in seqs], args.frames,
                  args.samples)
    log("wrote", ctx.out)


def write_outputs(ctx, rows, speed_rows, seqs, frames, samples):
    analysis = analyse(ctx, rows)
    keys = ["sequence", "codec", "point", "frames", "bytes_total", "bytes_per_frame", "kbps_30fps",
            "hausdorff", "mean", "rms", "d1_psnr", "decode_wall_s_per_frame",
            "decode_ms_per_frame_reported", "file_bytes_all_tiers", "decoded_frames", "error"]
    with open(os.path.join(ctx.out, "rd.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)
    for name, data in (("speed.csv", speed_rows), ("bdrate.csv", analysis)):
        if data:
            ks = sorted({k for d in data for k in d}, key=lambda k: (k != "sequence", k))
            with open(os.path.join(ctx.out, name), "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=ks)
                w.writeheader()
                w.writerows(data)
    with open(os.path.join(ctx.out, "rd.json"), "w") as f:
        json.dump({"frames": frames, "samples": samples, "rows": rows,
                   "speed": speed_rows, "analysis": analysis, "sequences": seqs}, f, indent=1,
                  default=lambda o: None)
    plot(ctx, rows, seqs)


if __name__ == "__main__":
    main()
