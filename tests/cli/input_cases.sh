# Sourced by cli_test.sh: inputs other than a constant-rate video file (a folder of numbered images,
# a printf-style pattern, a variable frame-rate video), the keyframe fit's verdict line, the reason
# when nothing is suggested, and where `vmocap edit` saves. Needs ffmpeg (skipped without it).
if ! command -v ffmpeg >/dev/null; then
  echo "input_cases: SKIP: ffmpeg not found"
elif "$VMOCAP" synth --motion builtin:walk --out "$TMP/in" --frames 0:19 --size 160x120 >/dev/null 2>&1; then
  I=$TMP/in
  mkdir -p "$I/imgs" "$I/empty" "$I/gap" "$I/sizes"
  ffmpeg -v error -i "$I/video.mp4" -start_number 1 "$I/imgs/frame_%04d.png"
  quick=(--keys "$I/keys.json" --init linear --no-refine)

  # A folder (numeric order) and a pattern give the video's result; the "video" field names them.
  expect 0 "" -- "$VMOCAP" track "$I/video.mp4" "${quick[@]}" --out "$I/video.json" --suggest-keyframes
  expect 0 "" -- "$VMOCAP" track "$I/imgs/" --fps 30 "${quick[@]}" --out "$I/folder.json"
  expect 0 "" -- "$VMOCAP" track "$I/imgs/frame_%04d.png" --fps 30 "${quick[@]}" --out "$I/pattern.json"
  python3 - "$I" <<'PY' || { echo "FAIL: image input results"; failures=$((failures + 1)); }
import json, sys
d = sys.argv[1]
video, folder, pattern = (json.load(open(f"{d}/{n}.json")) for n in ("video", "folder", "pattern"))
assert folder["video"] == "imgs" and pattern["video"] == "frame_%04d.png", (folder["video"], pattern["video"])
for r in (folder, pattern):
    assert r["fps"] == 30 and len(r["frames"]) == 20, (r["fps"], len(r["frames"]))
    for a, b in zip(video["frames"], r["frames"]):
        for name, p in a["joints"].items():
            q = b["joints"][name]
            assert abs(p[0] - q[0]) < 0.5 and abs(p[1] - q[1]) < 0.5, (a["frame"], name, p, q)
PY
  passes=$((passes + 1))
  # The verdict on the keyframe fit names the worst keyframe; an empty suggestion says why.
  expect 0 "suggested keyframes: none: the result has no per-frame confidence" -- \
    "$VMOCAP" track "$I/video.mp4" "${quick[@]}" --out "$I/video.json" --suggest-keyframes
  expect 0 "suggested keyframes: none: every frame is within 9 frames of a keyframe" -- \
    "$VMOCAP" track "$I/video.mp4" --keys "$I/keys.json" --init linear --out "$I/refined.json" --suggest-keyframes
  expect 0 "keyframe fit [0-9.]+ px RMS, [0-9.]+% of the body's height \([0-9]+ px\): good .*; worst keyframe: frame (0|19), [0-9.]+ px RMS, [a-z_]+ [0-9.]+ px off" \
    -- "$VMOCAP" track "$I/video.mp4" "${quick[@]}" --out "$I/video.json"
  # A wrist clicked 80 px off (about the body's height here): poor, and the worst is named.
  python3 - "$I" <<'PY'
