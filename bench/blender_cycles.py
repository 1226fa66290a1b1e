# Blender Cycles peer for bench_render and bench_fidelity: imports a glTF, places a pinhole
# camera from a TUM pose (camera-to-world, camera x right / y down / z forward, glTF world frame)
# and renders linear EXR on the CPU with the settings that match `codedvo render` (issue 10):
# - the world colour ENV, by the same rule as ours (1 when the scene has no lights, else 0);
# - 7 bounces for every lobe, which is our --max-bounces 8 (we count the emitter vertex);
# - no clamping, glossy filter 0, light threshold 0, no adaptive sampling, no denoising;
# - a 1-px box pixel filter (ours: uniform jitter over the pixel).
# Run: blender -b --factory-startup -P blender_cycles.py -- GLB POSE W H FX FY CX CY SPP THREADS
# ENV OUT.exr [SEED [DEPTH.exr]]. OUT.exr holds R, G, B; DEPTH.exr (multilayer) adds Cycles'
# planar depth pass. Prints "cycles_seconds S" (render only, import excluded).
import sys
import time

import numpy

numpy.bool = bool  # Debian 12's glTF importer still uses the removed numpy.bool alias.

import bpy  # noqa: E402
import mathutils  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
glb, pose = args[0], [float(v) for v in args[1].split()]
width, height = int(args[2]), int(args[3])
fx, fy, cx, cy = (float(v) for v in args[4:8])
spp, threads, env, out = int(args[8]), int(args[9]), float(args[10]), args[11]
seed = int(args[12]) if len(args) > 12 else 0
depth_out = args[13] if len(args) > 13 else ""

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene

# glTF (+Y up) to Blender (+Z up): (x, y, z) -> (x, -z, y), the importer's conversion.
to_blender = mathutils.Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))
t = mathutils.Vector(pose[0:3])
q = mathutils.Quaternion((pose[6], pose[3], pose[4], pose[5]))
# Our camera axes (x right, y down, z forward) -> Blender's (x right, y up, -z forward).
flip = mathutils.Matrix(((1, 0, 0), (0, -1, 0), (0, 0, -1)))
rotation = to_blender @ q.to_matrix() @ flip
cam_data = bpy.data.cameras.new("bench")
cam_data.sensor_fit = "HORIZONTAL"
cam_data.sensor_width = 36.0
cam_data.lens = fx * 36.0 / width
cam_data.shift_x = -(cx - (width - 1) / 2.0) / width
cam_data.shift_y = (cy - (height - 1) / 2.0) / width
cam = bpy.data.objects.new("bench", cam_data)
cam.matrix_world = mathutils.Matrix.Translation(to_blender @ t) @ rotation.to_4x4()
scene.collection.objects.link(cam)
scene.camera = cam

world = bpy.data.worlds.new("bench")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs[0].default_value = (env, env, env, 1.0)
scene.world = world

scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = spp
scene.cycles.use_adaptive_sampling = False
scene.cycles.use_denoising = False
scene.cycles.seed = seed
# Paths as long as ours whatever the lobe (Cycles' defaults cap diffuse and glossy at 4): Cycles
# counts scattering events, we count surface vertices after the camera ray including the one
# whose emission ends the path, so Cycles' 7 is our 8.
scene.cycles.max_bounces = 7
scene.cycles.diffuse_bounces = 7
scene.cycles.glossy_bounces = 7
scene.cycles.transmission_bounces = 7
scene.cycles.transparent_max_bounces = 7
scene.cycles.sample_clamp_direct = 0.0
scene.cycles.sample_clamp_indirect = 0.0
scene.cycles.blur_glossy = 0.0
scene.cycles.light_sampling_threshold = 0.0
scene.cycles.pixel_filter_type = "BOX"
scene.cycles.filter_width = 1.0
if depth_out:
    scene.view_layers[0].use_pass_z = True
scene.render.threads_mode = "FIXED"
scene.render.threads = threads
scene.render.resolution_x = width
scene.render.resolution_y = height
scene.render.resolution_percentage = 100
scene.render.pixel_aspect_x = 1.0
scene.render.pixel_aspect_y = fx / fy
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.view_settings.view_transform = "Standard"
start = time.time()
bpy.ops.render.render()
print("cycles_seconds %.3f" % (time.time() - start))
result = bpy.data.images["Render Result"]
result.save_render(out)
if depth_out:
    scene.render.image_settings.file_format = "OPEN_EXR_MULTILAYER"
    result.save_render(depth_out)
