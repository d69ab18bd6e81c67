#!/usr/bin/env python3
"""Check the bundled Cornell box OBJ: names, materials, and face orientation.

Usage: check_winding.py [cornell-box.obj]        (exit 0 = all checks pass, 1 = a check failed)

Face normal = (v1 - v0) x (v2 - v0), i.e. counter-clockwise winding is the front face.
Checks:
  * the room (floor, ceiling, walls): every normal points towards the room centre, and along the
    expected axis (floor +y, ceiling -y, back wall -z, left/red wall -x, right/green wall +x);
  * the blocks: every normal points away from the block's own centroid (into the room's air;
    a block face behind a block points away from the room centre, so "towards the centre" is
    the wrong test there);
  * the light: normal (0, -1, 0), below the ceiling and inside its rectangle;
  * with the camera at (278, 273, -800) looking at +z, up +y, in a right-handed frame
    (camera right = forward x up = -x), the red wall is on the left and the green on the right;
  * the materials in the .mtl have the documented values.
"""
import math
import os
import sys

EXPECTED_OBJECTS = ["floor", "ceiling", "back_wall", "left_wall", "right_wall",
                    "short_block", "tall_block", "light"]
EXPECTED_MATERIAL = {"floor": "white", "ceiling": "white", "back_wall": "white",
                     "left_wall": "red", "right_wall": "green", "short_block": "white",
                     "tall_block": "white", "light": "light"}
EXPECTED_AXIS = {"floor": (0, 1, 0), "ceiling": (0, -1, 0), "back_wall": (0, 0, -1),
                 "left_wall": (-1, 0, 0), "right_wall": (1, 0, 0), "light": (0, -1, 0)}
EXPECTED_MTL = {"white": {"Kd": (0.725, 0.71, 0.68)},
                "red": {"Kd": (0.63, 0.065, 0.05)},
                "green": {"Kd": (0.14, 0.45, 0.091)},
                "light": {"Kd": (0.78, 0.78, 0.78), "Ke": (17.0, 12.0, 4.0)}}


def sub(a, b): return tuple(x - y for x, y in zip(a, b))
def dot(a, b): return sum(x * y for x, y in zip(a, b))
def cross(a, b): return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
def norm(a):
    l = math.sqrt(dot(a, a))
    return tuple(x / l for x in a)
def centroid(ps): return tuple(sum(p[i] for p in ps) / len(ps) for i in range(3))


def parse_obj(path):
    verts, objects, order, mtllib = [], {}, [], None
    cur = None
    with open(path) as f:
        for lineno, line in enumerate(f, 1):
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "v":
                verts.append(tuple(float(x) for x in t[1:4]))
            elif t[0] == "o":
                cur = {"material": None, "faces": [], "line": lineno}
                objects[t[1]] = cur
                order.append(t[1])
            elif t[0] == "usemtl":
                cur["material"] = t[1]
            elif t[0] == "mtllib":
                mtllib = t[1]
            elif t[0] == "f":
                idx = [int(x.split("/")[0]) for x in t[1:]]
                idx = [i - 1 if i > 0 else len(verts) + i for i in idx]
                cur["faces"].append(([verts[i] for i in idx], lineno))
    return objects, order, mtllib


def parse_mtl(path):
    mats, cur = {}, None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t or t[0].startswith("#"):
                continue
            if t[0] == "newmtl":
                cur = mats.setdefault(t[1], {})
            elif t[0] in ("Kd", "Ke", "Ks", "Ka"):
                cur[t[0]] = tuple(float(x) for x in t[1:4])
    return mats


