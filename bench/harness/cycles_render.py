# Renders a scene that rastergi exported (bench/harness/cycles_peer.h) in Blender Cycles,
# as the peer of `rastergi bench --sweep --peer cycles`: run by
#   blender -b --factory-startup -noaudio --python cycles_render.py -- EXPORT_DIR
# EXPORT_DIR/cycles-job.json says what to render; one OpenEXR per (spp, seed) and
# cycles-result.json with each render's seconds are written beside it.
#
# The scene is rastergi's own triangles (world space, our winding), so every format
# rastergi loads reaches Cycles the same. Settings are those that make Cycles an
# unbiased path tracer of our model: no denoising, no adaptive sampling, no clamping, no
# glossy filter, caustics on, a box pixel filter of one pixel, one-sided emitters.
import json
import os
import sys
import time
from array import array

import bpy


def fail(message):
    print("cycles_render.py: " + message, file=sys.stderr)
    sys.exit(2)


def read_array(path, code, count):
    a = array(code)
    with open(path, "rb") as f:
        a.fromfile(f, count)
    return a


def build_material(m, index):
    mat = bpy.data.materials.new("rg%d %s" % (index, m["name"]))
    mat.use_nodes = True
    nodes, links = mat.node_tree.nodes, mat.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    color = tuple(m["color"]) + (1.0,)
    if m["type"] == "mirror":
        bsdf = nodes.new("ShaderNodeBsdfGlossy")
        bsdf.distribution = "SHARP"
        bsdf.inputs["Color"].default_value = color
    elif m["type"] == "glass":
        # Ours: reflection weighted by Fresnel alone, refraction by (1 - F) times the
        # transmittance; Cycles' Glass BSDF would tint the reflection too.
        fres = nodes.new("ShaderNodeFresnel")
        fres.inputs["IOR"].default_value = m["ior"]
        refl = nodes.new("ShaderNodeBsdfGlossy")
        refl.distribution = "SHARP"
        refl.inputs["Color"].default_value = (1.0, 1.0, 1.0, 1.0)
        refr = nodes.new("ShaderNodeBsdfRefraction")
        refr.distribution = "SHARP"
        refr.inputs["IOR"].default_value = m["ior"]
        refr.inputs["Color"].default_value = color
        bsdf = nodes.new("ShaderNodeMixShader")
        links.new(fres.outputs["Fac"], bsdf.inputs["Fac"])
        links.new(refr.outputs["BSDF"], bsdf.inputs[1])
        links.new(refl.outputs["BSDF"], bsdf.inputs[2])
    else:
        bsdf = nodes.new("ShaderNodeBsdfDiffuse")
        bsdf.inputs["Roughness"].default_value = 0.0  # Lambert
        bsdf.inputs["Color"].default_value = color
    shader = bsdf.outputs[0]
    if max(m["emission"]) > 0.0:
        # One-sided: the back face reflects like the front but emits nothing.
        emit = nodes.new("ShaderNodeEmission")
        emit.inputs["Color"].default_value = tuple(m["emission"]) + (1.0,)
        emit.inputs["Strength"].default_value = 1.0
        add = nodes.new("ShaderNodeAddShader")
        links.new(shader, add.inputs[0])
        links.new(emit.outputs["Emission"], add.inputs[1])
        geo = nodes.new("ShaderNodeNewGeometry")
        mix = nodes.new("ShaderNodeMixShader")
        links.new(geo.outputs["Backfacing"], mix.inputs["Fac"])
        links.new(add.outputs["Shader"], mix.inputs[1])
        links.new(shader, mix.inputs[2])
        shader = mix.outputs["Shader"]
    links.new(shader, out.inputs["Surface"])
    return mat


def build_mesh(job, folder):
    n = job["triangles"]
    verts = read_array(os.path.join(folder, job["vertices_file"]), "f", 9 * n)
    mats = read_array(os.path.join(folder, job["materials_file"]), "i", n)
    mesh = bpy.data.meshes.new("rastergi")
    mesh.vertices.add(3 * n)
    mesh.vertices.foreach_set("co", verts)
    mesh.loops.add(3 * n)
    mesh.loops.foreach_set("vertex_index", array("i", range(3 * n)))
    mesh.polygons.add(n)
    mesh.polygons.foreach_set("loop_start", array("i", range(0, 3 * n, 3)))
    mesh.polygons.foreach_set("loop_total", array("i", [3]) * n)
    mesh.polygons.foreach_set("material_index", mats)
    mesh.polygons.foreach_set("use_smooth", array("b", [0]) * n)
    for i, m in enumerate(job["materials"]):
        mesh.materials.append(build_material(m, i))
    mesh.update(calc_edges=True)
    obj = bpy.data.objects.new("rastergi", mesh)
    bpy.context.scene.collection.objects.link(obj)


