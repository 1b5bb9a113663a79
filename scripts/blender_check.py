"""Proof that our BVH, glTF/GLB, FBX and Collada exports come into Blender upright, facing the front
view, at real height and on the floor, through Blender's own importers at their default settings
(what a user gets from File > Import without touching the options), and that the four give one
skeleton: the same bones, at the same places, along the same axes, rolled alike.

    blender -b --factory-startup --python-exit-code 2 --python scripts/blender_check.py -- \
        [--expect-height H] [--expect-fps R] [--expect-length S] [--floor TOL] [--frame F]... [--positions-only] FILE...
    blender ... --python scripts/blender_check.py -- --same-skeleton [the checks above] FILE FILE...

Exit code 0: every file passed; 1: a check failed or a file did not import; 2: the script itself
broke (--python-exit-code). Checks:
  - upright, at every checked frame: the head joint (the bone named Head, else the highest
    joint) between 1.0 and 2.5 m above Blender's floor, and the top of the head (the head joint
    and what hangs off it: the head-top end) above every joint outside the arms;
  - facing, at the first checked frame: the horizontal direction the chest faces (the shoulders'
    left-to-right axis crossed with up) is -Y, toward Blender's front view, within 30 degrees.
    Later frames and the hips' facing are printed, not held to it: a clip may turn round;
    --any-facing prints it only (a subject who walks across the view);
  - --expect-height H: the standing height (top of head minus lowest joint, the largest over the
    checked frames) within 10 % of H;
  - a file with <stem>.positions.csv beside it (frame,time_s,node,x,y,z, Y up as the files): every
    node's world position within 1 mm of the CSV converted to Blender axes, at every frame whose
    time is a keyframe of every animation channel. --positions-only: this check alone, for
    files that are not a standing person (a test chain);
  - --expect-fps R: for an FBX, the scene's frame rate after the import is R (the FBX importer
    sets it from the file's GlobalSettings; the others leave Blender's 24, which is printed), and
    the action's span is printed for every file;
  - --expect-length S: the imported action spans S seconds of the clip (BVH: its keyed frames at
    the file's Frame Time, since Blender keys one BVH frame a scene frame; the others: their
    keyed frames at the scene's rate after the import), within half a frame;
  - --floor TOL: in every contact frame (the lowest foot joint, a joint named *Foot*, *Toe* or
    *Ankle*, moving under 0.25 m/s horizontally) that joint is within TOL m of Blender's floor;
    the median and worst over those frames are printed.
--expect-action NAME: this check alone, for an avatar given an animation: the armature's active
action after the import (the clip it plays) is NAME's (the glTF importer names it
"<animation>_<armature>" and makes the file's first animation the active one).
--same-skeleton: besides the checks above (on the same import of each file), each file's
armature at rest compared bone by bone with the first file's: the same bone names, heads within
1 mm, each bone's Y axis (along the bone) and X axis (its roll) within 1 degree, in Blender's
world; a bone's length may differ (each importer has its own rule for the last bones) and is
printed. Every joint at every frame is the positions CSV's check.

Frames (--frame F, repeatable) are Blender scene frames, as the timeline shows them; without
--frame the first, middle and last keyframes of the imported animation are checked.
  - BVH: the importer keys MOTION line k (0-based) at frame 1 + k (Start Frame 1, Scale FPS off:
    one BVH frame per Blender frame whatever the file's Frame Time, so a clip not at the scene's
    fps plays at the wrong speed until "Scale FPS" or "Update Scene FPS" is ticked).
  - glTF: the importer keys time t s at frame t * scene.render.fps (24 with --factory-startup;
    fps_base is ignored), with no offset: t = 0 is frame 0, one before the scene's first frame,
    and a 30 fps clip's frame k lands on frame 0.8 k, between integer frames (evaluated with a
    subframe).
  - FBX: the importer sets the scene's rate from GlobalSettings and keys time t at frame
    1 + t * fps (its Animation Offset, 1 by default).
  - Collada: as glTF, time t at frame t * scene fps (24: the importer keeps the scene's rate).

Blender 3.4.1 as packaged by Debian 12 needs two workarounds, applied inside this process only,
and only once the failure they fix has been seen (the output says so):
  - io_anim_bvh opens the file with mode 'rU', which Python 3.11 rejects: the importer module's
    open() drops the 'U' during the import;
  - io_scene_gltf2 builds meshes with np.bool, which numpy 1.24 removed: numpy.bool = bool
    during the import.
"""

