#!/usr/bin/env python3
"""Writes the hard scenes of scenes/hard/ (OBJ + MTL + scene.json each).

Each is a 1 m room (or two) with one thing known to break rasterization-based global
illumination: a 1 mm wall between a lit and an unlit room, a light flush with the
ceiling, a light laid on the ceiling in its plane, coplanar quads, a 1 mm^2 light, a light as large as the ceiling, a light
edge-on to a wall, a light smaller than a pixel seen directly and in a mirror, a glass slab (total internal reflection), a glass sphere inside a
glass sphere, two facing mirrors, the camera inside glass, degenerate triangles, a
wall wound the wrong way, a partition meeting the room at T-junctions, a light behind a
glass pane, a 128 x 16 image. Faces are counter-clockwise seen from their front: room
walls face in, objects face out, lights face where they shine.
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import generate_cornell as cornell  # noqa: E402
from generate_cornell import Obj, icosphere, orient, orient_away  # noqa: E402

MTL = """newmtl white
Kd 0.75 0.75 0.75
newmtl red
Kd 0.7 0.1 0.08
newmtl green
Kd 0.12 0.6 0.1
newmtl mirror
illum 5
Ks 0.9 0.9 0.9
newmtl glass
illum 7
Ni 1.5
Tf 1 1 1
"""
LIGHT_POWER_KE = 20.0  # emission of a 0.25 m x 0.25 m light; others keep its power


def light_mtl(ke):
    return f"newmtl light\nKd 0 0 0\nKe {ke:g} {ke:g} {ke:g}\n"


def box_faces(lo, hi):
    """The six faces of an axis-aligned box, unwound."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    return [
        [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)],  # bottom
        [(x0, y1, z0), (x0, y1, z1), (x1, y1, z1), (x1, y1, z0)],  # top
        [(x0, y0, z0), (x0, y0, z1), (x0, y1, z1), (x0, y1, z0)],  # x0
        [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)],  # x1
        [(x0, y0, z0), (x0, y1, z0), (x1, y1, z0), (x1, y0, z0)],  # z0
        [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)],  # z1
    ]


def room(obj, lo=(0, 0, 0), hi=(1, 1, 1), skip=(), colours=True, name="room"):
    """A closed room facing inward; `skip` names faces left out (e.g. 'top')."""
    names = ["bottom", "top", "x0", "x1", "z0", "z1"]
    c = tuple((a + b) / 2 for a, b in zip(lo, hi))
    for n, f in zip(names, box_faces(lo, hi)):
        if n in skip:
            continue
        mat = "white"
        if colours and n == "x0":
            mat = "red"
        if colours and n == "x1":
            mat = "green"
        obj.group(f"{name}_{n}", mat)
        obj.polygon(orient(f, c))


def solid_box(obj, name, mat, lo, hi):
    c = tuple((a + b) / 2 for a, b in zip(lo, hi))
    obj.group(name, mat)
    for f in box_faces(lo, hi):
        obj.polygon(orient_away(f, c))


def ceiling_light(obj, half, y=0.999, ke_name="light"):
    q = [(0.5 - half, y, 0.5 - half), (0.5 + half, y, 0.5 - half), (0.5 + half, y, 0.5 + half),
         (0.5 - half, y, 0.5 + half)]
    obj.group("light", ke_name)
    obj.polygon(orient(q, (0.5, 0.0, 0.5)))


CAMERA = {"eye": [0.5, 0.5, -1.35], "look_at": [0.5, 0.5, 0.5], "up": [0, 1, 0], "fov_y": 40}


def write(name, obj, mtl, note, camera=None, resolution=(64, 64)):
    cornell.write(name, obj, mtl, note, camera or CAMERA, resolution, HERE,
                  "scenes/hard/generate_hard.py", "materials")


def lit_room(skip=()):
    """A room open at the front (z = 0), where the camera looks in, like Cornell's."""
    o = Obj()
    room(o, skip=("z0",) + tuple(skip))
    return o


