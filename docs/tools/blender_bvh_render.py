# Renders a BVH from `vmocap track --bvh` in Blender, headless, for the README's guide: imports it
# with the settings the guide gives (scale 0.01 for centimetres, forward -Z, up Y, the scene's fps
# from the BVH), gives each bone a stick mesh (armatures do not render), and renders the chosen
# frames side by side with the workbench engine on a floor.
#
#   blender -b --factory-startup -P docs/tools/blender_bvh_render.py -- motion.bvh out.png [FRAME...]
#
# FRAME: BVH frames (0-based, default the first, middle and last). Needs Blender 2.9x-3.x; works
# around Debian 12 Blender 3.4's BVH importer bug (open(..., 'rU'), the README's "one-line fix").
import builtins
import math
import os
import sys

import bpy
from mathutils import Vector

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if len(args) < 2:
    sys.exit("usage: blender -b -P blender_bvh_render.py -- motion.bvh out.png [FRAME...]")
bvh_path, out_path = os.path.abspath(args[0]), os.path.abspath(args[1])

# Blender 3.4's importer opens the file with mode 'rU', which Python 3.11 removed.
_open = builtins.open
builtins.open = lambda f, mode="r", *a, **k: _open(f, mode.replace("U", ""), *a, **k)
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=0.01, axis_forward="-Z", axis_up="Y",
                        update_scene_fps=True, update_scene_duration=True)
builtins.open = _open
scene = bpy.context.scene
arm = next(o for o in scene.objects if o.type == "ARMATURE")
first, last = (int(round(f)) for f in arm.animation_data.action.frame_range)
frames = [first + int(f) for f in args[2:]] or [first, (first + last) // 2, last]

# A stick per BVH segment (a joint to each child joint, a leaf joint to its end site), modelled at
# the rest pose and parented to the bone that moves it. The armature's bones do not follow the BVH's
# segments where a joint has several children (the Hips).
colours = {"Left": (0.25, 0.45, 0.9, 1), "Right": (0.9, 0.3, 0.25, 1)}
segments = [(b.parent, b.parent.head_local, b.head_local, b.name) for b in arm.data.bones if b.parent]
segments += [(b, b.head_local, b.tail_local, b.name) for b in arm.data.bones if not b.children]
arm.data.pose_position = "REST"
bpy.context.view_layer.update()


def attach(obj, bone, colour):
    bpy.context.view_layer.update()
    world = obj.matrix_world.copy()
    obj.parent, obj.parent_type, obj.parent_bone = arm, "BONE", bone.name
    obj.matrix_world = world
    obj.color = colour


for bone, start, end, name in segments:
    head, tail = arm.matrix_world @ start, arm.matrix_world @ end
    if (tail - head).length < 1e-4:
        continue
    colour = next((c for k, c in colours.items() if name.startswith(k)), (0.85, 0.85, 0.8, 1))
    bpy.ops.mesh.primitive_cylinder_add(vertices=12, radius=0.035, depth=(tail - head).length,
                                        location=(head + tail) / 2)
    stick = bpy.context.object
    stick.rotation_mode = "QUATERNION"
    stick.rotation_quaternion = Vector((0, 0, 1)).rotation_difference(tail - head)
    attach(stick, bone, colour)
    if name == "Head" and bone.name == "Head":  # a ball for the head
        bpy.ops.mesh.primitive_uv_sphere_add(radius=0.11, location=(head + tail) / 2)
        attach(bpy.context.object, bone, colour)
arm.data.pose_position = "POSE"

bpy.ops.mesh.primitive_plane_add(size=60, location=(0, 0, 0))
bpy.context.object.color = (0.55, 0.55, 0.55, 1)

# The camera: front-left, three-quarter, framing the character over the frames shown.
def hips_at(frame):
    scene.frame_set(frame)
    return arm.matrix_world @ arm.pose.bones[0].head

centre = sum((hips_at(f) for f in frames), Vector()) / len(frames)
cam_data = bpy.data.cameras.new("camera")
cam_data.lens = 75
camera = bpy.data.objects.new("camera", cam_data)
scene.collection.objects.link(camera)
target = Vector((centre.x, centre.y, 0.8))
camera.location = target + Vector((-2.6, -5.2, 0.9))
camera.rotation_euler = (target - camera.location).to_track_quat("-Z", "Y").to_euler()
scene.camera = camera

scene.render.engine = "BLENDER_WORKBENCH"
scene.display.shading.light = "STUDIO"
scene.display.shading.color_type = "OBJECT"
scene.display.shading.show_shadows = True
scene.display.shading.show_cavity = False
scene.render.resolution_x, scene.render.resolution_y = 420, 560
scene.render.image_settings.file_format = "PNG"
world = bpy.data.worlds.new("world")
world.color = (0.92, 0.93, 0.95)
scene.world = world

tiles = []
for i, frame in enumerate(frames):
    scene.frame_set(frame)
    scene.render.filepath = f"{out_path}.{i}.png"
    bpy.ops.render.render(write_still=True)
    tiles.append(bpy.data.images.load(scene.render.filepath))

# Side by side into one image.
w, h = scene.render.resolution_x, scene.render.resolution_y
strip = bpy.data.images.new("strip", width=w * len(tiles), height=h, alpha=False)
pixels = [0.0] * (w * len(tiles) * h * 4)
for t, tile in enumerate(tiles):
    src = list(tile.pixels)
    for y in range(h):
        row = (y * w * len(tiles) + t * w) * 4
        pixels[row:row + w * 4] = src[y * w * 4:(y + 1) * w * 4]
strip.pixels = pixels
strip.filepath_raw = out_path
strip.file_format = "PNG"
strip.save()
for i in range(len(tiles)):
    os.remove(f"{out_path}.{i}.png")
print(f"blender_bvh_render: {out_path}: BVH frames {[f - first for f in frames]} of "
      f"{last - first + 1} at {scene.render.fps / scene.render.fps_base:g} fps")
