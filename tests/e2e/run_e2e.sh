#!/usr/bin/env bash
# End-to-end test of `vmocap edit` in a real headless browser (registered with CTest as editor_e2e).
#   run_e2e.sh VMOCAP_BINARY WORK_DIR
# Makes a synthetic clip, starts the editor on it, runs editor.test.mjs (playwright-core driving Debian's
# /usr/bin/chromium) and view3d.test.mjs (the 3D view of its result), then stops the server. Exits 77
# (CTest: skipped) when node, chromium or the npm packages cannot be had. VMOCAP_E2E_SHOTS=DIR keeps the
# screenshots there (default WORK_DIR/shots).
set -euo pipefail
SKIP=77
VMOCAP=$(realpath "$1")
WORK=$2
HERE=$(cd "$(dirname "$0")" && pwd)

source "$HERE/e2e_requirements.sh"

rm -rf "$WORK"
mkdir -p "$WORK"
SHOTS=${VMOCAP_E2E_SHOTS:-$WORK/shots}
mkdir -p "$SHOTS"
# The clip: synthetic, with keyframes at its first and last frames holding all 20 true landmarks (what a
# user places, hidden ones estimated).
"$VMOCAP" synth --motion builtin:shelf --out "$WORK/clip" --size 320x240 >/dev/null
node -e '
  const fs = require("fs");
  const truth = JSON.parse(fs.readFileSync(process.argv[1], "utf8"));
  const key = (f) => ({frame: f.frame, joints: f.joints2d || f.joints});
  const frames = truth.frames;
  const keys = {version: 1, video: "clip/video.mp4", camera: truth.camera,
                camera_tilt: {pitch_deg: 3, roll_deg: 0},
                keyframes: [key(frames[0]), key(frames[frames.length - 1])]};
  fs.writeFileSync(process.argv[2], JSON.stringify(keys, null, 1));
' "$WORK/clip/truth.json" "$WORK/keys.json"

# The editor's Track keeps the detector's runs here, not in the user's cache.
export VMOCAP_CACHE_DIR=$WORK/cache
"$VMOCAP" edit "$WORK/clip/video.mp4" --keys "$WORK/keys.json" >"$WORK/server.log" 2>&1 &
SERVER=$!
stop_server() {
  if kill -0 "$SERVER" 2>/dev/null; then
    kill -TERM "$SERVER"
    wait "$SERVER" || true
  fi
}
trap stop_server EXIT

URL=""
for _ in $(seq 1 100); do
  URL=$(sed -n 's/^vmocap edit: serving \(http[^ ]*\)$/\1/p' "$WORK/server.log")
  [[ -n $URL ]] && break
  kill -0 "$SERVER" 2>/dev/null || { cat "$WORK/server.log"; echo "FAIL: the editor did not start"; exit 1; }
  sleep 0.2
done
[[ -n $URL ]] || { cat "$WORK/server.log"; echo "FAIL: no URL printed"; exit 1; }
echo "editor at $URL"

VMOCAP_EDIT_URL=$URL VMOCAP_KEYS=$WORK/keys.json VMOCAP_SHOTS=$SHOTS VMOCAP_E2E_TRACK=1 \
  node "$HERE/editor.test.mjs"
# The 3D view of the result just tracked (three.js from web/node_modules, as vmocap.sh installs it).
VMOCAP_EDIT_URL=$URL VMOCAP_SHOTS=$SHOTS node "$HERE/view3d.test.mjs"

# The server stops cleanly on SIGTERM.
trap - EXIT
kill -TERM "$SERVER"
if ! wait "$SERVER"; then
  cat "$WORK/server.log"
  echo "FAIL: the editor did not exit cleanly"
  exit 1
fi
echo "screenshots in $SHOTS"
