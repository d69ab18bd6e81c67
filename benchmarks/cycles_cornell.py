# Render the bundled Cornell box with Blender's Cycles, matched to nytr's conventions.
#
#   blender -b --factory-startup -t THREADS --python-exit-code 1 -P benchmarks/cycles_cornell.py -- \
#       OUT.exr SPP THREADS WIDTH HEIGHT [--obj FILE.obj] [--verify] [--seed N] [--glass MTL [--ior N]]
#
# Written for Blender 3.4 (Debian 12). The geometry is built directly from the OBJ numbers
# (no importer, no axis conversion: Blender coordinates == OBJ coordinates, same triangles, same
# winding). Materials come from the OBJ's MTL (Kd -> Diffuse BSDF, Ke -> front-face Emission).
# --glass MTL (repeatable) renders that material as a sharp Glass BSDF of index --ior (default 1.5),
# as nytr's "dielectric" node (the caustic scene of benchmarks/bdpt_vs_pt.sh).
# --verify additionally (1) imports the OBJ with bpy.ops.wm.obj_import (identity axes) and checks
# that the importer would give the same triangles, (2) checks Blender's camera projection against
# an independent pinhole model (the one nytr's --camera-pos/--camera-look/--camera-up/--fov
# describes), and (3) after rendering, finds the light's footprint in the EXR and compares it with
# its projected rectangle.
#
# Prints one machine-readable line on stdout:
#   CYCLES_RESULT render_wall_s=... render_cpu_s=... samples=... samples_per_s=... width=... height=... spp=... threads=...
import argparse
import math
import os
import sys
import time

import bpy
from mathutils import Matrix, Vector

HERE = os.path.dirname(os.path.abspath(__file__))
DEFAULT_OBJ = os.path.join(HERE, "..", "pipelines", "scenes", "cornell-box", "cornell-box.obj")


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="cycles_cornell.py")
    p.add_argument("output", help="output EXR (float, linear beauty RGBA)")
    p.add_argument("spp", type=int)
    p.add_argument("threads", type=int)
    p.add_argument("width", type=int)
    p.add_argument("height", type=int)
    p.add_argument("--obj", default=DEFAULT_OBJ)
    p.add_argument("--camera-pos", default="278,273,-800")
    p.add_argument("--camera-look", default="278,273,0")
    p.add_argument("--camera-up", default="0,1,0")
    p.add_argument("--fov", type=float, default=39.3077, help="vertical field of view, degrees")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--verify", action="store_true")
    p.add_argument("--glass", action="append", default=[], metavar="MATERIAL",
                   help="render this MTL material as a smooth dielectric (Glass BSDF, sharp) instead of Kd")
    p.add_argument("--ior", type=float, default=1.5, help="index of refraction of the --glass materials")
    a = p.parse_args(argv)
    for k in ("camera_pos", "camera_look", "camera_up"):
        setattr(a, k, Vector([float(x) for x in getattr(a, k).split(",")]))
    return a


def log(msg):
    print(f"cycles_cornell: {msg}", file=sys.stderr, flush=True)


# --------------------------------------------------------------------------- OBJ / MTL
def parse_obj(path):
    """Returns ([(name, material, [tri vertices...]), ...], mtllib). Triangles and polygons as written."""
    verts, objects, mtllib = [], [], None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "o":
                objects.append([t[1], None, []])
            elif t[0] == "usemtl":
                objects[-1][1] = t[1]
            elif t[0] == "mtllib":
                mtllib = t[1]
            elif t[0] == "f":
                idx = [int(x.split("/")[0]) for x in t[1:]]
                objects[-1][2].append([verts[i - 1 if i > 0 else len(verts) + i] for i in idx])
    return objects, mtllib


def parse_mtl(path):
    mats, cur = {}, None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "newmtl":
                cur = mats.setdefault(t[1], {})
            elif t[0] in ("Kd", "Ke"):
                cur[t[0]] = tuple(float(x) for x in t[1:4])
    return mats


