#!/usr/bin/python3
"""Writes OUT/report.md from what bench/run.sh left in OUT (machine.txt, paper.json, rd.json,
gbench_*.json, meshlab_check.json). Every figure is read from those files; none is typed in.
Usage: bench/report.py OUT
"""
import json
import math
import os
import statistics
import sys


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, ValueError):
        return None


def f(v, fmt="%.3g"):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "–"
    return fmt % v


def geomean(xs):
    xs = [x for x in xs if x and x > 0]
    return math.exp(sum(map(math.log, xs)) / len(xs)) if xs else None


def paper_section(p, out):
    if not p:
        out.append("_Paper tables not run._\n")
        return
    P = p["paper"]
    q = p["qp_table"]
    out.append("Full sequences (175 frames), one 128x128 tier, 10-bit, qp %d for the table "
               "(the sweep below gives every qp on Samba). Hausdorff: symmetric, relative to the "
               "original's bbox diagonal, mean over frames (max in brackets), giv-metrics with %d "
               "samples per surface. Temporal MSE: mean over frames of the MSE between consecutive "
               "tier-0 geometry images, per coordinate, in 8-bit pixel units (step = bbox side / "
               "255; FrameStats.temporal_mse_8bit).\n" % (q, p["samples"]))
    out.append("| sequence | mode | size KB | paper KB (Samba) | Hausdorff / diag | paper (Samba) | temporal MSE (8-bit), mean (median) | paper | layouts | encode fps (wall / per CPU-s) | peak RSS enc / dec MB |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|")
    paper_mse = {("samba-fixed1000", "temporal"): P["temporal_mse_fixed"],
                 ("samba-mixed", "temporal"): P["temporal_mse_mixed"],
                 ("samba-fixed1000", "baseline"): P["temporal_mse_gis"]}
    for r in p["runs"]:
        if r["qp"] != q:
            continue
        key = (r["sequence"], r["mode"])
        pk = P["size_kb"] if r["mode"] == "temporal" else None
        ph = P["hausdorff"] if r["mode"] == "temporal" else None
        if not r["ok"]:
            out.append("| %s | %s | FAILED: %s | | | | | | | | |" % (r["sequence"], r["mode"], r["error"][:120]))
            continue
        out.append("| %s | %s | %s | %s | %s (%s) | %s | %s (%s) | %s | %s | %s / %s | %s / %s |" % (
            r["sequence"], r["mode"], f(r["size_kb"], "%.1f"), f(pk, "%.1f"),
            f(r.get("hausdorff_mean"), "%.4f"), f(r.get("hausdorff_max"), "%.4f"), f(ph, "%.4f"),
            f(r["temporal_mse_8bit"], "%.4g"), f(r.get("temporal_mse_8bit_median"), "%.3g"), f(paper_mse.get(key), "%d"), r.get("new_layouts"),
            f(r["encode_fps_wall"], "%.2f"), f(r["encode_fps_cpu"], "%.2f"),
            f(r.get("encode_peak_rss_mb"), "%.0f"), f(r.get("decode_peak_rss_mb"), "%.0f")))
    out.append("\nThe paper's temporal MSE values (2886 / 3282 / 35302) are in an unstated unit "
               "(METHOD.md §8); compare the ratios (temporal ÷ baseline, mixed ÷ fixed), not the "
               "absolute values. The paper's GIS figure is a different method, listed beside our "
               "--no-temporal baseline for orientation only.\n")
    out.append("qp sweep on Samba (temporal):\n")
    out.append("| qp | size KB | Hausdorff / diag (mean / max) | RMS / diag | D1 PSNR dB | temporal MSE |")
    out.append("|---|---|---|---|---|---|")
    for r in p["runs"]:
        if r["sequence"] == "samba" and r["mode"] == "temporal" and r["ok"]:
            out.append("| %d | %s | %s / %s | %s | %s | %s |" % (
                r["qp"], f(r["size_kb"], "%.1f"), f(r.get("hausdorff_mean"), "%.4f"),
                f(r.get("hausdorff_max"), "%.4f"), f(r.get("rms"), "%.3g"), f(r.get("d1_psnr"), "%.1f"),
                f(r["temporal_mse_8bit"], "%.4g")))
    c = p["checks"]
    out.append("\n**Targets (issue 3)**\n")
    s = c["size_and_hausdorff"]
    if s.get("lowest_qp_within_size"):
        out.append("- Lowest swept qp within %g KB: qp %s, %s KB, Hausdorff %s" % (
            87, s["lowest_qp_within_size"], f(s["lowest_qp_within_size_kb"], "%.1f"),
            f(s["lowest_qp_within_size_hausdorff"], "%.4f")))
    out.append("- Size and error: %s → qp %s gives %s KB at Hausdorff %s (mean; max %s); qps meeting "
               "both: %s → **%s**" % (s["target"], s["qp"], f(s["size_kb"], "%.1f"),
                                      f(s["hausdorff_mean"], "%.4f"), f(s["hausdorff_max"], "%.4f"),
                                      s["met_by_qps"] or "none", "PASS" if s["pass"] else "FAIL"))
    for seq, t in c["temporal_mse_tenth_of_baseline"].items():
        tm_, bm_ = t.get("temporal_median"), t.get("baseline_median")
        med = ""
        if tm_ is not None and bm_:
            med = "; by medians %.3g vs %.3g (ratio %.3f) → %s" % (
                tm_, bm_, tm_ / bm_, "PASS" if tm_ <= bm_ / 10 else "FAIL")
        out.append("- Temporal MSE ≤ 1/10 of baseline, %s: mean %.4g vs %.4g (ratio %.3f) → **%s**%s" % (
            seq, t["temporal"], t["baseline"], t["ratio"], "PASS" if t["pass"] else "FAIL", med))
    if "mixed_vs_fixed" in c and "mixed_kb" in c["mixed_vs_fixed"]:  # older files compared MSE only
        m = c["mixed_vs_fixed"]
        tmed = c["temporal_mse_tenth_of_baseline"]
        fm = tmed.get("samba-fixed1000", {}).get("temporal_median")
        mm = tmed.get("samba-mixed", {}).get("temporal_median")
        extra = ""
        if m.get("mse_ratio"):
            extra = "; temporal MSE %.4g vs %.4g (ratio %.2f)" % (m["mixed_mse"], m["fixed_mse"],
                                                                 m["mse_ratio"])
            if fm and mm:
                extra += ", by medians %.3g vs %.3g (ratio %.2f)" % (mm, fm, mm / fm)
        out.append("- Mixed file ≤ 1.2 × fixed file: %.1f KB vs %.1f KB (ratio %.3f) → **%s**%s" % (
            m["mixed_kb"], m["fixed_kb"], m["ratio"], "PASS" if m["pass"] else "FAIL", extra))
    e = c["encode_fps"]
    out.append("- Encoding %s: %s frames/s wall clock on the shared machine, %s frames per CPU "
               "second (user+sys of both encoder threads) → wall **%s**, per-CPU-second **%s**" % (
                   e["target"], f(e["fps_wall"], "%.2f"), f(e["fps_cpu"], "%.2f"),
                   "PASS" if e["pass_wall"] else "FAIL", "PASS" if e["pass_cpu"] else "FAIL"))
    out.append("")


