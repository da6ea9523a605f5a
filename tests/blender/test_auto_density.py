"""The element budget (issue 10, addon/auto_density.py): at Texel Density 0 a scene whose
preset tiles would make more elements than its preset's budget is baked at the highest
uniform texel density that fits, and that bake is the one typing the reported density
gives (the same images, value for value); a scene within the budget keeps the paper's
tiles.  Checks read the lightmap files back."""
import os
import re
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader  # noqa: E402
from radbake.bake_job import BakeJob, core_kwargs, core_settings  # noqa: E402

rb = core_loader.load()


def _scene(preset, budget=0):
    """The mixed sizes of test_texel_density (a 4 m floor, a box, a 0.5 m ball of 24
    segments: ~500 triangles, nearly all the ball's), a hard lamp."""
    harness.floor_box_ball()
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), "auto_density.blend")
    s.preset = preset
    s.tile_size = "32"
    s.shoot_level = 3
    s.target_convergence = 0.9
    s.max_elements = budget
    return s


def _bake(s):
    """The operator's bake; returns its report and each object's lightmap pixels."""
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "the bake did not finish")
    images = {}
    for img in bpy.data.images:
        if img.get("radbake_object"):
            px, _ = rb.read_exr(bpy.path.abspath(img.filepath))
            images[img["radbake_object"]] = px
    return s.last_report, images


def _prepared(s):
    """A BakeJob up to its solver's setup (never started: dropping it frees the solver), and
    the elements its atlas has."""
    job = BakeJob(bpy.context, s)
    job.solver = None
    return rb.estimate_memory(job.scene, core_settings(rb, s, job.desc)[0])["elements"], job


def test_over_the_budget_the_bake_is_the_fitted_densitys():
    s = _scene("custom")
    fixed, job = _prepared(s)
    expect(job.auto_density is None and job.desc.texel_density == 0.0, "no budget, yet a density")
    budget = fixed // 5
    s.max_elements = budget
    fitted, job = _prepared(s)
    auto = job.auto_density
    expect(auto is not None, f"{fixed} elements over a budget of {budget}, yet no density chosen")
    print(f"32-texel tiles: {fixed} elements; budget {budget}: {auto.density} texels/m, {fitted} elements")
    expect(job.desc.texel_density == auto.density and auto.tile_elements == fixed, "the export's density")
    expect(0.5 * budget < fitted <= budget, f"{fitted} elements for a budget of {budget}")
    report, images = _bake(s)
    line = next((l for l in report.splitlines() if "chosen automatically" in l), "")
    print(line)
    m = re.search(r"texel density ([0-9.]+) texels/m chosen automatically", line)
    expect(m and float(m.group(1)) == auto.density, f"the report's density: {line!r}")
    expect(f"at {auto.density:g} texels/m" in report, "the texel line names the density")
    # The same bake as typing that density with no budget: value for value.
    s.max_elements = 0
    s.texel_density = float(m.group(1))
    report2, typed = _bake(s)
    expect("chosen automatically" not in report2, "a typed density is not automatic")
    expect(sorted(images) == sorted(typed) == ["ball", "box", "floor"], f"objects {sorted(images)}")
    for name in images:
        expect(images[name].shape == typed[name].shape and np.array_equal(images[name], typed[name]),
               f"{name}: the automatic bake differs from the typed density's")
    expect(float(np.mean(images["floor"][..., :3])) > 0.0, "a dark floor")


def test_within_the_budget_the_paper_tiles_stay():
    s = _scene("fast")
    fixed, job = _prepared(s)
    expect(job.auto_density is None and job.desc.texel_density == 0.0, "a density within the budget")
    report, images = _bake(s)
    expect("chosen automatically" not in report and "fixed charts: Texel Density 0" in report,
           f"report: {report}")
    print(f"fast preset, {fixed} elements at its tiles: the paper's layout")


def test_fast_takes_small_triangles_down_to_four_texel_tiles():
    """At a texel density a triangle gets at least the smallest tile: 8 texels (21 elements)
    for Balanced, 4 (3 elements) for Fast, whose bakes are previews. At 2 texels/m all but
    the floor are at the floor: Fast's own settings solve the exported scene with under 1/5
    of the elements they had with 8-texel tiles, every object's area-weighted mean radiosity
    within 3% of theirs (measured: 0.2% at most, 1 566 against 11 070 elements); the bake
    writes images."""
    s = _scene("fast")
    s.texel_density = 2.0
    job = BakeJob(bpy.context, s)
    job.solver = None
    kw = core_kwargs(s, job.desc)
    expect(kw.get("min_tile_size") == 4 and kw.get("texels_per_metre") == 2.0, f"Fast's settings {kw}")
    solved = {floor: rb.bake(job.scene, rb.Settings(**dict(kw, min_tile_size=floor))) for floor in (4, 8)}
    counts = {k: r.stats["elements"] for k, r in solved.items()}
    expect(counts[4] * 5 < counts[8], f"elements {counts}")
    for mi, m in enumerate(job.desc.meshes):
        tri = np.arange(len(m.triangles))
        p = m.positions[m.triangles]
        area = 0.5 * np.linalg.norm(np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]), axis=1)
        bary = np.full((len(tri), 2), 1.0 / 3.0)
        mean = {k: float(area @ (r.sample(mi, tri, bary) @ [0.3, 0.59, 0.11]) / area.sum()) for k, r in solved.items()}
        print(f"{m.name}: mean radiosity at 4-texel floor {mean[4]:.4g}, 8-texel {mean[8]:.4g}; elements {counts}")
        expect(mean[8] > 0.0 and abs(mean[4] / mean[8] - 1.0) < 0.03, f"{m.name}: {mean}")
    _, images = _bake(s)
    expect(sorted(images) == ["ball", "box", "floor"] and all(float(np.mean(v[..., :3])) > 0.0 for v in images.values()),
           f"images {sorted(images)}")


harness.run(globals())
