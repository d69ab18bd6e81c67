#!/usr/bin/env python3
"""Writes the node gallery: one sphere per shade-tree node, on a ground plane.

    python3 pipelines/scenes/gallery/make_gallery.py

Regenerates, next to this script: sphere.obj (a uv sphere with normals and uvs), ground.obj,
textures/ (a label-like colour image, a tangent-space normal map and a height map, as PNG) and
gallery.json (the scene: 6 x 5 spheres, each a material that shows one node). Only the standard
library is used, so the files can be regenerated anywhere; they are committed as well.
"""
import json
import math
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write_png(path, width, height, pixel):
    """8-bit RGB PNG; pixel(x, y) -> (r, g, b) in [0, 1], row 0 at the top."""
    raw = bytearray()
    for y in range(height):
        raw.append(0)
        for x in range(width):
            for c in pixel(x, y):
                raw.append(max(0, min(255, int(round(c * 255)))))

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)))
        f.write(chunk(b"IDAT", zlib.compress(bytes(raw), 9)))
        f.write(chunk(b"IEND", b""))


def write_sphere(path, rings=32, segments=64):
    lines = ["# uv sphere, radius 1, centred at the origin; u around +y, v from the south pole"]
    for i in range(rings + 1):
        v = i / rings
        theta = math.pi * (1 - v)
        for j in range(segments + 1):
            u = j / segments
            phi = 2 * math.pi * u
            x, y, z = math.sin(theta) * math.cos(phi), math.cos(theta), -math.sin(theta) * math.sin(phi)
            lines.append(f"v {x:.6f} {y:.6f} {z:.6f}")
            lines.append(f"vn {x:.6f} {y:.6f} {z:.6f}")
            lines.append(f"vt {u:.6f} {v:.6f}")
    for i in range(rings):
        for j in range(segments):
            a = i * (segments + 1) + j + 1
            b, c, d = a + 1, a + segments + 1, a + segments + 2
            # counter-clockwise seen from outside
            if i != 0:
                lines.append(f"f {a}/{a}/{a} {b}/{b}/{b} {d}/{d}/{d}")
            if i != rings - 1:
                lines.append(f"f {a}/{a}/{a} {d}/{d}/{d} {c}/{c}/{c}")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def write_ground(path, half=40.0):
    with open(path, "w") as f:
        f.write("# ground plane y = 0, facing +y\n")
        for x, z in ((-half, -half), (half, -half), (half, half), (-half, half)):
            f.write(f"v {x} 0 {z}\n")
        for u, v in ((0, 0), (1, 0), (1, 1), (0, 1)):
            f.write(f"vt {u * 8} {v * 8}\n")
        f.write("f 1/1 4/4 3/3\nf 1/1 3/3 2/2\n")


def textures():
    os.makedirs(os.path.join(HERE, "textures"), exist_ok=True)

    def label(x, y):  # stripes and a band: something whose orientation shows on the sphere
        u, v = x / 256, 1 - y / 128
        if 0.4 < v < 0.6:
            return (0.95, 0.9, 0.2) if int(u * 16) % 2 else (0.1, 0.1, 0.1)
        return (0.8, 0.1, 0.1) if int(u * 8) % 2 else (0.1, 0.3, 0.8)

    write_png(os.path.join(HERE, "textures", "label.png"), 256, 128, label)

    def bumps(x, y):  # a grid of round bumps: height 0..1 (grey)
        u, v = (x % 32) / 32 - 0.5, (y % 32) / 32 - 0.5
        h = max(0.0, 1 - (u * u + v * v) * 8)
        return (h, h, h)

    write_png(os.path.join(HERE, "textures", "height.png"), 256, 128, bumps)

    def normals(x, y):  # the tangent-space normals of the same bumps (x right = +u, y up = +v)
        u, v = (x % 32) / 32 - 0.5, (y % 32) / 32 - 0.5
        inside = (u * u + v * v) * 8 < 1
        dhdu, dhdv = (-16 * u, 16 * v) if inside else (0.0, 0.0)  # image y runs down: v = -y
        n = (-dhdu * 0.3, -dhdv * 0.3, 1.0)
        l = math.sqrt(sum(c * c for c in n))
        return tuple(0.5 * c / l + 0.5 for c in n)

    write_png(os.path.join(HERE, "textures", "normal.png"), 256, 128, normals)


