# Issue 23 (reliability), sourced by cli_test.sh: bounded parsers, outputs that replace nothing they
# should not, bounded inputs, the editor's port, exit 2 naming the file and field.
R=$TMP/reliab
mkdir -p "$R"
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
# Runs a command under a 4 GB address-space cap: without their limits these inputs took memory
# until the OOM killer (a 20-line test must not take the machine down when a limit regresses).
capped() { bash -c 'ulimit -v 4000000; exec "$@"' _ "$@"; }
"$VMOCAP" synth --motion builtin:walk --out "$R/clip" --size 64x48 --frames 0:8 >/dev/null 2>&1 ||
  fail "synth of the test clip"
V=$R/clip/video.mp4 K=$R/clip/keys.json

# 1. Deep nesting: exit 2 with a short message (no stack overflow, no 60 KB message).
python3 -c "d=100000;print('{\"keyframes\":[{\"frame\":0,\"joints\":{\"neck\":'+'['*d+']'*d+'}}]}')" >"$R/deep.json"
expect 2 "deep.json: byte [0-9]+: nested deeper than 64" -- "$VMOCAP" track "$V" --keys "$R/deep.json" --out "$R/r.json"
python3 -c "d=30000;print('{\"keyframes\":[{\"frame\":0,\"joints\":{\"neck\":'+'['*d+']'*d+'}}]}')" >"$R/deep30k.json"
expect 2 "nested deeper" -- "$VMOCAP" track "$V" --keys "$R/deep30k.json" --out "$R/r.json"
(($(wc -c <"$TMP/stderr") < 300)) || fail "the 30k-deep message is $(wc -c <"$TMP/stderr") bytes"
python3 -c "print('{\"frames\":[{\"frame\":0,\"joints\":{\"neck\":'+'['*5000+']'*5000+'}}]}')" >"$R/deep_result.json"
expect 2 "deep_result.json: byte [0-9]+: nested deeper" -- "$VMOCAP" eval "$R/deep_result.json" "$R/clip/truth.json"
echo '{"frames":[{"frame":0,"joints":{"neck":[1e400,1]}}]}' >"$R/overflow.json"
expect 2 "overflow.json: holds a number beyond the range" -- "$VMOCAP" eval "$R/overflow.json" "$R/clip/truth.json"
python3 -c "print('{\"keyframes\":[{\"frame\":0,\"joints\":{\"neck\":\"' + 'x'*100000 + '\"}}]}')" >"$R/long.json"
expect 2 "long.json: keyframes\[0\].joints.neck: expected \[x, y\] in pixels, got \"x+\.\.\.$" -- \
  "$VMOCAP" track "$V" --keys "$R/long.json" --out "$R/r.json"

# 2. Outputs: devices, links to devices, folders, two outputs in one file, inputs are refused before
# any work; a failed run leaves earlier outputs alone; temporaries go with SIGTERM.
# Never the real /dev/null as the target: a binary without the check, run as root, replaces it.
# A device node of our own where mknod is allowed, a FIFO, and a link to /dev/null (a rename
# replaces the link itself, so /dev/null is safe even then).
if mknod "$R/null.json" c 1 3 2>/dev/null; then
  expect 2 "null.json: --out: is a device, FIFO or socket" -- "$VMOCAP" track "$V" --keys "$K" --out "$R/null.json"
  [[ -c $R/null.json ]] || fail "the device was replaced"
