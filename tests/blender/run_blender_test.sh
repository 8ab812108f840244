#!/bin/sh
# blender_import_test, blender_gltf_test: exports a BVH (or a .glb) with vmocap, imports it into Blender
# headless and compares joint positions (tests/blender/check_bvh.py, check_gltf.py). Exits 77 (CTest
# SKIP_RETURN_CODE) when /usr/bin/blender is absent.
# Usage: run_blender_test.sh FIXTURE_BINARY CHECK_SCRIPT WORK_DIR [EXTENSION]   (default bvh;
# VMOCAP_BLENDER overrides the binary)
set -eu
fixture=$1 script=$2 work=$3 ext=${4:-bvh}
blender=${VMOCAP_BLENDER:-/usr/bin/blender}
if [ ! -x "$blender" ]; then
  echo "blender_import_test: skipped: $blender is absent (apt-get install blender to run it)"
  exit 77
fi
mkdir -p "$work"
"$fixture" "$work/blender_check.$ext" "$work/blender_check_${ext}_expected.json"
status=0
"$blender" -b --factory-startup --python-exit-code 1 --python "$script" -- \
  "$work/blender_check.$ext" "$work/blender_check_${ext}_expected.json" >"$work/blender_check_$ext.log" 2>&1 ||
  status=$?
grep "check_\|Error\|Traceback" "$work/blender_check_$ext.log" || tail -n 20 "$work/blender_check_$ext.log"
exit $status