def lambert_of(tex_nodes, output):
    nodes = dict(tex_nodes)
    nodes["surface"] = {"type": "lambert", "color": output}
    return {"nodes": nodes, "output": "surface"}


def materials():
    m = {}
    # Light-integration nodes.
    m["lambert"] = {"nodes": {"c": {"type": "constant", "value": [0.7, 0.7, 0.7]},
                              "s": {"type": "lambert", "color": "c"}}, "output": "s"}
    m["phong"] = {"nodes": {"s": {"type": "phong", "diffuse": [0.5, 0.1, 0.1], "specular": 0.3, "exponent": 60}}, "output": "s"}
    m["lafortune"] = {"nodes": {"s": {"type": "lafortune", "diffuse": [0.1, 0.3, 0.1], "specular": 0.4,
                                      "lobes": [[-1, -1, 1, 30], [0.6, 0.6, 0.6, 8, 0.4]]}}, "output": "s"}
    m["mirror"] = {"nodes": {"s": {"type": "mirror", "color": 0.9}}, "output": "s"}
    m["conductor"] = {"nodes": {"s": {"type": "conductor", "preset": "gold"}}, "output": "s"}
    m["rough_conductor"] = {"nodes": {"s": {"type": "rough_conductor", "preset": "copper", "roughness": 0.4}}, "output": "s"}
    m["dielectric"] = {"nodes": {"s": {"type": "dielectric", "ior": 1.5}}, "output": "s"}
    m["rough_dielectric"] = {"nodes": {"s": {"type": "rough_dielectric", "ior": 1.5, "roughness": 0.3,
                                             "color": [0.8, 0.95, 0.9]}}, "output": "s"}
    m["emission"] = {"nodes": {"s": {"type": "emission", "color": [1.0, 0.6, 0.2], "strength": 3}}, "output": "s"}
    m["mix"] = {"nodes": {"a": {"type": "lambert", "color": [0.1, 0.2, 0.7]},
                          "b": {"type": "rough_conductor", "preset": "silver", "roughness": 0.2},
                          "f": {"type": "checker", "scale": 8, "color1": 0, "color2": 1},
                          "s": {"type": "mix", "a": "a", "b": "b", "factor": "f"}}, "output": "s"}
    m["add"] = {"nodes": {"a": {"type": "lambert", "color": [0.3, 0.3, 0.3]},
                          "b": {"type": "emission", "color": [0.2, 0.5, 1.0], "strength": 0.5},
                          "s": {"type": "add", "a": "a", "b": "b"}}, "output": "s"}
    m["normal_map"] = {"nodes": {"n": {"type": "image_texture", "file": "textures/normal.png", "colorspace": "linear"},
                                 "d": {"type": "phong", "diffuse": [0.6, 0.6, 0.6], "specular": 0.2, "exponent": 40},
                                 "s": {"type": "normal_map", "input": "d", "color": "n"}}, "output": "s"}
    m["bump"] = {"nodes": {"h": {"type": "image_texture", "file": "textures/height.png", "colorspace": "linear"},
                           "hs": {"type": "separate", "input": "h", "channel": "r"},
                           "d": {"type": "phong", "diffuse": [0.6, 0.5, 0.3], "specular": 0.2, "exponent": 40},
                           "s": {"type": "bump", "input": "d", "height": "hs", "strength": 0.1}}, "output": "s"}
    # Texture nodes, each shown as the colour of a lambert sphere.
    m["image_texture"] = lambert_of({"t": {"type": "image_texture", "file": "textures/label.png"}}, "t")
    m["checker"] = lambert_of({"t": {"type": "checker", "scale": 10, "color1": [0.9, 0.9, 0.9], "color2": [0.1, 0.1, 0.1]}}, "t")
    m["grid"] = lambert_of({"t": {"type": "grid", "scale": 12, "line_width": 0.1}}, "t")
    m["value_noise"] = lambert_of({"t": {"type": "value_noise", "scale": 6, "coordinates": "object"}}, "t")
    m["fractal_noise"] = lambert_of({"t": {"type": "fractal_noise", "scale": 3, "octaves": 6, "coordinates": "object"}}, "t")
    m["blend"] = lambert_of({"a": {"type": "checker", "scale": 6}, "n": {"type": "fractal_noise", "scale": 4, "coordinates": "object"},
                             "t": {"type": "blend", "a": [0.8, 0.2, 0.1], "b": "a", "factor": "n"}}, "t")
    m["math"] = lambert_of({"n": {"type": "value_noise", "scale": 5, "coordinates": "object"},
                            "t": {"type": "math", "operation": "power", "a": "n", "b": 3}}, "t")
    m["ramp"] = lambert_of({"n": {"type": "fractal_noise", "scale": 3, "coordinates": "object"},
                            "t": {"type": "ramp", "input": "n", "min": 0.3, "max": 0.7, "interpolation": "constant",
                                  "stops": [[0, [0.1, 0.2, 0.6]], [0.4, [0.9, 0.8, 0.3]], [0.7, [0.2, 0.6, 0.2]]]}}, "t")
    m["separate"] = lambert_of({"i": {"type": "image_texture", "file": "textures/label.png"},
                                "t": {"type": "separate", "input": "i", "channel": "b"}}, "t")
    m["uv"] = lambert_of({"t": {"type": "uv"}}, "t")
    m["position"] = lambert_of({"p": {"type": "position", "space": "object"},
                                "t": {"type": "math", "operation": "remap", "a": "p", "min": -1, "max": 1}}, "t")
    m["normal"] = lambert_of({"p": {"type": "normal"},
                              "t": {"type": "math", "operation": "remap", "a": "p", "min": -1, "max": 1}}, "t")
    m["object_id"] = lambert_of({"t": {"type": "object_id", "output": "random"}}, "t")
    m["elevation"] = lambert_of({"e": {"type": "elevation", "up": "y", "space": "world"},
                                 "t": {"type": "ramp", "input": "e", "min": 0, "max": 2, "preset": "hypsometric"}}, "t")
    m["slope"] = lambert_of({"e": {"type": "slope", "up": "y", "space": "world"},
                             "t": {"type": "ramp", "input": "e", "min": 0, "max": 90,
                                   "stops": [[0, [0.9, 0.9, 0.9]], [0.5, [0.3, 0.6, 0.2]], [1, [0.3, 0.2, 0.1]]]}}, "t")
    m["aspect"] = lambert_of({"e": {"type": "aspect", "up": "y", "space": "world"},
                              "t": {"type": "ramp", "input": "e", "min": 0, "max": 360,
                                    "stops": [[0, [1, 0, 0]], [0.25, [1, 1, 0]], [0.5, [0, 1, 0]], [0.75, [0, 0, 1]], [1, [1, 0, 0]]]}}, "t")
    m["facing_ratio"] = lambert_of({"f": {"type": "facing_ratio"},
                                    "t": {"type": "blend", "a": [0.05, 0.05, 0.3], "b": [0.9, 0.9, 1.0], "factor": "f"}}, "t")
    return m


