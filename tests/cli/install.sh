#!/usr/bin/env bash
# The installed package as a player's or a capture pipeline's build sees it: `cmake --install` into
# a prefix, then a project outside the tree finds the decoder with find_package(giv) (static
# library) and with pkg-config (shared library), both builds walk a file's access units, and the
# encoder component (find_package(giv COMPONENTS enc)) builds the capture example.
# Usage: install.sh GIV WORK_DIR BUILD_DIR SOURCE_DIR [CAPTURE_ENCODER_SOURCE]
source "$(dirname "$0")/lib.sh" "$1" "$2"
BUILD=$(realpath "$3")
SRC=$(realpath "$4")
CAPTURE_ENCODER=${5:-}
cmake --install "$BUILD" --prefix "$PWD/prefix" > install.log
[ -f prefix/include/giv/giv_dec.h ] || { echo "FAIL: giv_dec.h not installed"; exit 1; }
"$GIV" synth -o src --frames 6 --seed 2 > /dev/null
"$GIV" encode -o v.giv --tiers 32,16 --gop 3 src > /dev/null
want="frames=6 tiers=2 units=6 idr=2"

cmake -S "$SRC/tests/install" -B consumer -DCMAKE_PREFIX_PATH="$PWD/prefix" > consumer.log
cmake --build consumer > consumer-build.log
got=$(consumer/count_units v.giv)
[ "$got" = "$want" ] || { echo "FAIL: find_package build printed '$got', want '$want'"; exit 1; }

libdir=$(realpath "$(dirname "$(find prefix -name giv_dec.pc | head -1)")/..")
export PKG_CONFIG_PATH="$libdir/pkgconfig"
cc "$SRC/tests/install/count_units.c" -o count_pc $(pkg-config --cflags --libs giv_dec)
export LD_LIBRARY_PATH="$libdir"
got=$(./count_pc v.giv)
[ "$got" = "$want" ] || { echo "FAIL: pkg-config build printed '$got', want '$want'"; exit 1; }
expect 1 "cannot open" -- ./count_pc missing.giv

# The encoder component, when it was built: the capture example linked against the installed
# giv::enc writes a file that the installed decoder walks.
if [ -n "${CAPTURE_ENCODER:-}" ]; then
  unset LD_LIBRARY_PATH
  cmake -S "$SRC/tests/install" -B consumer-enc -DCMAKE_PREFIX_PATH="$PWD/prefix" \
    -DCAPTURE_ENCODER="$CAPTURE_ENCODER" > consumer-enc.log
  cmake --build consumer-enc > consumer-enc-build.log
  consumer-enc/capture_encoder cap.giv --frames 5 > cap.txt
  got=$(consumer-enc/count_units cap.giv)
  # (an IDR at every segment start: the capture's feature count changes, so 1 or more)
  [[ "$got" == "frames=5 tiers=2 units=5 idr="[1-5] ]] ||
    { echo "FAIL: installed encoder's file: '$got'"; exit 1; }
fi
# The player example built against the installed decoder and libavcodec adapter, as the README
# suggests, decodes the file.
if [ -f "$SRC/examples/player.c" ] && [ -f prefix/include/giv_dec_avcodec.h ]; then
  unset LD_LIBRARY_PATH
  cmake -S "$SRC/tests/install" -B consumer-player -DCMAKE_PREFIX_PATH="$PWD/prefix" \
    -DPLAYER="$SRC/examples/player.c" > consumer-player.log
  cmake --build consumer-player > consumer-player-build.log
  expect 0 "player: 6 frames of tier 1" -- consumer-player/player v.giv played --tier 16
else
  echo "FAIL: the libavcodec adapter (giv_dec_avcodec.h) is not installed"
  failures=$((failures + 1))
fi
finish
