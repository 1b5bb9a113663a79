"""Pictures of our BVH or glTF/GLB export as Blender's own importer brings it in, at its default
settings, seen from Blender's front view (looking along +Y, +X to the right), for docs/EXPORT.md.

    blender -b --factory-startup --python scripts/blender_render.py -- \
        --frame F [--frame F ...] --out PNG [--size WxH] FILE

--frame: a Blender scene frame as the timeline shows it (BVH line k is frame 1 + k; glTF time t s
is frame t * 24). One Cycles picture per frame, side by side, each captioned with the subject's
highest and lowest point. To measure it against: a floor of 0.25 m squares at z = 0, a 1.75 m
pole in 0.25 m bands, the world axes at the origin (X red, Y green, Z blue, 0.5 m). The camera is
orthographic, so heights read off the pole wherever the subject stands, and tilted 20 degrees
down from the front view only so that the floor shows. A BVH imports as an armature, which
renders as nothing: each of its joint offsets gets an octahedral bone shape skinned rigidly to
the importer's bone, the subject's left limbs orange, right purple, the rest white.
"""

import argparse
import builtins
import importlib
import math
import re
import sys
import tempfile
import time
from pathlib import Path

import bpy
from mathutils import Vector

TILT_DEG = 20.0
POLE_M, BAND_M = 1.75, 0.25


# Debian's Blender 3.4.1 importers fail on Debian's Python and numpy; the same workarounds as
# scripts/blender_check.py (which cannot be imported: it runs its checks on import): the module
# given an attribute it lacks, for the import only.
IMPORTERS = {
    # io_anim_bvh opens the file with mode 'rU', which Python 3.11 rejects; a module global open
    # shadows the builtin for that module only.
    ".bvh": ("import_anim.bvh", "invalid mode: 'rU'", ("io_anim_bvh.import_bvh", "open",
             lambda f, mode="r", *a, **k: builtins.open(f, mode.replace("U", ""), *a, **k))),
    # io_scene_gltf2 builds meshes with np.bool, which numpy 1.24 removed.
    ".glb": ("import_scene.gltf", "has no attribute 'bool'", ("numpy", "bool", bool)),
}
IMPORTERS[".gltf"] = IMPORTERS[".glb"]  # the same importer


def import_file(path):
    """Import at the importer's defaults; the workaround only once its failure has been seen."""
    name, signature, workaround = IMPORTERS[path.suffix.lower()]
    operator = getattr(getattr(bpy.ops, name.split(".")[0]), name.split(".")[1])
    bpy.ops.wm.read_factory_settings(use_empty=True)
    try:
        operator(filepath=str(path))
    except RuntimeError as error:
        if signature not in str(error):
            raise
        # A newline first: Blender prints the operator's traceback without a final one.
        print(f"\nblender_render: the importer failed with \"{signature}\" (a known Debian "
              f"bug); importing again with {workaround[0]}.{workaround[1]} patched")
        bpy.ops.wm.read_factory_settings(use_empty=True)
        module = importlib.import_module(workaround[0])
        setattr(module, *workaround[1:])
        operator(filepath=str(path))  # failing again ends the script: no finally to restore
        delattr(module, workaround[1])


def material(name, rgb, roughness=0.6):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    inputs = mat.node_tree.nodes["Principled BSDF"].inputs
    inputs["Base Color"].default_value, inputs["Roughness"].default_value = (*rgb, 1), roughness
    return mat


def add_mesh(name, verts, faces, materials, face_materials):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata(verts, [], faces)
    for mat in materials:
        mesh.materials.append(mat)
    for poly, index in zip(mesh.polygons, face_materials):
        poly.material_index = index
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    return obj


def add_bone_shapes(arm):
    """An octahedral shape along every offset of the file: joint (bone head) to child joint, leaf
    joint to End Site (bone tail). Not Blender's bones head to tail: gaps at the shoulders and
    hips (a tail is where the importer averages the children) and the root's made-up tail. Each
    shape weighs 1 on its joint's bone, so the Armature modifier poses it rigidly."""
    sides = ("centre", "left", "right")
    verts, faces, face_mats, groups = [], [], [], {}
    for bone in arm.data.bones:
        # Coloured by the joint the offset leads to: the shoulder offset is part of the left arm.
        ends = [(c.head_local, c.name) for c in bone.children] or [(bone.tail_local, bone.name)]
        for end, name in ends:
            axis = end - bone.head_local
            length, w, waist = axis.length, max(0.1 * axis.length, 0.02), 0.1 * axis.length
            if length < 1e-3:
                continue
            turn = axis.to_track_quat("Y", "Z").to_matrix()
            shape = [(0, 0, 0), (0, length, 0), (w, waist, 0), (0, waist, w), (-w, waist, 0),
                     (0, waist, -w)]
            base = len(verts)
            verts += [bone.head_local + turn @ Vector(p) for p in shape]
            side = re.search(r"left|right", name, re.I)
            for i in range(4):
                a, b = base + 2 + i, base + 2 + (i + 1) % 4
                faces += [(base, b, a), (base + 1, a, b)]
                face_mats += [sides.index(side.group().lower() if side else "centre")] * 2
            groups.setdefault(bone.name, []).extend(range(base, base + 6))
    colours = ((0.85, 0.85, 0.8), (0.95, 0.45, 0.05), (0.45, 0.2, 0.8))
    obj = add_mesh("bones", verts, faces,
                   [material(f"bone {s}", c) for s, c in zip(sides, colours)], face_mats)
    for name, indices in groups.items():
        obj.vertex_groups.new(name=name).add(indices, 1.0, "REPLACE")
    obj.parent = arm  # the vertices are in armature space: the object sits where the armature does
    obj.modifiers.new("Armature", "ARMATURE").object = arm
    return obj