# --------------------------------------------------------------------------- scene
def make_material(name, m, glass_ior=None):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nt.nodes.clear()
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    out.target = "ALL"
    if glass_ior is not None:
        # nytr's "dielectric" node: smooth, colourless, Fresnel-weighted reflection and refraction.
        glass = nt.nodes.new("ShaderNodeBsdfGlass")
        glass.distribution = "SHARP"
        glass.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        glass.inputs["IOR"].default_value = glass_ior
        nt.links.new(glass.outputs["BSDF"], out.inputs["Surface"])
        return mat
    diff = nt.nodes.new("ShaderNodeBsdfDiffuse")
    diff.inputs["Color"].default_value = (*m.get("Kd", (0.0, 0.0, 0.0)), 1.0)
    diff.inputs["Roughness"].default_value = 0.0  # Lambert (0 = Lambert, >0 = Oren-Nayar)
    ke = m.get("Ke", (0.0, 0.0, 0.0))
    if max(ke) > 0.0:
        # One-sided emission (nytr: MTL Ke is radiance from the front face only). Cycles' Emission
        # closure is two-sided, so gate it with Geometry.Backfacing: Mix(fac=backfacing) picks the
        # emission on the front (fac 0) and the empty second input (no closure) on the back.
        # The Backfacing flag is evaluated per ray, also when the light is sampled (NEE), so this
        # is consistent for camera rays, BSDF-sampled rays and light samples.
        emit = nt.nodes.new("ShaderNodeEmission")
        emit.inputs["Color"].default_value = (*ke, 1.0)
        emit.inputs["Strength"].default_value = 1.0  # strength 1: radiance == colour
        geom = nt.nodes.new("ShaderNodeNewGeometry")
        gate = nt.nodes.new("ShaderNodeMixShader")
        nt.links.new(geom.outputs["Backfacing"], gate.inputs["Fac"])
        nt.links.new(emit.outputs["Emission"], gate.inputs[1])
        add = nt.nodes.new("ShaderNodeAddShader")
        nt.links.new(diff.outputs["BSDF"], add.inputs[0])
        nt.links.new(gate.outputs["Shader"], add.inputs[1])
        nt.links.new(add.outputs["Shader"], out.inputs["Surface"])
        mat.cycles.sample_as_light = True  # multiple importance sampling of the emitter
    else:
        nt.links.new(diff.outputs["BSDF"], out.inputs["Surface"])
    return mat


def build_scene(args):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    objects, mtllib = parse_obj(args.obj)
    mats = parse_mtl(os.path.join(os.path.dirname(args.obj), mtllib))
    materials = {name: make_material(name, m, args.ior if name in args.glass else None) for name, m in mats.items()}
    for name, matname, faces in objects:
        verts, polys, index = [], [], {}
        for face in faces:
            poly = []
            for v in face:
                if v not in index:  # share identical positions within an object (does not move anything)
                    index[v] = len(verts)
                    verts.append(v)
                poly.append(index[v])
            polys.append(poly)
        mesh = bpy.data.meshes.new(name)
        mesh.from_pydata(verts, [], polys)
        if mesh.validate(verbose=True):
            raise RuntimeError(f"{name}: Blender had to correct the mesh")
        mesh.materials.append(materials[matname])
        for p in mesh.polygons:
            p.use_smooth = False  # flat: shading normal == geometric normal
        ob = bpy.data.objects.new(name, mesh)
        for attr in ("shadow_terminator_offset", "shadow_terminator_geometry_offset"):
            if hasattr(ob, attr):
                setattr(ob, attr, 0.0)
        scene.collection.objects.link(ob)
    return scene, objects


def look_at_matrix(eye, look, up):
    f = (look - eye).normalized()
    r = f.cross(up).normalized()  # right-handed: right = forward x up
    u = r.cross(f)
    # Blender camera: looks down local -Z, local +Y up, local +X right.
    m = Matrix.Identity(4)
    for i in range(3):
        m[i][0], m[i][1], m[i][2], m[i][3] = r[i], u[i], -f[i], eye[i]
    return m


def setup_camera(scene, args):
    cam = bpy.data.cameras.new("camera")
    cam.type = "PERSP"
    cam.sensor_fit = "VERTICAL"
    cam.sensor_height = 25.0  # Cornell's 25 mm film ...
    cam.lens = cam.sensor_height / 2.0 / math.tan(math.radians(args.fov) / 2.0)  # ... 35 mm lens at 39.3077 deg
    cam.shift_x = cam.shift_y = 0.0
    cam.clip_start = 1.0
    cam.clip_end = 1.0e5
    cam.dof.use_dof = False
    ob = bpy.data.objects.new("camera", cam)
    ob.matrix_world = look_at_matrix(args.camera_pos, args.camera_look, args.camera_up)
    scene.collection.objects.link(ob)
    scene.camera = ob
    return ob


