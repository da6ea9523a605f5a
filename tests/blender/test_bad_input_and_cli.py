"""Bad photometric files fail clearly and change nothing (the CLI tests: test_cli_batch.py)."""
import os
import sys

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


harness.run(globals())
