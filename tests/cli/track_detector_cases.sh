# Sourced by cli_test.sh: `vmocap track --detections` / `--init detector` (the detector initial
# trajectory). Bad inputs exit 2 naming the file or option; on a synthetic clip whose "detections"
# are its exact truth (16 of the 20 landmarks, as MediaPipe gives), the detector trajectory follows
# the walk that the linear interpolation misses; one 4 px above it is shifted back to the keyframes
# (unless --no-keyframe-shift).
bad_track "--detections: the detector's landmarks .* not with --init linear" \
  --detections "$TMP/none.det.json" --init linear
bad_track "--detector-model" --init detector --detector-model huge
bad_track "--refine: not with --no-refine" --refine --no-refine
bad_track "--detect-every" --init detector --detect-every 0
bad_track "--detect-every: the detector's: not with --init linear" --init linear --detect-every 2
if "$VMOCAP" synth --motion builtin:walk --out "$TMP/d" --frames 0:29 --size 160x120 >/dev/null 2>&1; then
  python3 - "$TMP/d" <<'PY'
import json, sys
d = sys.argv[1]
truth = json.load(open(d + "/truth.json"))
skip = {"head_top", "chest", "l_hand_tip", "r_hand_tip"}
frames = [{"frame": f["frame"],
           "joints": {n: [p[0], p[1], 0.9] for n, p in f["joints2d"].items() if n not in skip}}
          for f in truth["frames"]]
out = {"version": 1, "video": "video.mp4", "width": 160, "height": 120, "fps": 30,
       "detector": "mediapipe-pose", "package": "@mediapipe/pose@test", "model": "full", "frames": frames}
json.dump(out, open(d + "/det.json", "w"))
for f in frames:
    for p in f["joints"].values():
        p[1] -= 4  # a detector that puts every landmark 4 px above the keyframes' convention
out["frames"] = frames[::2]  # the detector on every other frame (vmocap detect --every 2)
json.dump(out, open(d + "/det_every.json", "w"))
out["frames"] = frames
json.dump(out, open(d + "/det_up.json", "w"))
out["width"] = 320
json.dump(out, open(d + "/det_other_size.json", "w"))
PY
  expect 2 "det_other_size.json: width, height: expected the video's size 160x120, got 320x120" -- \
    "$VMOCAP" track "$TMP/d/video.mp4" --keys "$TMP/d/keys.json" --out "$TMP/d/bad.json" \
    --detections "$TMP/d/det_other_size.json"
  expect 2 "no_such.json" -- "$VMOCAP" track "$TMP/d/video.mp4" --keys "$TMP/d/keys.json" \
    --out "$TMP/d/bad.json" --detections "$TMP/d/no_such.json"
  [[ ! -e $TMP/d/bad.json ]] || { echo "FAIL: bad detections wrote a result"; failures=$((failures + 1)); }
  expect 0 "initial detector, not refined" -- "$VMOCAP" track "$TMP/d/video.mp4" --keys "$TMP/d/keys.json" \
    --out "$TMP/d/r.json" --detections "$TMP/d/det.json"
  expect 0 "" -- "$VMOCAP" track "$TMP/d/video.mp4" --keys "$TMP/d/keys.json" --out "$TMP/d/lin.json" \
    --init linear --no-refine
  # expect_closer WHAT A.json B.json MAX_A MIN_B: A within MAX_A px of the truth, B more than MIN_B.
  expect_closer() {
    local a b
    a=$("$VMOCAP" eval "$TMP/d/$2" "$TMP/d/truth.json" | sed -n 's/^2D error, all landmarks: *mean \([0-9.]*\) px.*/\1/p')
    b=$("$VMOCAP" eval "$TMP/d/$3" "$TMP/d/truth.json" | sed -n 's/^2D error, all landmarks: *mean \([0-9.]*\) px.*/\1/p')
    if awk -v a="$a" -v b="$b" -v x="$4" -v y="$5" 'BEGIN { exit !(a != "" && a < x && b > y) }'; then
      passes=$((passes + 1))
    else
      echo "FAIL: $1: $a px and $b px (expected < $4 and > $5)"
      failures=$((failures + 1))
    fi
  }
  # The detector trajectory within 1.5 px of the truth; the linear one more than 5 px off.
  expect_closer "detector trajectory, linear" r.json lin.json 1.5 5
  expect 0 "shifted by \(-?0\.0, 4\.0\) px to the keyframes" -- "$VMOCAP" track "$TMP/d/video.mp4" \
    --keys "$TMP/d/keys.json" --out "$TMP/d/up.json" --detections "$TMP/d/det_up.json"
  expect 0 "not shifted to the keyframes" -- "$VMOCAP" track "$TMP/d/video.mp4" \
    --keys "$TMP/d/keys.json" --out "$TMP/d/up_kept.json" --detections "$TMP/d/det_up.json" \
    --no-keyframe-shift
  expect_closer "detections 4 px off, shifted and kept" up.json up_kept.json 1.5 3
  # Every other frame detected: those between are posed from the fits either side.
  expect 0 "fitted in 14 frames .* 14 not detected posed from the frames either side" -- \
    "$VMOCAP" track "$TMP/d/video.mp4" --keys "$TMP/d/keys.json" --out "$TMP/d/every.json" \
    --detections "$TMP/d/det_every.json"
  expect_closer "every other frame detected, linear" every.json lin.json 1.5 5
  expect 2 "--detect-every: runs the detector on every N-th frame: not with --detections" -- \
    "$VMOCAP" track "$TMP/d/video.mp4" --keys "$TMP/d/keys.json" --out "$TMP/d/bad.json" \
    --detections "$TMP/d/det_every.json" --detect-every 2
fi