def rd_section(rd, out):
    if not rd:
        out.append("_RD sweep not run._\n")
        return {}
    rows = rd["rows"]
    out.append("First %d frames of each sequence (static meshes: 1 frame), %d samples per surface. "
               "GIV: one file per qp with tiers 256,128 (10-bit, gop 30); the rate of a tier is its "
               "H.264 bytes plus all metadata (what a client of that tier downloads). Draco: "
               "`draco_encoder -qp Q -cl 7` per frame. OpenCTM: `ctmconv --method MG2 --vprecrel P "
               "--level 9`. PLY+zstd: the binary PLY at `zstd -19` (lossless). Distances are "
               "symmetric (max of both directions), relative to the original's bbox diagonal; "
               "D1 PSNR uses peak = that diagonal.\n" % (rd["frames"], rd["samples"]))
    out.append("![RD, RMS](plots/rd_rms.png)\n")
    out.append("![RD, D1 PSNR](plots/rd_d1psnr.png)\n")
    seqs = [s for s, _ in rd["sequences"]]
    an = {(a["sequence"], a["giv"]): a for a in rd["analysis"]}
    out.append("**GIV against Draco** (BD-rate: PCHIP, over the overlapping quality range; negative = "
               "GIV smaller. Size ratio: GIV bytes ÷ Draco bytes at GIV's RMS, Draco interpolated "
               "log-log, geometric mean over GIV's points inside Draco's range.)\n")
    out.append("| sequence | frames | GIV-256 BD-rate (D1) | GIV-256 BD-rate (RMS-PSNR) | GIV-256 size ÷ Draco @ equal RMS | GIV-128 BD-rate (D1) | GIV-128 size ÷ Draco @ equal RMS | note |")
    out.append("|---|---|---|---|---|---|---|---|")
    ratios = {"GIV-256": [], "GIV-128": []}
    for seq, n in rd["sequences"]:
        a2, a1 = an.get((seq, "GIV-256"), {}), an.get((seq, "GIV-128"), {})
        errs = sorted({r["error"].split(": ", 1)[-1].split("ply): ")[-1].split("ply: ")[-1] for r in rows if r["sequence"] == seq and r["codec"].startswith("GIV") and r["error"]})
        note = "; ".join(e[:110] for e in errs)
        notes = [a.get("note") for a in (a2, a1) if a.get("note")]
        for k in ("GIV-256-largest-component", "GIV-128-largest-component"):
            lc = an.get((seq, k))
            if lc:
                notes.append("%s: %s" % (k, lc.get("note") or "size ratio %s" % f(lc.get("size_ratio_equal_rms"), "%.2f")))
        if notes:
            note = (note + "; " if note else "") + "; ".join(notes)
        out.append("| %s | %d | %s | %s | %s | %s | %s | %s |" % (
            seq, n, f(a2.get("bd_rate_d1_psnr"), "%+.1f%%"), f(a2.get("bd_rate_rms_psnr"), "%+.1f%%"),
            f(a2.get("size_ratio_equal_rms"), "%.2f"), f(a1.get("bd_rate_d1_psnr"), "%+.1f%%"),
            f(a1.get("size_ratio_equal_rms"), "%.2f"), note.replace("|", "/")))
        for k, a in (("GIV-256", a2), ("GIV-128", a1)):
            if a.get("size_ratio_equal_rms"):
                ratios[k].append(a["size_ratio_equal_rms"])
    out.append("")
    out.append("Per operating point (bytes per frame, kbit/s at 30 fps, distortion):\n")
    out.append("| sequence | codec | point | B/frame | kbit/s | Hausdorff | mean | RMS | D1 PSNR | decode s/frame (CLI wall) |")
    out.append("|---|---|---|---|---|---|---|---|---|---|")
    for seq in seqs:
        for r in rows:
            if r["sequence"] != seq:
                continue
            if r["error"] and not r["bytes_total"]:
                out.append("| %s | %s | %s | failed: %s | | | | | | |" % (seq, r["codec"], r["point"], r["error"][:100].replace("|", "/")))
                continue
            out.append("| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                seq, r["codec"], r["point"], f(r["bytes_per_frame"], "%.0f"), f(r["kbps_30fps"], "%.1f"),
                f(r["hausdorff"], "%.2e"), f(r["mean"], "%.2e"), f(r["rms"], "%.2e"),
                f(r["d1_psnr"], "%.1f") if r["codec"] != "PLY+zstd" else "lossless",
                f(r.get("decode_wall_s_per_frame"), "%.4f")))
    out.append("")
    return ratios


