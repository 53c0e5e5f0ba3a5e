#!/usr/bin/env bash
# The main job on the built-in default: synthesize a 3D video (an animated performer polygonized
# independently every frame), encode it with three resolution tiers, verify it, decode every tier,
# and report sizes, compression ratio against the raw meshes (binary PLY) and the distortion.
# Environment: GIV_DEMO_FRAMES (default 60), GIV_DEMO_GENUS (0), GIV_DEMO_DIR (out/demo).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
GIV=${GIV_BUILD_DIR:-build}/tools/giv
OUT=${GIV_DEMO_DIR:-out/demo}
FRAMES=${GIV_DEMO_FRAMES:-60}
GENUS=${GIV_DEMO_GENUS:-0}
TIERS=256,128,64
rm -rf "$OUT"
mkdir -p "$OUT"

echo
echo "== 1. synthesize $FRAMES frames (genus $GENUS) =="
"$GIV" synth -o "$OUT/frames" --frames "$FRAMES" --genus "$GENUS"
echo
echo "== 2. encode with tiers $TIERS =="
"$GIV" encode -o "$OUT/demo.giv" --tiers "$TIERS" "$OUT/frames"
echo
echo "== 3. inspect =="
"$GIV" info "$OUT/demo.giv"
"$GIV" info "$OUT/demo.giv" --json > "$OUT/info.json"
echo
echo "== 4. verify (CRCs, every frame of every tier decoded, watertightness) =="
"$GIV" verify "$OUT/demo.giv"
echo
echo "== 5. decode every tier and measure the distortion against the source frames =="
for t in ${TIERS//,/ }; do
  "$GIV" decode "$OUT/demo.giv" -o "$OUT/decoded_$t" --tier "$t"
  "$GIV" compare "$OUT/frames" "$OUT/decoded_$t" --json > "$OUT/compare_$t.json"
done

echo
echo "== Summary =="
python3 - "$OUT" "$TIERS" <<'PY'
import json, os, sys
out, tiers = sys.argv[1], [int(t) for t in sys.argv[2].split(",")]
info = json.load(open(os.path.join(out, "info.json")))
frames_dir = os.path.join(out, "frames")
raw = sum(os.path.getsize(os.path.join(frames_dir, f)) for f in os.listdir(frames_dir))
giv = info["bytes"]
meta = giv - sum(t["bytes"] for t in info["tiers"])
fps = info["fps"] or 30
secs = info["frames"] / fps
print(f"frames: {info['frames']} ({secs:.1f} s at {fps:g} fps)")
print(f"raw meshes (binary PLY, float32): {raw:,} bytes ({raw / info['frames'] / 1e3:.0f} KB/frame)")
print(f"GIV file, all {len(tiers)} tiers:  {giv:,} bytes -> compression ratio {raw / giv:.1f}:1, "
      f"{giv * 8 / secs / 1e3:.0f} kbit/s")
print()
print("tier  grid      bytes (video+meta)  ratio vs raw  kbit/s   RMS error       Hausdorff (mean, max)")
for t in info["tiers"]:
    c = json.load(open(os.path.join(out, f"compare_{t['size']}.json")))
    alone = t["bytes"] + meta  # what a client streaming only this tier downloads (upper bound)
    print(f"{t['index']:>4}  {t['size']:>3}x{t['size']:<3}  {alone:>12,}        {raw / alone:>7.1f}:1  "
          f"{alone * 8 / secs / 1e3:>7.0f}   {100 * c['rms_relative']:.4f}% diag  "
          f"{100 * c['hausdorff_relative_mean']:.3f}%, {100 * c['hausdorff_relative']:.3f}% diag")
print()
print("Distortion (giv compare): point-to-surface distances measured both ways from 20,000 area samples")
print("and every vertex of each surface; Hausdorff per frame, mean and max over frames; relative to the")
print(f"bounding-box diagonal (about {c['bbox_diagonal']:.2f} m). The decoded meshes are the geometry-image")
print("resamplings.")
PY
echo
echo "demo: done. Files in $OUT/ (frames/, demo.giv, decoded_*/)."