def setup_render(scene, args):
    r = scene.render
    r.engine = "CYCLES"
    r.resolution_x, r.resolution_y, r.resolution_percentage = args.width, args.height, 100
    r.pixel_aspect_x = r.pixel_aspect_y = 1.0
    r.use_border = False
    r.film_transparent = False
    r.use_motion_blur = False
    r.use_compositing = False
    r.use_sequencer = False
    r.use_persistent_data = False
    r.dither_intensity = 0.0
    r.threads_mode = "FIXED"
    r.threads = args.threads
    r.image_settings.file_format = "OPEN_EXR"
    r.image_settings.color_mode = "RGBA"
    r.image_settings.color_depth = "32"
    r.image_settings.exr_codec = "ZIP"

    c = scene.cycles
    c.device = "CPU"
    c.feature_set = "SUPPORTED"
    c.shading_system = False  # SVM, not OSL
    c.progressive = "PATH"
    c.samples = args.spp
    c.use_adaptive_sampling = False
    c.use_denoising = False
    c.use_preview_denoising = False
    c.sampling_pattern = "PROGRESSIVE_MULTI_JITTER"  # the 3.4 default
    c.seed = args.seed
    c.use_animated_seed = False
    c.sample_offset = 0
    c.light_sampling_threshold = 0.0  # no probabilistic dropping of weak light samples
    c.direct_light_sampling_type = "MULTIPLE_IMPORTANCE_SAMPLING"
    c.sample_clamp_direct = 0.0
    c.sample_clamp_indirect = 0.0
    c.max_bounces = c.diffuse_bounces = c.glossy_bounces = 1024
    c.transmission_bounces = c.volume_bounces = c.transparent_max_bounces = 1024
    c.min_light_bounces = 0  # Russian roulette from the first bounce (Cycles' default)
    c.min_transparent_bounces = 0
    c.caustics_reflective = True
    c.caustics_refractive = True
    c.blur_glossy = 0.0
    c.use_guiding = False
    c.film_exposure = 1.0  # linear film scale; 1 = none
    c.pixel_filter_type = "BOX"
    c.filter_width = 1.0
    c.use_auto_tile = False  # whole 256x256 frame in one go
    c.use_camera_cull = False
    c.use_distance_cull = False

    vl = scene.view_layers[0]
    vl.use_pass_combined = True
    vl.cycles.denoising_store_passes = False

    # Colour management: "Standard", no look, exposure 0, gamma 1. A float EXR is written as
    # scene-linear data (the view transform only affects display/8-bit outputs), but keep the
    # view neutral so the Render Result shown in a UI is not Filmic either.
    scene.display_settings.display_device = "sRGB"
    scene.view_settings.view_transform = "Standard"
    scene.view_settings.look = "None"
    scene.view_settings.exposure = 0.0
    scene.view_settings.gamma = 1.0
    scene.view_settings.use_curve_mapping = False

    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    bg = world.node_tree.nodes["Background"]
    bg.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    bg.inputs["Strength"].default_value = 0.0
    world.cycles.sampling_method = "NONE"
    scene.world = world


# --------------------------------------------------------------------------- verification
def pinhole(p, args):
    """Independent pinhole model of nytr's quick camera: returns (x, y) in pixels, origin top-left."""
    eye, look, up = args.camera_pos, args.camera_look, args.camera_up
    f = (look - eye).normalized()
    r = f.cross(up).normalized()
    u = r.cross(f)
    d = Vector(p) - eye
    t = math.tan(math.radians(args.fov) / 2.0)
    aspect = args.width / args.height
    sx = d.dot(r) / (d.dot(f) * t * aspect)  # -1..1 left..right
    sy = d.dot(u) / (d.dot(f) * t)           # -1..1 bottom..top
    return ((sx + 1.0) / 2.0 * args.width, (1.0 - sy) / 2.0 * args.height)


def verify_camera(scene, cam, objects, args):
    from bpy_extras.object_utils import world_to_camera_view
    worst = 0.0
    for _, _, faces in objects:
        for face in faces:
            for p in face:
                v = world_to_camera_view(scene, cam, Vector(p))  # x, y in 0..1 from bottom-left
                bx, by = v.x * args.width, (1.0 - v.y) * args.height
                px, py = pinhole(p, args)
                worst = max(worst, abs(bx - px), abs(by - py))
    log(f"verify camera: Blender projection vs pinhole model, max difference {worst:.2e} px over all vertices")
    if worst > 1e-3:
        raise RuntimeError("camera mismatch")
    cam_data = cam.data
    log(f"verify camera: lens {cam_data.lens:.6f} mm, sensor height {cam_data.sensor_height} mm, "
        f"vertical fov {math.degrees(cam_data.angle_y):.4f} deg, matrix_world rows "
        f"{[tuple(round(x, 6) for x in row) for row in cam.matrix_world]}")
    left = pinhole((556.0, 274.4, 559.2), args)[0]
    right = pinhole((0.0, 274.4, 559.2), args)[0]
    log(f"verify camera: red wall top-back edge at x {left:.1f} px (left), green at x {right:.1f} px (right)")


