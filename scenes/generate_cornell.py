#!/usr/bin/env python3
"""Writes scenes/cornell-box and scenes/cornell-caustics (OBJ + MTL + scene.json).

Geometry is Cornell's measured data (the Cornell box web page), with the light quad
0.1 below the ceiling. Every face is wound counter-clockwise seen from its front:
walls face into the room, blocks and spheres face out, the light faces down. The
script checks that before writing, because emission is one-sided and glass needs
outward normals.
"""
import json
import math
import os
import re

HERE = os.path.dirname(os.path.abspath(__file__))
ROOM_CENTRE = (278.0, 274.4, 279.6)

MTL_COMMON = """newmtl white
Kd 0.725 0.71 0.68
newmtl red
Kd 0.63 0.065 0.05
newmtl green
Kd 0.14 0.45 0.091
newmtl light
Kd 0.78 0.78 0.78
Ke 17 12 4
"""

ROOM = {
    "white": [
        # floor
        [(552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)],
        # ceiling
        [(556, 548.8, 0), (556, 548.8, 559.2), (0, 548.8, 559.2), (0, 548.8, 0)],
        # back wall
        [(549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2), (556, 548.8, 559.2)],
    ],
    "green": [[(0, 0, 559.2), (0, 0, 0), (0, 548.8, 0), (0, 548.8, 559.2)]],
    "red": [[(552.8, 0, 0), (549.6, 0, 559.2), (556, 548.8, 559.2), (556, 548.8, 0)]],
    "light": [[(343, 548.7, 227), (343, 548.7, 332), (213, 548.7, 332), (213, 548.7, 227)]],
}

SHORT_BLOCK = [
    [(130, 165, 65), (82, 165, 225), (240, 165, 272), (290, 165, 114)],
    [(290, 0, 114), (290, 165, 114), (240, 165, 272), (240, 0, 272)],
    [(130, 0, 65), (130, 165, 65), (290, 165, 114), (290, 0, 114)],
    [(82, 0, 225), (82, 165, 225), (130, 165, 65), (130, 0, 65)],
    [(240, 0, 272), (240, 165, 272), (82, 165, 225), (82, 0, 225)],
]
TALL_BLOCK = [
    [(423, 330, 247), (265, 330, 296), (314, 330, 456), (472, 330, 406)],
    [(423, 0, 247), (423, 330, 247), (472, 330, 406), (472, 0, 406)],
    [(472, 0, 406), (472, 330, 406), (314, 330, 456), (314, 0, 456)],
    [(314, 0, 456), (314, 330, 456), (265, 330, 296), (265, 0, 296)],
    [(265, 0, 296), (265, 330, 296), (423, 330, 247), (423, 0, 247)],
]


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def normal(poly):
    return cross(sub(poly[1], poly[0]), sub(poly[2], poly[0]))


def centroid(poly):
    return tuple(sum(p[i] for p in poly) / len(poly) for i in range(3))


def orient(poly, towards):
    """Returns poly wound so its normal points towards `towards` (a point)."""
    if dot(normal(poly), sub(towards, centroid(poly))) < 0:
        return list(reversed(poly))
    return poly


def orient_away(poly, centre):
    if dot(normal(poly), sub(centroid(poly), centre)) < 0:
        return list(reversed(poly))
    return poly


