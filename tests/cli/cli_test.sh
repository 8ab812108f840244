#!/usr/bin/env bash
# End-to-end checks of the vmocap CLI contract: exit codes (0 ok, 2 bad input, 1 internal), messages that
# name the file and the field, nothing half-written. Usage: cli_test.sh VMOCAP_BINARY
set -uo pipefail
VMOCAP=$1
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
failures=0
passes=0

# shellcheck source=../cli/expect.sh
source "$(dirname "${BASH_SOURCE[0]}")/expect.sh"

# `vmocap track`'s default --init auto runs the detector (chromium) where it is installed; these cases
# test everything else, so they see no chromium and fall back to template-ik (tests/detect runs the
# detector itself).
export VMOCAP_CHROMIUM=/nonexistent/chromium
# Nothing of the user's cache of detector runs is read or written (vmocap track keeps them).
export VMOCAP_CACHE_DIR=$TMP/cache

# A tiny valid result/truth pair.
python3 - "$TMP" <<'PY'
import json, sys
names = ["head_top","neck","chest","pelvis"] + [s + n for s in ("l_","r_") for n in
         ("shoulder","elbow","wrist","hand_tip","hip","knee","ankle","toe")]
frames = [{"frame": f, "joints": {n: [100.0 + i, 50.0 + 10 * i] for i, n in enumerate(names)}} for f in range(3)]
json.dump({"version": 1, "frames": frames}, open(sys.argv[1] + "/truth.json", "w"))
PY

expect 0 "frames compared: 3" -- "$VMOCAP" eval "$TMP/truth.json" "$TMP/truth.json"
expect 0 "mean 0.00 px" -- "$VMOCAP" eval "$TMP/truth.json" "$TMP/truth.json"
expect 2 "missing.json: no such file" -- "$VMOCAP" eval "$TMP/missing.json" "$TMP/truth.json"
echo '{"frames": [' >"$TMP/truncated.json"
expect 2 "truncated.json: byte [0-9]+: not valid JSON" -- "$VMOCAP" eval "$TMP/truncated.json" "$TMP/truth.json"
expect 2 "unknown landmark or part" -- "$VMOCAP" eval "$TMP/truth.json" "$TMP/truth.json" --exclude tail
expect 2 "refusing to overwrite" -- "$VMOCAP" eval "$TMP/truth.json" "$TMP/truth.json" --json "$TMP/truth.json"
expect 2 "--limb-search: planar mode only" -- "$VMOCAP" track "$TMP/none.mp4" --keys "$TMP/none.json" \
  --out "$TMP/out.json" --mode 3d --limb-search
[[ ! -e $TMP/out.json ]] || { echo "FAIL: track --limb-search --mode 3d wrote out.json"; failures=$((failures + 1)); }
expect 2 "--threads: Value 3 not in range 1 to 2" -- "$VMOCAP" track "$TMP/none.mp4" --keys "$TMP/none.json" \
  --out "$TMP/out.json" --threads 3
expect 2 "--threads: Value 0 not in range 1 to 2" -- "$VMOCAP" points "$TMP/none.mp4" --keys "$TMP/none.json" \
  --out "$TMP/out.json" --threads 0
[[ ! -e $TMP/out.json ]] || { echo "FAIL: --threads out of range wrote out.json"; failures=$((failures + 1)); }
# Depth hints (keys.json keyframes[i].depth) are read before the video is opened.
echo '{"keyframes": [{"frame": 0, "joints": {}, "depth": {"l_elbow": "toward"}}]}' >"$TMP/hint_part.json"
expect 2 "hint_part.json: keyframes\[0\]\.depth\.l_elbow: unknown part" -- "$VMOCAP" track "$TMP/none.mp4" \
  --keys "$TMP/hint_part.json" --out "$TMP/out.json" --mode 3d
echo '{"keyframes": [{"frame": 0, "joints": {}, "depth": {"r_shin": "behind"}}]}' >"$TMP/hint_value.json"
expect 2 "keyframes\[0\]\.depth\.r_shin: expected \"toward\" or \"away\"" -- "$VMOCAP" track "$TMP/none.mp4" \
  --keys "$TMP/hint_value.json" --out "$TMP/out.json" --mode 3d
expect 2 "--height: expected metres in 0.5..2.5" -- "$VMOCAP" track "$TMP/none.mp4" --keys "$TMP/none.json" \
  --out "$TMP/out.json" --height 170
expect 2 "--fov: expected degrees in 10..170" -- "$VMOCAP" track "$TMP/none.mp4" --keys "$TMP/none.json" \
  --out "$TMP/out.json" --fov 0
[[ ! -e $TMP/out.json ]] || { echo "FAIL: a bad hint, --height or --fov wrote out.json"; failures=$((failures + 1)); }
expect 2 "" -- "$VMOCAP" no-such-command
expect 0 "Usage" -- "$VMOCAP" --help
expect 0 "^vmocap [0-9]+\.[0-9]+\.[0-9]+" -- "$VMOCAP" --version

# A track run on missing inputs that must fail on an option first (the *_cases.sh use it).
bad_track() {  # bad_track PATTERN OPTIONS...
  local pattern=$1
  shift
  expect 2 "$pattern" -- "$VMOCAP" track "$TMP/none.mp4" --keys "$TMP/none.json" --out "$TMP/out.json" "$@"
}

# Further command checks live beside their commands (synth, track, points): this script runs any
# tests/cli/*_cases.sh that define more `expect` lines.
for cases in "$(dirname "$0")"/*_cases.sh; do
  [[ -f $cases ]] && source "$cases"
done

echo "cli: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
