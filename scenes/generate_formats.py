#!/usr/bin/env python3
"""Writes the Cornell scenes in the other formats we read, from the OBJ/MTL that
scenes/generate_cornell.py writes (Cornell's measured data):

  scenes/cornell-box-gltf/cornell-box.gltf + .bin   glTF 2.0, one node per OBJ object
  scenes/cornell-caustics-glb/cornell-caustics.glb  binary glTF, with a mirror and a glass
                                                    sphere (metallic 1 / transmission 1)
  scenes/cornell-box-mitsuba/scene.xml + PLYs       Mitsuba 3 XML, one PLY per material
                                                    (ASCII, binary little and big endian)

Each keeps the OBJ's vertices and the triangles the OBJ loader makes of its faces, so the loaded scenes
hold the same triangles as the OBJ's (tests/scene_formats_test.cpp checks that) and
render the same image within noise. Camera: eye (278, 273, -800) looking down +z, up
+y, vertical field of view 39.3077 degrees, 256 x 256.
"""
import json
import math
import os
import re
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
EYE, TARGET, FOV_Y = (278.0, 273.0, -800.0), (278.0, 273.0, 0.0), 39.3077


def read_obj(path):
    """Objects in order: (name, material, [polygon as vertex list])."""
    verts, objects = [], []
    for line in open(path):
        t = line.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0] == "v":
            verts.append(tuple(float(x) for x in t[1:4]))
        elif t[0] == "o":
            objects.append([t[1], None, []])
        elif t[0] == "usemtl":
            objects[-1][1] = t[1]
        elif t[0] == "f":
            objects[-1][2].append([verts[int(i.split("/")[0]) - 1] for i in t[1:]])
    return objects


def read_mtl(path):
    mats, cur = {}, None
    for line in open(path):
        t = line.split()
        if not t or t[0].startswith("#"):
            continue
        if t[0] == "newmtl":
            cur = mats.setdefault(t[1], {})
        else:
            cur[t[0]] = [float(x) for x in t[1:]]
    return mats


def triangles(poly):
    """The triangles the OBJ loader makes of a convex polygon: tinyobjloader splits a
    quad along its shorter diagonal and fans the rest from the first vertex."""
    n = len(poly)
    if n == 4:
        d02 = sum((a - b) ** 2 for a, b in zip(poly[0], poly[2]))
        d13 = sum((a - b) ** 2 for a, b in zip(poly[1], poly[3]))
        return [(0, 1, 2), (0, 2, 3)] if d02 < d13 else [(0, 1, 3), (1, 2, 3)]
    return [(0, i, i + 1) for i in range(1, n - 1)]


def indexed(polys):
    """The polygons' distinct vertices, in first use, and each polygon's indices."""
    index, pts, faces = {}, [], []
    for poly in polys:
        ids = []
        for p in poly:
            if p not in index:
                index[p] = len(pts)
                pts.append(p)
            ids.append(index[p])
        faces.append(ids)
    return pts, faces


def gltf_material(name, m):
    out = {"name": name}
    if m.get("illum", [2])[0] == 5:
        out["pbrMetallicRoughness"] = {"baseColorFactor": m["Ks"] + [1], "metallicFactor": 1,
                                       "roughnessFactor": 0}
    elif m.get("illum", [2])[0] == 7:
        out["pbrMetallicRoughness"] = {"baseColorFactor": m.get("Tf", [1, 1, 1]) + [1],
                                       "metallicFactor": 0, "roughnessFactor": 0}
        out["extensions"] = {"KHR_materials_transmission": {"transmissionFactor": 1},
                             "KHR_materials_ior": {"ior": m["Ni"][0]}}
    else:
        out["pbrMetallicRoughness"] = {"baseColorFactor": m["Kd"] + [1], "metallicFactor": 0,
                                       "roughnessFactor": 1}
    if "Ke" in m:
        # glTF's emissive factor is in [0, 1]; the strength extension carries the rest.
        peak = max(m["Ke"])
        out["emissiveFactor"] = [e / peak for e in m["Ke"]]
        out.setdefault("extensions", {})["KHR_materials_emissive_strength"] = {
            "emissiveStrength": peak}
    return out