def icosphere(centre, radius, level):
    t = (1 + 5 ** 0.5) / 2
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [tuple(c / math.sqrt(dot(v, v)) for c in v) for v in verts]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(level):
        cache = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = tuple((x + y) / 2 for x, y in zip(verts[a], verts[b]))
                n = math.sqrt(dot(m, m))
                verts.append(tuple(c / n for c in m))
                cache[key] = len(verts) - 1
            return cache[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    pts = [tuple(centre[i] + radius * v[i] for i in range(3)) for v in verts]
    return pts, faces


class Obj:
    def __init__(self):
        self.lines = []
        self.nverts = 0

    def group(self, name, material):
        self.lines.append(f"o {name}\nusemtl {material}")

    def polygon(self, poly):
        for p in poly:
            self.lines.append("v " + " ".join(f"{c:g}" for c in p))
        n = len(poly)
        self.lines.append("f " + " ".join(str(self.nverts + i + 1) for i in range(n)))
        self.nverts += n

    def mesh(self, pts, faces, centre):
        base = self.nverts
        for p in pts:
            self.lines.append("v " + " ".join(f"{c:.6f}" for c in p))
        for f in faces:
            tri = [pts[i] for i in f]
            assert dot(normal(tri), sub(centroid(tri), centre)) > 0, "sphere face inward"
            self.lines.append("f " + " ".join(str(base + i + 1) for i in f))
        self.nverts += len(pts)

    def text(self, header):
        return header + "\n".join(self.lines) + "\n"


def room(obj):
    for material, polys in ROOM.items():
        for i, poly in enumerate(polys):
            if material == "light":
                poly = orient(poly, (278, 0, 279.6))
                assert normal(poly)[1] < 0
            else:
                poly = orient(poly, ROOM_CENTRE)
            obj.group(f"{material}_{i}", material)
            obj.polygon(poly)


CORNELL_CAMERA = {"eye": [278, 273, -800], "look_at": [278, 273, 0], "up": [0, 1, 0],
                  "fov_y": 39.3077}
MTL_NOTE = "materials (Kd diffuse, Ke emission, illum 5 mirror, illum 7 glass)"


def write(name, obj, mtl, note, camera=CORNELL_CAMERA, resolution=(256, 256), root=HERE,
          generator="scenes/generate_cornell.py", mtl_note=MTL_NOTE):
    """Writes root/name/{name.obj, name.mtl, scene.json}."""
    d = os.path.join(root, name)
    os.makedirs(d, exist_ok=True)
    header = f"# {name}: generated by {generator}. {note}\nmtllib {name}.mtl\n"
    with open(os.path.join(d, f"{name}.obj"), "w") as f:
        f.write(obj.text(header))
    with open(os.path.join(d, f"{name}.mtl"), "w") as f:
        f.write(f"# {name}: {mtl_note}\n" + mtl)
    scene = {
        "obj": f"{name}.obj",
        "camera": camera,
        "resolution": list(resolution),
        "render": {"spp": 64, "max_depth": 256},
    }
    with open(os.path.join(d, "scene.json"), "w") as f:
        text = json.dumps(scene, indent=2)
        # Keep short number lists on one line, as a person would write them.
        text = re.sub(r"\[\s+([^\[\]{}]*?)\s+\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text)
        f.write(text + "\n")


def main():
    box = Obj()
    room(box)
    for bname, block in (("short_block", SHORT_BLOCK), ("tall_block", TALL_BLOCK)):
        c = centroid([p for poly in block for p in poly])  # inside: the blocks are convex
        for i, poly in enumerate(block):
            obj_poly = orient_away(poly, c)
            box.group(f"{bname}_{i}", "white")
            box.polygon(obj_poly)
    write("cornell-box", box, MTL_COMMON, "Cornell's measured box.")

    caustics = Obj()
    room(caustics)
    mirror_c, glass_c = (400.0, 100.0, 380.0), (170.0, 100.0, 200.0)
    pts, faces = icosphere(mirror_c, 100.0, 5)
    caustics.group("mirror_sphere", "mirror")
    caustics.mesh(pts, faces, mirror_c)
    pts, faces = icosphere(glass_c, 100.0, 5)
    caustics.group("glass_sphere", "glass")
    caustics.mesh(pts, faces, glass_c)
    mtl = MTL_COMMON + "newmtl mirror\nillum 5\nKs 1 1 1\nnewmtl glass\nillum 7\nNi 1.5\nTf 1 1 1\n"
    write("cornell-caustics", caustics, mtl,
          "Mirror sphere and glass sphere (IOR 1.5), radius 100, 20480 triangles each.")


if __name__ == "__main__":
    main()
