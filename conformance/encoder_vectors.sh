#!/usr/bin/env bash
# Encoder-made conformance vectors: `giv synth` + `giv encode` with fixed recipes, then described
# (expected hashes) by giv_conformance_gen --describe, which reads the file without libdec.
#   conformance/encoder_vectors.sh GIV_BINARY OUTDIR   (called by conformance/generate.sh)
set -euo pipefail
giv=$1 out=$2
gen=$(dirname "$giv")/../conformance/giv_conformance_gen
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# id | synth options | encode options | description | spec sections
recipes=(
  "enc_performer_g0|--frames 4 --seed 1 --genus 0 --resolution 48|--tiers 64,32 --bits 10 --qp 24 --gop 2 --threads 1|encoder: synthetic performer (genus 0), tiers 64+32 at 10 bits, 2 segments of 2 frames|container.md,layout.md,frame_records.md,reconstruction.md"
  "enc_performer_g1|--frames 3 --seed 2 --genus 1 --resolution 48|--tiers 32 --bits 8 --qp 26 --gop 3 --threads 1|encoder: performer holding a ring (genus 1), tier 32 at 8 bits|layout.md,reconstruction.md"
  "enc_lossless|--frames 2 --seed 3 --genus 0 --resolution 48|--tiers 32 --bits 10 --lossless --gop 2 --threads 1|encoder: lossless geometry images, tier 32 at 10 bits|reconstruction.md"
  "enc_ladder_compat|--frames 4 --seed 5 --genus 0 --resolution 48|--tiers 64,48,32 --profile 444,compat,compat --qp 30,18,18 --gop 2 --threads 1|encoder: ladder of a 4:4:4 10-bit tier and two luma-tiles tiers (8-bit 4:2:0 High profile, x264 veryslow with B-frames), 2 segments|video.md,sequence_header.md"
  "enc_no_temporal|--frames 3 --seed 4 --genus 0 --resolution 48|--tiers 32 --bits 10 --qp 24 --gop 3 --no-temporal --threads 1|encoder: fresh cut and layout every frame (layout changes, a segment per frame)|layout.md,container.md"
)
for r in "${recipes[@]}"; do
  IFS='|' read -r id synth enc desc spec <<<"$r"
  rm -rf "$tmp/m" && mkdir -p "$tmp/m"
  # shellcheck disable=SC2086
  "$giv" synth -o "$tmp/m" $synth >/dev/null 2>&1
  # shellcheck disable=SC2086
  "$giv" encode "$tmp/m" -o "$tmp/$id.giv" $enc >/dev/null 2>&1
  lossless=""
  [[ "$enc" == *--lossless* ]] && lossless=lossless
  "$gen" --describe "$tmp/$id.giv" "$out" "$id" "$desc" "$spec" "giv synth $synth; giv encode $enc" $lossless
done
