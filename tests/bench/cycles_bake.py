"""Cycles side of bench_accuracy.py: run as
    blender -b --factory-startup --python tests/bench/cycles_bake.py -- spec.json out.json
spec.json (written by bench_accuracy.py) holds each scene's meshes (positions, triangles,
per-triangle reflectance and emission), point lights, the RadBake atlas UVs of the receiver
mesh, the atlas page size, the sample points (triangle id + barycentrics) and the sample
counts.  For every scene and count this bakes Cycles' DIFFUSE pass (Direct + Indirect, no
Color) on the "RadBake" UV layer at the atlas resolution, times bpy.ops.object.bake, and
writes the irradiance E = pi V (addon/export/units.py) at the sample points, interpolated
bilinearly from baked texels only.  Units: RadBake exitance M -> emission strength M/pi;
point light intensity I (W/sr) -> Blender power 4 pi I; sun (optional "sun_lights":
direction of travel, irradiance W/m²) -> sun strength = irradiance, angle 0.
"""
import json
import math
import sys
import time

import bpy
import numpy as np


def _material(name, rho, emission):
    mat = bpy.data.materials.new(name)
    mat.use_nodes = True
    nt = mat.node_tree
    nodes = nt.nodes
    nodes.remove(nodes["Principled BSDF"])
    out = nodes["Material Output"]
    diff = nodes.new("ShaderNodeBsdfDiffuse")        # Lambert: roughness 0
    diff.inputs["Color"].default_value = (*rho, 1.0)
    diff.inputs["Roughness"].default_value = 0.0
    if max(emission) <= 0.0:
        nt.links.new(diff.outputs[0], out.inputs["Surface"])
        return mat
    peak = max(emission)
    em = nodes.new("ShaderNodeEmission")             # radiance S*C, exitance pi*S*C
    em.inputs["Color"].default_value = (*[e / peak for e in emission], 1.0)
    em.inputs["Strength"].default_value = peak / math.pi
    add = nodes.new("ShaderNodeAddShader")
    nt.links.new(diff.outputs[0], add.inputs[0])
    nt.links.new(em.outputs[0], add.inputs[1])
    # RadBake's emitters are one-sided (front = right-hand winding): black on the back.
    geo = nodes.new("ShaderNodeNewGeometry")
    black = nodes.new("ShaderNodeBsdfDiffuse")
    black.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    mix = nodes.new("ShaderNodeMixShader")
    nt.links.new(geo.outputs["Backfacing"], mix.inputs[0])
    nt.links.new(add.outputs[0], mix.inputs[1])
    nt.links.new(black.outputs[0], mix.inputs[2])
    nt.links.new(mix.outputs[0], out.inputs["Surface"])
    return mat


def _mesh(spec):
    P = np.asarray(spec["positions"], float)
    T = np.asarray(spec["triangles"], int)
    me = bpy.data.meshes.new(spec["name"])
    me.from_pydata(P.tolist(), [], T.tolist())
    rho = np.asarray(spec["rho"], float)
    em = np.asarray(spec["emission"], float)
    keys = {}
    idx = []
    for t in range(len(T)):
        k = (tuple(np.round(rho[t], 6)), tuple(np.round(em[t], 6)))
        if k not in keys:
            keys[k] = len(keys)
            me.materials.append(_material(f"{spec['name']}_{keys[k]}", *k))
        idx.append(keys[k])
    me.polygons.foreach_set("material_index", idx)
    if spec.get("uvs") is not None:
        uv = me.uv_layers.new(name="RadBake")
        uvs = np.asarray(spec["uvs"], float)          # (T, 3, 2), corner order = triangle order
        flat = np.zeros((len(me.loops), 2))
        for poly in me.polygons:
            for j, li in enumerate(poly.loop_indices):
                flat[li] = uvs[poly.index, j]
        uv.data.foreach_set("uv", flat.ravel())
    me.update()
    ob = bpy.data.objects.new(spec["name"], me)
    bpy.context.scene.collection.objects.link(ob)
    return ob


