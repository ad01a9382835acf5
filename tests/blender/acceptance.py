# Run by tests/blender_test.cpp inside Debian's Blender, headless:
#   BLENDER_EXTERN_DRACO_LIBRARY_PATH=build/tools/blender_draco/libextern_draco.so \
#   blender -b --factory-startup --python tests/blender/acceptance.py -- MODEL.glb DRACO.glb TAKE.glb TAKE.bvh EXPECTED.json OUT.json RENDER.png
# Imports handrig's uncompressed model, the same model Draco-compressed (decoded by our
# libextern_draco.so, tools/blender_draco), its take (glTF) and the same take as BVH with Blender's
# own importers, and writes what Blender sees to OUT.json for the C++ test to judge: bones,
# vertex groups, extras, how a posed bone moves the skin, the take's action, and every joint's
# position at the expected frames from the glTF and the BVH imports. Renders one frame (Cycles, CPU).
import json
import math
import sys

import numpy

# Debian 12: Blender 3.4's glTF importer uses numpy.bool, which NumPy 1.24 removed.
if "bool" not in numpy.__dict__:
    numpy.bool = bool

import builtins

import bpy
import io_anim_bvh.import_bvh
import mathutils.kdtree
from mathutils import Vector

# Debian 12: Blender 3.4's BVH importer opens files with mode "rU", which Python 3.11 removed.
io_anim_bvh.import_bvh.open = lambda path, mode="r", *a, **k: builtins.open(path, mode.replace("U", ""), *a, **k)

model_path, draco_path, take_path, bvh_path, expected_path, out_path, render_path = sys.argv[sys.argv.index("--") + 1:]
expected = json.load(open(expected_path))
out = {}


def to_blender(p):
    # glTF (+Y up) -> Blender (+Z up), as both importers convert: (x, y, z) -> (x, -z, y).
    return Vector((p[0], -p[2], p[1]))


def only(kind):
    found = [o for o in bpy.context.scene.objects if o.type == kind]
    assert len(found) == 1, f"expected one {kind}, found {[o.name for o in found]}"
    return found[0]


def joint_errors(arm, frame_of_key):
    # Largest distance (mm) between each pose bone's head and the expected joint position.
    worst = 0.0
    scene = bpy.context.scene
    for k, key in enumerate(expected["keys"]):
        frame = frame_of_key(k, key["time"])
        scene.frame_set(int(math.floor(frame)), subframe=frame - math.floor(frame))
        for name, p in key["joints"].items():
            head = arm.matrix_world @ arm.pose.bones[name].head
            worst = max(worst, (head - to_blender(p)).length * 1000.0)
    return worst


# --- the model, uncompressed, then the same model Draco-compressed (through our libextern_draco.so) ---
def import_model(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    arm, mesh = only("ARMATURE"), only("MESH")
    report = {"bones": [b.name for b in arm.data.bones],
              "bone_parents": {b.name: (b.parent.name if b.parent else None) for b in arm.data.bones},
              "vertices": len(mesh.data.vertices),
              "vertex_groups": [g.name for g in mesh.vertex_groups]}
    scene = bpy.context.scene
    report["extras"] = {k: (scene[k].to_dict() if hasattr(scene[k], "to_dict") else scene[k])
                        for k in ("hand", "units", "source", "measurements_mm") if k in scene.keys()}
    rest = {name: list(to_blender(p)) for name, p in expected["rest"].items()}
    report["rest_error_mm"] = max((arm.matrix_world @ b.head_local - Vector(rest[b.name])).length * 1000.0
                                  for b in arm.data.bones)

    # A posed bone moves the vertices it carries and leaves the others: the index finger's proximal
    # phalanx turned 40 degrees.
    bone = "index-finger-phalanx-proximal"
    chain = {bone, "index-finger-phalanx-intermediate", "index-finger-phalanx-distal", "index-finger-tip"}
    group_names = {g.index: g.name for g in mesh.vertex_groups}
    before = [mesh.matrix_world @ v.co for v in mesh.data.vertices]
    pb = arm.pose.bones[bone]
    pb.rotation_mode = "XYZ"
    pb.rotation_euler = (math.radians(40.0), 0.0, 0.0)
    bpy.context.view_layer.update()
    evaluated = mesh.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    carried_min, others_max, carried, others = float("inf"), 0.0, 0, 0
    for v in mesh.data.vertices:
        w = sum(g.weight for g in v.groups if group_names[g.group] in chain)
        moved = (mesh.matrix_world @ evaluated.vertices[v.index].co - before[v.index]).length * 1000.0
        if w >= 0.99:
            carried_min, carried = min(carried_min, moved), carried + 1
        elif w == 0.0 and all(not group_names[g.group].startswith("index-finger") for g in v.groups):
            others_max, others = max(others_max, moved), others + 1
    report["posed"] = {"bone": bone, "carried": carried, "carried_min_mm": carried_min if carried else None, "others": others,
                       "others_max_mm": others_max}
    pb.rotation_euler = (0.0, 0.0, 0.0)
    return report, before


def glb_extensions(path):
    # extensionsUsed of a .glb (its JSON chunk).
    data = open(path, "rb").read()
    length = int.from_bytes(data[12:16], "little")
    return json.loads(data[20:20 + length]).get("extensionsUsed", [])


out, rest_positions = import_model(model_path)
out["draco"], draco_positions = import_model(draco_path)
# Blender's export with Draco (our library's encoder), of what it just imported, and back.
reexport_path = out_path + ".draco-export.glb"
bpy.ops.export_scene.gltf(filepath=reexport_path, export_format="GLB", export_draco_mesh_compression_enable=True)
out["draco"]["export_extensions"] = glb_extensions(reexport_path)
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=reexport_path)
reexported = only("MESH")
out["draco"]["export_bones"] = len(only("ARMATURE").data.bones)
reexport_positions = [reexported.matrix_world @ v.co for v in reexported.data.vertices]
# Each Draco-imported vertex against the nearest uncompressed one (Draco may reorder vertices).
tree = mathutils.kdtree.KDTree(len(rest_positions))
for i, p in enumerate(rest_positions):
    tree.insert(p, i)
