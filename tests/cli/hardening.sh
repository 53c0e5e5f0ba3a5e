#!/usr/bin/env bash
# Regression tests of issue 23: the tools never lose a user's file and never crash, on hostile
# files made here by tests/cli/hostile.py from good ones (no opaque blobs).
# Usage: hardening.sh GIV WORK_DIR [GIV_PLAYER]
source "$(dirname "$0")/lib.sh" "$1" "$2"
HOSTILE="python3 $(dirname "$(realpath "$0")")/hostile.py"
PLAYER=${3:+$(realpath "$3")}

"$GIV" synth -o src --frames 15 >/dev/null 2>&1
"$GIV" encode -o good.giv --tiers 48,32,16 --gop 5 src >/dev/null 2>&1
"$GIV" encode -o g32.giv --tiers 32 --gop 5 src >/dev/null 2>&1
"$GIV" encode -o g48.giv --tiers 48 --gop 5 src >/dev/null 2>&1
"$GIV" encode -o g32b8.giv --tiers 32 --bits 8 --gop 5 src >/dev/null 2>&1
check_same() {  # FILE COPY WHAT: FILE is byte-identical to COPY
  if cmp -s "$1" "$2"; then echo "ok: $3"; else
    echo "FAIL: $3 ($1 changed)"
    failures=$((failures + 1))
  fi
}
no_temp_left() {
  local left
  left=$(find . -maxdepth 2 -name '.*.giv.*' | head -3)
  if [ -z "$left" ]; then echo "ok: no temporary file left ($1)"; else
    echo "FAIL: temporary files left after $1: $left"
    failures=$((failures + 1))
  fi
}

# ---- Data loss: a failed, refused or interrupted encode leaves an existing output as it was.
cp good.giv keep.giv && cp good.giv keep.orig
printf 'not a mesh\n' > bad.ply
cp -r src mixed && cp bad.ply mixed/frame_99999.ply
expect 4 "bad.ply" -- "$GIV" encode -o keep.giv bad.ply
check_same keep.giv keep.orig "a bad first input leaves the output"
expect 4 "frame_99999.ply" -- "$GIV" encode -o keep.giv --tiers 16 mixed
check_same keep.giv keep.orig "a bad later input leaves the output"
expect 2 "output 'keep.giv' is also an input" -- "$GIV" encode -o keep.giv src/frame_00000.ply keep.giv
expect 2 "also an input" -- "$GIV" encode -o ./src/../keep.giv keep.giv
check_same keep.giv keep.orig "an output that is an input is refused"
no_temp_left "failed encodes"
# A device or pipe is written as a stream and never removed.
expect 4 "bad.ply" -- "$GIV" encode -o /dev/null bad.ply
[ -c /dev/null ] && echo "ok: /dev/null is still a device" ||
  { echo "FAIL: /dev/null is gone"; failures=$((failures + 1)); }
mkfifo pipe.giv
(cat pipe.giv > piped.giv) &
reader=$!
expect 0 "" -- "$GIV" encode -o pipe.giv --tiers 16 src/frame_0000[0-4].ply
wait $reader
[ -p pipe.giv ] && echo "ok: the fifo stays" || { echo "FAIL: fifo removed"; failures=$((failures + 1)); }
expect 0 "5 frames" -- "$GIV" info piped.giv
# Interrupted: SIGINT and SIGTERM while encoding leave the old output and no temporary file.
for sig in INT TERM; do
  "$GIV" encode -o keep.giv --tiers 64 --preset veryslow src >/dev/null 2>&1 &
  pid=$!
  for _ in $(seq 100); do  # until the temporary file exists (the encode is under way)
    ls .keep.giv.* >/dev/null 2>&1 && break
    sleep 0.05
  done
  sleep 0.3
  kill -s $sig $pid
  rc=0
  wait $pid || rc=$?
  [ "$rc" -ne 0 ] && echo "ok: SIG$sig stopped the encode (status $rc)" ||
    { echo "FAIL: the encode finished before SIG$sig"; failures=$((failures + 1)); }
  check_same keep.giv keep.orig "SIG$sig leaves the output"
  no_temp_left "SIG$sig"
