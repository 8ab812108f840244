# Sourced by cli_test.sh: `vmocap track`'s world outputs and their options (--foot-lock, --smooth,
# --smooth-hz, --frames, --bvh-units, --csv, --gltf). Bad values exit 2 naming the option, before any work.
bad_track "--bvh-units: expected cm or m" --bvh "$TMP/o.bvh" --bvh-units mm
bad_track "--frames: expected A:B" --frames 5
bad_track "--frames: expected A:B .*A > B" --frames 9:3
bad_track "--frames: expected A:B" --frames a:b
bad_track "--smooth-hz: expected a frequency > 0" --smooth --smooth-hz 0
bad_track "--smooth-hz" --smooth-hz -2
[[ ! -e $TMP/out.json ]] || { echo "FAIL: a bad world option wrote out.json"; failures=$((failures + 1)); }

# A tiny clip, tracked without refinement (well under a second).
if "$VMOCAP" synth --motion builtin:walk --out "$TMP/w" --frames 0:19 --size 160x120 >/dev/null 2>&1; then
  bad_track_clip() {
    local pattern=$1
    shift
    expect 2 "$pattern" -- "$VMOCAP" track "$TMP/w/video.mp4" --keys "$TMP/w/keys.json" \
      --out "$TMP/w/bad.json" --init linear --no-refine "$@"
  }
  bad_track_clip "--frames: 0:25 is not within the frames tracked, 0:19" --frames 0:25
  [[ ! -e $TMP/w/bad.json ]] || { echo "FAIL: --frames out of range wrote a result"; failures=$((failures + 1)); }
  expect 0 "floor from the resting feet: the camera looks [0-9.]+ degrees (down|up) \(\+-[0-9.]+\), roll" \
    -- "$VMOCAP" track "$TMP/w/video.mp4" --keys "$TMP/w/keys.json" --out "$TMP/w/r.json" \
    --init linear --no-refine --frames 3:15 --foot-lock --smooth --bvh "$TMP/w/r.bvh" --bvh-units m \
    --csv "$TMP/w/r.csv" --gltf "$TMP/w/r.glb"
  python3 - "$TMP/w" <<'PY' || { echo "FAIL: track world outputs"; failures=$((failures + 1)); }
import json, sys
d = sys.argv[1]
r = json.load(open(d + "/r.json"))
assert r["world_up"] == "z" and len(r["camera_from_world"]["R"]) == 3, "world_up, camera_from_world"
floor = r["floor"]
assert floor["from"] == "feet" and floor["pitch_sd_deg"] > 0 and floor["camera_height_m"] > 0, floor
frames = r["frames"]
assert [f["frame"] for f in frames] == list(range(3, 16)), "--frames 3:15"
assert all(len(f["joints3d_world"]) == 20 for f in frames), "joints3d_world"
assert all(sorted(f["contacts"]) == ["l_heel", "l_toe", "r_heel", "r_toe"] for f in frames), "contacts"
rows = open(d + "/r.csv").read().splitlines()
assert rows[0].startswith("frame,time_s,landmark,x_px,y_px,"), rows[0]
assert len(rows) == 1 + 13 * 20, len(rows)
bvh = open(d + "/r.bvh").read()
assert "Frames: 13\n" in bvh and "Frame Time: 0.0333333333\n" in bvh, "BVH frames and frame time"
# Metres: the hip offsets are centimetres / 100 (a 1.7 m person's hip is about 0.09 m from the pelvis).
offset = [l for l in bvh.splitlines() if "OFFSET" in l][1:3]
assert all(abs(float(v)) < 0.5 for l in offset for v in l.split()[1:]), offset
# The .glb: its JSON chunk names the 13 frames at the clip's rate (gltf_test checks the rest).
import struct
glb = open(d + "/r.glb", "rb").read()
magic, version, length = struct.unpack_from("<4sII", glb)
assert magic == b"glTF" and version == 2 and length == len(glb), "glb header"
chunk_length, chunk_type = struct.unpack_from("<I4s", glb, 12)
g = json.loads(glb[20:20 + chunk_length])
assert chunk_type == b"JSON" and g["scenes"][0]["extras"] == {"first_frame": 3, "fps": 30.0}, g["scenes"]
times = g["accessors"][g["animations"][0]["samplers"][0]["input"]]
assert times["count"] == 13 and abs(times["max"][0] - 12 / 30.0) < 1e-6, times
PY
  passes=$((passes + 1))
fi