import argparse
import builtins
import csv
import math
import re
import sys
import time
from pathlib import Path

import bpy
from mathutils import Vector

HEAD_MIN_M, HEAD_MAX_M = 1.0, 2.5
FACING_TOLERANCE_DEG = 30.0
HEIGHT_TOLERANCE = 0.10
POSITION_TOLERANCE_M = 1e-3
# A keyframe's frame is stored as float32 time * fps; anything this close is the same sample.
KEY_MATCH_FRAMES = 1e-3
# Left and right joints closer than this (a clavicle or hip joint with a zero offset) cannot
# tell left from right; the next pair down the limb is used.
MIN_PAIR_SEPARATION_M = 0.05


class BvhOpenWorkaround:
    """Python 3.11 removed open()'s 'U' mode, which io_anim_bvh.import_bvh still passes."""

    signature = "invalid mode: 'rU'"
    description = "io_anim_bvh's open(..., 'rU') given 'r' (Python 3.11 removed mode 'U')"

    def __enter__(self):
        import io_anim_bvh.import_bvh as importer

        def open_without_u(file, mode="r", *args, **kwargs):
            return builtins.open(file, mode.replace("U", ""), *args, **kwargs)

        # A module global shadows the builtin for that module only, and deleting it restores it.
        self.importer = importer
        importer.open = open_without_u
        return self

    def __exit__(self, *exc):
        del self.importer.open


class NumpyBoolWorkaround:
    """numpy 1.24 removed the np.bool alias, which io_scene_gltf2's mesh import still uses."""

    signature = "has no attribute 'bool'"
    description = "numpy.bool = bool for io_scene_gltf2 (numpy 1.24 removed the alias)"

    def __enter__(self):
        import numpy

        self.numpy = numpy
        # Not hasattr(): numpy's module __getattr__ answers it with a FutureWarning.
        self.added = "bool" not in vars(numpy)
        if self.added:
            numpy.bool = bool
        return self

    def __exit__(self, *exc):
        if self.added:
            del self.numpy.bool


class Importer:
    """One of Blender's importers, at its default settings, with the workaround its failure needs
    once that failure has been seen in this process."""

    def __init__(self, kind, operator, workaround):
        self.kind = kind
        self.operator = operator
        self.workaround = workaround
        self.workaround_needed = False

    def load(self, path, log):
        fresh_scene()
        if self.workaround is None:
            return self._run(path)
        if not self.workaround_needed:
            try:
                return self._run(path)
            except RuntimeError as error:
                if self.workaround.signature not in str(error):
                    raise
                # A newline first: Blender prints the operator's error truncated, without one.
                log(f"\n  without the workaround the {self.kind} importer fails: "
                    f"{last_error_line(error)}")
                self.workaround_needed = True
                fresh_scene()
        log(f"  workaround applied: {self.workaround.description}")
        with self.workaround:
            return self._run(path)

    def _run(self, path):
        result = self.operator(filepath=str(path))
        if "FINISHED" not in result:
            raise RuntimeError(f"the {self.kind} importer returned {sorted(result)}")


def last_error_line(error):
    """The exception line of the traceback an operator's RuntimeError carries."""
    lines = [line.strip() for line in str(error).splitlines()
             if re.match(r"\w+(Error|Exception): ", line)]
    return lines[-1] if lines else str(error).strip()


def fresh_scene():
    # Factory settings again before every file: no objects left from the previous file, and the
    # scene fps (24) the glTF importer keys times with is the factory one.
    bpy.ops.wm.read_factory_settings(use_empty=True)


GLTF_IMPORTER = Importer("glTF", lambda **kw: bpy.ops.import_scene.gltf(**kw),
                         NumpyBoolWorkaround())
IMPORTERS = {
    ".bvh": Importer("BVH", lambda **kw: bpy.ops.import_anim.bvh(**kw), BvhOpenWorkaround()),
    ".glb": GLTF_IMPORTER,
    ".gltf": GLTF_IMPORTER,
    ".fbx": Importer("FBX", lambda **kw: bpy.ops.import_scene.fbx(**kw), None),
    ".dae": Importer("Collada", lambda **kw: bpy.ops.wm.collada_import(**kw), None),
}


def scene_frame(path, frame_index, time_s):
    """The Blender scene frame a file's frame lands on (module docstring)."""
    fps = bpy.context.scene.render.fps
    suffix = path.suffix.lower()
    if suffix == ".bvh":
        return 1 + frame_index
    if suffix == ".fbx":
        return 1 + time_s * fps
    return time_s * fps