def verify_import(objects, args):
    """The stock OBJ importer with identity axes must give the same triangles as our direct build."""
    before = set(bpy.data.objects.keys())
    bpy.ops.wm.obj_import(filepath=args.obj, forward_axis="Y", up_axis="Z", global_scale=1.0, clamp_size=0.0)
    new = [bpy.data.objects[n] for n in bpy.data.objects.keys() if n not in before]
    ours = {name: sorted(tuple(tuple(round(c, 4) for c in v) for v in face) for face in faces)
            for name, _, faces in objects}
    ok = True
    for ob in new:
        me = ob.data
        mw = ob.matrix_world
        tris = sorted(tuple(tuple(round(c, 4) for c in (mw @ me.vertices[i].co)) for i in poly.vertices)
                      for poly in me.polygons)
        name = ob.name.split(".")[0]
        if ours.get(name) != tris:
            ok = False
            log(f"verify import: {name}: importer triangles differ from the OBJ numbers")
    names = sorted(ob.name.split(".")[0] for ob in new)
    if names != sorted(ours):
        ok = False
        log(f"verify import: importer objects {names} != {sorted(ours)}")
    for ob in new:
        bpy.data.objects.remove(ob, do_unlink=True)
    log(f"verify import: bpy.ops.wm.obj_import(forward_axis='Y', up_axis='Z') "
        f"{'gives identical triangles (same vertices, same order/winding)' if ok else 'DIFFERS'}")
    if not ok:
        raise RuntimeError("importer mismatch")


def verify_image(path, objects, args):
    img = bpy.data.images.load(path)
    w, h = img.size
    px = list(img.pixels)  # RGBA float, rows bottom-up
    bright = [(i % w, h - 1 - i // w) for i in range(w * h) if px[4 * i] > 8.0]
    light = [p for name, _, faces in objects if name == "light" for face in faces for p in face]
    proj = [pinhole(p, args) for p in light]
    pb = (min(x for x, _ in proj), min(y for _, y in proj), max(x for x, _ in proj), max(y for _, y in proj))
    if not bright:
        raise RuntimeError("no light pixels found in the image")
    ib = (min(x for x, _ in bright), min(y for _, y in bright), max(x for x, _ in bright) + 1, max(y for _, y in bright) + 1)
    cx, cy = int((pb[0] + pb[2]) / 2), int((pb[1] + pb[3]) / 2)
    c = px[4 * ((h - 1 - cy) * w + cx): 4 * ((h - 1 - cy) * w + cx) + 3]
    log(f"verify image: light projected to x {pb[0]:.2f}..{pb[2]:.2f}, y {pb[1]:.2f}..{pb[3]:.2f} px; "
        f"pixels with R > 8 span x {ib[0]}..{ib[2]}, y {ib[1]}..{ib[3]}; light centre pixel RGB "
        f"{tuple(round(x, 3) for x in c)} (emitted radiance 17 12 4 + reflected)")
    bpy.data.images.remove(img)


# --------------------------------------------------------------------------- main
def main():
    args = parse_args()
    scene, objects = build_scene(args)
    cam = setup_camera(scene, args)
    setup_render(scene, args)
    if args.verify:
        verify_camera(scene, cam, objects, args)
        verify_import(objects, args)
    log(f"rendering {args.width}x{args.height}, {args.spp} spp, {args.threads} threads, Cycles "
        f"{bpy.app.version_string}, device {scene.cycles.device}")
    t0, c0 = time.perf_counter(), time.process_time()
    bpy.ops.render.render()
    t1, c1 = time.perf_counter(), time.process_time()
    out = os.path.abspath(args.output)
    tmp = out + ".part.exr"
    bpy.data.images["Render Result"].save_render(tmp, scene=scene)
    os.replace(tmp, out)
    samples = args.width * args.height * args.spp
    wall = t1 - t0
    print(f"CYCLES_RESULT render_wall_s={wall:.3f} render_cpu_s={c1 - c0:.3f} samples={samples} "
          f"samples_per_s={samples / wall:.1f} "
          f"width={args.width} height={args.height} spp={args.spp} threads={args.threads}", flush=True)
    if args.verify:
        verify_image(out, objects, args)


if __name__ == "__main__":
    main()