def gltf(objects, mats, bin_uri):
    """The glTF document and its binary buffer."""
    names = sorted({o[1] for o in objects})
    doc = {
        "asset": {"version": "2.0", "generator": "rastergi scenes/generate_formats.py"},
        "scene": 0,
        "scenes": [{"nodes": list(range(len(objects) + 1))}],
        "nodes": [],
        "meshes": [],
        "materials": [gltf_material(n, mats[n]) for n in names],
        "accessors": [],
        "bufferViews": [],
        "buffers": [],
        # A glTF camera looks down its -z: turned half a turn about +y it looks down +z.
        "cameras": [{"type": "perspective", "perspective": {
            "yfov": math.radians(FOV_Y), "aspectRatio": 1.0, "znear": 1.0}}],
    }
    used = set()
    for o in objects:
        m = mats[o[1]]
        used.update(k for k in ("KHR_materials_transmission", "KHR_materials_ior",
                                "KHR_materials_emissive_strength")
                    if k in gltf_material(o[1], m).get("extensions", {}))
    if used:
        doc["extensionsUsed"] = sorted(used)
    data = bytearray()
    for name, material, polys in objects:
        pts, faces = indexed(polys)
        tris = [(ids[a], ids[b], ids[c]) for poly, ids in zip(polys, faces)
                for a, b, c in triangles(poly)]
        pos_off = len(data)
        for p in pts:
            data += struct.pack("<3f", *p)
        idx_off = len(data)
        for t in tris:
            data += struct.pack("<3I", *t)
        views = len(doc["bufferViews"])
        doc["bufferViews"] += [
            {"buffer": 0, "byteOffset": pos_off, "byteLength": idx_off - pos_off, "target": 34962},
            {"buffer": 0, "byteOffset": idx_off, "byteLength": len(data) - idx_off,
             "target": 34963}]
        acc = len(doc["accessors"])
        lo = [min(p[k] for p in pts) for k in range(3)]
        hi = [max(p[k] for p in pts) for k in range(3)]
        doc["accessors"] += [
            {"bufferView": views, "componentType": 5126, "count": len(pts), "type": "VEC3",
             "min": lo, "max": hi},
            {"bufferView": views + 1, "componentType": 5125, "count": 3 * len(tris),
             "type": "SCALAR"}]
        doc["meshes"].append({"name": name, "primitives": [{
            "attributes": {"POSITION": acc}, "indices": acc + 1, "mode": 4,
            "material": names.index(material)}]})
        doc["nodes"].append({"name": name, "mesh": len(doc["meshes"]) - 1})
    doc["nodes"].append({"name": "camera", "camera": 0, "translation": list(EYE),
                         "rotation": [0, 1, 0, 0]})
    buf = {"byteLength": len(data)}
    if bin_uri:
        buf["uri"] = bin_uri
    doc["buffers"].append(buf)
    return doc, bytes(data)


def write_glb(path, doc, data):
    js = json.dumps(doc, separators=(",", ":")).encode()
    js += b" " * (-len(js) % 4)
    data += b"\0" * (-len(data) % 4)
    total = 12 + 8 + len(js) + 8 + len(data)
    with open(path, "wb") as f:
        f.write(struct.pack("<4sII", b"glTF", 2, total))
        f.write(struct.pack("<I4s", len(js), b"JSON") + js)
        f.write(struct.pack("<I4s", len(data), b"BIN\0") + data)


def write_ply(path, polys, fmt):
    pts, polygons = indexed(polys)
    faces = [[ids[a], ids[b], ids[c]] for poly, ids in zip(polys, polygons)
             for a, b, c in triangles(poly)]
    head = (f"ply\nformat {fmt} 1.0\ncomment generated by rastergi scenes/generate_formats.py "
            f"from Cornell's measured box\nelement vertex {len(pts)}\nproperty float x\n"
            f"property float y\nproperty float z\nelement face {len(faces)}\n"
            f"property list uchar int vertex_indices\nend_header\n").encode()
    if fmt == "ascii":
        body = "".join(" ".join(repr(c) for c in p) + "\n" for p in pts)
        body += "".join(f"{len(f)} " + " ".join(map(str, f)) + "\n" for f in faces)
        body = body.encode()
    else:
        e = "<" if fmt == "binary_little_endian" else ">"
        body = b"".join(struct.pack(e + "3f", *p) for p in pts)
        body += b"".join(struct.pack(e + "B%di" % len(f), len(f), *f) for f in faces)
    with open(path, "wb") as f:
        f.write(head + body)