def bvh_end_sites(path):
    """{joint name: End Site length} of a BVH file: which leaf bones' tails are points of the file
    (a zero End Site, which closes a leaf JOINT, is none)."""
    sites, stack, pending = {}, [], None
    with open(path) as f:
        lines = iter(f)
        for line in lines:
            words = line.split()
            if not words:
                continue
            if words[0] in ("ROOT", "JOINT"):
                pending = words[1]
            elif words[0] == "End":
                pending = None
                next(lines)  # {
                offset = [float(v) for v in next(lines).split()[1:4]]
                sites[stack[-1]] = math.sqrt(sum(v * v for v in offset))
                next(lines)  # }
            elif words[0] == "{":
                stack.append(pending)
            elif words[0] == "}":
                stack.pop()
            elif words[0] == "MOTION":
                break
    return sites


class Skeleton:
    """The imported joints: an armature's bones, or the empties Blender makes of a glTF node
    hierarchy without a skin. Joint names are the file's; a BVH End Site is its bone's tail
    (the BVH importer puts it there), named '<bone> end'."""

    def __init__(self, scene, end_sites, log):
        """end_sites: {bone name: End Site length} of a BVH (its non-zero ones are tails that are
        points of the file), or None."""
        armatures = [o for o in scene.objects if o.type == "ARMATURE"]
        if armatures:
            self.armature = max(armatures, key=lambda o: len(o.pose.bones))
            if len(armatures) > 1:
                log(f"  note: {len(armatures)} armatures, checking '{self.armature.name}' "
                    f"({len(self.armature.pose.bones)} bones)")
            self.parents = {}
            for bone in self.armature.pose.bones:
                self.parents[bone.name] = bone.parent.name if bone.parent else None
                if end_sites and not bone.children and end_sites.get(bone.name, 0) > 1e-9:
                    self.parents[f"{bone.name} end"] = bone.name
            animated = [self.armature]
        else:
            self.armature = None
            empties = [o for o in scene.objects if o.type == "EMPTY"]
            if not empties:
                raise RuntimeError("no armature and no empties were imported")
            log(f"  note: no armature: Blender imported the {len(empties)} nodes as empties "
                f"(a glTF skeleton without a skin)")
            self.objects = {o.name: o for o in empties}
            self.parents = {o.name: (o.parent.name if o.parent in empties else None)
                            for o in empties}
            animated = empties
        self.fcurves = [fc for o in animated if o.animation_data and o.animation_data.action
                        for fc in o.animation_data.action.fcurves]
        self.children = {name: [] for name in self.parents}
        for name, parent in self.parents.items():
            if parent is not None:
                self.children[parent].append(name)

    def positions(self, frame):
        """World positions of every joint at a scene frame (fractional frames via subframe)."""
        whole = math.floor(frame)
        bpy.context.scene.frame_set(whole, subframe=frame - whole)
        if self.armature is None:
            return {name: o.matrix_world.translation.copy() for name, o in self.objects.items()}
        world = self.armature.matrix_world
        result = {}
        for bone in self.armature.pose.bones:
            result[bone.name] = world @ bone.head
            if f"{bone.name} end" in self.parents:
                result[f"{bone.name} end"] = world @ bone.tail
        return result

    def keyframes(self):
        """Frames keyed on every animation channel, and all keyed frames."""
        per_curve = [sorted({round(k.co.x / KEY_MATCH_FRAMES) for k in fc.keyframe_points})
                     for fc in self.fcurves]
        if not per_curve:
            return [], []
        common = set(per_curve[0]).intersection(*per_curve[1:])
        every = set().union(*per_curve)
        return ([k * KEY_MATCH_FRAMES for k in sorted(common)],
                [k * KEY_MATCH_FRAMES for k in sorted(every)])

    def depth(self, name):
        d = 0
        while self.parents[name] is not None:
            name = self.parents[name]
            d += 1
        return d

    def ancestors(self, name):
        chain = [name]
        while self.parents[chain[-1]] is not None:
            chain.append(self.parents[chain[-1]])
        return chain

    def subtree(self, name):
        names = [name]
        for n in names:
            names.extend(self.children[n])
        return names


