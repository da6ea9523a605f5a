"""A second Bake reads the scene as the first did (issue 11).

With "Preview in Materials" on (the default) the first bake adds RadBake's emission preview
to every material and makes its Material Output active.  A rebake must still read the
user's shader (the output the preview remembered), not the preview, so the export and the
lightmaps come out the same.  Every sample scene, at the fast preset.
"""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import export  # noqa: E402

SAMPLES = ("cornell_box", "simple_box", "museum", "street", "normalmap_box")
TOLERANCE = 0.005


def _materials():
    """(mesh name, reflectance, emission) of every exported core mesh, in export order."""
    desc = export.export_scene(bpy.context, bpy.context.scene.radbake)
    export.cleanup(desc)
    return [(m.name, tuple(m.reflectance), m.emission and tuple(m.emission))
            for m in desc.meshes]


def _same(a, b):
    """Same meshes, reflectances and emissions, to rounding: two exports of one unchanged
    scene gave the street's area lamp corners 9e-16 apart (same matrix, numpy's matrix
    product), which moves its exitance in the 16th digit."""
    def close(x, y):
        return (x is None) == (y is None) and (x is None or np.allclose(x, y, rtol=1e-9,
                                                                        atol=0.0))
    return len(a) == len(b) and all(
        n1 == n2 and close(r1, r2) and close(e1, e2) for (n1, r1, e1), (n2, r2, e2) in zip(a, b))


def _bake_means():
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake did not finish")
    means = {}
    for img in bpy.data.images:
        name = img.get("radbake_object")
        if name is not None:
            px = probe.image_array(bpy.data.objects[name])
            means[name] = px[px[..., 3] > 0.0][:, :3].mean(axis=0)
    return means


def _rebake(sample):
    harness.open_sample(sample + ".blend")
    s = bpy.context.scene.radbake
    s.preset = "fast"
    expect(s.preview, "the preview is on by default")
    first_export = _materials()
    first = _bake_means()
    expect(first, f"{sample}: nothing baked")
    second_export = _materials()
    expect(_same(first_export, second_export), f"{sample}: the rebake reads "
           f"{second_export}, the first bake read {first_export}")
    second = _bake_means()
    expect(sorted(first) == sorted(second), f"{sample}: other objects baked")
    for name, m1 in first.items():
        m2 = second[name]
        # Relative to the object's brightest channel, so a dark channel does not divide by ~0.
        worst = float(np.max(np.abs(m2 - m1)) / max(float(m1.max()), 1e-9))
        print(f"{sample} / {name}: mean {np.round(m1, 4)} then {np.round(m2, 4)}, "
              f"{100 * worst:.3f}%")
        expect(worst <= TOLERANCE, f"{sample} / {name}: {m1} then {m2}")


def test_every_sample_rebakes_the_same():
    for sample in SAMPLES:
        _rebake(sample)


def test_user_output_missing_falls_back_to_the_first_cycles_output():
    """The preview remembered no output (or one since deleted): read the material as Cycles
    would with the preview removed, the first output for All/Cycles."""
    harness.open_sample("cornell_box.blend")
    bpy.context.scene.radbake.preset = "fast"
    first = _materials()
    _bake_means()
    for mat in bpy.data.materials:
        if "radbake_previous_output" in mat:
            mat["radbake_previous_output"] = "deleted output"
    expect(_same(_materials(), first), "rebake after the remembered output went away")


harness.run(globals())