done
# A successful encode replaces the output whole, with the permissions it had.
chmod 640 keep.giv
expect 0 "" -- "$GIV" encode -o keep.giv --tiers 16 src/frame_0000[0-2].ply
[ "$(stat -c %a keep.giv)" = 640 ] && echo "ok: permissions kept" ||
  { echo "FAIL: permissions $(stat -c %a keep.giv)"; failures=$((failures + 1)); }
expect 0 "3 frames" -- "$GIV" info keep.giv

# ---- giv decode: no mixing with an earlier run; a partial decode does not exit 0.
expect 0 "15 frames" -- "$GIV" decode good.giv -o dec --tier 16
expect 3 "15 frame\(s\) of an earlier decode" -- "$GIV" decode good.giv -o dec --tier 16 --frames 0:3
expect 0 "3 frames" -- "$GIV" decode good.giv -o dec --tier 16 --frames 0:3 --force
[ "$(ls dec | wc -l)" = 3 ] && echo "ok: --force left only the new frames" ||
  { echo "FAIL: dec holds $(ls dec | wc -l) files"; failures=$((failures + 1)); }
mkdir other && touch other/notes.txt
expect 3 "notes.txt" -- "$GIV" decode good.giv -o other --force
[ -f other/notes.txt ] && echo "ok: a foreign file is never removed" ||
  { echo "FAIL: notes.txt removed"; failures=$((failures + 1)); }

# ---- Hostile files: libdec's checks and limits, exit 5, bounded memory, no crash.
for c in seqh8 layt_bomb frec_bomb index_entry segment_index flip_tier0 flip_index far_tail; do
  $HOSTILE $c $c.giv good.giv
done
$HOSTILE swap_pictures size.giv g32.giv g48.giv
$HOSTILE swap_pictures depth.giv g32.giv g32b8.giv
$HOSTILE huge_sps huge.giv g32.giv
limited() { (ulimit -v 1500000 && "$@"); }  # 1.5 GB of address space
expect 5 "second SEQH|outside a segment" -- limited "$GIV" verify seqh8.giv
expect 5 "LAYT" -- limited "$GIV" info layt_bomb.giv
expect 5 "LAYT" -- limited "$GIV" verify layt_bomb.giv
expect 5 "FREC" -- limited "$GIV" info frec_bomb.giv
expect 5 "does not match the index" -- "$GIV" verify index_entry.giv
expect 5 "does not match the index" -- "$GIV" info index_entry.giv
expect 5 "segment_index 7" -- "$GIV" info segment_index.giv
expect 5 "does not fit|CORRUPT" -- "$GIV" verify size.giv
expect 5 "does not fit|CORRUPT|picture" -- "$GIV" decode size.giv -o dsize
expect 5 "bit|depth|picture|CORRUPT" -- "$GIV" verify depth.giv
expect 5 "CORRUPT" -- limited "$GIV" verify huge.giv
/usr/bin/time -o huge.mem -f "%M" "$GIV" decode huge.giv -o dhuge >/dev/null 2>&1 || true
mem=$(tail -1 huge.mem)
[ "${mem:-999999}" -lt 400000 ] && echo "ok: a 16240x16240 SPS costs $mem KB" ||
  { echo "FAIL: a 16240x16240 SPS costs ${mem} KB"; failures=$((failures + 1)); }
# info --json on a non-GIV file is a JSON error object.
expect 5 "" -- "$GIV" info --json bad.ply
json_out=$("$GIV" info --json bad.ply 2>/dev/null || true)
python3 -c 'import json,sys; d=json.load(sys.stdin); assert d["error"]' <<<"$json_out" &&
  echo "ok: info --json prints an error object" ||
  { echo "FAIL: info --json on a non-GIV file"; failures=$((failures + 1)); }
# A stream on standard input is read in pieces.
expect 0 "15 frames" -- bash -c "cat good.giv | '$GIV' info -"

