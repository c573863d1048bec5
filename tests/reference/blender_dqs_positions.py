# Manual reference check, NOT run by CI (Blender is not a project dependency): posed positions of
# `skinray pose --skinning lbs|dqs` against Blender's armature modifier with "Preserve Volume"
# off (linear blend) and on (dual quaternions). Tested with Blender 3.4.1 and its glTF importer.
# From the repository root, after building skinray (.glb models only):
#
#   blender -b --python tests/reference/blender_dqs_positions.py -- MODEL TIMES [--anim A]
#       [--skinray build/renderer/cli/skinray] [--out results.txt]
#   e.g. ... -- ../shared/models/Fox.glb 0.5416667 --anim Walk
#
# TIMES: glTF seconds, comma-separated; prefer keyframe times (Blender interpolates quaternion
# channels component-wise, glTF by slerp). The one command does it all: imports MODEL, runs
# skinray pose for each time and skinning, matches vertices by rest position (nearest neighbour
# on each mesh node's POSITION, which the importer keeps as mesh data but may reorder or merge)
# and prints max and mean |Blender - skinray| in world space over the rest bounding-box diagonal.
# Blender's evaluated mesh is in object space: matrix_world is applied (it holds e.g.
# RiggedSimple's Z_UP node rotation). Morph targets are cleared (skinray poses the rest shape).
# Seen: LBS and DQS both agree to ~1e-6 (float noise) on the shared models. DQS may differ where
# the sign rules do (reported per time: Blender picks each quaternion's sign against the running
# sum, skinray against the largest weight's) and for scaling bones (Blender ignores scale within
# 1e-4 and splits it off by Gram-Schmidt, skinray by polar decomposition).
import json, os, struct, subprocess, sys, tempfile
import numpy as np
if not hasattr(np, "bool"): np.bool = bool  # Blender 3.4's importer vs numpy >= 1.24
import bpy
from mathutils.kdtree import KDTree
from io_scene_gltf2.blender.imp.gltf2_blender_animation_utils import restore_animation_on_object

args = sys.argv[sys.argv.index("--") + 1:]
opt = {"--anim": None, "--skinray": "build/renderer/cli/skinray", "--out": None}
pos = []
while args:
    a = args.pop(0)
    if a in opt: opt[a] = args.pop(0)
    else: pos.append(a)
model, times = pos[0], [float(t) for t in pos[1].split(",")]
Z_TO_Y = np.array([[1, 0, 0], [0, 0, 1], [0, -1, 0]], float)  # Blender Z up -> glTF Y up

# --- skinray's side: rest positions in its PLY vertex order (scene DFS, primitives in order) ---
def read_glb(path):
    data = open(path, "rb").read()
    if data[:4] != b"glTF": sys.exit("expects a .glb")
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    return doc, data[28 + n:] if len(data) > 20 + n else b""

def skinray_rest(path):
    """Per mesh node in skinray's order (scene DFS, triangle primitives in order): its name and
    POSITION, the mesh-local rest positions that Blender's mesh data holds too."""
    doc, blob = read_glb(path)
    def positions(i):
        acc = doc["accessors"][i]; bv = doc["bufferViews"][acc["bufferView"]]
        off = bv.get("byteOffset", 0) + acc.get("byteOffset", 0); stride = bv.get("byteStride", 12)
        return np.array([struct.unpack_from("<3f", blob, off + k * stride) for k in range(acc["count"])])
    nodes, out = doc["nodes"], []
    stack = list(reversed(doc["scenes"][doc.get("scene", 0)]["nodes"]))
    while stack:
        nd = nodes[stack.pop()]
        if "mesh" in nd:
            mesh = doc["meshes"][nd["mesh"]]
            ps = [positions(p["attributes"]["POSITION"]) for p in mesh["primitives"] if p.get("mode", 4) == 4]
            out.append((nd.get("name") or mesh.get("name"), np.concatenate(ps)))
        stack += reversed(nd.get("children", []))
    return out

def read_ply(path):
    data = open(path, "rb").read(); end = data.index(b"end_header\n") + 11
    n = int(data[:end].split(b"element vertex ")[1].split(b"\n")[0])
    return np.frombuffer(data, "<f4", n * 6, end).reshape(n, 6)[:, :3].astype(float)

# --- Blender's side ---
bpy.ops.wm.read_factory_settings(use_empty=True)
bpy.ops.import_scene.gltf(filepath=model)  # defaults; guess_original_bind_pose keeps mesh data = POSITION
scene = bpy.context.scene
parts = skinray_rest(model)
objs = {o.name: o for o in scene.objects if o.type == 'MESH'}
meshes = []  # Blender object per mesh node (the importer names it after the node, else the mesh)
for name, _ in parts:
    o = objs.pop(name, None) or objs.pop(next(k for k in objs if k.rsplit(".", 1)[0] == name))
    meshes.append(o)
    if o.data.shape_keys: o.shape_key_clear()
doc, _ = read_glb(model)
anims = doc.get("animations", [])
ai = 0 if opt["--anim"] is None else (int(opt["--anim"]) if opt["--anim"].isdigit()
                                      else [a.get("name") for a in anims].index(opt["--anim"]))