def build_camera(job):
    import mathutils

    c = job["camera"]
    cam = bpy.data.cameras.new("camera")
    cam.type = "PERSP"
    cam.sensor_fit = "VERTICAL"
    cam.angle_y = c["fov_y_rad"]
    cam.clip_start = c["clip_start"]
    cam.clip_end = c["clip_end"]
    obj = bpy.data.objects.new("camera", cam)
    # Blender's camera looks down its -Z with +Y up: columns right, up, -forward.
    r, u, f = (mathutils.Vector(c[k]) for k in ("right", "up", "forward"))
    m = mathutils.Matrix((r, u, -f)).transposed().to_4x4()
    m.translation = mathutils.Vector(c["eye"])
    obj.matrix_world = m
    bpy.context.scene.collection.objects.link(obj)
    bpy.context.scene.camera = obj


def set_all(owner, values):
    # Blender accepts an attribute it does not know without a word: a setting misspelled
    # or gone in another Blender version must stop the render instead.
    for name, value in values.items():
        if name not in owner.bl_rna.properties:
            fail("this Blender (%s) has no setting %s.%s" % (bpy.app.version_string, owner.bl_rna.identifier, name))
        setattr(owner, name, value)


def configure(job):
    s = bpy.context.scene
    s.render.engine = "CYCLES"
    # Cycles counts bounces after the first hit (0: direct light only); our max_depth
    # counts the hits (1: direct light only).
    bounces = job["max_bounces"]
    set_all(
        s.cycles,
        {
            "device": "CPU",
            "use_adaptive_sampling": False,
            "use_denoising": False,
            "use_preview_denoising": False,
            "sample_clamp_direct": 0.0,
            "sample_clamp_indirect": 0.0,
            "blur_glossy": 0.0,
            "caustics_reflective": True,
            "caustics_refractive": True,
            "light_sampling_threshold": 0.0,
            "pixel_filter_type": "BOX",
            "filter_width": 1.0,
            "use_animated_seed": False,
            "max_bounces": bounces,
            "diffuse_bounces": bounces,
            "glossy_bounces": bounces,
            "transmission_bounces": bounces,
            "transparent_max_bounces": bounces,
            "volume_bounces": 0,
        },
    )
    set_all(
        s.render,
        {
            "threads_mode": "FIXED",
            "threads": job["threads"],
            "resolution_x": job["width"],
            "resolution_y": job["height"],
            "resolution_percentage": 100,
            "pixel_aspect_x": 1.0,
            "pixel_aspect_y": 1.0,
            "film_transparent": False,
            "use_compositing": False,
            "use_sequencer": False,
        },
    )
    set_all(s.view_settings, {"view_transform": "Standard", "look": "None", "exposure": 0.0, "gamma": 1.0})
    world = bpy.data.worlds.new("black")
    world.use_nodes = True
    world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
    s.world = world
    set_all(
        s.render.image_settings,
        {"file_format": "OPEN_EXR", "color_depth": "32", "color_mode": "RGB", "exr_codec": "ZIP"},
    )


def render(spp, seed, path):
    s = bpy.context.scene
    s.cycles.samples = spp
    s.cycles.seed = seed
    t0 = time.perf_counter()
    bpy.ops.render.render()
    seconds = time.perf_counter() - t0
    bpy.data.images["Render Result"].save_render(path)
    return seconds


def main():
    argv = sys.argv[sys.argv.index("--") + 1 :] if "--" in sys.argv else []
    if len(argv) != 1:
        fail("usage: blender -b --python cycles_render.py -- EXPORT_DIR")
    folder = argv[0]
    try:
        with open(os.path.join(folder, "cycles-job.json")) as f:
            job = json.load(f)
    except (OSError, ValueError) as e:
        fail("%s/cycles-job.json: %s" % (folder, e))
    bpy.ops.wm.read_factory_settings(use_empty=True)
    configure(job)
    build_mesh(job, folder)
    build_camera(job)
    # The first render of a process pays one-time set-up; the sweep times warm renders.
    render(1, 1, os.path.join(folder, "warm-up.exr"))
    results = []
    for r in job["renders"]:
        path = os.path.join(folder, r["image"])
        seconds = render(r["spp"], r["seed"], path)
        results.append({"spp": r["spp"], "seed": r["seed"], "seconds": seconds, "image": r["image"]})
        print("cycles_render.py: %d spp, seed %d: %.2f s" % (r["spp"], r["seed"], seconds), flush=True)
    with open(os.path.join(folder, "cycles-result.json"), "w") as f:
        json.dump({"blender": bpy.app.version_string, "renders": results}, f, indent=2)


main()
