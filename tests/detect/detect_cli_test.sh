#!/usr/bin/env bash
# `vmocap detect`'s bad input (registered with CTest as detect_cli): exit 2 with a message naming the
# option or the file, checked before any browser starts (so no chromium or npm package is needed), and
# nothing written. Usage: detect_cli_test.sh VMOCAP_BINARY WORK_DIR
set -uo pipefail
VMOCAP=$1
TMP=$2
rm -rf "$TMP"
mkdir -p "$TMP"
failures=0
passes=0

# shellcheck source=../cli/expect.sh
source "$(dirname "${BASH_SOURCE[0]}")/../cli/expect.sh"

"$VMOCAP" synth --motion builtin:walk --out "$TMP/clip" --frames 0:2 --size 64x48 >/dev/null || {
  echo "FAIL: vmocap synth"; exit 1; }
V=$TMP/clip/video.mp4
OUT=$TMP/out.json
echo "not a video" >"$TMP/text.mp4"

expect 0 "--model" -- "$VMOCAP" detect --help
expect 2 "missing.mp4: no such video file" -- "$VMOCAP" detect "$TMP/missing.mp4" --out "$OUT"
expect 2 "text.mp4: cannot be read as a video" -- "$VMOCAP" detect "$TMP/text.mp4" --out "$OUT"
expect 2 "--out is required" -- "$VMOCAP" detect "$V"
expect 2 "--model: got 'medium', expected lite, full or heavy" -- "$VMOCAP" detect "$V" --out "$OUT" --model medium
expect 2 "--frames: got '5:2', expected A:B" -- "$VMOCAP" detect "$V" --out "$OUT" --frames 5:2
expect 2 "--max-side" -- "$VMOCAP" detect "$V" --out "$OUT" --max-side -5
expect 2 "--every" -- "$VMOCAP" detect "$V" --out "$OUT" --every 0
expect 2 "--frames: got 'x', expected A:B" -- "$VMOCAP" detect "$V" --out "$OUT" --frames x
expect 2 "--frames: got '0:3', but .*video.mp4 has 3 frames \(0..2\)" -- "$VMOCAP" detect "$V" --out "$OUT" --frames 0:3
expect 2 "--out: its folder .*/no_such_folder does not exist" -- "$VMOCAP" detect "$V" --out "$TMP/no_such_folder/d.json"
expect 2 "refusing to overwrite" -- "$VMOCAP" detect "$V" --out "$V"
# What to install, when the environment lacks it (bad input too: nothing vmocap can fix).
expect 2 "/nonexistent/chromium: chromium is not installed there: .*apt-get install chromium" -- \
  env VMOCAP_CHROMIUM=/nonexistent/chromium "$VMOCAP" detect "$V" --out "$OUT"
mkdir -p "$TMP/assets_without_page" "$TMP/assets_without_package"
expect 2 "detect.html: the detector's page is missing" -- \
  env VMOCAP_CHROMIUM=/bin/true VMOCAP_DETECT_DIR="$TMP/assets_without_page" "$VMOCAP" detect "$V" --out "$OUT"
touch "$TMP/assets_without_package/"{detect.html,detect.js,pose_detector.js}
expect 2 "pose.js: the npm package @mediapipe/pose is not installed: .*npm ci" -- \
  env VMOCAP_CHROMIUM=/bin/true VMOCAP_DETECT_DIR="$TMP/assets_without_package" "$VMOCAP" detect "$V" --out "$OUT"
# A folder of images is a video too (with --fps): it opens, and the run then needs chromium.
if command -v ffmpeg >/dev/null; then
  mkdir -p "$TMP/imgs"
  ffmpeg -v error -i "$V" "$TMP/imgs/%03d.png"
  expect 2 "imgs: --fps: images carry no frame rate" -- "$VMOCAP" detect "$TMP/imgs" --out "$OUT"
  expect 2 "/nonexistent/chromium: chromium is not installed there" -- \
    env VMOCAP_CHROMIUM=/nonexistent/chromium "$VMOCAP" detect "$TMP/imgs/%03d.png" --fps 30 --out "$OUT"
fi
[[ ! -e $OUT ]] || { echo "FAIL: a failed run wrote $OUT"; failures=$((failures + 1)); }

echo "detect_cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
