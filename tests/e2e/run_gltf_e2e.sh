#!/usr/bin/env bash
# three.js reads vmocap's .glb (registered with CTest as gltf_e2e): writes the fixture .glb and its
# expected joints (bvh_blender_fixture, as blender_gltf_test), then gltf.test.mjs serves it with three.js
# on 127.0.0.1 and loads it with GLTFLoader in Debian's headless chromium. Exits 77 (CTest: skipped)
# when node, chromium or the npm packages cannot be had.
#   run_gltf_e2e.sh FIXTURE_BINARY WORK_DIR
set -euo pipefail
SKIP=77
FIXTURE=$(realpath "$1")
WORK=$2
HERE=$(cd "$(dirname "$0")" && pwd)

source "$HERE/e2e_requirements.sh"

rm -rf "$WORK"
mkdir -p "$WORK"
"$FIXTURE" "$WORK/fixture.glb" "$WORK/fixture_expected.json"
VMOCAP_GLB=$WORK/fixture.glb VMOCAP_GLB_EXPECTED=$WORK/fixture_expected.json node "$HERE/gltf.test.mjs"
