#!/usr/bin/env python3
"""Writes the fuzz seed corpora in tests/fuzz/corpus/<target>/ (tests/fuzz/README.md).

Text and glTF seeds are written here; the binary seeds (.nyg, .nyh, frame .exr) are made by the
tools of a build, so the seeds are what the tools really write:
    tests/fuzz/make_seeds.py [BUILD_DIR]      (default: build)
The seeds are committed; run this again only to change them.
"""
import base64
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CORPUS = os.path.join(ROOT, "tests", "fuzz", "corpus")


def put(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data.encode() if isinstance(data, str) else data)


def obj_seeds():
    # obj_fuzz's folder holds lib.mtl (red, glass, textured, lamp) and tex.png.
    put("obj_fuzz", "triangle.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    put("obj_fuzz", "quad_uv_normals.obj",
        "mtllib lib.mtl\no quad\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
        "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nusemtl textured\nf 1/1/1 2/2/1 3/3/1 4/4/1\n")
    put("obj_fuzz", "concave_polygon.obj",
        "g star\n" + "".join("v %g %g 0\n" % p for p in
                             [(0, 3), (1, 1), (3, 1), (1.5, -0.5), (2, -3), (0, -1.5), (-2, -3), (-1.5, -0.5),
                              (-3, 1), (-1, 1)]) + "f 1 2 3 4 5 6 7 8 9 10\n")
    put("obj_fuzz", "materials_objects.obj",
        "# two objects, four materials, negative indices, a continued line\nmtllib lib.mtl\n"
        "o box part\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nvn 0 1 0\n"
        "usemtl red\nf -6 -5 -4\nf 1 3 \\\n 4\nusemtl glass\nf 1//1 2//1 5//1\n"
        "o lamp\nusemtl lamp\nf 2//1 6//1 3//1\ns 1\nl 1 2\nusemtl textured\nvt 0.5 0.5\nf 1/1 2/1 6/1\n")
    put("obj_fuzz", "zero_normal.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 0\nf 1//1 2//1 3//1\n")


def mtl_seeds():
    put("mtl_fuzz", "phong.mtl", "newmtl red\nKa 0 0 0\nKd 0.8 0.1 0.1\nKs 0.2 0.2 0.2\nNs 40\nillum 2\n")
    put("mtl_fuzz", "glass_mirror.mtl",
        "newmtl glass\nillum 7\nNi 1.5\nTf 0.9 1 0.9\nd 0.5\nnewmtl mirror\nillum 3\nKs 0.9 0.9 0.9\n"
        "newmtl fade\nTr 0.25\nNi 1.33\n")
    put("mtl_fuzz", "maps.mtl",
        "newmtl textured\nKd 1 1 1\nmap_Kd -blendu on -s 2 2 1 -o 0.5 0 0 tex.png\nmap_Ks -cc off spec.png\n"
        "map_Bump -bm 0.5 height.png\nnorm -imfchan l normal.png\nbump h2.png\n")
    put("mtl_fuzz", "emission.mtl", "newmtl lamp\nKe 17 12 4\nKd 0 0 0\nnewmtl glow\nKe 1\nKd 0.5\n")


def ply_seeds():
    put("ply_fuzz", "ascii_triangle.ply",
        "ply\nformat ascii 1.0\ncomment a triangle\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    put("ply_fuzz", "ascii_quad_normals_uv.ply",
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\n"
        "element face 1\nproperty list uchar uint vertex_index\nend_header\n"
        "0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n4 0 1 2 3\n")
    verts = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (0.5, 0.5, 1)]
    faces = [(0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4), (0, 3, 2, 1)]
    for order, fmt, name in (("<", "binary_little_endian", "binary_le.ply"), (">", "binary_big_endian",
                                                                              "binary_be.ply")):
        head = ("ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
                "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                "element face %d\nproperty list uchar int vertex_indices\nend_header\n" %
                (fmt, len(verts), len(faces))).encode()
        body = b"".join(struct.pack(order + "fffBBB", *v, 200, 100, 50) for v in verts)
        body += b"".join(struct.pack(order + "B" + "i" * len(f), len(f), *f) for f in faces)
        put("ply_fuzz", name, head + body)


