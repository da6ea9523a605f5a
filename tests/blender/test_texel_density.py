"""Texel density (issue 13): one scene of mixed object sizes baked at one texels-per-metre
gets one texel size on every surface (within the power-of-two rounding; polygons smaller than
a few texels get finer ones), the per-object scale
and override change only their object, the report states the range, and the light stays what
the fixed-tile bake gives.  Every check reads the lightmap files or the solver's values."""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader, importer  # noqa: E402
from radbake.bake_job import BakeJob  # noqa: E402

rb = core_loader.load()


def _scene():
    """A 4 m floor, a 0.6 m box on it and a 0.5 m sphere (many small faces), a lamp above."""
    harness.floor_box_ball()
    return harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "density.blend")


def _bake_job(s):
    """The operator's bake, step by step, so the test sees the charts' texel edges."""
    job = BakeJob(bpy.context, s)
    job.start()
    while not job.wait(1.0):
        pass
    result = job.solver.result()
    written, _, lux, _, edges, _ = importer.import_results(job.desc, result, job.mids, job.chart_size, job.output)
    per_object = {}
    for ob_name in ("floor", "box", "ball"):
        lay_edges = _object_edges(job, ob_name)
        per_object[ob_name] = lay_edges
    e_avg = {st.object: st.e_avg for st in lux}
    return edges, per_object, e_avg, dict(result.stats)


def _object_edges(job, name):
    rmap = next(r for r in job.desc.receivers if r.object_name == name)
    from radbake.importer import charts
    lay = charts.layout(rmap.tri_polys, rmap.tri_corners, rmap.tri_loops, rmap.loop_count, job.chart_size,
                        density=rmap.texel_density * rmap.world_scale)
    return lay.texel_edge * rmap.world_scale, (lay.width, lay.height)


def _image_size(name):
    img = next(i for i in bpy.data.images if i.get("radbake_object") == name)
    px, _ = rb.read_exr(bpy.path.abspath(img.filepath))
    return px.shape[1], px.shape[0]


def test_one_density_one_texel_size_and_the_same_light():
    s = _scene()
    fixed_edges, _, fixed_e, fixed_stats = _bake_job(s)
    s.texel_density = 32.0
    edges, per, e_avg, stats = _bake_job(s)
    inner = edges[(edges > 0)]
    p10, p90 = np.percentile(inner, [10, 90])
    print(f"fixed charts: texels {fixed_edges.min():.4f}-{fixed_edges.max():.4f} m "
          f"(x{fixed_edges.max() / fixed_edges.min():.1f}), {fixed_stats['elements']} elements; "
          f"32/m: {inner.min():.4f}-{inner.max():.4f} m (10-90%: x{p90 / p10:.2f}), {stats['elements']} elements; "
          f"solver texels {stats['texel_size_m']}")
    expect(fixed_edges.max() / fixed_edges.min() > 10.0, "fixed charts: texel sizes vary with the polygon")
    expect(inner.max() <= 1.0 / 32.0 + 1e-9, f"a texel coarser than asked: {inner.max():.4f} m")
    expect(p90 / p10 < 2.0, f"texel sizes spread x{p90 / p10:.2f} at one density")
    # The solver's elements follow the density too (its tiles, not only the output charts).
    lo, mid, hi = stats["texel_size_m"]
    expect(hi <= 1.0 / 32.0 * 1.5 and mid > 1.0 / 32.0 / 3.0, f"solver texels {stats['texel_size_m']}")
    # The files on disk are the packed charts: the floor's 4 m at 32/m is one 256-texel chart.
    expect(_image_size("floor") == per["floor"][1] == (256, 256), f"floor image {_image_size('floor')}")
    # The light: at one density the objects converge (32/m against 64/m), where the fixed
    # tiles give the floor 29 cm texels and the ball under-reads the floor's bounce.
    s.texel_density = 64.0
    _, _, fine_e, _ = _bake_job(s)
    for name in ("floor", "box", "ball"):
        rel = abs(e_avg[name] - fine_e[name]) / fine_e[name]
        rel_fixed = abs(fixed_e[name] - fine_e[name]) / fine_e[name]
        print(f"{name}: E_avg at 64/m {fine_e[name]:.2f} lx; at 32/m {rel:.2%} off, fixed tiles {rel_fixed:.2%} off")
        expect(rel < 0.02, f"{name}: 32/m is {rel:.2%} from 64/m")
    expect(abs(fixed_e["ball"] - fine_e["ball"]) > 2.0 * abs(e_avg["ball"] - fine_e["ball"]),
           "the density's bake is nearer the finer one than the fixed tiles' on the ball")


def test_object_scale_and_override_change_only_their_object():
    s = _scene()
    s.texel_density = 32.0
    bpy.data.objects["box"].radbake.texel_density_override = 128.0
    bpy.data.objects["floor"].radbake.texel_density_scale = 0.5
    _, per, _, _ = _bake_job(s)
    box, floor, ball = per["box"][0], per["floor"][0], per["ball"][0]
    print(f"box {box.max():.4f} m (override 128/m), floor {floor.max():.4f} m (scale 0.5), "
          f"ball {ball.max():.4f} m (32/m)")
    expect(1.0 / 256.0 < box.max() <= 1.0 / 128.0 + 1e-9, f"box texel {box.max():.4f}")
    expect(1.0 / 32.0 < floor.max() <= 1.0 / 16.0 + 1e-9, f"floor texel {floor.max():.4f}")
    # Its 6.5 cm faces take the smallest chart that holds them: finer than asked, never coarser.
    expect(1.0 / 128.0 < ball.max() <= 1.0 / 32.0 + 1e-9, f"ball texel {ball.max():.4f}")
    # The operator's report says what the density gave.
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake finished")
    line = next((l for l in s.last_report.splitlines() if l.startswith("lightmap texels")), "")
    print(line)
    expect("at 32 texels/m" in line, f"report: {s.last_report!r}")


def test_a_scaled_object_gets_world_texels():
    s = _scene()
    s.texel_density = 32.0
    floor = bpy.data.objects["floor"]
    floor.scale = (0.5, 0.5, 0.5)          # a 2 m floor from a 4 m mesh
    _, per, _, _ = _bake_job(s)
    edge = per["floor"][0].max()
    print(f"scaled floor: texel {edge:.4f} m, chart {per['floor'][1]}")
    expect(1.0 / 64.0 < edge <= 1.0 / 32.0 + 1e-9, f"texel {edge:.4f} m on the scaled floor")
    expect(per["floor"][1] == (128, 128), f"a 2 m floor at 32/m: {per['floor'][1]}")


harness.run(globals())