# ---- Recovery: damage in tier 0 loses one segment of tier 2, which resumes after it.
expect 5 "resumed at frame 10" -- "$GIV" decode flip_tier0.giv -o rec --tier 16
[ "$(ls rec | wc -l)" = 10 ] && echo "ok: the 10 undamaged frames were written" ||
  { echo "FAIL: rec holds $(ls rec | wc -l) frames"; failures=$((failures + 1)); }
expect 0 "5 frames" -- "$GIV" decode flip_tier0.giv -o rec10 --tier 16 --frames 10:
expect 0 "15 frames" -- "$GIV" decode flip_index.giv -o recidx --tier 16
expect 5 "INDX" -- "$GIV" verify flip_index.giv
expect 5 "TAIL" -- "$GIV" verify far_tail.giv

# ---- Encoder input: absurd coordinates, missing vertices, counts beyond the file.
tet() { printf 'v %s 0 0\nv 0 1 0\nv 0 0 1\nv 1 1 1\nf 1 2 3\nf 1 4 2\nf 2 4 3\nf 1 3 %s\n' "$1" "$2"; }
tet 3e38 4 > huge.obj
tet -3e38 4 > neghuge.obj
tet 1e30 4 > e30.obj
tet nan 4 > nan.obj
tet 0 9 > missing.obj
expect 4 "beyond" -- "$GIV" encode -o x.giv huge.obj
expect 4 "beyond" -- "$GIV" encode -o x.giv neghuge.obj
expect 4 "beyond" -- "$GIV" encode -o x.giv e30.obj
expect 4 "nan.obj:1: .*not a finite number" -- "$GIV" encode -o x.giv nan.obj
expect 4 "missing.obj:8: face names vertex 9, the file has 4" -- "$GIV" encode -o x.giv missing.obj
printf 'ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n' > claims.ply
expect 4 "claims 4000000000 vertex" -- limited "$GIV" encode -o x.giv claims.ply
printf 'OFF\n4000000000 1 0\n0 0 0\n' > claims.off
expect 4 "claims 4000000000 vertices" -- "$GIV" encode -o x.giv claims.off
expect 2 "--tiers: 2560 exceeds 2048" -- "$GIV" encode -o x.giv --tiers 2560 src
expect 2 "not largest first" -- "$GIV" encode -o x.giv --tiers 64,128 src
[ ! -e x.giv ] || { echo "FAIL: a refused encode left x.giv"; failures=$((failures + 1)); }

# ---- Exit statuses as documented.
"$GIV" --help | grep -q "open mesh" && { echo "FAIL: --help lists open meshes as exit 4"; failures=$((failures + 1)); } || echo "ok: --help exit list"
mkdir -p c3 && cp src/frame_0000[0-2].ply c3/
expect 2 "frame count|frames" -- "$GIV" compare src c3

# ---- The player example: unknown options and absent tiers are errors; a TAIL pointing past the
# file is checked before anything is allocated; it resumes after damage.
if [ -n "$PLAYER" ]; then
  expect 2 "unknown option --bogus" -- "$PLAYER" good.giv pl --bogus
  expect 2 "unknown option --bogus" -- "$PLAYER" good.giv pl --tier 16 --bogus 1
  expect 2 "no tier 512" -- "$PLAYER" good.giv pl --tier 512
  expect 2 "needs a number" -- "$PLAYER" good.giv pl --from
  expect 0 "does not fit|player: 15 frames" -- limited "$PLAYER" far_tail.giv pl1 --tier 16
  expect 1 "resumed at byte" -- "$PLAYER" flip_tier0.giv pl2 --tier 16
  [ "$(ls pl2 | wc -l)" = 10 ] && echo "ok: the player wrote the 10 undamaged frames" ||
    { echo "FAIL: pl2 holds $(ls pl2 | wc -l) frames"; failures=$((failures + 1)); }
  expect 0 "player: 5 frames" -- "$PLAYER" flip_tier0.giv pl3 --tier 16 --from 10
fi
finish