def gltf_document(uri_or_none, buffer_length, with_texture):
    """A two-node glTF: a textured indexed quad under a transformed parent, and a second mesh."""
    doc = {
        "asset": {"version": "2.0", "generator": "nytr make_seeds.py"},
        "scene": 0,
        "scenes": [{"name": "scene", "nodes": [0]}],
        "nodes": [
            {"name": "parent", "children": [1, 2], "translation": [0, 1, 0], "rotation": [0, 0, 0.3826834, 0.9238795]},
            {"name": "quad", "mesh": 0, "scale": [2, 2, 2]},
            {"name": "mirrored", "mesh": 1, "matrix": [-1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 3, 0, 0, 1]},
        ],
        "meshes": [
            {"name": "quad", "primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2},
                                              "indices": 3, "material": 0}]},
            {"name": "tri", "primitives": [{"attributes": {"POSITION": 0}, "mode": 4, "material": 1}]},
        ],
        "materials": [
            {"name": "painted", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.5, 0.2, 1],
                                                          "metallicFactor": 0.25, "roughnessFactor": 0.6},
             "emissiveFactor": [0, 0, 0]},
            {"name": "glow", "pbrMetallicRoughness": {"metallicFactor": 0}, "emissiveFactor": [1, 0.5, 0.25],
             "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}},
        ],
        "buffers": [{"byteLength": buffer_length}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 48, "byteStride": 12},
            {"buffer": 0, "byteOffset": 48, "byteLength": 48},
            {"buffer": 0, "byteOffset": 96, "byteLength": 32},
            {"buffer": 0, "byteOffset": 128, "byteLength": 12},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
    }
    if uri_or_none is not None:
        doc["buffers"][0]["uri"] = uri_or_none
    if with_texture:
        doc["images"] = [{"uri": "tex.png"}]
        doc["samplers"] = [{}]
        doc["textures"] = [{"source": 0, "sampler": 0}]
        doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
        doc["materials"][0]["normalTexture"] = {"index": 0, "scale": 0.5}
    return doc


def gltf_buffer():
    positions = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)  # 36 bytes, padded to 48 below
    positions += b"\0" * 12
    normals = struct.pack("<9f", 0, 0, 1, 0, 0, 1, 0, 0, 1) + b"\0" * 12
    uvs = struct.pack("<6f", 0, 0, 1, 0, 0, 1) + b"\0" * 8
    indices = struct.pack("<3H", 0, 1, 2) + b"\0" * 6
    return positions + normals + uvs + indices


def gltf_seeds():
    buf = gltf_buffer()
    data_uri = "data:application/octet-stream;base64," + base64.b64encode(buf).decode()
    put("gltf_fuzz", "embedded.gltf", json.dumps(gltf_document(data_uri, len(buf), True), indent=1))
    # gltf_fuzz's folder holds buffer.bin: 256 bytes, the floats 0..63.
    doc = gltf_document("buffer.bin", 140, False)
    del doc["meshes"][0]["primitives"][0]["indices"]  # the floats of buffer.bin are no indices
    put("gltf_fuzz", "external_buffer.gltf", json.dumps(doc))
    # GLB: JSON chunk (space-padded) + BIN chunk (zero-padded).
    js = json.dumps(gltf_document(None, len(buf), False), separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    bin_ = buf + b"\0" * (-len(buf) % 4)
    body = struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(bin_), 0x004E4942) + bin_
    put("gltf_fuzz", "binary.glb", struct.pack("<4sII", b"glTF", 2, 12 + len(body)) + body)