def side_of(name):
    """('L' or 'R', the name without the side) for Left*/Right*, LHipJoint, arm.L, l_arm ...;
    None for a name without a side (lowerback and lhand: too ambiguous to guess)."""
    patterns = (r"(left|right)", r"^([LR])(?=[A-Z_.:-])", r"[_.:-]([LRlr])$", r"^([LRlr])[_.-]")
    for flags, pattern in zip((re.I, 0, 0, 0), patterns):
        match = re.search(pattern, name, flags)
        if match:
            base = (name[:match.start(1)] + name[match.end(1):]).lower().strip("_.:-")
            return match.group(1)[0].upper(), base
    return None


def left_right_pairs(skeleton, positions):
    """(chest pair, hip pair): the left and right joints the facing is read from, None without
    Left/Right names. Left/right pairs are grouped by the joint they branch from: the arms branch
    highest up the spine (the deepest branching joint), the legs lowest; in each group the pair
    nearest the branch that is more than 5 cm apart is taken (the shoulders, the hip joints).
    A rig that branches everything from one joint gives the same pair twice."""
    sides = {}
    for name in skeleton.parents:
        side = side_of(name)
        if side:
            sides.setdefault(side[1], {})[side[0]] = name
    pairs = [(s["L"], s["R"]) for s in sides.values() if "L" in s and "R" in s and
             (positions[s["L"]] - positions[s["R"]]).length > MIN_PAIR_SEPARATION_M]
    if not pairs:
        return None, None

    def branch(pair):
        right_chain = set(skeleton.ancestors(pair[1]))
        return next((a for a in skeleton.ancestors(pair[0]) if a in right_chain), None)

    branches = {pair: branch(pair) for pair in pairs}
    rooted = [b for b in branches.values() if b is not None]
    if not rooted:
        return None, None

    def nearest(branch_joint):
        group = [p for p in pairs if branches[p] == branch_joint]
        return min(group, key=lambda p: skeleton.depth(p[0]))

    return (nearest(max(rooted, key=skeleton.depth)),
            nearest(min(rooted, key=skeleton.depth)))


def facing(left, right):
    """The horizontal direction a subject faces whose left joint is at `left`: the left-to-right
    axis crossed with Blender's up (+Z) gives forward, -Y for a subject whose left is +X.
    Returns (name, degrees away from -Y) or None when left and right are one above the other."""
    lr = left - right
    forward = Vector((lr.y, -lr.x))
    if forward.length < 1e-6:
        return None
    off_front = abs(math.degrees(math.atan2(forward.x, -forward.y)))
    axes = {"-Y (toward the front view)": (0, -1), "+Y (away from the front view)": (0, 1),
            "+X (toward the right view)": (1, 0), "-X (toward the left view)": (-1, 0)}
    name = max(axes, key=lambda a: forward.normalized().dot(Vector(axes[a])))
    return name, off_front


def head_joint(skeleton, positions):
    names = {n.lower(): n for n in skeleton.parents}
    if "head" in names:
        return names["head"], ""
    ending = [n for n in skeleton.parents if n.lower().endswith("head")]
    if ending:
        return min(ending, key=len), ""
    return max(positions, key=lambda n: positions[n].z), " (no Head bone: the highest joint)"


def read_positions_csv(path):
    """{frame: (time_s, {node: position in Blender axes})}; glTF's Y up, +Z toward the viewer
    becomes Blender's Z up, -Y toward the front view: (x, y, z) -> (x, -z, y)."""
    frames = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            entry = frames.setdefault(int(row["frame"]), (float(row["time_s"]), {}))
            x, y, z = (float(row[c]) for c in "xyz")
            entry[1][row["node"]] = Vector((x, -z, y))
    return frames