def add_cylinder(mat, start, end, radius):
    start, end = Vector(start), Vector(end)
    bpy.ops.mesh.primitive_cylinder_add(vertices=16, radius=radius, depth=(end - start).length,
                                        location=(start + end) / 2)
    bpy.context.object.rotation_euler = (end - start).to_track_quat("Z", "Y").to_euler()
    bpy.context.object.data.materials.append(mat)


def add_text(body, location, mat, size=0.1, align="CENTER"):
    curve = bpy.data.curves.new(body, "FONT")
    curve.body, curve.size, curve.align_x = body, size, align
    curve.materials.append(mat)
    obj = bpy.data.objects.new(body, curve)
    obj.location, obj.rotation_euler = location, (math.radians(90), 0, 0)  # readable from -Y
    obj.visible_shadow = False  # a label's shadow on the floor reads as a second label
    bpy.context.scene.collection.objects.link(obj)


def add_floor(half_width, half_depth=1.5):
    """0.25 m tiles at z = 0, aligned with the origin, as geometry rather than a texture. Only 3 m
    deep: an orthographic camera shows all of a deep floor, which then reads as a wall."""
    n, m = round(half_width / BAND_M), round(half_depth / BAND_M)
    tiles = [(i, j) for i in range(-n, n) for j in range(-m, m)]
    verts = [(x * BAND_M, y * BAND_M, 0) for i, j in tiles
             for x, y in ((i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1))]
    add_mesh("floor", verts, [tuple(range(4 * k, 4 * k + 4)) for k in range(len(tiles))],
             [material("floor", (0.62, 0.62, 0.6), 0.9), material("floor", (0.4, 0.4, 0.38), 0.9)],
             [(i + j) % 2 for i, j in tiles])


def add_references(pole_x):
    """The pole and the axes, and the points that frame them with their labels."""
    dark, white = material("pole dark", (0.05, 0.05, 0.05)), material("pole white", (0.9, 0.9, 0.9))
    for i in range(round(POLE_M / BAND_M)):
        add_cylinder(dark if i % 2 else white, (pole_x, 0, i * BAND_M),
                     (pole_x, 0, (i + 1) * BAND_M), 0.025)
    add_text(f"{POLE_M:g} m", (pole_x, 0, POLE_M + 0.04), dark)
    for axis, rgb in zip("XYZ", ((0.9, 0.05, 0.05), (0.05, 0.7, 0.05), (0.05, 0.15, 0.95))):
        tip = Vector([0.5 if a == axis else 0 for a in "XYZ"])
        mat = material(axis, rgb, 0.4)
        add_cylinder(mat, (0, 0, 0), tip, 0.02)
        if axis != "Y":
            add_text(axis, tip * 1.15 + Vector((0, 0, 0.02)), mat, size=0.09)
    # Seen from the front, +Y points into the picture, right behind the Z axis: a ball on its
    # tip, wider than Z, and a label beside it show where it goes.
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.045, location=(0, 0.5, 0))
    bpy.context.object.data.materials.append(bpy.data.materials["Y"])
    add_text("Y (away)", (0.07, 0.5, 0.04), bpy.data.materials["Y"], size=0.07, align="LEFT")
    return [Vector(p) for p in ((pole_x - 0.15, 0, POLE_M + 0.15), (0.65, 0, 0), (0, 0.6, 0),
                                (0, 0, 0.6), (0, 0, -0.05))]


def subject_points(objects, frame):
    """World positions of the posed, skinned vertices of the subject's meshes at a frame."""
    bpy.context.scene.frame_set(math.floor(frame), subframe=frame % 1)
    depsgraph = bpy.context.evaluated_depsgraph_get()
    points = []
    for obj in objects:
        evaluated = obj.evaluated_get(depsgraph)
        points += [evaluated.matrix_world @ v.co for v in evaluated.to_mesh().vertices]
        evaluated.to_mesh_clear()
    return points


