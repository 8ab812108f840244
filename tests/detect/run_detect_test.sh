#!/usr/bin/env bash
# End-to-end test of `vmocap detect` (registered with CTest as detect_e2e).
#   run_detect_test.sh VMOCAP_BINARY WORK_DIR
# Runs the lite model on a short clip: ../shared/data/renders/jacks_front frames 0:4 when present
# (checked against its truth.json), else a synthetic walk of 10 frames (vmocap synth). Checks the
# landmarks (inside the image, on the figure: compare_detections.mjs) and that a second run writes the
# same bytes. Exits 77 (CTest: skipped) when chromium, node or the npm package cannot be had.
set -euo pipefail
SKIP=77
VMOCAP=$(realpath "$1")
WORK=$2
HERE=$(cd "$(dirname "$0")" && pwd)
DETECT_DIR=$(cd "$HERE/../../detect" && pwd)
SHARED=${VMOCAP_SHARED_DIR:-$HERE/../../../shared}

CHROMIUM=${VMOCAP_CHROMIUM:-/usr/bin/chromium}
[[ -x $CHROMIUM ]] || { echo "SKIP: $CHROMIUM is not installed (apt-get install chromium)"; exit $SKIP; }
command -v node >/dev/null || { echo "SKIP: node is not installed (apt-get install nodejs npm)"; exit $SKIP; }
if [[ ! -f $DETECT_DIR/node_modules/@mediapipe/pose/pose.js ]]; then
  echo "installing @mediapipe/pose into $DETECT_DIR/node_modules"
  if ! (cd "$DETECT_DIR" && npm ci --no-audit --no-fund --loglevel=error); then
    echo "SKIP: npm could not install @mediapipe/pose (offline? no npm?)"
    exit $SKIP
  fi
fi

rm -rf "$WORK"
mkdir -p "$WORK"
RENDER=$SHARED/data/renders/jacks_front
if [[ -f $RENDER/video.mp4 && -f $RENDER/truth.json ]]; then
  VIDEO=$RENDER/video.mp4
  TRUTH=$RENDER/truth.json
  FRAMES=0:4
  # MediaPipe lite is 2-3% of the body height off on these frames; the bound leaves room, and still
  # fails a detection off the figure or with a wrong pixel convention or landmark mapping.
  LIMITS=(--max-mean-percent 6 --max-median-percent 5)
else
  echo "(../shared/data absent: a synthetic walk instead of the render)"
  "$VMOCAP" synth --motion builtin:walk --out "$WORK/clip" --frames 0:9 >/dev/null
  VIDEO=$WORK/clip/video.mp4
  TRUTH=$WORK/clip/truth.json
  FRAMES=0:9
  LIMITS=(--max-mean-percent 8 --max-median-percent 6)
fi

echo "vmocap detect $VIDEO --frames $FRAMES --model lite"
"$VMOCAP" detect "$VIDEO" --out "$WORK/detections.json" --model lite --frames "$FRAMES" 2>"$WORK/stderr1.txt" || {
  cat "$WORK/stderr1.txt"; echo "FAIL: vmocap detect failed"; exit 1; }
cat "$WORK/stderr1.txt"
# Progress reaches stderr even though it is not a terminal here (the frame counts every few seconds:
# not in a run this short).
grep -q "vmocap detect: detecting [0-9]* frames" "$WORK/stderr1.txt" || { echo "FAIL: no progress on stderr"; exit 1; }
node "$HERE/compare_detections.mjs" "$WORK/detections.json" "$TRUTH" --min-found 1 "${LIMITS[@]}"
node -e '
  const d = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const [a, b] = process.argv[2].split(":").map(Number);
  const fail = (m) => { console.error("FAIL: " + m); process.exit(1); };
  if (d.version !== 1 || d.model !== "lite" || d.detector !== "mediapipe-pose") fail("header " + JSON.stringify(d).slice(0, 200));
  if (!/^@mediapipe\/pose@0\.5\./.test(d.package)) fail("package " + d.package);
  if (d.frames.length !== b - a + 1 || d.frames[0].frame !== a) fail("frames " + d.frames.map((f) => f.frame));
  const expected = ["l_ankle", "l_elbow", "l_hip", "l_knee", "l_shoulder", "l_toe", "l_wrist", "neck", "pelvis",
    "r_ankle", "r_elbow", "r_hip", "r_knee", "r_shoulder", "r_toe", "r_wrist"].join();
  for (const f of d.frames) {
    if (Object.keys(f.joints).sort().join() !== expected) fail(`frame ${f.frame} joints ${Object.keys(f.joints)}`);
    if (Object.keys(f.joints3d_world).sort().join() !== expected) fail(`frame ${f.frame} joints3d_world`);
    // World landmarks: metres, hip-centred, y down: the shoulders above the hips, within a body size.
    const w = f.joints3d_world;
    if (!(Math.abs(w.pelvis[0]) < 0.05 && Math.abs(w.pelvis[1]) < 0.05)) fail(`frame ${f.frame} pelvis ${w.pelvis}`);
    if (!(w.neck[1] < -0.3 && w.neck[1] > -0.8)) fail(`frame ${f.frame} neck height ${w.neck}`);
    if (!f.extra_joints.nose || !f.extra_joints.left_heel) fail(`frame ${f.frame} extra_joints`);
  }
  console.log("format: OK");