def _bilinear(px, uv, tile):
    """Sample (H,W,4) at UVs (K,2) in [0,1] (row 0 = bottom) bilinearly, weighting only baked
    texels of the sample's own atlas tile (one triangle per tile; a neighbouring tile is
    another place in the scene).  Where none of the 4 texels is baked (points within half a
    texel of a triangle edge), the nearest baked texel of the tile within 2 texels is used."""
    h, w = px.shape[:2]
    x, y = uv[:, 0] * w - 0.5, uv[:, 1] * h - 0.5
    tx = np.floor(uv[:, 0] * w / tile).astype(int)
    ty = np.floor(uv[:, 1] * h / tile).astype(int)
    x0, y0 = np.floor(x).astype(int), np.floor(y).astype(int)
    fx, fy = x - x0, y - y0
    acc = np.zeros((len(uv), 3))
    wsum = np.zeros(len(uv))

    def texel(xi, yi):
        inside = (xi // tile == tx) & (yi // tile == ty) & (xi >= 0) & (yi >= 0) \
            & (xi < w) & (yi < h)
        xi, yi = np.clip(xi, 0, w - 1), np.clip(yi, 0, h - 1)
        return inside & (px[yi, xi, 3] > 0.5), px[yi, xi, :3]

    for dx, dy, wt in ((0, 0, (1 - fx) * (1 - fy)), (1, 0, fx * (1 - fy)),
                       (0, 1, (1 - fx) * fy), (1, 1, fx * fy)):
        ok, val = texel(x0 + dx, y0 + dy)
        a = ok * np.maximum(wt, 1e-6)
        acc += a[:, None] * val
        wsum += a
    out = acc / np.maximum(wsum, 1e-30)[:, None]
    best = np.full(len(uv), np.inf)
    for dx in range(-2, 4):
        for dy in range(-2, 4):
            xi, yi = x0 + dx, y0 + dy
            ok, val = texel(xi, yi)
            d = (xi - x) ** 2 + (yi - y) ** 2
            take = ok & (wsum == 0) & (d < best)
            out[take] = val[take]
            best[take] = d[take]
    out[(wsum == 0) & ~np.isfinite(best)] = np.nan
    return out


def bake_scene(sc):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    c = scene.cycles
    c.device = 'CPU'
    c.use_denoising = False
    c.use_adaptive_sampling = False
    c.max_bounces = c.diffuse_bounces = sc["bounces"]
    c.glossy_bounces = c.transmission_bounces = c.volume_bounces = 0
    c.sample_clamp_direct = c.sample_clamp_indirect = 0.0   # clamping biases indirect light
    c.caustics_reflective = c.caustics_refractive = False
    scene.world = bpy.data.worlds.new("black")
    scene.world.color = (0.0, 0.0, 0.0)
    receiver = None
    for m in sc["meshes"]:
        ob = _mesh(m)
        if m.get("uvs") is not None:
            receiver = ob
    for i, lamp in enumerate(sc["point_lights"]):
        data = bpy.data.lights.new(f"point{i}", 'POINT')
        data.energy = 4.0 * math.pi * lamp["intensity"]  # I = P / (4 pi), units.py
        data.shadow_soft_size = 0.0
        ob = bpy.data.objects.new(f"point{i}", data)
        ob.location = lamp["position"]
        scene.collection.objects.link(ob)
    for i, sun in enumerate(sc.get("sun_lights", [])):
        # Blender's sun shines along its local -Z; strength is the irradiance (W/m²) on a
        # surface facing it (units.sun_irradiance); angle 0: a hard shadow like RadBake's.
        from mathutils import Vector
        data = bpy.data.lights.new(f"sun{i}", 'SUN')
        data.energy = sun["irradiance"]
        data.angle = 0.0
        ob = bpy.data.objects.new(f"sun{i}", data)
        ob.rotation_euler = Vector((0.0, 0.0, -1.0)).rotation_difference(
            Vector(sun["direction"])).to_euler()
        scene.collection.objects.link(ob)
    h, w = sc["page"]
    img = bpy.data.images.new("target", w, h, alpha=True, float_buffer=True)
    for mat in receiver.data.materials:
        node = mat.node_tree.nodes.new("ShaderNodeTexImage")
        node.image = img
        mat.node_tree.nodes.active = node
    bpy.context.view_layer.update()
    for ob in bpy.context.view_layer.objects:
        ob.select_set(False)
    receiver.select_set(True)
    bpy.context.view_layer.objects.active = receiver
    uvs = np.asarray(sc["uvs_receiver"], float)
    tri = np.asarray(sc["sample_tri"], int)
    bary = np.asarray(sc["sample_bary"], float)
    u, v = bary[:, 0:1], bary[:, 1:2]
    suv = (1 - u - v) * uvs[tri, 0] + u * uvs[tri, 1] + v * uvs[tri, 2]
    out = []
    for n in sc["samples"]:
        c.samples = n
        img.generated_color = (0.0, 0.0, 0.0, 0.0)
        t0 = time.perf_counter()
        bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT', 'INDIRECT'}, margin=0,
                            uv_layer="RadBake", use_clear=True)
        dt = time.perf_counter() - t0
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
        e = math.pi * _bilinear(px.reshape(h, w, 4), suv, sc["tile"])   # irradiance W/m²
        print(f"CYCLES {sc['name']}: {n} samples, {w}x{h}, {dt:.2f} s", flush=True)
        out.append({"samples": n, "seconds": dt, "irradiance": e.tolist()})
    return out


def main():
    argv = sys.argv[sys.argv.index("--") + 1:]
    with open(argv[0]) as f:
        spec = json.load(f)
    res = {"blender": bpy.app.version_string, "threads": bpy.context.scene.render.threads}
    for sc in spec["scenes"]:
        res[sc["name"]] = bake_scene(sc)
    with open(argv[1], "w") as f:
        json.dump(res, f)


main()
