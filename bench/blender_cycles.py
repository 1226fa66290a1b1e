# Blender Cycles peer for bench_render and bench_fidelity: imports a glTF, places a pinhole
# camera from a TUM pose (camera-to-world, camera x right / y down / z forward, glTF world frame)
# and renders linear EXR on the CPU with the settings that match `codedvo render` (issue 10):
# - the world colour ENV, by the same rule as ours (1 when the scene has no lights, else 0);
# - 7 bounces for every lobe, which is our --max-bounces 8 (we count the emitter vertex);
# - no clamping, glossy filter 0, light threshold 0, no adaptive sampling, no denoising;
# - a 1-px box pixel filter (ours: uniform jitter over the pixel);
# - no shadow terminator offsets (Cycles' per-object shadow_terminator_geometry_offset, 0.1 by
#   default, moves shadow rays off low-poly faces with smoothed normals; we trace from the face,
#   and the offset made the shared Cornell box's smoothed block 5-7 % brighter in Cycles).
# Run: blender -b --factory-startup -P blender_cycles.py -- GLB POSE W H FX FY CX CY SPP THREADS
# ENV OUT.exr [SEED [DEPTH.exr]] [--one-sided-emission] [--mask-duplicates]. OUT.exr holds R, G,
# B; DEPTH.exr (multilayer) adds Cycles' planar depth pass. Prints "cycles_seconds S" (render
# only, import excluded). The flags remove or mark Cycles' two artefacts (renderer/README.md):
# --one-sided-emission: Cycles emits from both sides of every emitter; this multiplies the
#   emission of glTF single-sided materials (the importer's use_backface_culling) by
#   1 - Backfacing, as glTF means them. Their back emission lights the scene indirectly (a
#   ceiling lamp's back lights the ceiling behind it), so no pixel mask could remove it.
# --mask-duplicates=MASK.exr: faces that duplicate another face (the same corners, either
#   winding) render black in Cycles (each ray leaving one starts on its twin). After the render,
#   a second one with those faces emitting 1 and everything else black (no bounces, 4 spp) goes
#   to MASK.exr: the pixels to exclude are those above 0. Prints "duplicate_faces N".
import sys
import time

import numpy

numpy.bool = bool  # Debian 12's glTF importer still uses the removed numpy.bool alias.

import bpy  # noqa: E402
import mathutils  # noqa: E402

args = sys.argv[sys.argv.index("--") + 1:]
flags = dict((a.split("=", 1) + [""])[:2] for a in args if a.startswith("--"))
args = [a for a in args if not a.startswith("--")]
glb, pose = args[0], [float(v) for v in args[1].split()]
width, height = int(args[2]), int(args[3])
fx, fy, cx, cy = (float(v) for v in args[4:8])
spp, threads, env, out = int(args[8]), int(args[9]), float(args[10]), args[11]
seed = int(args[12]) if len(args) > 12 else 0
depth_out = args[13] if len(args) > 13 else ""

bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=glb)
scene = bpy.context.scene


def one_sided_emission():
    """Emission Strength x (1 - Backfacing) on the single-sided materials that emit."""
    for mat in bpy.data.materials:
        if not mat.use_backface_culling or not mat.use_nodes:
            continue
        nodes, links = mat.node_tree.nodes, mat.node_tree.links
        for node in [n for n in nodes if n.type == "BSDF_PRINCIPLED"]:
            strength = node.inputs["Emission Strength"]
            if strength.is_linked or strength.default_value == 0.0:
                continue
            geometry = nodes.new("ShaderNodeNewGeometry")
            front = nodes.new("ShaderNodeMath")
            front.operation = "SUBTRACT"
            front.inputs[0].default_value = 1.0
            links.new(geometry.outputs["Backfacing"], front.inputs[1])
            scaled = nodes.new("ShaderNodeMath")
            scaled.operation = "MULTIPLY"
            scaled.inputs[1].default_value = strength.default_value
            links.new(front.outputs[0], scaled.inputs[0])
            links.new(scaled.outputs[0], strength)


def duplicate_faces():
    """The (object, face index) of every face whose world-space corners repeat another's."""
    faces = {}
    for obj in scene.objects:
        if obj.type != "MESH":
            continue
        world = obj.matrix_world
        verts = obj.data.vertices
        for poly in obj.data.polygons:
            if poly.area <= 1e-10:
                continue  # Degenerate: no pixel sees it.
            key = tuple(sorted(tuple(round(c, 4) for c in world @ verts[v].co)
                               for v in poly.vertices))
            faces.setdefault(key, []).append((obj, poly.index))
    return [f for group in faces.values() if len(group) > 1 for f in group]


def emission_material(name, strength):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.clear()
    emit = nodes.new("ShaderNodeEmission")
    emit.inputs["Strength"].default_value = strength
    out = nodes.new("ShaderNodeOutputMaterial")
    mat.node_tree.links.new(emit.outputs[0], out.inputs["Surface"])
    return mat


def render_duplicate_mask(faces, path):
    """Renders the faces white on black (camera rays only) to path."""
    black, white = emission_material("mask_black", 0.0), emission_material("mask_white", 1.0)
    marked = {(obj.name, index) for obj, index in faces}
    for obj in scene.objects:
        if obj.type != "MESH":
            continue
        obj.data.materials.clear()
        obj.data.materials.append(black)
        obj.data.materials.append(white)
        for poly in obj.data.polygons:
            poly.material_index = 1 if (obj.name, poly.index) in marked else 0
    scene.world.node_tree.nodes["Background"].inputs[0].default_value = (0, 0, 0, 1)
    scene.cycles.samples = 4
    scene.cycles.max_bounces = 0
    scene.render.image_settings.file_format = "OPEN_EXR"
    bpy.ops.render.render()
    bpy.data.images["Render Result"].save_render(path)


if "--one-sided-emission" in flags:
    one_sided_emission()
duplicates = duplicate_faces() if "--mask-duplicates" in flags else []
if "--mask-duplicates" in flags:
    print("duplicate_faces %d" % len(duplicates))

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
for obj in scene.objects:
    obj.cycles.shadow_terminator_geometry_offset = 0.0
    obj.cycles.shadow_terminator_offset = 0.0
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
if "--mask-duplicates" in flags:
    render_duplicate_mask(duplicates, flags["--mask-duplicates"])