def main():
    path = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "cornell-box.obj")
    objects, order, mtllib = parse_obj(path)
    failures = []

    def check(ok, msg):
        if not ok:
            failures.append(msg)

    check(order == EXPECTED_OBJECTS, f"objects {order}, expected {EXPECTED_OBJECTS}")
    allpts = [p for o in objects.values() for face, _ in o["faces"] for p in face]
    room = [p for n in ("floor", "ceiling", "back_wall", "left_wall", "right_wall")
            for face, _ in objects.get(n, {"faces": []})["faces"] for p in face]
    lo = tuple(min(p[i] for p in room) for i in range(3))
    hi = tuple(max(p[i] for p in room) for i in range(3))
    room_centre = tuple((a + b) / 2 for a, b in zip(lo, hi))
    print(f"{path}: {len(objects)} objects, {sum(len(o['faces']) for o in objects.values())} triangles, "
          f"bounds {tuple(min(p[i] for p in allpts) for i in range(3))} .. "
          f"{tuple(max(p[i] for p in allpts) for i in range(3))}, room centre {room_centre}")

    for name in order:
        o = objects[name]
        check(o["material"] == EXPECTED_MATERIAL.get(name), f"{name}: material {o['material']}")
        block = name.endswith("_block")
        bc = centroid([p for face, _ in o["faces"] for p in face])
        worst = 1.0
        for face, lineno in o["faces"]:
            n = cross(sub(face[1], face[0]), sub(face[2], face[0]))
            if dot(n, n) < 1e-12:
                failures.append(f"{name}: degenerate face at line {lineno}")
                continue
            n = norm(n)
            c = centroid(face)
            if block:
                d = norm(sub(c, bc))           # away from the block's centroid
            else:
                d = norm(sub(room_centre, c))  # towards the room centre
            s = dot(n, d)
            worst = min(worst, s)
            check(s > 0, f"{name}: face at line {lineno} has normal {n} pointing the wrong way (dot {s:.3f})")
            if name in EXPECTED_AXIS:
                a = dot(n, EXPECTED_AXIS[name])
                check(a > 0.999, f"{name}: face at line {lineno} normal {n}, expected about {EXPECTED_AXIS[name]}")
        print(f"  {name:12s} {len(o['faces']):2d} triangles, material {o['material']:5s}, "
              f"min cos(normal, {'outward from block' if block else 'to room centre'}) = {worst:.3f}")

    # the light: below the ceiling, inside it, facing down
    ceiling_y = min(p[1] for face, _ in objects["ceiling"]["faces"] for p in face)
    ly = [p[1] for face, _ in objects["light"]["faces"] for p in face]
    check(max(ly) < ceiling_y, f"light at y {max(ly)} is not below the ceiling (y {ceiling_y})")
    cpts = [p for face, _ in objects["ceiling"]["faces"] for p in face]
    lpts = [p for face, _ in objects["light"]["faces"] for p in face]
    for i in (0, 2):
        check(min(p[i] for p in cpts) < min(p[i] for p in lpts) and max(p[i] for p in lpts) < max(p[i] for p in cpts),
              "light quad is not inside the ceiling rectangle")
    print(f"  light y = {max(ly)}, ceiling y = {ceiling_y} (gap {ceiling_y - max(ly):.3g} mm)")

    # camera handedness: red on the left, green on the right
    eye, look, up = (278.0, 273.0, -800.0), (278.0, 273.0, 0.0), (0.0, 1.0, 0.0)
    fwd = norm(sub(look, eye))
    right = norm(cross(fwd, up))  # right-handed frame (Blender, OpenGL)
    xl = dot(sub(centroid([p for f, _ in objects["left_wall"]["faces"] for p in f]), eye), right)
    xr = dot(sub(centroid([p for f, _ in objects["right_wall"]["faces"] for p in f]), eye), right)
    check(xl < 0 < xr, "red wall not on the left / green wall not on the right of the camera")
    print(f"  camera right = {right}: red (left_wall) at camera x {xl:.1f}, green (right_wall) at {xr:.1f}")

    # materials
    mtl = os.path.join(os.path.dirname(path), mtllib)
    mats = parse_mtl(mtl)
    for m, want in EXPECTED_MTL.items():
        for k, v in want.items():
            got = mats.get(m, {}).get(k)
            check(got is not None and all(abs(a - b) < 1e-9 for a, b in zip(got, v)),
                  f"{mtl}: {m} {k} = {got}, expected {v}")
        check("Ke" in want or "Ke" not in mats.get(m, {}) or max(mats[m]["Ke"]) == 0,
              f"{mtl}: {m} should not emit")
    print(f"  {mtl}: {', '.join(f'{m} {mats[m]}' for m in mats)}")

    if failures:
        print("FAIL:\n  " + "\n  ".join(failures))
        return 1
    print("OK: all faces wound counter-clockwise from inside the room; light faces -y")
    return 0


if __name__ == "__main__":
    sys.exit(main())
