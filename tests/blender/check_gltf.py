"""Checks that Blender's glTF importer reads a vmocap .glb as a skinned mannequin with vmocap's joints.

Run by blender_gltf_test (tests/blender/run_blender_test.sh):
    blender -b --factory-startup --python-exit-code 1 --python check_gltf.py -- FILE.glb EXPECTED.json

EXPECTED.json (written by bvh_blender_fixture): {"height": m, "fps": f, "num_frames": n, "frames":
[{"frame": i, "joints": {"Hips": [x, y, z], ...}, "segments": {"Hips": [[x, y, z], [x, y, z]], ...}}],
"bones": [names]} in glTF axes (metres, Y up), i counted from the first frame; "segments" and "bones"
optional. Asserts: one armature with a bone per joint ("bones" exactly); one mesh parented to it with
an Armature modifier and a vertex group per part; the action spans num_frames frames; the rest mesh is
as tall as the person; at each listed frame every bone's head is at its joint (1e-4 of the height) and
each part's deformed vertices centre on that part's posed segment (within 2 cm). Exits 1 on a failure.
"""
import json
import sys

import bpy
from mathutils import Vector

failures = []


def check(condition, message):
    print("check_gltf: %s: %s" % ("ok" if condition else "FAILED", message))
    if not condition:
        failures.append(message)


def to_gltf(point):
    """Blender world (Z up) back to glTF axes (Y up): the importer mapped glTF (x, y, z) to (x, -z, y)."""
    return Vector((point.x, point.z, -point.y))


def main():
    args = sys.argv[sys.argv.index("--") + 1:]
    glb_path, expected_path = args[0], args[1]
    with open(expected_path) as f:
        expected = json.load(f)
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.fps = int(round(expected["fps"]))  # one glTF frame per Blender frame
    scene.render.fps_base = 1.0
    # Shading 'SMOOTH' (the mesh is smooth): the default 'NORMALS' fails in Debian's Blender 3.4 with
    # numpy >= 1.24 (np.bool).
    bpy.ops.import_scene.gltf(filepath=glb_path, import_shading='SMOOTH')
    armatures = [o for o in scene.objects if o.type == 'ARMATURE']
    meshes = [o for o in scene.objects if o.type == 'MESH']
    check(len(armatures) == 1 and len(meshes) == 1,
          "%d armature(s), %d mesh(es)" % (len(armatures), len(meshes)))
    armature, mesh = armatures[0], meshes[0]
    bones = set(armature.data.bones.keys())
    check(bones == set(expected.get("bones", bones)) and set(expected["frames"][0]["joints"]) <= bones,
          "bones %s" % sorted(bones))
    modifiers = [m for m in mesh.modifiers if m.type == 'ARMATURE']
    check(len(modifiers) == 1 and modifiers[0].object == armature, "mesh has an Armature modifier")
    check(mesh.parent == armature, "mesh parented to the armature")
    part_groups = set(expected["frames"][0].get("segments", {}))
    groups = {g.name for g in mesh.vertex_groups}
    check(part_groups <= groups, "vertex groups %s" % sorted(groups))

    action = armature.animation_data.action if armature.animation_data else None
    check(action is not None, "armature has an action")
    first, last = (int(round(v)) for v in action.frame_range)
    check(last - first + 1 == expected["num_frames"],
          "action frames %d..%d for %d frames" % (first, last, expected["num_frames"]))

    heights = [v.co.z for v in mesh.data.vertices]
    height = (mesh.matrix_world.to_scale().z) * (max(heights) - min(heights))
    check(abs(height - expected["height"]) < 0.03 * expected["height"],
          "rest mesh height %.3f m, person %.3f m" % (height, expected["height"]))

    tolerance = 1e-4 * expected["height"]
    worst, worst_where = 0.0, ""
    worst_centre, worst_centre_where = 0.0, ""
    index_of = {g.name: g.index for g in mesh.vertex_groups}
    for entry in expected["frames"]:
        scene.frame_set(first + entry["frame"])
        bpy.context.view_layer.update()
        for name, position in entry["joints"].items():
            point = to_gltf(armature.matrix_world @ armature.pose.bones[name].head)
            error = (point - Vector(position)).length
            if error > worst:
                worst, worst_where = error, "%s at frame %d" % (name, entry["frame"])
        deformed = mesh.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
        for name, (a, b) in entry.get("segments", {}).items():
            members = [v.index for v in mesh.data.vertices
                       if any(g.group == index_of[name] and g.weight > 0.5 for g in v.groups)]
            centre = sum((to_gltf(mesh.matrix_world @ deformed.vertices[i].co) for i in members),
                         Vector()) / max(len(members), 1)
            error = (centre - (Vector(a) + Vector(b)) / 2).length
            if error > worst_centre:
                worst_centre, worst_centre_where = error, "%s at frame %d" % (name, entry["frame"])
    check(worst <= tolerance, "bone heads: max distance %.3g m at %s; tolerance %.3g"
          % (worst, worst_where, tolerance))
    check(worst_centre <= 0.02, "part centres: max distance %.3g m from the segment middle at %s"
          % (worst_centre, worst_centre_where))
    if failures:
        print("check_gltf: FAILED")
        sys.exit(1)
    print("check_gltf: passed")


main()