def scene_seeds():
    put("scene_fuzz", "minimal.json",
        json.dumps({"camera": {"position": [0, 1, 5], "look_at": [0, 0, 0], "fov": 40},
                    "film": {"width": 32, "height": 24, "spp": 4},
                    "lights": [{"name": "sun", "type": "directional", "direction": [0, -1, 0],
                                "irradiance": [1, 1, 1]}],
                    "objects": [{"name": "a", "geometry": "a.nyg", "material": "m"}],
                    "materials": {"m": {"nodes": {"b": {"type": "lambert", "color": [0.5, 0.5, 0.5]}},
                                        "output": "b"}}}, indent=1))
    for src in ("pipelines/scenes/soda-can/soda-can.json", "pipelines/scenes/gallery/gallery.json"):
        with open(os.path.join(ROOT, src), "rb") as f:
            put("scene_fuzz", os.path.basename(src), f.read())


def tool_seeds(build):
    bindir = os.path.join(build, "bin")
    tmp = tempfile.mkdtemp()
    try:
        # .nyg: a small OBJ with uvs, normals and two materials; the Cornell box.
        obj = os.path.join(tmp, "quad.obj")
        with open(obj, "w") as f:
            f.write("mtllib q.mtl\no quad\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                    "usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 3/3 4/4\n")
        with open(os.path.join(tmp, "q.mtl"), "w") as f:
            f.write("newmtl a\nKd 0.5 0.2 0.1\nnewmtl b\nKe 2 2 2\n")
        for src, name in ((obj, "quad.nyg"),
                          (os.path.join(ROOT, "pipelines/scenes/cornell-box/cornell-box.obj"), "cornell.nyg")):
            out = os.path.join(tmp, name)
            subprocess.run([os.path.join(bindir, "nytr-mesh"), "-q", src, "-o", out], check=True)
            with open(out, "rb") as f:
                put("nyg_fuzz", name, f.read())
        # .nyh: scattered points, with and without no-data.
        pts = os.path.join(tmp, "points.txt")
        with open(pts, "w") as f:
            for y in range(5):
                for x in range(6):
                    f.write("%d %d %g\n" % (x, y, 0.1 * x * y + (2 if (x, y) == (2, 2) else 0)))
        for spacing, name in (("1", "points.nyh"), ("0.5", "points_fine.nyh")):
            out = os.path.join(tmp, name)
            subprocess.run([os.path.join(bindir, "nytr-heightmap"), "-q", "--points", pts, "--spacing", spacing,
                            "-o", out], check=True)
            with open(out, "rb") as f:
                put("nyh_fuzz", name, f.read())
        # Frames: an 8x6 render of a lit quad, without and with the effect part.
        shutil.copy(os.path.join(tmp, "quad.nyg"), os.path.join(tmp, "a.nyg"))
        scene = {"camera": {"position": [0, 0, 4], "look_at": [0, 0, 0], "fov": 40},
                 "film": {"width": 8, "height": 6, "spp": 2},
                 "lights": [{"name": "sun", "type": "directional", "direction": [0, 0, -1],
                             "irradiance": [1, 1, 1]}],
                 "objects": [{"name": "a", "geometry": "a.nyg"}]}
        for effect, name in ((False, "frame.exr"), (True, "frame_effect.exr")):
            scene["film"]["effect_channels"] = effect
            sj = os.path.join(tmp, "s.json")
            with open(sj, "w") as f:
                json.dump(scene, f)
            out = os.path.join(tmp, name)
            subprocess.run([os.path.join(bindir, "nytr-render"), "-q", sj, "-o", out], check=True)
            with open(out, "rb") as f:
                put("frame_fuzz", name, f.read())
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    build = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build"))
    shutil.rmtree(CORPUS, ignore_errors=True)
    obj_seeds()
    mtl_seeds()
    ply_seeds()
    gltf_seeds()
    scene_seeds()
    tool_seeds(build)
