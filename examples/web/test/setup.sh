#!/usr/bin/env bash
# Set-up of the browser tests (ctest fixture "browser"):
#  1. puppeteer-core from npm into BUILD/web_npm (never committed; the browser is the system's
#     Chromium, puppeteer-core downloads none);
#  2. the synthetic video the player test plays (giv synth, tiers 64 + 32, 8-frame segments);
#  3. with GIV_DATA: Samba at tier 128 (giv encode --tiers 128), for the real-sequence test.
# Outputs are kept between runs and remade when the giv binary is newer.
# Usage: setup.sh GIV BUILD_DIR SOURCE_DIR
set -euo pipefail
GIV=$1
BUILD=$2
SRC=$3
NPM_DIR=$BUILD/web_npm
DATA_DIR=$BUILD/examples/web/testdata
PUPPETEER=puppeteer-core@24.43.1 # the last line supporting Debian 12's node 18
mkdir -p "$NPM_DIR" "$DATA_DIR/synth" "$DATA_DIR/samba"
rm -f "$DATA_DIR/skip_reason"
if [ ! -f "$NPM_DIR/node_modules/puppeteer-core/package.json" ]; then
  echo "setup: npm install $PUPPETEER into $NPM_DIR"
  if ! (cd "$NPM_DIR" && npm install --no-audit --no-fund --loglevel=error --prefix . "$PUPPETEER"); then
    echo "npm could not install $PUPPETEER (no network?)" > "$DATA_DIR/skip_reason"
    echo "setup: $(cat "$DATA_DIR/skip_reason")"
    exit 0
  fi
fi
synth=$DATA_DIR/synth/synth.giv
if [ ! -f "$synth" ] || [ "$GIV" -nt "$synth" ]; then
  rm -rf "$DATA_DIR/synth/frames"
  "$GIV" synth -o "$DATA_DIR/synth/frames" --frames 32 --genus 0 > /dev/null
  "$GIV" encode -o "$synth.tmp" --tiers 64,32 --gop 8 "$DATA_DIR/synth/frames" > /dev/null
  mv "$synth.tmp" "$synth"
  rm -rf "$DATA_DIR/synth/frames"
fi
DATA=${GIV_DATA:-$SRC/../shared/data}
samba=$DATA_DIR/samba/samba128.giv
if [ -d "$DATA/samba" ]; then
  if [ ! -f "$samba" ] || [ "$GIV" -nt "$samba" ]; then
    echo "setup: encoding $DATA/samba at tier 128"
    "$GIV" encode -o "$samba.tmp" --tiers 128 "$DATA/samba" > /dev/null
    mv "$samba.tmp" "$samba"
  fi
else
  rm -f "$samba"
  echo "setup: no samba data at $DATA/samba (set GIV_DATA): the real-sequence test will skip"
fi
echo "setup: browser tests ready ($DATA_DIR)"