fi
mkfifo "$R/fifo.json"
expect 2 "fifo.json: --out: is a device, FIFO or socket" -- "$VMOCAP" track "$V" --keys "$K" --out "$R/fifo.json"
[[ -p $R/fifo.json ]] || fail "the FIFO was replaced"
ln -s /dev/null "$R/null_link.json"
expect 2 "null_link.json: --out: is a device" -- "$VMOCAP" track "$V" --keys "$K" --out "$R/null_link.json"
[[ -L $R/null_link.json ]] || fail "the link to /dev/null was replaced"
expect 2 "--out: is a folder" -- "$VMOCAP" track "$V" --keys "$K" --out "$R"
expect 2 "same.json: --bvh: is the same file as another output" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/same.json" --bvh "$R/same.json"
ln -s same.json "$R/same_link.json"
expect 2 "same_link.json: --overlay: is the same file as another output" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/same.json" --overlay "$R/same_link.json"
expect 2 "same.json: --csv: is the same file as another output" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/same.json" --csv "$R/same.json"
expect 2 "same.json: --gltf: is the same file as another output" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/same.json" --gltf "$R/same.json"
[[ ! -e $R/same.json ]] || fail "a refused run wrote same.json"
expect 2 "is an input of this command" -- "$VMOCAP" track "$V" --keys "$K" --out "$R/r.json" --bvh "$K"
echo "previous result" >"$R/keep.json"
expect 2 "o.mp4: --overlay: its folder .*missing does not exist" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/keep.json" --overlay "$R/missing/o.mp4"
expect 2 "o.glb: --gltf: its folder .*missing does not exist" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/keep.json" --gltf "$R/missing/o.glb"
[[ $(cat "$R/keep.json") == "previous result" ]] || fail "a failed run replaced keep.json"
long_name=$(printf 'a%.0s' {1..245}).json
expect 0 "vmocap track: frames" -- "$VMOCAP" track "$V" --keys "$K" --out "$R/$long_name" --no-refine --init linear
[[ -s $R/$long_name ]] || fail "a 250-byte --out name was not written"
expect 2 "the file name is 256 bytes, longer than the 255" -- \
  "$VMOCAP" track "$V" --keys "$K" --out "$R/$(printf 'a%.0s' {1..251}).json" --no-refine --init linear
rm -rf "$R/sig"
"$VMOCAP" synth --motion builtin:walk --out "$R/sig" --size 1280x720 >/dev/null 2>&1 &
synth_pid=$!
for _ in $(seq 200); do
  compgen -G "$R/sig/.vmocap-*" >/dev/null && break
  sleep 0.05
done
kill -TERM $synth_pid
wait $synth_pid
synth_status=$?
[[ $synth_status -eq 143 ]] || fail "synth after SIGTERM exited $synth_status (expected 143)"
! compgen -G "$R/sig/.vmocap-*" >/dev/null || fail "SIGTERM left $(ls -A "$R/sig")"
[[ ! -e $R/sig/video.mp4 ]] || fail "synth stopped by SIGTERM left video.mp4"

# 3. Unbounded input: sizes are checked while reading; FIFOs and devices are no videos.
expect 2 "/dev/zero: is larger than 32 MB" -- capped "$VMOCAP" track "$V" --keys /dev/zero --out "$R/r.json"
mkfifo "$R/fifo.mp4"
expect 2 "fifo.mp4: is a device, FIFO or socket, expected a regular video file" -- \
  timeout 20 "$VMOCAP" track "$R/fifo.mp4" --keys "$K" --out "$R/r.json"
expect 2 "/dev/zero: is a device" -- timeout 20 "$VMOCAP" points /dev/zero --keys "$K" --out "$R/t.json"

# 4. A second editor on a port in use: exit 2 naming the port.
"$VMOCAP" edit "$V" --keys "$R/edit.keys.json" >"$R/edit.out" 2>&1 &
edit_pid=$!
for _ in $(seq 100); do
  grep -q "serving" "$R/edit.out" && break
  sleep 0.1