import json, sys
keys = json.load(open(sys.argv[1] + "/keys.json"))
keys["keyframes"][1]["joints"]["r_wrist"][0] += 80
json.dump(keys, open(sys.argv[1] + "/off.json", "w"))
PY
  expect 0 "% of the body's height \([0-9]+ px\): poor .*; worst keyframe: frame 19, [0-9.]+ px RMS, r_wrist [0-9.]+ px off" \
    -- "$VMOCAP" track "$I/video.mp4" --keys "$I/off.json" --init linear --no-refine --mode planar --out "$I/off_result.json"
  # points reads images too.
  "$VMOCAP" points "$I/imgs" --fps 30 --keys "$I/keys.json" --out "$I/tracks.json" --tracker appearance \
    --points head >/dev/null 2>&1
  expect 0 '"frames"' -- cat "$I/tracks.json"

  # Errors: exit 2, naming the input and what is wrong, before any work.
  expect 2 "imgs/: --fps: images carry no frame rate: give it with --fps" -- \
    "$VMOCAP" track "$I/imgs/" "${quick[@]}" --out "$I/bad.json"
  expect 2 "video.mp4: --fps: is a video file, which has its own frame rate" -- \
    "$VMOCAP" track "$I/video.mp4" --fps 30 "${quick[@]}" --out "$I/bad.json"
  expect 2 "--fps: expected a frame rate above 0" -- \
    "$VMOCAP" track "$I/imgs" --fps -5 "${quick[@]}" --out "$I/bad.json"
  expect 2 "empty: holds no images \(expected numbered .png or .jpg files\)" -- \
    "$VMOCAP" track "$I/empty" --fps 30 "${quick[@]}" --out "$I/bad.json"
  cp "$I"/imgs/frame_000[1-3].png "$I"/imgs/frame_000[5-9].png "$I/gap/"
  expect 2 "gap: no image numbered 4 \(between frame_0003.png and frame_0005.png\)" -- \
    "$VMOCAP" track "$I/gap" --fps 30 "${quick[@]}" --out "$I/bad.json"
  expect 2 "no image numbered 4" -- \
    "$VMOCAP" edit "$I/gap/frame_%04d.png" --fps 30 --keys "$I/bad.keys.json"
  cp "$I"/imgs/frame_000[1-2].png "$I/sizes/"
  ffmpeg -v error -i "$I/imgs/frame_0003.png" -vf scale=80:60 "$I/sizes/frame_0003.png"
  expect 2 "sizes: frame_0003.png: is 80x60, expected the first image's size 160x120" -- \
    "$VMOCAP" track "$I/sizes" --fps 30 "${quick[@]}" --out "$I/bad.json"
  expect 2 "nothing_%03d.png: no such folder of images" -- \
    "$VMOCAP" track "$I/nowhere/nothing_%03d.png" --fps 30 "${quick[@]}" --out "$I/bad.json"
  # No output replaces an input image.
  expect 2 "frame_0002.png: --overlay: is an input of this command" -- \
    "$VMOCAP" track "$I/imgs" --fps 30 "${quick[@]}" --out "$I/bad.json" --overlay "$I/imgs/frame_0002.png"
  [[ ! -e $I/bad.json ]] || { echo "FAIL: a bad image input wrote a result"; failures=$((failures + 1)); }

  # A variable frame-rate video (30 fps, then 15): refused with the command that fixes it.
  ffmpeg -v error -i "$I/video.mp4" -vf "setpts='if(lt(N,10),N/30,1/3+(N-10)/15)/TB'" -vsync vfr \
    -c:v libx264 -pix_fmt yuv420p "$I/vfr.mp4"
  expect 2 "vfr.mp4: has a variable frame rate: frame [0-9]+ is shown at [0-9]+ ms.*ffmpeg -i vfr.mp4 -r 30 constant.mp4" \
    -- "$VMOCAP" track "$I/vfr.mp4" "${quick[@]}" --out "$I/bad.json"
  ffmpeg -v error -i "$I/vfr.mp4" -r 30 "$I/constant.mp4"
  expect 0 "keyframe fit" -- "$VMOCAP" track "$I/constant.mp4" "${quick[@]}" --out "$I/constant.json"

  # vmocap edit without --keys saves NAME.keys.json in the current folder, says so, and notes a
  # keys file beside the video.
  edit_default() {  # edit_default VIDEO PATTERN [OPTIONS...]
    local video=$1 pattern=$2
    shift 2
    mkdir -p "$I/cwd"
    local bin
    bin=$(realpath "$VMOCAP")
    (cd "$I/cwd" && exec "$bin" edit "$video" "$@" >"$I/edit.out" 2>&1) &
    local pid=$!
    for _ in $(seq 100); do
      grep -q "serving" "$I/edit.out" && break
      sleep 0.1
    done
    kill -TERM $pid
    wait $pid
    expect 0 "$pattern" -- cat "$I/edit.out"
  }
  edit_default "$I/video.mp4" "saving keyframes to $I/cwd/video.keys.json \(a new file; --keys chooses\)"
  echo '{"keyframes": [{"frame": 0, "joints": {}}]}' >"$I/video.keys.json"
  edit_default "$I/video.mp4" "note: $I/video.keys.json exists beside the video; --keys $I/video.keys.json edits it"
  edit_default "$I/imgs/frame_%04d.png" "saving keyframes to $I/cwd/imgs.keys.json" --fps 30
  cp "$I/keys.json" "$I/cwd/mine.json"
  edit_default "$I/video.mp4" "saving keyframes to $I/cwd/mine.json \(it exists" --keys "$I/cwd/mine.json"
fi