def check_positions(skeleton, path, csv_path, log):
    """Failures of the world positions against the CSV. Compared only at frames keyed on every
    channel: between keys Blender interpolates quaternions component-wise (glTF slerps), and a
    key-reduced file is not the CSV's motion there anyway; the error over all CSV frames is
    printed for information."""
    try:
        expected = read_positions_csv(csv_path)
    except (OSError, KeyError, TypeError, ValueError) as error:
        return [f"cannot read {csv_path.name}: {type(error).__name__} {error}"]
    missing = sorted({n for _, nodes in expected.values() for n in nodes} - set(skeleton.parents))
    if missing:
        return [f"{csv_path.name}: nodes not in Blender: {', '.join(missing)}"]
    common, _ = skeleton.keyframes()
    keyed = {round(f / KEY_MATCH_FRAMES) for f in common}
    worst_keyed = worst_all = (0.0, None, None)
    compared = 0
    for frame_index, (time_s, nodes) in sorted(expected.items()):
        at = scene_frame(path, frame_index, time_s)
        actual = skeleton.positions(at)
        error, node = max(((actual[n] - p).length, n) for n, p in nodes.items())
        worst_all = max(worst_all, (error, node, frame_index), key=lambda w: w[0])
        if round(at / KEY_MATCH_FRAMES) in keyed:
            compared += 1
            worst_keyed = max(worst_keyed, (error, node, frame_index), key=lambda w: w[0])
    if compared:
        log(f"  positions vs {csv_path.name}: {compared} of {len(expected)} frames keyed on "
            f"every channel, max error {worst_keyed[0] * 1000:.4f} mm (node {worst_keyed[1]}, "
            f"CSV frame {worst_keyed[2]})")
    if compared < len(expected):
        log(f"    (information) over all {len(expected)} CSV frames, interpolated by Blender: "
            f"max error {worst_all[0] * 1000:.4f} mm (node {worst_all[1]}, "
            f"CSV frame {worst_all[2]})")
    if compared == 0:
        return [f"{csv_path.name}: no CSV frame falls on a keyframe of every channel"]
    if worst_keyed[0] > POSITION_TOLERANCE_M:
        return [f"positions off by {worst_keyed[0] * 1000:.3f} mm > "
                f"{POSITION_TOLERANCE_M * 1000:g} mm ({worst_keyed[1]}, "
                f"CSV frame {worst_keyed[2]})"]
    return []


def file_frame_label(path, frame):
    suffix = path.suffix.lower()
    if suffix == ".bvh":
        return f"BVH frame {frame - 1:g}"
    offset = 1 if suffix == ".fbx" else 0
    return f"t={(frame - offset) / bpy.context.scene.render.fps:.4f} s"


FOOT_WORDS = ("foot", "toe", "ankle")
CONTACT_SPEED_M_S = 0.25


def check_floor(skeleton, frames, tolerance, log):
    """Failures of the floor check (module docstring) over `frames` (every keyframe)."""
    feet = [n for n in skeleton.parents if any(w in n.lower() for w in FOOT_WORDS)]
    if not feet:
        return ["--floor: no joint named *Foot*, *Toe* or *Ankle*"]
    lowest = []
    for frame in frames:
        positions = skeleton.positions(frame)
        name = min(feet, key=lambda n: positions[n].z)
        lowest.append((frame, name, positions[name].copy()))
    fps = bpy.context.scene.render.fps
    contact = []
    for i, (frame, name, p) in enumerate(lowest):
        neighbours = [lowest[k] for k in (i - 1, i + 1) if 0 <= k < len(lowest)]
        speeds = [math.hypot(q.x - p.x, q.y - p.y) / (abs(f - frame) / fps)
                  for f, _, q in neighbours if f != frame]
        if speeds and min(speeds) < CONTACT_SPEED_M_S:
            contact.append((abs(p.z), p.z, frame, name))
    if not contact:
        return ["--floor: no contact frame (no foot ever still)"]
    heights = sorted(c[0] for c in contact)
    worst = max(contact)
    log(f"  floor: {len(contact)} contact frames of {len(frames)}, lowest foot joint median "
        f"{heights[len(heights) // 2] * 100:.2f} cm, worst {worst[1] * 100:.2f} cm "
        f"({worst[3]} at frame {worst[2]:g}) from the floor")
    if worst[0] > tolerance:
        return [f"lowest foot joint {worst[1] * 100:.2f} cm from the floor at frame {worst[2]:g} "
                f"({worst[3]}), more than {tolerance * 100:g} cm"]
    return []


