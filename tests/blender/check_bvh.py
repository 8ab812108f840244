"""Checks that Blender's BVH importer reads a vmocap-exported BVH with the joint positions vmocap computes.

Run by blender_import_test (tests/blender/run_blender_test.sh):
    blender -b --factory-startup --python-exit-code 1 --python check_bvh.py -- FILE.bvh EXPECTED.json

EXPECTED.json (written by bvh_blender_fixture): {"height": cm, "frames": [{"frame": i, "joints":
{"Hips": [x, y, z], ..., "Head/End Site": [x, y, z]}}]} with positions in the BVH's own units and axes
(centimetres, Y up). A joint's expected position is compared with its Blender bone's head, an End Site's
with its parent bone's tail, at each listed frame (BVH frame i is Blender frame i + 1). Exits 1 when any
distance exceeds 1e-4 of the height, 0 otherwise.
"""
import json
import sys

import bpy
from mathutils import Vector


def allow_python311_open_modes():
    """Debian's Blender 3.4 importer opens files with mode 'rU', which Python 3.11 rejects: drop the 'U'."""
    import io_anim_bvh.import_bvh as import_bvh
    builtin_open = open

    def open_without_u(file, mode="r", *args, **kwargs):
        return builtin_open(file, mode.replace("U", ""), *args, **kwargs)

    import_bvh.open = open_without_u


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    bvh_path, expected_path = args[0], args[1]
    with open(expected_path) as f:
        expected = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    allow_python311_open_modes()
    # Blender's defaults for BVH: Y up, -Z forward; global_scale 1 keeps BVH units as Blender units.
    bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=1.0, frame_start=1, use_fps_scale=False,
                            rotate_mode='NATIVE', axis_forward='-Z', axis_up='Y')
    armature = next(o for o in bpy.context.scene.objects if o.type == 'ARMATURE')
    tolerance = 1e-4 * expected["height"]
    worst = 0.0
    worst_where = ""
    for entry in expected["frames"]:
        bpy.context.scene.frame_set(entry["frame"] + 1)
        bpy.context.view_layer.update()
        for name, position in entry["joints"].items():
            if name.endswith("/End Site"):
                bone = armature.pose.bones[name[:-len("/End Site")]]
                point = armature.matrix_world @ bone.tail
            else:
                point = armature.matrix_world @ armature.pose.bones[name].head
            # Blender world (Z up) back to BVH axes (Y up): the importer mapped BVH (x, y, z) to (x, -z, y).
            in_bvh = Vector((point.x, point.z, -point.y))
            error = (in_bvh - Vector(position)).length
            if error > worst:
                worst, worst_where = error, "%s at frame %d" % (name, entry["frame"])
    print("check_bvh: %d frames, %d joints each: max distance %.3g units (%.3g of height) at %s; tolerance %.3g"
          % (len(expected["frames"]), len(expected["frames"][0]["joints"]), worst, worst / expected["height"],
             worst_where, tolerance))
    if worst > tolerance:
        print("check_bvh: FAILED")
        sys.exit(1)
    print("check_bvh: passed")


main()
