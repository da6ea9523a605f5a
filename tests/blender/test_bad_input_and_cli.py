"""Bad photometric files fail clearly and change nothing; the batch CLI bakes several files."""
import os
import subprocess
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
TMP = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
CLI = "import radbake.cli; radbake.cli.main()"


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


def _cli(blend, *args):
    cmd = [bpy.app.binary_path, "-b", blend, "--python-exit-code", "1", "--python-expr", CLI,
           "--", *args]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    lines = [l for l in r.stdout.splitlines() if l.startswith("radbake:")]
    print("\n".join(lines))
    return r.returncode, lines


def test_cli_bakes_several_files_into_output():
    harness.open_sample("museum.blend")
    harness.open_sample("cornell_box.blend")
    out = os.path.join(TMP, "cli_out")
    rc, lines = _cli(os.path.join(TMP, "cornell_box.blend"), "--preset", "fast", "--output",
                     out, os.path.join(TMP, "museum.blend"))
    expect(rc == 0, f"exit code {rc}")
    for name, obj in (("cornell_box", "floor"), ("museum", "gallery")):
        expect(os.path.isfile(os.path.join(out, name + ".blend")), f"{name}.blend saved")
        expect(os.path.isfile(os.path.join(out, "radbake", f"RadBake_{obj}.exr")), "EXR")
    expect(any("done: 2 baked, 0 failed" in l for l in lines), "summary line")
    expect(any("iteration" in l for l in lines), "progress lines")


def test_cli_fails_on_bad_file_and_empty_scene():
    path = os.path.join(TMP, "bad_museum.blend")
    _museum_with("garbage\n", "garbage.ldt")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    rc, lines = _cli(path, "--preset", "fast")
    expect(rc != 0 and any("FAILED" in l and "photometric" in l for l in lines), str(lines))
    expect(not os.path.isdir(os.path.join(TMP, "radbake")) or not any(
        f.startswith("RadBake_gallery") for f in os.listdir(os.path.join(TMP, "radbake"))),
        "nothing written for the failed file")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    empty = os.path.join(TMP, "empty.blend")
    bpy.ops.wm.save_as_mainfile(filepath=empty)
    rc, lines = _cli(empty)
    expect(rc != 0 and any("nothing to bake" in l for l in lines), str(lines))


harness.run(globals())