def check_frame(skeleton, frame, label, pairs, enforce_facing, log):
    """(failures, standing height) of one frame."""
    positions = skeleton.positions(frame)
    failures = []
    head, head_note = head_joint(skeleton, positions)
    head_z = positions[head].z
    head_chain = skeleton.subtree(head)
    head_top = max(head_chain, key=lambda n: positions[n].z)
    lowest = min(positions, key=lambda n: positions[n].z)
    standing = positions[head_top].z - positions[lowest].z

    chest, hips = pairs
    facing_text = ""
    if chest is not None:
        for what, pair in (("chest", chest), ("hips", hips)):
            direction = facing(positions[pair[0]], positions[pair[1]])
            if direction is None:
                text = f"{what} facing undefined ({pair[0]} above {pair[1]}: lying on its side)"
            else:
                text = (f"{what} facing {direction[0]} {direction[1]:.1f} deg off -Y "
                        f"[{pair[0]}/{pair[1]}]")
            facing_text += ", " + text
            if what == "chest" and enforce_facing and (
                    direction is None or direction[1] > FACING_TOLERANCE_DEG):
                failures.append(f"{label}: {text}; wanted -Y (the front view) within "
                                f"{FACING_TOLERANCE_DEG:g} deg")

    # The arms may rise above the head (and hang off the chest pair); nothing else may.
    arms = skeleton.subtree(chest[0]) + skeleton.subtree(chest[1]) if chest else []
    others = [n for n in positions if n not in head_chain and n not in arms]
    above_head = max(others, key=lambda n: positions[n].z, default=None)
    if not HEAD_MIN_M <= head_z <= HEAD_MAX_M:
        failures.append(f"{label}: head {head} at {head_z:.3f} m, outside "
                        f"{HEAD_MIN_M:g}..{HEAD_MAX_M:g} m (lying down, upside down or wrong unit)")
    if above_head is not None and positions[above_head].z >= positions[head_top].z:
        failures.append(f"{label}: {above_head} ({positions[above_head].z:.3f} m) is above the "
                        f"head ({head_top} {positions[head_top].z:.3f} m): not upright")

    log(f"  frame {frame:g} ({label}): head {head}{head_note} {head_z:.3f} m, "
        f"head top {head_top} {positions[head_top].z:.3f} m, lowest {lowest} "
        f"{positions[lowest].z:.3f} m{facing_text}{'  FAIL' if failures else ''}")
    return failures, standing