def scene(mats):
    names = list(mats)
    cols = 6
    objects = [{"name": "ground", "geometry": "ground.nyg", "material": "floor"}]
    for i, name in enumerate(names):
        r, c = divmod(i, cols)
        x = (c - (cols - 1) / 2) * 2.6
        z = (r - 2) * 2.6
        objects.append({"name": name, "geometry": "sphere.nyg", "material": name,
                        "transform": [{"translate": [x, 1, z]}]})
    mats = dict(mats)
    mats["floor"] = {"nodes": {"c": {"type": "checker", "scale": 1, "color1": 0.5, "color2": 0.35},
                               "s": {"type": "lambert", "color": "c"}}, "output": "s"}
    return {
        "camera": {"position": [0, 13, 14], "look_at": [0, 0.4, 0.6], "up": [0, 1, 0], "fov": 42},
        "film": {"width": 960, "height": 720, "spp": 256},
        "lights": [
            {"name": "sun", "type": "directional", "direction": [-0.4, -1, -0.6], "irradiance": [2.6, 2.5, 2.3],
             "angular_diameter": 2},
            {"name": "sky", "type": "environment", "radiance": [0.25, 0.3, 0.4]}
        ],
        "objects": objects,
        "materials": mats,
    }


def main():
    write_sphere(os.path.join(HERE, "sphere.obj"))
    write_ground(os.path.join(HERE, "ground.obj"))
    textures()
    with open(os.path.join(HERE, "gallery.json"), "w") as f:
        json.dump(scene(materials()), f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