' "$WORK/detections.json" "$FRAMES"

# Frames scaled down before the detector (--max-side): the landmarks stay in the video's pixels.
"$VMOCAP" detect "$VIDEO" --out "$WORK/detections_small.json" --model lite --frames "$FRAMES" --max-side 320 \
  2>/dev/null >/dev/null || { echo "FAIL: vmocap detect --max-side 320 failed"; exit 1; }
node -e '
  const d = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const [w, h] = d.input_size || [];
  const longer = Math.max(d.width, d.height);
  if (Math.max(w, h) !== Math.min(320, longer) || Math.abs(w / h - d.width / d.height) > 0.02)
    { console.error(`FAIL: input_size ${d.input_size} for ${d.width}x${d.height}`); process.exit(1); }
' "$WORK/detections_small.json"
node "$HERE/compare_detections.mjs" "$WORK/detections_small.json" "$TRUTH" --min-found 1 "${LIMITS[@]}"
echo "scaled input: OK"

# Every other frame (--every 2): frames A, A+2, ... and the last, nothing else.
"$VMOCAP" detect "$VIDEO" --out "$WORK/detections_every.json" --model lite --frames "$FRAMES" --every 2 \
  2>/dev/null >/dev/null || { echo "FAIL: vmocap detect --every 2 failed"; exit 1; }
node -e '
  const d = JSON.parse(require("fs").readFileSync(process.argv[1], "utf8"));
  const [a, b] = process.argv[2].split(":").map(Number);
  const want = [];
  for (let f = a; f <= b; f += 2) want.push(f);
  if (want[want.length - 1] !== b) want.push(b);
  if (d.frames.map((f) => f.frame).join() !== want.join())
    { console.error(`FAIL: --every 2 frames ${d.frames.map((f) => f.frame)}, expected ${want}`); process.exit(1); }
' "$WORK/detections_every.json" "$FRAMES"
echo "every other frame: OK"

# The same input gives the same bytes.
"$VMOCAP" detect "$VIDEO" --out "$WORK/detections2.json" --model lite --frames "$FRAMES" 2>/dev/null >/dev/null
cmp "$WORK/detections.json" "$WORK/detections2.json" || { echo "FAIL: a second run wrote different output"; exit 1; }
echo "deterministic: OK"

# vmocap track keeps the detector's run (VMOCAP_CACHE_DIR here): tracking again over the same frames
# reuses it, with the same result; --no-detector-cache runs the detector again.
"$VMOCAP" synth --motion builtin:walk --out "$WORK/walk" --frames 0:9 >/dev/null
export VMOCAP_CACHE_DIR=$WORK/cache
track() { "$VMOCAP" track "$WORK/walk/video.mp4" --keys "$WORK/walk/keys.json" --out "$WORK/$1.json" "${@:2}" \
  2>"$WORK/$1.txt" || { cat "$WORK/$1.txt"; echo "FAIL: vmocap track ($1)"; exit 1; }; }
track first
grep -q "detecting [0-9]* frames" "$WORK/first.txt" || { cat "$WORK/first.txt"; echo "FAIL: the first track did not detect"; exit 1; }
track again
grep -q "landmarks of an earlier run of these frames reused" "$WORK/again.txt" ||
  { cat "$WORK/again.txt"; echo "FAIL: the second track did not reuse the detector's run"; exit 1; }
cmp "$WORK/first.json" "$WORK/again.json" || { echo "FAIL: the reused run gave another result"; exit 1; }
track fresh --no-detector-cache
grep -q "detecting [0-9]* frames" "$WORK/fresh.txt" || { echo "FAIL: --no-detector-cache reused"; exit 1; }
cmp "$WORK/first.json" "$WORK/fresh.json" || { echo "FAIL: a new run gave another result"; exit 1; }
runs=$(find "$WORK/cache" -name '*.json' | wc -l)
[[ $runs -eq 1 ]] || { echo "FAIL: $runs runs kept, expected 1 (--no-detector-cache keeps nothing)"; exit 1; }
echo "track reuses the detector's run: OK"
echo "PASS"