def speed_section(rd, out):
    sp = rd.get("speed") if rd else None
    if not sp:
        out.append("_No decode-speed rows._\n")
        return []
    out.append("Same frames, same run: GIV = `giv-bench decode` (libdec + libavcodec adapter, "
               "reconstruction included, in memory, best of 3) on the GIV-128 qp20 file; Draco = the "
               "decode time `draco_decoder` itself reports (excludes its file I/O), qp 11, summed over "
               "frames. CLI wall = whole process per frame including PLY writing (`giv decode` for the "
               "sequence ÷ frames; `draco_decoder` once per frame).\n")
    out.append("| sequence | GIV fps (in-process) | Draco fps (own timer) | ratio GIV ÷ Draco | GIV CLI s/frame | Draco CLI s/frame | ratio (CLI wall) |")
    out.append("|---|---|---|---|---|---|---|")
    ratios = []
    for s in sp:
        out.append("| %s | %s | %s | %s | %s | %s | %s |" % (
            s["sequence"], f(s.get("giv_fps_inprocess"), "%.0f"), f(s.get("draco_fps_reported"), "%.0f"),
            f(s.get("ratio_inprocess"), "%.1f"), f(s.get("giv_cli_wall_s_per_frame"), "%.4f"),
            f(s.get("draco_cli_wall_s_per_frame"), "%.4f"), f(s.get("ratio_cli_wall"), "%.1f")))
        if s.get("ratio_inprocess"):
            ratios.append(s["ratio_inprocess"])
    out.append("\nDraco's own timer has 1 ms resolution: for small meshes it reports 0–2 ms, so "
               "those ratios are coarse (a 0 ms report gives no ratio).\n")
    return ratios


