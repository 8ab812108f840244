"""Renders a vmocap .glb with Blender's workbench engine (vertex colours, a floor plane, a camera in front
and to the side of the Hips) at one frame: the pictures in docs/images/gltf_blender_*.png.
Usage: blender -b --factory-startup --python bench/render_glb.py -- FILE.glb OUT.png FRAME [FPS]
"""
import bpy, sys, math
args = sys.argv[sys.argv.index("--") + 1:]
glb, out, frame = args[0], args[1], int(args[2])
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = int(args[3]) if len(args) > 3 else 30
bpy.ops.import_scene.gltf(filepath=glb, import_shading='SMOOTH')
scene.frame_set(frame)
scene.render.engine = 'BLENDER_WORKBENCH'
scene.display.shading.light = 'STUDIO'
scene.display.shading.color_type = 'VERTEX'
scene.display.shading.show_shadows = True
scene.render.resolution_x, scene.render.resolution_y = 480, 540
scene.render.film_transparent = False
world = bpy.data.worlds.new("w"); world.color = (0.8, 0.8, 0.82); scene.world = world
bpy.ops.mesh.primitive_plane_add(size=6, location=(0, 0, 0))
mesh = next(o for o in scene.objects if o.type == 'MESH' and o.name != 'Plane')
arm = next(o for o in scene.objects if o.type == 'ARMATURE')
hips = arm.matrix_world @ arm.pose.bones['Hips'].head
cam_data = bpy.data.cameras.new("cam"); cam_data.lens = 50
cam = bpy.data.objects.new("cam", cam_data); scene.collection.objects.link(cam)
cam.location = (hips.x + 2.6, hips.y - 4.2, 1.5)
direction = (hips.x - cam.location.x, hips.y - cam.location.y, 0.9 - cam.location.z)
from mathutils import Vector
cam.rotation_euler = Vector(direction).to_track_quat('-Z', 'Y').to_euler()
scene.camera = cam
arm.hide_render = True
scene.render.filepath = out
bpy.ops.render.render(write_still=True)