def setup_camera(points, aspect):
    """An orthographic camera tilted TILT_DEG down from the front view, framing every point."""
    tilt = math.radians(TILT_DEG)
    right, up = Vector((1, 0, 0)), Vector((0, math.sin(tilt), math.cos(tilt)))
    forward = Vector((0, math.cos(tilt), -math.sin(tilt)))
    xs, ys = [p.dot(right) for p in points], [p.dot(up) for p in points]
    width, height = (max(xs) - min(xs)) * 1.12, (max(ys) - min(ys)) * 1.16  # room for the caption
    centre = right * (max(xs) + min(xs)) / 2 + up * ((max(ys) + min(ys)) / 2 + 0.02 * height)
    camera = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    camera.data.type, camera.data.clip_end = "ORTHO", 100
    # ortho_scale spans the image's longer side (sensor fit Auto).
    camera.data.ortho_scale = (max(width, height * aspect) if aspect >= 1
                               else max(height, width / aspect))
    camera.location, camera.rotation_euler = centre - forward * 20, (math.radians(90) - tilt, 0, 0)
    bpy.context.scene.collection.objects.link(camera)
    bpy.context.scene.camera = camera


def setup_render(size):
    scene, render = bpy.context.scene, bpy.context.scene.render
    render.engine, (render.resolution_x, render.resolution_y) = "CYCLES", size
    render.resolution_percentage = 100
    # Cycles on the CPU needs no OpenGL context (Workbench and EEVEE rendered here too, after EGL
    # errors, Workbench with flat grey shading). No denoising: Debian's build has no OIDN.
    scene.cycles.device, scene.cycles.samples, scene.cycles.use_denoising = "CPU", 64, False
    scene.view_settings.view_transform = "Standard"  # Filmic washes the colours out
    scene.world = bpy.data.worlds.new("world")  # without nodes: a uniform sky of this colour
    scene.world.color = (0.45, 0.48, 0.53)
    sun = bpy.data.objects.new("sun", bpy.data.lights.new("sun", "SUN"))
    sun.data.energy, sun.data.angle = 2.0, math.radians(5)
    sun.rotation_euler = (math.radians(45), 0, math.radians(-30))  # from above, the camera's left
    scene.collection.objects.link(sun)
    # The caption is burnt in by Blender's stamp, with every other stamp field off.
    for field in [p.identifier for p in render.bl_rna.properties]:
        if field.startswith("use_stamp_") and field != "use_stamp_note":
            setattr(render, field, False)
    render.use_stamp, render.use_stamp_note, render.stamp_font_size = True, True, 14
    render.stamp_foreground, render.stamp_background = (1, 1, 1, 1), (0, 0, 0, 0.55)


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(prog="blender -b --factory-startup --python "
                                          "scripts/blender_render.py --")
    parser.add_argument("--frame", type=float, action="append", required=True, metavar="F")
    parser.add_argument("--out", type=Path, required=True, metavar="PNG")
    parser.add_argument("--size", default="520x640", help="one frame's WxH in pixels")
    parser.add_argument("file", type=Path)
    args = parser.parse_args(argv)
    size, started = tuple(int(v) for v in args.size.split("x")), time.perf_counter()

    import_file(args.file)
    imported = list(bpy.context.scene.objects)
    subject = [o for o in imported if o.type == "MESH"] or \
        [add_bone_shapes(o) for o in imported if o.type == "ARMATURE"]  # a BVH: bones only
    poses = {frame: subject_points(subject, frame) for frame in args.frame}
    everywhere = [p for points in poses.values() for p in points]
    pole_x = min(p.x for p in everywhere) - 0.35
    add_floor(max(abs(pole_x), max(abs(p.x) for p in everywhere)) + 1.0)
    # One camera framing the subject in every pose, so that the frames compare.
    setup_camera(everywhere + add_references(pole_x), size[0] / size[1])
    setup_render(size)

    from PIL import Image  # Debian's Blender runs the system Python, which has python3-pil
    with tempfile.TemporaryDirectory() as tmp:
        pictures = []
        for i, frame in enumerate(args.frame):
            when = (f"BVH frame {frame - 1:g}" if args.file.suffix.lower() == ".bvh"
                    else f"t={frame / bpy.context.scene.render.fps:.3f} s")
            top, low = max(p.z for p in poses[frame]), min(p.z for p in poses[frame])
            text = (f"{args.file.name} frame {frame:g} ({when}): top {top:.2f} m, "
                    f"lowest {round(low, 3) + 0:.3f} m")
            print(f"blender_render: {text}")
            bpy.context.scene.render.stamp_note_text = text
            bpy.context.scene.frame_set(math.floor(frame), subframe=frame % 1)
            bpy.context.scene.render.filepath = f"{tmp}/{i}.png"
            bpy.ops.render.render(write_still=True)
            pictures.append(Image.open(f"{tmp}/{i}.png").convert("RGB"))
    sheet = Image.new("RGB", (len(pictures) * size[0], size[1]))
    for i, picture in enumerate(pictures):
        sheet.paste(picture, (i * size[0], 0))
    args.out.parent.mkdir(parents=True, exist_ok=True)
    # A 256-colour palette, undithered: some 40 % smaller, and no banding visible at this size.
    sheet.quantize(256, dither=Image.Dither.NONE).save(args.out, optimize=True)
    print(f"blender_render: wrote {args.out} ({args.out.stat().st_size // 1024} KB, "
          f"{len(pictures)} frames, Blender {bpy.app.version_string}, "
          f"{time.perf_counter() - started:.1f} s)")


main()