done
port=$(sed -n 's|.*http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$R/edit.out")
expect 2 "cannot listen on port $port" -- timeout 10 "$VMOCAP" edit "$V" --keys "$R/edit2.keys.json" --port "$port"
kill -TERM $edit_pid
wait $edit_pid

# 5. Frame numbers and the version are never cut to 32 bits.
frames_keys() { echo "{\"version\": $2, \"keyframes\": [{\"frame\": $1, \"joints\": {}}]}" >"$R/frames.json"; }
for frame in 4294967316 2147483648 -1 18446744073709551616; do
  frames_keys $frame 1
  expect 2 "frames.json: keyframes\[0\].frame: expected an integer in 0..2147483647" -- \
    "$VMOCAP" track "$V" --keys "$R/frames.json" --out "$R/r.json"
done
frames_keys 0 4294967297
expect 2 "frames.json: version: expected 1, got 4294967297" -- "$VMOCAP" track "$V" --keys "$R/frames.json" --out "$R/r.json"

# 6, 7. Absurd values: exit 2 naming the field, before the work.
camera_keys() { python3 -c "
import json, sys
k = json.load(open('$K'))
k['camera'].update({sys.argv[1]: float(sys.argv[2])})
if sys.argv[1] == 'fx': k['camera']['fy'] = float(sys.argv[2])
json.dump(k, open('$R/camera.json', 'w'))" "$1" "$2"; }
camera_keys cx -1e9
expect 2 "camera.json: camera.cx: -1e\+09 px is beyond the limit" -- "$VMOCAP" track "$V" --keys "$R/camera.json" --out "$R/r.json"
camera_keys cx -200
expect 2 "camera.json: camera.cx: -200 px is outside -64..128" -- "$VMOCAP" track "$V" --keys "$R/camera.json" --out "$R/r.json"
camera_keys fx 1e-300
expect 2 "camera.json: camera.fx: 1e-300 px is outside" -- "$VMOCAP" track "$V" --keys "$R/camera.json" --out "$R/r.json"
python3 -c "
import json
k = json.load(open('$K'))
k['keyframes'][0]['joints']['l_wrist'] = [1e5, 1e5]
json.dump(k, open('$R/far.json', 'w'))"
expect 2 "far.json: keyframes\[0\].joints.l_wrist: \(100000, 100000\) is more than one image size outside" -- \
  timeout 20 "$VMOCAP" points "$V" --keys "$R/far.json" --out "$R/t.json" --tracker appearance
expect 2 "--size: got '8192x8192'" -- capped "$VMOCAP" synth --motion builtin:walk --out "$R/big" --size 8192x8192
[[ ! -e $R/big ]] || fail "a refused synth left its folder"

# 6, 8, 9. BVH: counts, sizes and values bounded (exit 2 naming the line, before the work); a
# 100000-deep hierarchy stops at the joint limit at once; a byte order mark is skipped.
python3 - "$R" <<'PY'
import sys
d = sys.argv[1]
def chain(names):
    text = ""
    for n in names:
        text += "JOINT %s\n{\nOFFSET 0 -4 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n" % n
    return text + "End Site\n{\nOFFSET 0 -1 0\n}\n" + "}\n" * len(names)
head = "HIERARCHY\nROOT Hips\n{\nOFFSET 0 0 0\nCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
body = "".join(chain([side + "UpLeg", side + "Leg", side + "Foot"]).replace("OFFSET 0 -4 0", "OFFSET %d -1 0" % x, 1)
               for side, x in (("Left", 1), ("Right", -1)))
body += "JOINT Spine\n{\nOFFSET 0 4 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nJOINT Spine1\n{\nOFFSET 0 4 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n"
body += chain(["Neck", "Head"]).replace("OFFSET 0 -4 0", "OFFSET 0 3 0").replace("OFFSET 0 -1 0", "OFFSET 0 3 0")
for side, x in (("Left", 3), ("Right", -3)):
    body += chain([side + "Arm", side + "ForeArm", side + "Hand"]).replace("OFFSET 0 -4 0", "OFFSET %d 0 0" % x, 1)
body += "}\n}\n}\n"
channels = 6 + 3 * 16
def motion(frames, time, rows, first="0"):
    row = " ".join([first] + ["0"] * (channels - 1))
    return "MOTION\nFrames: %s\nFrame Time: %s\n" % (frames, time) + (row + "\n") * rows
ok = head + body + motion(30, 0.0333333, 30)
open(d + "/ok.bvh", "w").write(ok)
open(d + "/bom.bvh", "w").write("\ufeff" + ok)
open(d + "/frames3e9.bvh", "w").write(head + body + motion(3000000000, 0.0333333, 30))
open(d + "/frames1e8.bvh", "w").write(head + body + motion(100000000, 0.0333333, 30))
open(d + "/time1e9.bvh", "w").write(head + body + motion(30, 1e9, 30))
open(d + "/time1e5.bvh", "w").write(head + body + motion(30, 100000, 30))
open(d + "/root1e300.bvh", "w").write(head + body + motion(30, 0.0333333, 30, "1e300"))
pinned = (head + body).replace("CHANNELS 3 ", "CHANNELS 6 Xposition Yposition Zposition ")
open(d + "/pinned.bvh", "w").write(pinned + "MOTION\nFrames: 2\nFrame Time: 0.0333\n" + (" ".join(["0"] * (6 * 17)) + "\n") * 2)
deep = head + "".join("JOINT j%d\n{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\n" % i for i in range(100000))
open(d + "/deep.bvh", "w").write(deep + "}\n" * 100001 + "MOTION\nFrames: 1\nFrame Time: 0.0333\n" + " ".join(["0"] * 300006) + "\n")
PY
synth_bvh() { capped "$VMOCAP" synth --motion "$R/$1.bvh" --out "$R/out_$1" --size 64x48; }
expect 0 "wrote .*out_ok/video.mp4" -- synth_bvh ok
expect 0 "wrote .*out_bom/video.mp4" -- synth_bvh bom
expect 2 "frames3e9.bvh: line 108: frame count 3e\+09 with 22 joints is beyond the limit" -- synth_bvh frames3e9
expect 2 "frames1e8.bvh: line 108: frame count 1e\+08 .* is beyond the limit" -- synth_bvh frames1e8
expect 2 "time1e9.bvh: line 109: frame time 1e\+09 s, expected > 0 and at most 60 seconds" -- synth_bvh time1e9
expect 2 "time1e5.bvh: line 109: frame time 100000 s" -- synth_bvh time1e5
expect 2 "root1e300.bvh: line 110: value 1 is 1e300, beyond the limit" -- synth_bvh root1e300
expect 2 "pinned.bvh: MOTION: the .* measures 0 m on average" -- synth_bvh pinned
expect 2 "deep.bvh: line 40002: more than 10000 joints and End Sites, the limit" -- synth_bvh deep
printf 'HI\x01ERARCHY\n' >"$R/control.bvh"
expect 2 "control.bvh: line 1: not a BVH file: expected HIERARCHY, found 'HI\\\\x01ERARCHY'" -- synth_bvh control

# 9. Messages: a bad --fps is not blamed on the folder; solver libraries print nothing.
expect 2 "--fps: expected a frame rate in 1..1000" -- "$VMOCAP" synth --motion builtin:walk --out "$R/fps" --fps 1e-9
# Scrambled landmarks whose keyframe fit Ceres cannot evaluate (it used to log through glog).
cat >"$R/scrambled.json" <<'JSON'
{"camera":{"cx":31.5,"cy":23.5,"fx":55.4256,"fy":55.4256},"keyframes":[{"frame":0,"joints":{"chest":[-38.2,74.03],"head_top":[82.64,-11.27],"l_ankle":[31.12,16.73],"l_elbow":[61.11,65.58],"l_hand_tip":[-45.98,-43.92],"l_hip":[96.47,14.32],"l_knee":[82.36,-47.7],"l_shoulder":[21.51,55.9],"l_toe":[-20.08,88.12],"l_wrist":[109.07,-43.6],"neck":[-59.11,29.96],"pelvis":[116.32,6.89],"r_ankle":[-22.41,12.78],"r_elbow":[-58.42,-16.08],"r_knee":[20.07,23.4],"r_toe":[-19.25,-14.76]}},{"frame":8,"joints":{"chest":[-21.99,18.18],"head_top":[-8.36,-44.91],"l_ankle":[96.81,32.13],"l_elbow":[59.32,-21.23],"l_hand_tip":[126.57,75.83],"l_hip":[-40.79,-0.09],"l_knee":[74.53,54.41],"l_shoulder":[115.8,12.78],"l_toe":[95.37,48.52],"l_wrist":[-5.75,36.61],"neck":[105.44,73.85],"pelvis":[33.01,36.82],"r_ankle":[-57.37,-13.05],"r_toe":[89.1,11.66]}}],"version":1,"video":"video.mp4"}
JSON
expect 2 "scrambled.json: keyframes" -- "$VMOCAP" track "$V" --keys "$R/scrambled.json" --out "$R/r.json" --no-refine
! grep -q "InitGoogleLogging\|trust_region\|^[EWF][0-9]" "$TMP/stderr" || fail "glog printed: $(head -2 "$TMP/stderr")"
