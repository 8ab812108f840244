#!/bin/sh
# blender_import_test: exports a BVH with vmocap, imports it into Blender headless and compares joint
# positions (tests/blender/check_bvh.py). Exits 77 (CTest SKIP_RETURN_CODE) when /usr/bin/blender is absent.
# Usage: run_blender_test.sh FIXTURE_BINARY CHECK_SCRIPT WORK_DIR   (VMOCAP_BLENDER overrides the binary)
set -eu
fixture=$1 script=$2 work=$3
blender=${VMOCAP_BLENDER:-/usr/bin/blender}
if [ ! -x "$blender" ]; then
  echo "blender_import_test: skipped: $blender is absent (apt-get install blender to run it)"
  exit 77
fi
mkdir -p "$work"
"$fixture" "$work/blender_check.bvh" "$work/blender_check_expected.json"
status=0
"$blender" -b --factory-startup --python-exit-code 1 --python "$script" -- \
  "$work/blender_check.bvh" "$work/blender_check_expected.json" >"$work/blender_check.log" 2>&1 || status=$?
grep "check_bvh\|Error\|Traceback" "$work/blender_check.log" || tail -n 20 "$work/blender_check.log"
exit $status
