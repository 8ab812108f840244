# Sourced by cli_test.sh: the README guide's Blender step, headless. docs/tools/blender_bvh_render.py
# imports a tracked BVH with the guide's settings and renders it: the scene's frame rate and the frame
# count must come from the BVH. Skipped without blender.
if ! command -v blender >/dev/null; then
  echo "blender_cases: SKIP: blender not found"
elif "$VMOCAP" synth --motion builtin:walk --out "$TMP/bl" --frames 0:19 --size 160x120 >/dev/null 2>&1 &&
  "$VMOCAP" track "$TMP/bl/video.mp4" --keys "$TMP/bl/keys.json" --out "$TMP/bl/r.json" --init linear \
    --no-refine --bvh "$TMP/bl/m.bvh" >/dev/null 2>&1; then
  expect 0 "blender_bvh_render: .*/bl/m.png: BVH frames \[0, 9, 19\] of 20 at 30 fps" -- \
    timeout 300 blender -b --factory-startup -P "$(dirname "${BASH_SOURCE[0]}")/../../docs/tools/blender_bvh_render.py" \
    -- "$TMP/bl/m.bvh" "$TMP/bl/m.png"
  [[ -s $TMP/bl/m.png ]] || { echo "FAIL: blender_bvh_render.py wrote no image"; failures=$((failures + 1)); }
fi