def rgb(v):
    return ", ".join(f"{x:g}" for x in v)


def mitsuba(objects, mats, d):
    by_material = {}
    for name, material, polys in objects:
        by_material.setdefault(material, []).extend(polys)
    formats = ["ascii", "binary_little_endian", "binary_big_endian"]
    shapes = []
    for i, (material, polys) in enumerate(by_material.items()):
        fname = f"{material}.ply"
        write_ply(os.path.join(d, fname), polys, formats[i % 3])
        m = mats[material]
        emitter = ""
        if "Ke" in m:
            emitter = (f'\n        <emitter type="area">\n            <rgb name="radiance" '
                       f'value="{rgb(m["Ke"])}"/>\n        </emitter>')
        shapes.append(f'    <shape type="ply" id="{material}">\n'
                      f'        <string name="filename" value="{fname}"/>\n'
                      f'        <ref id="{material}-bsdf"/>{emitter}\n    </shape>')
    bsdfs = [f'    <bsdf type="twosided" id="{n}-bsdf">\n        <bsdf type="diffuse">\n'
             f'            <rgb name="reflectance" value="{rgb(mats[n]["Kd"])}"/>\n'
             f'        </bsdf>\n    </bsdf>' for n in by_material]
    xml = f"""<?xml version="1.0" encoding="utf-8"?>
<!-- cornell-box as a Mitsuba 3 scene: generated by scenes/generate_formats.py from
     Cornell's measured box (the same vertices and faces as scenes/cornell-box). -->
<scene version="3.0.0">
    <default name="res" value="256"/>
    <default name="spp" value="64"/>
    <integrator type="path">
        <integer name="max_depth" value="256"/>
    </integrator>
    <sensor type="perspective">
        <string name="fov_axis" value="y"/>
        <float name="fov" value="{FOV_Y}"/>
        <transform name="to_world">
            <lookat origin="{rgb(EYE)}" target="{rgb(TARGET)}" up="0, 1, 0"/>
        </transform>
        <sampler type="independent">
            <integer name="sample_count" value="$spp"/>
        </sampler>
        <film type="hdrfilm">
            <integer name="width" value="$res"/>
            <integer name="height" value="$res"/>
        </film>
    </sensor>
{chr(10).join(bsdfs)}
{chr(10).join(shapes)}
</scene>
"""
    with open(os.path.join(d, "scene.xml"), "w") as f:
        f.write(xml)


def main():
    box = read_obj(os.path.join(HERE, "cornell-box", "cornell-box.obj"))
    box_mtl = read_mtl(os.path.join(HERE, "cornell-box", "cornell-box.mtl"))
    d = os.path.join(HERE, "cornell-box-gltf")
    os.makedirs(d, exist_ok=True)
    doc, data = gltf(box, box_mtl, "cornell-box.bin")
    with open(os.path.join(d, "cornell-box.gltf"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    with open(os.path.join(d, "cornell-box.bin"), "wb") as f:
        f.write(data)

    caustics = read_obj(os.path.join(HERE, "cornell-caustics", "cornell-caustics.obj"))
    caustics_mtl = read_mtl(os.path.join(HERE, "cornell-caustics", "cornell-caustics.mtl"))
    d = os.path.join(HERE, "cornell-caustics-glb")
    os.makedirs(d, exist_ok=True)
    doc, data = gltf(caustics, caustics_mtl, None)
    write_glb(os.path.join(d, "cornell-caustics.glb"), doc, data)

    d = os.path.join(HERE, "cornell-box-mitsuba")
    os.makedirs(d, exist_ok=True)
    mitsuba(box, box_mtl, d)


if __name__ == "__main__":
    main()