track = anims[ai].get("name") or "Anim_%d" % ai  # the importer's NLA track names
for o in scene.objects: restore_animation_on_object(o, track)

def blender_positions(local=False):
    dg = bpy.context.evaluated_depsgraph_get(); out = []
    for o in meshes:
        ev = o.evaluated_get(dg); me = o.data if local else ev.to_mesh()
        co = np.empty(len(me.vertices) * 3); me.vertices.foreach_get("co", co); co = co.reshape(-1, 3)
        if not local: m = np.array(ev.matrix_world); co = co @ m[:3, :3].T + m[:3, 3]; ev.to_mesh_clear()
        out.append(co @ Z_TO_Y.T)
    return out

def set_preserve(on):
    for o in meshes:
        for mod in o.modifiers:
            if mod.type == 'ARMATURE': mod.use_deform_preserve_volume = on

# Match by rest position within each mesh node: keys are mesh-local, shifted apart per node.
b_local = blender_positions(local=True)
span = 10 * max(np.abs(np.concatenate([p for _, p in parts])).max(), 1)
b_key = np.concatenate([p + k * span for k, p in enumerate(b_local)])
s_key = np.concatenate([p + k * span for k, (_, p) in enumerate(parts)])
for arm in (o for o in scene.objects if o.type == 'ARMATURE'): arm.data.pose_position = 'REST'
scene.frame_set(0)
b_world = np.concatenate(blender_positions())
for arm in (o for o in scene.objects if o.type == 'ARMATURE'): arm.data.pose_position = 'POSE'
diag = np.linalg.norm(b_world.max(0) - b_world.min(0))  # of the rest (bind) pose in world space
tree = KDTree(len(s_key))
for i, p in enumerate(s_key): tree.insert(p, i)
tree.balance()
cands = []  # rest-coincident candidates (seams, unindexed corners) of each Blender vertex
for p in b_key:
    _, _, d0 = tree.find(p)
    cands.append([i for _, i, _ in tree.find_range(p, d0 + 1e-6 * diag)])
rest_err = max(np.linalg.norm(s_key[c[0]] - p) for c, p in zip(cands, b_key)) / diag

def error(b, s):  # the nearest of the candidates (coincident at rest, normally coincident posed)
    return np.array([min(np.linalg.norm(s[c] - p, axis=1)) for c, p in zip(cands, b)]) / diag

def sign_rules():
    """Per vertex: do Blender's quaternion signs (each against the running sum, in vertex group
    order) differ from skinray's (each against the largest weight's)? Then DQS differs. Also the
    largest rotation of an influence relative to the largest-weight one, in degrees."""
    flags, angle = [], 0.0
    for o in meshes:
        mod = next((m for m in o.modifiers if m.type == 'ARMATURE' and m.object), None)
        if mod is None: flags += [False] * len(o.data.vertices); continue
        pb = mod.object.pose.bones
        q = {g.index: np.array((pb[g.name].matrix @ pb[g.name].bone.matrix_local.inverted()).to_quaternion())
             for g in o.vertex_groups if g.name in pb}
        for v in o.data.vertices:
            inf = [(g.weight, q[g.group]) for g in v.groups if g.group in q and g.weight > 0]
            acc, side = np.zeros(4), set()
            pivot = max(inf, key=lambda x: x[0])[1] if inf else None
            for w, qi in inf:
                qi = -qi if qi @ acc < 0 else qi; acc += w * qi; side.add(bool(qi @ pivot < 0))
                angle = max(angle, np.degrees(2 * np.arccos(min(1.0, abs(qi @ pivot)))))
            flags.append(len(side) > 1)
    return np.array(flags, bool), angle

fps = scene.render.fps / scene.render.fps_base
lines = ["%s anim %s: %d Blender / %d skinray vertices, rest diagonal %.4g, rest match max %.1e"
         % (os.path.basename(model), track, len(b_key), len(s_key), diag, rest_err)]
with tempfile.TemporaryDirectory() as tmp:
    for t in times:
        f = t * fps  # the importer keys glTF time t at frame t * fps
        row = "t=%-6g" % t
        for skinning, on in (("lbs", False), ("dqs", True)):
            set_preserve(on); scene.frame_set(int(np.floor(f)), subframe=f - np.floor(f))
            b = np.concatenate(blender_positions()); ply = os.path.join(tmp, skinning + ".ply")
            cmd = [opt["--skinray"], "pose", model, "--anim", str(ai), "--time", repr(t),
                   "--skinning", skinning, "--method", "exact", "--out", ply]
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            e = error(b, read_ply(ply))
            row += "  %s max %.2e mean %.2e" % (skinning, e.max(), e.mean())
        differs, angle = sign_rules()
        row += " (dqs worst at rest %s; influences up to %.0f deg apart; sign rules differ at %d%s)" % (
            np.array2string(b_world[e.argmax()], precision=3), angle, differs.sum(),
            ", elsewhere max %.2e" % e[~differs].max() if differs.any() else "")
        lines.append(row)
print("\n".join(lines))
if opt["--out"]: open(opt["--out"], "a").write("\n".join(lines) + "\n")