def gbench_section(outdir, out):
    rows = []
    for name in ("bench_metadata", "bench_encoder_stages", "bench_reconstruct", "bench_zstd"):
        j = load(os.path.join(outdir, "gbench_%s.json" % name))
        if not j:
            out.append("- %s: not run or failed (see gbench_%s.txt)" % (name, name))
            continue
        for b in j.get("benchmarks", []):
            if b.get("aggregate_name") not in (None, "median"):
                continue
            extra = []
            for k in ("items_per_second", "bytes_per_second", "frames_per_s", "frames/s", "vertices/s",
                      "bytes_per_frame", "segments", "access_units"):
                if k in b:
                    v = b[k]
                    extra.append("%s %s" % (k.replace("_per_second", "/s"), f(v, "%.4g")))
            if b.get("error_occurred"):
                extra.append("skipped: " + b.get("error_message", ""))
            rows.append("| %s | %s | %s %s | %s |" % (name, b["name"].replace("_median", ""),
                                                      f(b.get("real_time"), "%.4g"), b.get("time_unit", ""),
                                                      ", ".join(extra)))
    if rows:
        out.append("| program | benchmark | real time (median of 3) | throughput |")
        out.append("|---|---|---|---|")
        out += rows
    out.append("")


def meshlab_section(m, out):
    if not m:
        out.append("_MeshLab cross-check not run._\n")
        return None
    out.append("Both tools: %d face samples + every vertex, both directions, absolute units. "
               "giv-metrics samples are stratified per triangle; MeshLab's are its own "
               "(Montecarlo/stratified per its defaults).\n" % m["samples"])
    out.append("| pair | Hausdorff ours | Hausdorff MeshLab | diff | RMS ours | RMS MeshLab | diff |")
    out.append("|---|---|---|---|---|---|---|")
    diffs = []
    for r in m["rows"]:
        ho = max(r["ours_hausdorff_ab"], r["ours_hausdorff_ba"])
        hm = max(r["meshlab_hausdorff_ab"] or 0, r["meshlab_hausdorff_ba"] or 0)
        ro = max(r["ours_rms_ab"], r["ours_rms_ba"])
        rm = max(r["meshlab_rms_ab"] or 0, r["meshlab_rms_ba"] or 0)
        out.append("| %s | %.4g | %.4g | %s | %.4g | %.4g | %s |" % (
            r["pair"], ho, hm, f(r.get("hausdorff_rel_diff", None) and 100 * r["hausdorff_rel_diff"], "%+.1f%%"),
            ro, rm, f(r.get("rms_rel_diff", None) and 100 * r["rms_rel_diff"], "%+.1f%%")))
        if r.get("hausdorff_rel_diff") is not None:
            diffs.append(abs(r["hausdorff_rel_diff"]))
    out.append("")
    return max(diffs) if diffs else None


def main():
    outdir = sys.argv[1]
    out = ["# GIV benchmark report\n"]
    try:
        with open(os.path.join(outdir, "machine.txt")) as fh:
            out.append("```\n" + fh.read().strip() + "\n```\n")
    except OSError:
        pass
    paper = load(os.path.join(outdir, "paper.json"))
    rd = load(os.path.join(outdir, "rd.json"))
    ml = load(os.path.join(outdir, "meshlab_check.json"))
    body = []
    body.append("## 1. Seed paper's Samba tables\n")
    paper_section(paper, body)
    body.append("## 2. Rate–distortion against Draco, OpenCTM MG2, PLY+zstd\n")
    size_ratios = rd_section(rd, body)
    body.append("## 3. Decode speed\n")
    speed_ratios = speed_section(rd, body)
    body.append("## 4. Google Benchmark\n")
    gbench_section(outdir, body)
    body.append("## 5. MeshLab cross-check of the metric\n")
    ml_max = meshlab_section(ml, body)
    head = ["## Headline\n"]
    for k, v in (size_ratios or {}).items():
        if v:
            head.append("- %s size ÷ Draco size at equal RMS distance: geometric mean %.2f over %d "
                        "sequences (median %.2f, range %.2f–%.2f)" % (
                            k, geomean(v), len(v), statistics.median(v), min(v), max(v)))
    if speed_ratios:
        head.append("- GIV decode speed ÷ Draco's (in-process, same frames, same run): geometric "
                    "mean %.1f× over %d sequences (range %.1f–%.1f)" % (
                        geomean(speed_ratios), len(speed_ratios), min(speed_ratios), max(speed_ratios)))
    if ml_max is not None:
        head.append("- Hausdorff vs MeshLab: largest relative difference %.1f%%" % (100 * ml_max))
    head.append("")
    out += head + body
    with open(os.path.join(outdir, "report.md"), "w") as fh:
        fh.write("\n".join(out) + "\n")
    print(os.path.join(outdir, "report.md"))


if __name__ == "__main__":
    main()
