# Sourced by cli_test.sh: `vmocap bench renders` and `vmocap bench real` on a folder of two tiny
# synthetic clips (the real renders are too slow for the tests), and their input errors.
expect 2 "nowhere: is not a folder of rendered clips" -- "$VMOCAP" bench renders "$TMP/nowhere" --out "$TMP/bench"
expect 2 "--variants: expected planar-linear, planar-tik" -- "$VMOCAP" bench renders "$TMP" --variants bogus
expect 2 "--variants: 3d-detector needs --detections DIR or --detect" -- "$VMOCAP" bench renders "$TMP" \
  --variants 3d-detector
expect 2 "nokeys: is not a folder" -- "$VMOCAP" bench real --keys-dir "$TMP/nokeys" --out "$TMP/bench"
expect 2 "--detect-every: how --detect runs: only with --detect" -- "$VMOCAP" bench renders "$TMP" \
  --detect-every 2 --out "$TMP/bench"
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

# vmocap bench speed: a tiny synthetic clip, its rows and stage times; the detector's variant needs
# chromium (cli_test.sh points VMOCAP_CHROMIUM nowhere).
expect 2 "--variants: expected planar-tik" -- "$VMOCAP" bench speed --variants bogus --out "$TMP/speed"
expect 2 "--frames: expected at least 2" -- "$VMOCAP" bench speed --frames 1 --out "$TMP/speed"
expect 2 "chromium is not installed" -- "$VMOCAP" bench speed --variants 3d-detector --out "$TMP/speed"
expect 0 "without the detector's variant: .*chromium is not installed" -- "$VMOCAP" bench speed \
  --sizes 64x48 --frames 4 --out "$TMP/speed_default"
expect 0 "\| walk 96x64 \| 96x64 \| 12 \| planar-tik \| [0-9.]+ \| [0-9.]+ \|" -- "$VMOCAP" bench speed \
  --sizes 96x64 --frames 12 --variants planar-tik,3d-linear --out "$TMP/speed" --json "$TMP/speed.json"
python3 - "$TMP/speed.json" <<'PY' || { echo "FAIL: bench speed rows"; failures=$((failures + 1)); }
import json, sys
rows = json.load(open(sys.argv[1]))
assert [(r["clip"], r["variant"], r["frames"]) for r in rows] == [
    ("walk 96x64", "planar-tik", 12), ("walk 96x64", "3d-linear", 12)], rows
tik, linear = rows
assert all(tik["stage_s"][s] > 0 for s in ["fit", "track", "initial", "refine", "retrack", "output"]), tik
assert sum(tik["stage_s"].values()) <= tik["total_s"] and 0 < tik["decode_s"] < tik["total_s"], tik
assert linear["stage_s"]["refine"] == 0 and linear["stage_s"]["track"] == 0, linear
assert "detector_ms_per_frame" not in tik, tik
PY

# --init auto without the detector: template-ik, said on stderr.
if [[ -f $TMP/renders/walk/video.mp4 ]]; then
  expect 0 "the pose detector is not installed, so the initial trajectory is template-ik .*chromium" -- \
    "$VMOCAP" track "$TMP/renders/walk/video.mp4" --keys "$TMP/renders/walk/keys.json" --out "$TMP/auto.json" \
    --no-refine
fi
