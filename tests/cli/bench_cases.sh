# Sourced by cli_test.sh: `vmocap bench renders` and `vmocap bench real` on a folder of two tiny
# synthetic clips (the real renders are too slow for the tests), and their input errors.
expect 2 "nowhere: is not a folder of rendered clips" -- "$VMOCAP" bench renders "$TMP/nowhere" --out "$TMP/bench"
expect 2 "--variants: expected planar-linear, planar-tik" -- "$VMOCAP" bench renders "$TMP" --variants bogus
expect 2 "--variants: 3d-detector needs --detections DIR or --detect" -- "$VMOCAP" bench renders "$TMP" \
  --variants 3d-detector
expect 2 "nokeys: is not a folder" -- "$VMOCAP" bench real --keys-dir "$TMP/nokeys" --out "$TMP/bench"
mkdir -p "$TMP/empty_renders"
expect 2 "no folder with video.mp4, keys.json and truth.json" -- "$VMOCAP" bench renders "$TMP/empty_renders" \
  --out "$TMP/bench" --variants planar-linear

if "$VMOCAP" synth --motion builtin:walk --out "$TMP/renders/walk" --frames 0:11 --size 160x120 >/dev/null 2>&1 &&
  "$VMOCAP" synth --motion builtin:wave --out "$TMP/renders/wave" --frames 0:9 --size 160x120 \
    --camera front >/dev/null 2>&1; then
  expect 0 "\| walk \| truth \| 10 \| planar, linear \| [0-9.]+ \| [0-9.]+% \|" -- "$VMOCAP" bench renders \
    "$TMP/renders" --variants planar-linear,3d-linear --out "$TMP/bench" --json "$TMP/bench.json"
  python3 - "$TMP" <<'PY' || { echo "FAIL: bench renders outputs"; failures=$((failures + 1)); }
import json, os, sys
d = sys.argv[1]
rows = json.load(open(d + "/bench.json"))
assert [(r["clip"], r["variant"]) for r in rows] == [
    ("walk", "planar-linear"), ("walk", "3d-linear"), ("wave", "planar-linear"), ("wave", "3d-linear")
], rows
# The keyframes (first and last frame) are left out: 12 and 10 frames, 10 and 8 compared.
assert [r["frames"] for r in rows] == [10, 10, 8, 8], [r["frames"] for r in rows]
for r in rows:
    assert r["mean_px"] > 0 and 0 < r["mean_percent_height"] < 100 and 0 <= r["pck5"] <= 1, r
    assert r["pa_mpjpe_mm"] > 0 and r["mpjpe_root_mm"] > 0, r
for f in ["walk/planar-linear.json", "wave/3d-linear.json", "walk_planar-linear_worst.png"]:
    assert os.path.getsize(d + "/bench/" + f) > 0, f
PY
else
  echo "FAIL: vmocap synth for the bench cases"
  failures=$((failures + 1))
fi
