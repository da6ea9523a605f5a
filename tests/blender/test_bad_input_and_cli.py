"""Bad photometric files fail clearly and change nothing (the CLI tests: test_cli_batch.py)."""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
TMP = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"


def _museum_with(photometry_text, name):
    harness.open_sample("museum.blend")
    path = os.path.join(TMP, name)
    if photometry_text is not None:
        with open(path, "w") as f:
            f.write(photometry_text)
    bpy.data.objects["wall washer"].data.radbake.photometry_file = path
    bpy.context.scene.radbake.preset = "fast"
    return path


def _operator_error():
    try:
        bpy.ops.radbake.bake()
    except RuntimeError as e:          # bpy.ops raises on report({'ERROR'})
        return str(e)
    raise AssertionError("bake with a bad photometric file succeeded")


def test_missing_photometric_file():
    path = _museum_with(None, "nowhere.ldt")
    before = harness.snapshot()
    msg = _operator_error()
    expect("wall washer" in msg and path in msg and "does not exist" in msg, msg)
    expect(harness.snapshot() == before, "scene changed")


def test_malformed_photometric_file():
    _museum_with("not a photometric file\n1\n2\n", "broken.ldt")
    before = harness.snapshot()
    msg = _operator_error()
    expect("photometric" in msg and "broken.ldt" in msg, msg)
    expect(harness.snapshot() == before, "scene changed")


def test_scene_too_large_for_memory():
    # 500 k triangles at 64-texel tiles with no element budget (Custom, budget 0): ~1e9
    # elements, over 100 GB. The solver refuses it from its estimate before allocating,
    # and the scene is as it was. (1 M triangles took twice the time to say the same.)
    harness.open_sample("simple_box.blend")
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=500, y_subdivisions=500, size=4.0, location=(0, 0, 0.5))
    s = bpy.context.scene.radbake
    s.preset, s.tile_size, s.shoot_level, s.max_elements = "custom", "64", 4, 0
    before = harness.snapshot()
    t0 = time.monotonic()
    msg = _operator_error()
    print(f"radbake: refused in {time.monotonic() - t0:.1f} s: {msg[:200]}")
    expect("not enough memory" in msg and "GB" in msg and "tile_size" in msg, msg)
    expect(harness.snapshot() == before, "scene changed")
    # The High preset's budget takes the same scene to its smallest tiles (~10 M elements,
    # ~2 GB): refused under a 1 GiB memory limit, the message naming the automatic density.
    s.preset, s.memory_limit_mb = "high", 1024
    msg = _operator_error()
    print(f"radbake: at the High preset's budget: {msg[:300]}")
    expect("not enough memory" in msg and "chosen automatically" in msg and "smallest tile" in msg, msg)
    expect(harness.snapshot() == before, "scene changed")


def test_skipped_triangles_are_reported():
    harness.open_sample("simple_box.blend")
    mesh = bpy.data.meshes.new("sliver")
    mesh.from_pydata([(0, 0, 1), (1, 0, 1), (2, 0, 1), (0, 1, 1)], [], [(0, 1, 2), (0, 1, 3)])
    ob = bpy.data.objects.new("sliver", mesh)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.scene.radbake.preset = "fast"
    bpy.ops.radbake.bake()
    report = bpy.context.scene.radbake.last_report
    print("radbake:", [l for l in report.splitlines() if "skipped" in l])
    expect("warning: mesh 'sliver/(none)': 1 of 2 triangles skipped: zero area" in report, report)


harness.run(globals())
