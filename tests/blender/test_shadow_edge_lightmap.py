"""A hard shadow's edge in the lightmap a user ships (issue 13: "its shadow edge passes the
roughness test"). tests/python/test_shadow_edge.py measures the solver's own answer; this is
the whole pipeline: the scene exported from Blender, baked at a texel density, resampled into
the lightmap layout (RadBake's charts, and Smart UV Project's page), written as EXR, and read
back through the "RadBake" UV map with a renderer's bilinear filter.

A point lamp of no radius 1 m over a subdivided 4 m floor, a thin square occluder turned 20°
to the floor's grid half way down: the shadow's edge is the occluder's outline projected
from the lamp, a straight line that crosses the floor's quads (and so its charts' borders).
Per row across one edge, the 50% contour of the lightmap over the unshadowed falloff; its
mean offset from the line (edge position) and its wander about its best straight line (edge
roughness), in lightmap texels."""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
import uv_checks  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader  # noqa: E402

rb = core_loader.load()
H, ZO, HALF, TURN = 1.0, 0.5, 0.2, math.radians(20.0)
DENSITY = 32.0            # texels per metre: 3.1 cm texels, 16 per 0.5 m floor quad


def _scene():
    harness.empty_dark_scene()
    floor = harness.subdivided_floor(4.0, 7)     # 0.5 m quads
    c, s = math.cos(TURN), math.sin(TURN)
    corners = [(x, y, z) for z in (ZO - 0.01, ZO + 0.01) for y in (-HALF, HALF) for x in (-HALF, HALF)]
    verts = [(x * c - y * s, x * s + y * c, z) for x, y, z in corners]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    me = bpy.data.meshes.new("occluder")
    me.from_pydata(verts, [], faces)
    me.update()
    occluder = bpy.data.objects.new("occluder", me)
    bpy.context.scene.collection.objects.link(occluder)
    s = harness.hard_lamp_and_save(100.0, (0.0, 0.0, H), "shadow_edge_lightmap.blend")
    s.texel_density = DENSITY
    return s, floor


def _uv_at(ob, xy):
    """The RadBake UVs of floor points (world = local: the floor sits at the origin), each
    point's UV interpolated in the triangle of its polygon's fan that holds it."""
    me = ob.data
    uv = uv_checks.uvs(ob, "RadBake")
    out = np.full((len(xy), 2), np.nan)
    for p in me.polygons:
        loops = list(p.loop_indices)
        co = np.array([tuple(me.vertices[me.loops[l].vertex_index].co)[:2] for l in loops])
        for k in range(1, len(loops) - 1):
            a, b, c = co[0], co[k], co[k + 1]
            m = np.column_stack([b - a, c - a])
            w = np.linalg.solve(m, (xy - a).T).T          # (u, v) of corners k, k+1
            inside = (w[:, 0] >= -1e-9) & (w[:, 1] >= -1e-9) & (w.sum(axis=1) <= 1 + 1e-9)
            ua, ub, uc = uv[loops[0]], uv[loops[k]], uv[loops[k + 1]]
            out[inside] = ua + w[inside, :1] * (ub - ua) + w[inside, 1:] * (uc - ua)
    return out


def _edge(floor):
    """(offset, roughness RMS, worst, rows crossing 50% more than once, lit, dark) of the
    shadow edge at x' = e (x' along the turned occluder's axis), in the lightmap's texels."""
    img = probe.lightmap_image(floor)
    px, _ = rb.read_exr(bpy.path.abspath(img.filepath))
    c, s = math.cos(TURN), math.sin(TURN)
    e = HALF * H / (H - (ZO + 0.01))                       # the top face's edge, from the lamp
    across = np.linspace(e - 0.12, e + 0.12, 241)           # 1 mm steps
    rows = np.linspace(-0.7 * e, 0.7 * e, 57)
    xp, yp = np.meshgrid(across, rows)
    xy = np.stack([xp.ravel() * c - yp.ravel() * s, xp.ravel() * s + yp.ravel() * c], axis=1)
    got = probe.luminance(uv_checks.bilinear(px, _uv_at(floor, xy)))
    falloff = H / np.sqrt(np.sum(xy ** 2, axis=1) + H * H) ** 3
    ratio = (got / falloff).reshape(len(rows), len(across))
    ratio /= np.median(ratio[:, -40:])                     # the lit side, 8 cm and more out
    contour = []
    for row in ratio:
        k = np.nonzero((row[:-1] < 0.5) & (row[1:] >= 0.5))[0]
        if len(k) != 1:
            contour.append(np.nan)
            continue
        k = k[0]
        contour.append(across[k] + (0.5 - row[k]) / (row[k + 1] - row[k]) * (across[1] - across[0]))
    contour = np.array(contour)
    texel = 1.0 / DENSITY
    ok = np.isfinite(contour)
    fit = np.polyval(np.polyfit(rows[ok], contour[ok], 1), rows[ok])
    return (float(np.mean(contour[ok] - e)) / texel, float(np.sqrt(np.mean((contour[ok] - fit) ** 2))) / texel,
            float(np.max(np.abs(contour[ok] - fit))) / texel, int(np.count_nonzero(~ok)),
            float(ratio[:, -1].mean()), float(ratio[:, 0].mean()))


def test_shadow_edge_in_the_lightmap_is_straight_and_in_place():
    s, floor = _scene()
    for layout in ('CHARTS', 'SMART_UV'):
        s.lightmap_layout = layout
        expect(bpy.ops.radbake.bake() == {'FINISHED'}, f"{layout} bake")
        offset, rough, worst, ragged, lit, dark = _edge(floor)
        print(f"SHADOWEDGE {layout}: offset {offset:+.3f} texel, roughness RMS {rough:.3f} max {worst:.3f} "
              f"texel, {ragged} rows crossing 50% more than once; lit {lit:.4f} dark {dark:.4f}; {s.last_report}")
        expect(lit > 0.98 and dark < 0.02, f"{layout}: full light and umbra either side ({lit:.4f}, {dark:.4f})")
        expect(ragged == 0, f"{layout}: {ragged} rows cross 50% more than once (a ragged edge)")
        # Measured (Blender 3.4, llvmpipe): charts RMS 0.077, worst 0.195, offset -0.015 texel;
        # Smart UV 0.085 / 0.226 / -0.007: the solver's own edge (test_shadow_edge.py, 0.10-0.12
        # RMS on its tiles) survives the resampling into charts and the renderer's filter.
        expect(rough < 0.15 and worst < 0.4, f"{layout}: edge roughness RMS {rough:.3f}, worst {worst:.3f} texel")
        expect(abs(offset) < 0.1, f"{layout}: edge offset {offset:+.3f} texel")


if __name__ == "__main__":
    harness.run(globals())