tree.balance()
out["draco"]["position_error_mm"] = max(tree.find(p)[2] for p in draco_positions) * 1000.0 if draco_positions else None
out["draco"]["export_vertices"] = len(reexport_positions)
out["draco"]["export_position_error_mm"] = (max(tree.find(p)[2] for p in reexport_positions) * 1000.0
                                            if reexport_positions else None)

# --- the take as glTF: its action, and the joints at the keys' times ---
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.context.scene.render.fps = 24
bpy.ops.import_scene.gltf(filepath=take_path)
arm = only("ARMATURE")
action = arm.animation_data.action if arm.animation_data else None
assert action is not None, "the take imported without an action"
start, end = action.frame_range
out["gltf_take"] = {"action": action.name, "frame_start": start, "frame_end": end, "fps": bpy.context.scene.render.fps,
                    "fcurves": len(action.fcurves), "keyframes": max(len(f.keyframe_points) for f in action.fcurves)}
# Blender 3.4's importer keys time t at frame t * fps (the action starts at frame 0).
out["gltf_take"]["duration_s"] = (end - start) / bpy.context.scene.render.fps
out["gltf_take"]["max_error_mm"] = joint_errors(arm, lambda k, t: t * bpy.context.scene.render.fps)

# --- a rendered frame of the glTF take two thirds into the grasp, Cycles on the CPU ---
scene = bpy.context.scene
mesh = only("MESH")
start, end = arm.animation_data.action.frame_range
scene.frame_set(int(start + 2 * (end - start) / 3))
points = [mesh.matrix_world @ Vector(c) for c in mesh.bound_box]
lo = Vector([min(p[i] for p in points) for i in range(3)])
hi = Vector([max(p[i] for p in points) for i in range(3)])
centre, extent = (lo + hi) / 2, hi - lo
# Look along the box's thinnest axis (about the palm's normal), from a little above.
thin = min(range(3), key=lambda i: extent[i])
view = Vector([1.0 if i == thin else 0.0 for i in range(3)]) + Vector((0.0, 0.0, 0.3))
cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
scene.collection.objects.link(cam)
cam.location = centre + view.normalized() * 2.4 * max(extent)
cam.rotation_euler = (centre - cam.location).to_track_quat("-Z", "Y").to_euler()
scene.camera = cam
sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
sun.data.energy = 3.0
sun.rotation_euler = (cam.location - centre).to_track_quat("Z", "Y").to_euler()
sun.rotation_euler.x += 0.4
scene.collection.objects.link(sun)
skin = bpy.data.materials.new("skin")
skin.use_nodes = True
skin.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (0.80, 0.55, 0.45, 1.0)
mesh.data.materials.clear()
mesh.data.materials.append(skin)
world = bpy.data.worlds.new("world")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Color"].default_value = (0.18, 0.2, 0.24, 1.0)
scene.world = world
scene.render.engine = "CYCLES"
scene.cycles.device = "CPU"
scene.cycles.samples = 12
scene.cycles.use_denoising = False  # Debian builds Cycles without OpenImageDenoise
scene.render.resolution_x = scene.render.resolution_y = 320
scene.render.image_settings.file_format = "PNG"
scene.render.filepath = render_path
bpy.ops.render.render(write_still=True)
out["render"] = render_path

# --- the take as BVH: frame i of the file at scene frame 1 + i ---
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=0.001, frame_start=1, use_fps_scale=False, rotate_mode="NATIVE")
arm = only("ARMATURE")
out["bvh"] = {"bones": [b.name for b in arm.data.bones],
              "frame_range": list(arm.animation_data.action.frame_range),
              "max_error_mm": joint_errors(arm, lambda k, t: 1.0 + expected["keys"][k]["frame"])}

json.dump(out, open(out_path, "w"), indent=1)
print("acceptance: wrote", out_path)
