#!/usr/bin/env python3
"""Generates the bundled soda-can scene's geometry and label (standard library only).

    python3 make_can.py [OUT_DIR]     (default: this script's folder)

writes soda-can.obj + soda-can.mtl (a 12-oz can: 6.6 cm wide, 12.15 cm tall, +y up, standing on
y = 0, centimetres), ground.obj (a 120 x 120 cm floor at y = 0) and label.png (512 x 256, the label
wrapped once around the body). The outputs are committed; re-running reproduces them byte for byte.

The can is a lathe of a profile (radius, height) revolved about +y in 96 steps. Each profile
segment has its own ring of vertices, so normals are smooth around the can and sharp at the
profile's corners. Faces are counter-clockwise seen from outside. The body (the straight part)
carries the material `label` with uv u = angle / 360 degrees (u = 0 faces +z, u grows towards +x)
and v from 0 at the body's bottom to 1 at its top; the rest is `metal`.
"""
import math
import os
import struct
import sys
import zlib

SEGMENTS = 96
# (radius, height) from the bottom centre to the lid centre.
PROFILE = [
    (0.0, 0.0), (2.6, 0.0), (3.3, 0.7), (3.3, 11.3), (2.75, 12.0), (2.75, 12.15), (2.55, 12.15),
    (2.55, 11.95), (0.0, 11.95),
]
BODY = 2  # index of the profile segment that carries the label: (3.3, 0.7) -> (3.3, 11.3)


def fmt(x):
    s = "%.6f" % x
    s = s.rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def can_obj():
    v, vt, vn, faces = [], [], [], {"label": [], "metal": []}
    for seg in range(len(PROFILE) - 1):
        (r0, y0), (r1, y1) = PROFILE[seg], PROFILE[seg + 1]
        dr, dy = r1 - r0, y1 - y0
        ln = math.hypot(dr, dy)
        nr, ny = dy / ln, -dr / ln  # profile direction turned to the outside
        base = len(v)
        for k in range(SEGMENTS + 1):
            t = 2.0 * math.pi * k / SEGMENTS
            s, c = math.sin(t), math.cos(t)
            u = k / SEGMENTS
            for r, y in ((r0, y0), (r1, y1)):
                v.append((r * s, y, r * c))
                vn.append((nr * s, ny, nr * c))
                vt.append((u, (y - PROFILE[BODY][1]) / (PROFILE[BODY + 1][1] - PROFILE[BODY][1]) if seg == BODY else 0.0))
        mat = "label" if seg == BODY else "metal"
        for k in range(SEGMENTS):
            a, d = base + 2 * k, base + 2 * k + 1
            b, c = base + 2 * (k + 1), base + 2 * (k + 1) + 1
            for tri in ((a, b, c), (a, c, d)):
                p = [v[i] for i in tri]
                e1 = [p[1][j] - p[0][j] for j in range(3)]
                e2 = [p[2][j] - p[0][j] for j in range(3)]
                cr = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0])
                if math.sqrt(sum(x * x for x in cr)) > 1e-9:  # rings at the axis give slivers
                    faces[mat].append(tri)
    out = ["# soda can made by make_can.py: centimetres, +y up, standing on y = 0", "mtllib soda-can.mtl", "o can"]
    out += ["v %s %s %s" % tuple(map(fmt, p)) for p in v]
    out += ["vt %s %s" % tuple(map(fmt, t)) for t in vt]
    out += ["vn %s %s %s" % tuple(map(fmt, n)) for n in vn]
    for mat in ("label", "metal"):
        out.append("usemtl " + mat)
        out += ["f " + " ".join("%d/%d/%d" % (i + 1, i + 1, i + 1) for i in tri) for tri in faces[mat]]
    return "\n".join(out) + "\n"


MTL = """# materials of soda-can.obj (the scene file gives its own shade trees)
newmtl label
Kd 1 1 1
Ks 0.1 0.1 0.1
Ns 60
map_Kd label.png

newmtl metal
Kd 0.55 0.56 0.58
Ks 0.3 0.3 0.3
Ns 120
"""

GROUND = """# floor for the soda-can scene: 120 x 120 cm at y = 0, facing +y
o ground
v -60 0 60
v 60 0 60
v 60 0 -60
v -60 0 -60
vn 0 1 0
f 1//1 2//1 3//1
f 1//1 3//1 4//1
"""

# 5 x 7 glyphs, top row first.
GLYPHS = {
    "N": ["10001", "11001", "10101", "10101", "10011", "10001", "10001"],
    "Y": ["10001", "10001", "01010", "00100", "00100", "00100", "00100"],
    "T": ["11111", "00100", "00100", "00100", "00100", "00100", "00100"],
    "R": ["11110", "10001", "10001", "11110", "10100", "10010", "10001"],
}


def label_png(width=512, height=256):
    red, white, yellow, ink = (196, 28, 40), (250, 246, 236), (246, 196, 40), (120, 10, 24)
    px = [[red] * width for _ in range(height)]
    for y in list(range(14, 26)) + list(range(230, 242)):
        px[y] = [yellow] * width
    # A white wave around the can, the name written on it twice (front at u = 0, back at u = 0.5).
    for x in range(width):
        centre = 128 + 9 * math.sin(2 * math.pi * 2 * x / width)
        for y in range(height):
            if abs(y - centre) < 46:
                px[y][x] = white
    scale, text = 5, "NYTR"
    w = len(text) * 5 * scale + (len(text) - 1) * 2 * scale
    for centre_x in (0, width // 2):
        x0 = centre_x - w // 2
        for gi, ch in enumerate(text):
            for row, bits in enumerate(GLYPHS[ch]):
                for col, bit in enumerate(bits):
                    if bit != "1":
                        continue
                    for dy in range(scale):
                        for dx in range(scale):
                            x = (x0 + gi * 7 * scale + col * scale + dx) % width
                            y = 128 - 7 * scale // 2 + row * scale + dy
                            px[y][x] = ink
    raw = b"".join(b"\x00" + bytes(c for p in row for c in p) for row in px)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)) +
            chunk(b"sRGB", b"\x00") + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    with open(os.path.join(out, "soda-can.obj"), "w") as f:
        f.write(can_obj())
    with open(os.path.join(out, "soda-can.mtl"), "w") as f:
        f.write(MTL)
    with open(os.path.join(out, "ground.obj"), "w") as f:
        f.write(GROUND)
    with open(os.path.join(out, "label.png"), "wb") as f:
        f.write(label_png())


if __name__ == "__main__":
    main()