def main():
    # Two rooms either side of a 1 mm wall; the camera is in the unlit one, which is
    # sealed: every term must be exactly zero.
    o = Obj()
    room(o, (0, 0, 0), (1, 1, 1), skip=("x1",), name="lit")
    ceiling_light(o, 0.125)
    solid_box(o, "thin_wall", "white", (1.0, 0, 0), (1.001, 1, 1))
    room(o, (1.001, 0, 0), (2.001, 1, 1), skip=("x0",), colours=False, name="dark")
    write("thin-wall", o, MTL + light_mtl(LIGHT_POWER_KE),
          "A lit and a sealed unlit room either side of a 1 mm wall; camera in the dark one.",
          {"eye": [1.9, 0.5, 0.5], "look_at": [1.0, 0.5, 0.5], "up": [0, 1, 0], "fov_y": 70})

    # The light flush with the ceiling: the ceiling is four quads around it.
    o = lit_room(skip=("top",))
    a, b = 0.375, 0.625
    for i, q in enumerate([
            [(0, 1, 0), (1, 1, 0), (1, 1, a), (0, 1, a)],
            [(0, 1, b), (1, 1, b), (1, 1, 1), (0, 1, 1)],
            [(0, 1, a), (a, 1, a), (a, 1, b), (0, 1, b)],
            [(b, 1, a), (1, 1, a), (1, 1, b), (b, 1, b)]]):
        o.group(f"ceiling_{i}", "white")
        o.polygon(orient(q, (0.5, 0, 0.5)))
    ceiling_light(o, 0.125, y=1.0)
    write("flush-light", o, MTL + light_mtl(LIGHT_POWER_KE), "The light in the ceiling's plane.")

    # The light laid on the whole ceiling quad, in its plane and overlapping it (a common
    # modelling habit): every stage must give the tie to the light.
    o = lit_room()
    ceiling_light(o, 0.125, y=1.0)
    write("coplanar-light", o, MTL + light_mtl(LIGHT_POWER_KE),
          "The light laid on the ceiling, in its plane.")

    # Two white quads lying exactly on the white floor, overlapping each other.
    o = lit_room()
    ceiling_light(o, 0.125)
    for i, (x0, z0) in enumerate([(0.2, 0.2), (0.4, 0.35)]):
        o.group(f"coplanar_{i}", "white")
        o.polygon(orient([(x0, 0, z0), (x0 + 0.4, 0, z0), (x0 + 0.4, 0, z0 + 0.4), (x0, 0, z0 + 0.4)],
                         (0.5, 1, 0.5)))
    solid_box(o, "block", "white", (0.55, 0, 0.55), (0.8, 0.3, 0.8))
    write("coplanar-quads", o, MTL + light_mtl(LIGHT_POWER_KE),
          "Two white quads on the floor's plane, overlapping each other and the floor.")

    # The same power from 1 mm^2 and from the whole ceiling.
    o = lit_room()
    ceiling_light(o, 0.0005)
    solid_box(o, "block", "white", (0.2, 0, 0.3), (0.5, 0.4, 0.6))
    write("tiny-light", o, MTL + light_mtl(LIGHT_POWER_KE * (0.25 / 0.001) ** 2),
          "A 1 mm x 1 mm light with the power of a 0.25 m x 0.25 m one.")
    o = lit_room(skip=("top",))
    ceiling_light(o, 0.5, y=1.0)
    solid_box(o, "block", "white", (0.2, 0, 0.3), (0.5, 0.4, 0.6))
    write("large-light", o, MTL + light_mtl(LIGHT_POWER_KE * 0.25 ** 2),
          "The whole ceiling is the light, with the power of a 0.25 m x 0.25 m one.")

    # A 19 mm light, smaller than a pixel at 64 x 64, seen directly and in a mirror panel
    # on the right wall (its image there is as small): the room's only light. A pixel
    # centre rarely falls on either image, so sampled pixels lose both. The panel sends
    # the light it reflects out of the open front, so the path-traced reference has no
    # caustic of a tiny light to converge (it cannot aim at a light through a mirror).
    o = lit_room()
    o.group("mirror_panel", "mirror")
    o.polygon(orient([(0.998, 0.6, 0.3), (0.998, 0.9, 0.3), (0.998, 0.9, 0.65),
                      (0.998, 0.6, 0.65)], (0.5, 0.5, 0.5)))
    solid_box(o, "block", "white", (0.2, 0, 0.4), (0.45, 0.3, 0.65))
    n = (0.0, -0.3 / math.hypot(0.3, 1.0), -1.0 / math.hypot(0.3, 1.0))
    u, v = (1.0, 0.0, 0.0), (0.0, n[2], -n[1])  # both across n
    c, h = (0.88, 0.75, 0.9), 0.0095
    q = [tuple(c[i] + su * h * u[i] + sv * h * v[i] for i in range(3))
         for su, sv in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    o.group("light", "light")
    o.polygon(orient(q, tuple(c[i] + n[i] for i in range(3))))
    write("subpixel-light", o, MTL + light_mtl(LIGHT_POWER_KE * 0.25 ** 2 / 0.019 ** 2),
          "A 19 mm light facing the camera, seen directly and in a mirror panel.")

    # A light 1 mm from the red wall and tilted 1 degree from edge-on to it.
    o = lit_room()
    t = math.radians(1.0)
    y = 0.9
    q = [(0.001, y, 0.35), (0.001, y, 0.65), (0.201, y - 0.2 * math.sin(t), 0.65),
         (0.201, y - 0.2 * math.sin(t), 0.35)]
    o.group("light", "light")
    o.polygon(orient(q, (0.5, 0, 0.5)))
    write("grazing-light", o, MTL + light_mtl(LIGHT_POWER_KE * 0.25 ** 2 / (0.2 * 0.3)),
          "A light almost edge-on to the red wall, 1 mm from it.")

    # Glass: a slab (total internal reflection), a sphere in a sphere, the camera inside.
    o = lit_room()
    ceiling_light(o, 0.125)
    solid_box(o, "slab", "glass", (0.15, 0.25, 0.3), (0.85, 0.35, 0.7))
    write("tir-slab", o, MTL + light_mtl(LIGHT_POWER_KE),
          "A glass slab seen from above at a grazing angle.",
          {"eye": [0.5, 0.75, -0.6], "look_at": [0.5, 0.2, 0.5], "up": [0, 1, 0], "fov_y": 40})
    o = lit_room()
    ceiling_light(o, 0.125)
    c = (0.5, 0.3, 0.5)
    for name, r in (("outer", 0.25), ("inner", 0.12)):
        pts, faces = icosphere(c, r, 3)
        o.group(name, "glass")
        o.mesh(pts, faces, c)
    write("nested-glass", o, MTL + light_mtl(LIGHT_POWER_KE), "A glass sphere inside a glass sphere.")
    o = lit_room()
    ceiling_light(o, 0.125)
    solid_box(o, "cube", "glass", (0.3, 0.3, 0.1), (0.7, 0.7, 0.5))
    write("camera-in-glass", o, MTL + light_mtl(LIGHT_POWER_KE), "The camera inside a glass cube.",
          {"eye": [0.5, 0.5, 0.2], "look_at": [0.5, 0.45, 1.0], "up": [0, 1, 0], "fov_y": 60})

    # Two facing mirrors: the side walls.
    o = Obj()
    c = (0.5, 0.5, 0.5)
    for n, f in zip(["bottom", "top", "x0", "x1", "z1"], box_faces((0, 0, 0), (1, 1, 1))[:4] +
                    box_faces((0, 0, 0), (1, 1, 1))[5:]):
        o.group(f"room_{n}", "mirror" if n in ("x0", "x1") else "white")
        o.polygon(orient(f, c))
    ceiling_light(o, 0.125)
    solid_box(o, "block", "red", (0.4, 0, 0.4), (0.6, 0.3, 0.6))
    write("mirror-mirror", o, MTL + light_mtl(LIGHT_POWER_KE), "The side walls are facing mirrors.",
          {"eye": [0.3, 0.5, 0.05], "look_at": [0.0, 0.45, 0.6], "up": [0, 1, 0], "fov_y": 50})

    # Degenerate triangles: zero-area (a point, collinear), needles, duplicate vertices,
    # a fin of three quads on one edge (non-manifold).
    o = lit_room()
    ceiling_light(o, 0.125)
    o.group("degenerate", "white")
    o.polygon([(0.3, 0.2, 0.5), (0.3, 0.2, 0.5), (0.3, 0.2, 0.5)])
    o.polygon([(0.2, 0.5, 0.5), (0.4, 0.5, 0.5), (0.6, 0.5, 0.5)])
    o.polygon([(0.1, 0.05, 0.3), (0.9, 0.05, 0.3), (0.9, 0.05 + 1e-6, 0.3)])
    o.polygon([(0.6, 0.0, 0.6), (0.6, 0.0, 0.6), (0.8, 0.0, 0.6), (0.8, 0.3, 0.6), (0.6, 0.3, 0.6)])
    o.group("fin", "white")
    for ang in (0, 120, 240):
        a = math.radians(ang)
        d = (0.15 * math.cos(a), 0, 0.15 * math.sin(a))
        base = (0.35, 0, 0.4)
        o.polygon([base, (base[0], 0.35, base[2]), (base[0] + d[0], 0.35, base[2] + d[2]),
                   (base[0] + d[0], 0, base[2] + d[2])])
        o.polygon([base, (base[0] + d[0], 0, base[2] + d[2]), (base[0] + d[0], 0.35, base[2] + d[2]),
                   (base[0], 0.35, base[2])])
    write("degenerate", o, MTL + light_mtl(LIGHT_POWER_KE),
          "Zero-area, needle and duplicate-vertex triangles and a non-manifold fin.")

    # The back wall wound the wrong way: its front faces out of the room.
    o = Obj()
    for n, f in zip(["bottom", "top", "x0", "x1", "z1"], box_faces((0, 0, 0), (1, 1, 1))[:4] +
                    box_faces((0, 0, 0), (1, 1, 1))[5:]):
        o.group(f"room_{n}", {"x0": "red", "x1": "green"}.get(n, "white"))
        o.polygon(orient_away(f, c) if n == "z1" else orient(f, c))
    ceiling_light(o, 0.125)
    write("flipped-wall", o, MTL + light_mtl(LIGHT_POWER_KE), "The back wall faces out of the room.")

    # A partition from floor to ceiling and back wall, 1 cm thick, that shares no vertex
    # with them: its bottom, top and back faces lie inside the floor's, ceiling's and back
    # wall's single quads (T-junctions, the common way a wall is modelled). The light is
    # on its left; the right half is lit only around the partition's front edge, so light
    # that leaks under, over or behind it shows.
    o = lit_room()
    q = [(0.2, 0.999, 0.4), (0.4, 0.999, 0.4), (0.4, 0.999, 0.6), (0.2, 0.999, 0.6)]
    o.group("light", "light")
    o.polygon(orient(q, (0.3, 0.0, 0.5)))
    solid_box(o, "partition", "white", (0.5, 0.0, 0.35), (0.51, 1.0, 1.0))
    write("t-junction", o, MTL + light_mtl(LIGHT_POWER_KE * 0.25 ** 2 / (0.2 * 0.2)),
          "A partition meeting floor, ceiling and back wall at T-junctions; the light on its left.")

    # The light behind a 1 cm glass pane: every surface is lit through glass, so all the
    # light that is direct elsewhere is caustic here (L S S D), and the light is seen only
    # through the pane. A smooth caustic over the whole room, not a focused one.
    o = lit_room()
    ceiling_light(o, 0.2)
    solid_box(o, "pane", "glass", (0.25, 0.97, 0.25), (0.75, 0.98, 0.75))
    solid_box(o, "block", "white", (0.55, 0, 0.5), (0.8, 0.3, 0.75))
    write("glass-pane", o, MTL + light_mtl(LIGHT_POWER_KE * 0.25 ** 2 / 0.4 ** 2),
          "A ceiling light behind a 1 cm glass pane that covers it.",
          {"eye": [0.5, 0.35, -1.35], "look_at": [0.5, 0.55, 0.5], "up": [0, 1, 0], "fov_y": 40})

    # A very wide image: 128 x 16, a 110 degree horizontal view from inside the room (pixels
    # at its edges cover twice the solid angle of those at its centre; few rows, so a
    # vertical edge is a whole column of aliasing).
    o = lit_room()
    ceiling_light(o, 0.125)
    solid_box(o, "block", "white", (0.3, 0, 0.55), (0.55, 0.35, 0.8))
    write("wide-strip", o, MTL + light_mtl(LIGHT_POWER_KE), "A 128 x 16 strip at 110 degrees across.",
          {"eye": [0.5, 0.3, 0.05], "look_at": [0.5, 0.3, 1.0], "up": [0, 1, 0], "fov_y": 20},
          resolution=(128, 16))


if __name__ == "__main__":
    main()