def check_file(path, args, log, rest=None):
    """Failures of one file (an empty list: it passed); with `rest`, rest[path] the armature's
    bones at rest (rest_bones)."""
    importer = IMPORTERS.get(path.suffix.lower())
    if importer is None:
        return ["not a .bvh, .glb, .gltf, .fbx or .dae file"]
    if not path.is_file():
        return ["no such file"]
    started = time.perf_counter()
    try:
        importer.load(path, log)
    except RuntimeError as error:
        return [f"the {importer.kind} importer failed: {last_error_line(error)}"]
    log(f"  imported in {time.perf_counter() - started:.2f} s")
    if rest is not None:
        try:
            rest[path] = rest_bones()
        except RuntimeError as error:
            return [str(error)]
    try:
        # End Sites (bone tails) only for BVH: a glTF, FBX or Collada leaf bone's tail is made up
        # by the importer's bone-direction heuristic, not a point of the file.
        sites = bvh_end_sites(path) if path.suffix.lower() == ".bvh" else None
        skeleton = Skeleton(bpy.context.scene, sites, log)
    except RuntimeError as error:
        return [str(error)]

    if args.frame:
        frames = sorted(args.frame)
    else:
        _, keyed = skeleton.keyframes()
        if not keyed:
            return ["no animation was imported"]
        frames = sorted({keyed[0], keyed[len(keyed) // 2], keyed[-1]})
    suffix = path.suffix.lower()
    fps = bpy.context.scene.render.fps / bpy.context.scene.render.fps_base
    if suffix == ".bvh":
        log(f"  BVH frame k is Blender frame 1 + k; the file's {bvh_fps(path)} plays at the "
            f"scene's {fps:g} fps")
    elif suffix == ".fbx":
        log(f"  time t is Blender frame 1 + t * {fps:g} (scene fps after the import)")
    else:
        log(f"  time t is Blender frame t * {fps:g} (scene fps)")

    csv_path = path.with_name(path.stem + ".positions.csv")
    has_csv = csv_path.is_file()
    if args.expect_action:
        action = skeleton.armature.animation_data.action if (
            skeleton.armature and skeleton.armature.animation_data) else None
        name = action.name if action else None
        log(f"  active action: {name} (of {len(bpy.data.actions)} actions)")
        if name is None or not (name == args.expect_action or name.startswith(args.expect_action + "_")):
            return [f"the active action is {name}, not {args.expect_action}'s"]
        return []
    if args.positions_only:
        return (check_positions(skeleton, path, csv_path, log) if has_csv
                else [f"--positions-only without {csv_path.name}"])

    failures = []
    if args.expect_fps or args.expect_length:
        _, keyed = skeleton.keyframes()
        # A BVH's frames are scene frames whatever its Frame Time: its span is in the file's rate.
        rate = bvh_rate(path) if suffix == ".bvh" else fps
        span = (keyed[-1] - keyed[0]) / rate if keyed else 0
        log(f"  scene at {fps:g} fps; the action spans frames {keyed[0]:g}-{keyed[-1]:g}: "
            f"{span:.4f} s{' at the file' + chr(39) + 's rate' if suffix == '.bvh' else ''}")
        if args.expect_fps and suffix == ".fbx" and abs(fps - args.expect_fps) > 1e-3 * args.expect_fps:
            failures.append(f"the scene plays at {fps:g} fps after the import, expected "
                            f"{args.expect_fps:g}")
        if args.expect_length is not None and abs(span - args.expect_length) > 0.5 / rate:
            failures.append(f"the action spans {span:.4f} s, expected {args.expect_length:g} s")
    if args.floor is not None:
        _, keyed = skeleton.keyframes()
        failures += check_floor(skeleton, keyed, args.floor, log)
    pairs = left_right_pairs(skeleton, skeleton.positions(frames[0]))
    if pairs[0] is None:
        failures.append("no Left/Right joint pair to read the facing from")
    standing = []
    for frame in frames:
        # The facing is held to -Y at the first checked frame only: a clip may turn round later
        # (a mocap actor walking a circle; our test clip's root turns 0.03 rad a frame).
        frame_failures, height = check_frame(skeleton, frame, file_frame_label(path, frame),
                                             pairs, frame == frames[0] and not args.any_facing, log)
        failures += frame_failures
        standing.append(height)
    log(f"  standing height {max(standing):.3f} m (top of head minus lowest joint, "
        f"the largest of the checked frames)")
    if args.expect_height and abs(max(standing) - args.expect_height) > \
            HEIGHT_TOLERANCE * args.expect_height:
        failures.append(f"standing height {max(standing):.3f} m, expected "
                        f"{args.expect_height:g} m +-{HEIGHT_TOLERANCE:.0%}")

    if has_csv:
        failures += check_positions(skeleton, path, csv_path, log)
    return failures


def bvh_rate(path):
    """The BVH's frames a second, from its Frame Time (0 without one)."""
    with open(path) as f:
        for line in f:
            if line.strip().lower().startswith("frame time:"):
                return 1 / float(line.split(':')[1])
    return 0.0


def bvh_fps(path):
    rate = bvh_rate(path)
    return f"{rate:g} fps" if rate else "frame rate (no Frame Time)"


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    parser = argparse.ArgumentParser(
        prog="blender -b --factory-startup --python-exit-code 2 "
             "--python scripts/blender_check.py --",
        description="Import BVH/glTF/FBX/Collada files with Blender's default importers and check "
                    "the subject stands upright, faces the front view (-Y), has the right height "
                    "and stands on the floor; or compare their skeletons.")
    parser.add_argument("--expect-height", type=float, metavar="H",
                        help="the subject's standing height in metres (10%% tolerance)")
    parser.add_argument("--frame", type=float, action="append", metavar="F",
                        help="a Blender scene frame to check (repeatable; fractions allowed); "
                             "default: the first, middle and last keyframes")
    parser.add_argument("--positions-only", action="store_true",
                        help="only compare with <stem>.positions.csv (not a standing person)")
    parser.add_argument("--any-facing", action="store_true",
                        help="print the facing, do not hold it to -Y (a subject walking across the view)")
    parser.add_argument("--expect-fps", type=float, metavar="R",
                        help="an FBX's: the scene's frame rate after the import")
    parser.add_argument("--expect-length", type=float, metavar="S",
                        help="the imported action's span in seconds")
    parser.add_argument("--floor", type=float, metavar="TOL",
                        help="the lowest foot joint within TOL m of the floor in contact frames")
    parser.add_argument("--expect-action", metavar="NAME",
                        help="only check that the armature's active action is NAME's")
    parser.add_argument("--same-skeleton", action="store_true",
                        help="also compare the files' armatures at rest, bone by bone")
    parser.add_argument("files", nargs="+", metavar="FILE", type=Path)
    return parser.parse_args(argv)


SAME_HEAD_M = 1e-3
SAME_AXIS_DEG = 1.0


def rest_bones():
    """{bone: (head, Y axis, X axis, length, centred)} of the imported armature at rest, in
    Blender's world."""
    armatures = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    if not armatures:
        raise RuntimeError("no armature imported")
    arm = max(armatures, key=lambda o: len(o.data.bones))
    out = {}
    for bone in arm.data.bones:
        m = arm.matrix_world @ bone.matrix_local
        rot = m.to_3x3().normalized()
        children = [arm.matrix_world @ c.head_local for c in bone.children]
        centre = sum(children, Vector()) / len(children) if children else None
        out[bone.name] = (m.translation.copy(), rot.col[1].copy(), rot.col[0].copy(),
                          (arm.matrix_world @ bone.tail_local - arm.matrix_world @ bone.head_local).length,
                          centre is not None and (centre - m.translation).length < SAME_HEAD_M)
    return out


def same_skeleton(files, bones, log):
    """Failures of the bone-by-bone comparison with the first file, from each file's rest bones
    (`bones`; a file missing there did not import)."""
    missing = [path.name for path in files if path not in bones]
    if missing:
        return [f"not compared: {', '.join(missing)} did not import"]
    for path in files:
        log(f"{path.name}: {len(bones[path])} bones")
    first = files[0]
    failures = []
    for path in files[1:]:
        a, b = bones[first], bones[path]
        if set(a) != set(b):
            failures.append(f"{path.name}: bones differ from {first.name}'s: only in {first.name}: "
                            f"{sorted(set(a) - set(b))}, only in {path.name}: {sorted(set(b) - set(a))}")
            continue
        # Blender's glTF importer (its default Temperance heuristic) points a bone at the centre
        # of its children; where they average to the bone's own head (the vitruvian hips: spine
        # above, thighs below either side) it has no direction and the importer picks one.
        exempt = sorted(n for n in a if a[n][4]) if path.suffix.lower() in (".glb", ".gltf") else []
        if exempt:
            log(f"{path.name}: not compared for direction and roll (children centred on the head, "
                f"no direction for the glTF importer): {', '.join(exempt)}")
        oriented = [n for n in a if n not in exempt]
        worst_head = max(((a[n][0] - b[n][0]).length, n) for n in a)
        worst_y = max((math.degrees(a[n][1].angle(b[n][1], 0.0)), n) for n in oriented)
        worst_x = max((math.degrees(a[n][2].angle(b[n][2], 0.0)), n) for n in oriented)
        lengths = max((abs(a[n][3] - b[n][3]), n) for n in a)
        log(f"{path.name} vs {first.name}: {len(a)} bones; heads within {worst_head[0] * 1000:.3f} mm "
            f"({worst_head[1]}), along-bone axes within {worst_y[0]:.3f} deg ({worst_y[1]}), rolls "
            f"within {worst_x[0]:.3f} deg ({worst_x[1]}); lengths differ by up to "
            f"{lengths[0] * 100:.1f} cm ({lengths[1]})")
        if worst_head[0] > SAME_HEAD_M:
            failures.append(f"{path.name}: {worst_head[1]}'s head {worst_head[0] * 1000:.3f} mm from "
                            f"{first.name}'s")
        for what, (angle, name) in (("direction", worst_y), ("roll", worst_x)):
            if angle > SAME_AXIS_DEG:
                failures.append(f"{path.name}: {name}'s {what} {angle:.2f} deg from {first.name}'s")
    return failures


def main():
    args = parse_args()
    started = time.perf_counter()
    failed = []
    rest = {} if args.same_skeleton else None
    for path in args.files:
        print(f"{path}:")
        failures = check_file(path, args, print, rest)
        for failure in failures:
            print(f"  FAIL {path.name}: {failure}")
        print(f"  {'FAIL' if failures else 'OK'}")
        if failures:
            failed.append(path.name)
    if args.same_skeleton:
        print("--same-skeleton:")
        failures = same_skeleton(args.files, rest, print)
        for failure in failures:
            print(f"  FAIL {failure}")
        print(f"  {'FAIL' if failures else 'OK'}")
    different = bool(args.same_skeleton and failures)
    print(f"blender_check: {'FAIL' if failed or different else 'OK'}: {len(args.files) - len(failed)} of "
          f"{len(args.files)} files passed{': failed ' + ', '.join(failed) if failed else ''}"
          f"{'; not one skeleton' if different else ''} "
          f"(Blender {bpy.app.version_string}, {time.perf_counter() - started:.1f} s)")
    sys.stdout.flush()
    sys.exit(1 if failed or different else 0)


main()
