#!/usr/bin/env python3
"""Seeds for scene_fuzz from a folder of OBJ files (the assimp-testmodels corpus):
each OBJ with its first mtllib, a camera and a light appended, in scene_fuzz's input
format (scene.json 0x01 scene.obj 0x01 scene.mtl). Usage: seeds_from_objs.py OBJ_DIR OUT_DIR
"""
import os
import re
import sys

JSON = (b'{"obj": "scene.obj", "camera": {"eye": [0, 0, 10], "look_at": [0, 0, 0], '
        b'"up": [0, 1, 0], "fov_y": 40}, "resolution": [8, 8]}')
LIGHT = (b"\nmtllib scene.mtl\nv -0.1 5 -0.1\nv 0.1 5 -0.1\nv 0.1 5 0.1\nv -0.1 5 0.1\n"
         b"usemtl rg_light\nf -1 -2 -3 -4\n")
LIGHT_MTL = b"\nnewmtl rg_light\nKe 10 10 10\n"


def main():
    src, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    n = 0
    for name in sorted(os.listdir(src)):
        if not name.endswith(".obj"):
            continue
        obj = open(os.path.join(src, name), "rb").read()
        mtl = b""
        m = re.search(rb"^mtllib\s+(\S+)", obj, re.M)
        if m:
            path = os.path.join(src, m.group(1).decode("latin-1"))
            if os.path.isfile(path):
                mtl = open(path, "rb").read()
        # The library is renamed to the fuzz target's one file.
        obj = re.sub(rb"^mtllib\s+.*$", b"mtllib scene.mtl", obj, flags=re.M)
        with open(os.path.join(out, "assimp-" + name[:-4]), "wb") as f:
            f.write(JSON + b"\x01" + obj + LIGHT + b"\x01" + mtl + LIGHT_MTL)
        n += 1
    print(f"seeds_from_objs: {n} seeds in {out}")


if __name__ == "__main__":
    main()
