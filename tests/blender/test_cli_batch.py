"""The batch CLI: never loses the input, checks before baking, one FAILED line per bad file.

The CLI runs as a `blender -b` subprocess; this (parent) Blender prepares the inputs and
opens the saved files to check what was written.
"""
import hashlib
import os
import shutil
import subprocess
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
TMP = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
CLI = "import radbake.cli; radbake.cli.main()"


def _cli(blend, *args, timeout=300, expr=CLI):
    """Run the CLI; blend=None opens nothing before --python-expr.  -> (rc, log lines, all)"""
    cmd = [bpy.app.binary_path, "-b", *([blend] if blend else []), "--python-exit-code", "1",
           "--python-expr", expr, "--", *args]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    lines = [l for l in r.stdout.splitlines() if l.startswith("radbake:")]
    print("\n".join(lines))
    return r.returncode, lines, r.stdout + r.stderr


def _our_tracebacks(output):
    """Tracebacks with a RadBake or --python-expr frame.  Blender's own start-up can print
    others (Debian's 5.2 build: its extension code lacks the cattrs module); not ours."""
    found = []
    for chunk in output.split("Traceback (most recent call last):")[1:]:
        frames = []
        for line in chunk.splitlines()[1:]:
            if not line.startswith(" "):
                frames.append(line)       # the exception line ends the traceback
                break
            frames.append(line)
        if any(l.lstrip().startswith("File") and ("/radbake/" in l or '"<string>"' in l)
               for l in frames):
            found.append("\n".join(frames))
    return found


def _sample(name, folder, as_name=None):
    """A copy of a sample in a fresh folder of TMP (photometric files beside it)."""
    d = os.path.join(TMP, folder)
    shutil.rmtree(d, ignore_errors=True)
    os.makedirs(d)
    for extra in os.listdir(harness.SAMPLES):
        if extra.endswith((".ldt", ".ies")):
            shutil.copy(os.path.join(harness.SAMPLES, extra), d)
    path = os.path.join(d, as_name or name)
    shutil.copy(os.path.join(harness.SAMPLES, name), path)
    return path


def _sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _exrs(folder):
    return [os.path.join(r, f) for r, _, fs in os.walk(os.path.join(folder, "radbake"))
            for f in fs if f.endswith(".exr")]


def _baked_images(blend):
    """Open a saved file here; its RadBake images, each checked to hold a lit pixel."""
    bpy.ops.wm.open_mainfile(filepath=blend)
    images = [i for i in bpy.data.images if i.get("radbake_object")]
    expect(images, f"{blend} has no RadBake images")
    for img in images:
        w, h = img.size
        expect(w * h > 0, f"{img.name} has no pixels (file {img.filepath!r} not found?)")
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
        expect(px.reshape(-1, 4)[:, :3].max() > 0, f"{img.name} is black")
    return images


def test_default_saves_a_baked_copy_and_keeps_the_input():
    src = _sample("cornell_box.blend", "default")
    before = _sha(src)
    rc, lines, _ = _cli(src, "--preset", "fast")
    expect(rc == 0, f"exit code {rc}")
    expect(_sha(src) == before, "the input .blend changed")
    target = os.path.join(os.path.dirname(src), "cornell_box_baked.blend")
    expect(os.path.isfile(target), "cornell_box_baked.blend not written")
    expect(not os.path.exists(target + "1"), "a .blend1 of the unbaked intermediate copy")
    expect(_exrs(os.path.dirname(src)), "no lightmap EXR under radbake/")
    images = _baked_images(target)
    expect(all(i.packed_file is None for i in images), "images packed without --pack")
    expect(any(f"saved {target}" in l for l in lines), "saved line")


def test_in_place_keeps_a_blend1_backup():
    src = _sample("simple_box.blend", "in_place")
    with open(src, "rb") as f:
        original = f.read()
    rc, lines, _ = _cli(src, "--preset", "fast", "--in-place")
    expect(rc == 0, f"exit code {rc}")
    expect(_sha(src) != hashlib.sha256(original).hexdigest(), "input not baked in place")
    with open(src + "1", "rb") as f:
        expect(f.read() == original, "simple_box.blend1 is not the original file")
    expect(not os.path.exists(os.path.join(os.path.dirname(src), "simple_box_baked.blend")),
           "a _baked copy with --in-place")
    _baked_images(src)


def test_render_without_camera_fails_before_saving():
    src = _sample("simple_box.blend", "no_camera")
    bpy.ops.wm.open_mainfile(filepath=src)
    bpy.data.objects.remove(bpy.context.scene.camera)
    nocam = os.path.join(os.path.dirname(src), "nocam.blend")
    bpy.ops.wm.save_as_mainfile(filepath=nocam)
    before = _sha(nocam)
    rc, lines, _ = _cli(nocam, "--preset", "fast", "--render",
                        os.path.join(TMP, "no_camera", "out.png"))
    expect(rc == 1, f"exit code {rc}")
    expect(any("FAILED" in l and "camera" in l for l in lines), str(lines))
    expect(not any("baking" in l for l in lines), "baked although it could not render")
    expect(_sha(nocam) == before, "input changed")
    folder = os.path.dirname(nocam)
    expect(not os.path.exists(os.path.join(folder, "nocam_baked.blend")), "_baked written")
    expect(not os.path.exists(os.path.join(folder, "out.png")), "a render written")
    expect(not os.path.exists(os.path.join(folder, "radbake")), "lightmaps written")


def test_memory_limit_refuses_before_baking_and_saves_nothing():
    # 50 MiB is below the GL driver's own share: the estimate refuses it at once; the
    # same file with room bakes.
    src = _sample("simple_box.blend", "memory_limit")
    before = _sha(src)
    rc, lines, _ = _cli(src, "--preset", "fast", "--memory-limit", "50")
    expect(rc == 1, f"exit code {rc}")
    expect(any("FAILED" in l and "not enough memory" in l and "memory_limit_mb = 50" in l for l in lines),
           str(lines))
    folder = os.path.dirname(src)
    expect(_sha(src) == before, "input changed")
    expect(not os.path.exists(os.path.join(folder, "simple_box_baked.blend")), "_baked written")
    expect(not os.path.exists(os.path.join(folder, "radbake")), "lightmaps written")
    rc, lines, _ = _cli(src, "--preset", "fast", "--memory-limit", "4096")
    expect(rc == 0 and any("memory about" in l for l in lines), str(lines))
    _baked_images(os.path.join(folder, "simple_box_baked.blend"))


def test_texel_density_from_the_command_line():
    # The option reaches the bake (its report line, the lightmap's size on disk) and a bad
    # value is refused before anything is opened.
    src = _sample("simple_box.blend", "density")
    folder = os.path.dirname(src)
    rc, lines, _ = _cli(src, "--preset", "fast", "--texel-density", "-3")
    expect(rc != 0 and any("--texel-density" in l for l in lines), str(lines))
    expect(not os.path.exists(os.path.join(folder, "simple_box_baked.blend")), "_baked written")
    rc, lines, _ = _cli(src, "--preset", "fast", "--texel-density", "24")
    expect(rc == 0, str(lines))
    texels = [l for l in lines if "lightmap texels" in l and "at 24 texels/m" in l]
    print(texels)
    expect(texels, f"no texel line: {lines}")
    _baked_images(os.path.join(folder, "simple_box_baked.blend"))


def test_smart_uv_from_the_command_line():
    # --lightmap-uvs smart reaches the bake (the EXR header says the layout, the report
    # counts objects); with --uv-map as well it is refused before anything is opened.
    src = _sample("simple_box.blend", "smart_uv")
    folder = os.path.dirname(src)
    rc, lines, _ = _cli(src, "--preset", "fast", "--lightmap-uvs", "smart", "--uv-map", "UVMap")
    expect(rc != 0 and any("--lightmap-uvs" in l for l in lines), str(lines))
    expect(not os.path.exists(os.path.join(folder, "simple_box_baked.blend")), "_baked written")
    rc, lines, _ = _cli(src, "--preset", "fast", "--lightmap-uvs", "smart", "--texel-density", "24")
    expect(rc == 0, str(lines))
    expect(any("lightmap texels" in l and "objects at 24 texels/m" in l for l in lines), f"no texel line: {lines}")
    from radbake import core_loader
    headers = [core_loader.load().read_exr(f)[1] for f in _exrs(folder)]
    expect(headers and all(h.get("radbake:uv_layout", "").startswith("Smart UV Project") for h in headers),
           f"the EXRs say their layout: {[h.get('radbake:uv_layout') for h in headers]}")
    _baked_images(os.path.join(folder, "simple_box_baked.blend"))


def test_atlas_size_from_the_command_line():
    # --atlas-size 1024 reaches the bake: every EXR written is a 1024 page, fewer files than
    # objects, and the report says so; an unknown size is refused by the parser.
    src = _sample("simple_box.blend", "atlas")
    folder = os.path.dirname(src)
    rc, lines, _ = _cli(src, "--preset", "fast", "--atlas-size", "1000")
    expect(rc != 0 and not os.path.exists(os.path.join(folder, "simple_box_baked.blend")), str(lines))
    rc, lines, _ = _cli(src, "--preset", "fast", "--atlas-size", "1024", "--texel-density", "24")
    expect(rc == 0, str(lines))
    expect(any("lightmap images:" in l and "atlas 1024x1024" in l for l in lines), f"no images line: {lines}")
    from radbake import core_loader
    sizes = [core_loader.load().read_exr(f)[0].shape[:2] for f in _exrs(folder)]
    objects = next(int(l.split("RadBake: ")[1].split(" object")[0]) for l in lines if "RadBake: " in l)
    print(f"PAGES cli: {objects} objects in {len(sizes)} EXRs of {sorted(set(sizes))}")
    expect(sizes and all(s == (1024, 1024) for s in sizes), f"1024 pages: {sizes}")
    expect(len(sizes) < objects, f"{objects} objects in {len(sizes)} files")
    _baked_images(os.path.join(folder, "simple_box_baked.blend"))


def test_same_file_name_twice_into_output_is_refused():
    a = _sample("simple_box.blend", "dup_a", "x.blend")
    b = _sample("simple_box.blend", "dup_b", "x.blend")
    out = os.path.join(TMP, "dup_out")
    shutil.rmtree(out, ignore_errors=True)
    rc, lines, _ = _cli(a, "--preset", "fast", "--output", out, b)
    expect(rc == 1, f"exit code {rc}")
    expect(any("error" in l and a in l and b in l for l in lines), f"names both: {lines}")
    expect(not any("baking" in l or "exporting" in l for l in lines), "started baking")
    expect(not os.path.exists(out) or not os.listdir(out), "something written to --output")


def test_corrupt_file_in_the_middle_fails_alone():
    one = _sample("simple_box.blend", "corrupt", "one.blend")
    folder = os.path.dirname(one)
    three = os.path.join(folder, "three.blend")
    shutil.copy(one, three)
    bad = os.path.join(folder, "x.blend")
    with open(bad, "wb") as f:
        f.write(np.random.default_rng(1).bytes(4096))
    rc, lines, everything = _cli(one, "--preset", "fast", bad, three)
    expect(rc == 1, f"exit code {rc}")
    failed = [l for l in lines if "FAILED" in l]
    expect(len(failed) == 1 and "[2/3] x.blend: FAILED: " in failed[0], str(failed))
    expect(any("done: 2 baked, 1 failed" in l for l in lines), "summary line")
    expect(not _our_tracebacks(everything), f"a traceback: {_our_tracebacks(everything)}")
    for name in ("one", "three"):
        expect(os.path.isfile(os.path.join(folder, f"{name}_baked.blend")), f"{name} baked")
    expect(not os.path.exists(os.path.join(folder, "x_baked.blend")), "x_baked.blend written")


def test_failed_finish_leaves_no_half_baked_copy():
    # finish() (which writes the lightmaps) fails as on a full disk: the new target is
    # removed, an earlier target is put back as it was, the input is never touched.
    a = _sample("simple_box.blend", "finish_fails", "a.blend")
    b = os.path.join(os.path.dirname(a), "b.blend")
    shutil.copy(a, b)
    old_target = os.path.join(os.path.dirname(a), "b_baked.blend")
    with open(old_target, "wb") as f:
        f.write(b"an earlier bake")
    inputs = {p: _sha(p) for p in (a, b)}
    full_disk = ("import radbake.cli, radbake.bake_job as j\n"
                 "def finish(self): raise OSError(28, 'No space left on device')\n"
                 "j.BakeJob.finish = finish\n"
                 "radbake.cli.main()")
    rc, lines, everything = _cli(a, "--preset", "fast", "--time-limit", "0.5", b,
                                 expr=full_disk)
    expect(rc == 1, f"exit code {rc}")
    failed = [l for l in lines if "FAILED: [Errno 28] No space left on device" in l]
    expect(len(failed) == 2, str(lines))
    expect(any("done: 0 baked, 2 failed" in l for l in lines), "summary line")
    expect(not _our_tracebacks(everything),
           f"a traceback for an expected error: {_our_tracebacks(everything)}")
    expect(not os.path.exists(os.path.join(os.path.dirname(a), "a_baked.blend")),
           "half-baked a_baked.blend left")
    with open(old_target, "rb") as f:
        expect(f.read() == b"an earlier bake", "the earlier b_baked.blend was not put back")
    expect(not os.path.exists(old_target + "1"), "b_baked.blend1 left")
    expect(all(_sha(p) == h for p, h in inputs.items()), "an input changed")


def test_bad_arguments_exit_before_opening_anything():
    src = _sample("simple_box.blend", "bad_args")
    listing = sorted(os.listdir(os.path.dirname(src)))
    for args, option in ((["--time-limit", "nan"], "--time-limit"),
                         (["--time-limit", "-5"], "--time-limit"),
                         (["--progress-seconds", "0"], "--progress-seconds"),
                         (["--progress-seconds", "inf"], "--progress-seconds"),
                         (["--in-place", "--output", TMP], "--output")):
        rc, lines, _ = _cli(src, "--preset", "fast", *args, timeout=60)
        expect(rc == 1, f"{args}: exit code {rc}")
        expect(any("error" in l and option in l for l in lines), f"{args}: {lines}")
        expect(not any("exporting" in l for l in lines), f"{args}: started a bake")
    expect(sorted(os.listdir(os.path.dirname(src))) == listing, "something was saved")


def test_pack_stores_the_lightmaps_in_the_blend():
    src = _sample("simple_box.blend", "pack")
    rc, lines, _ = _cli(src, "--preset", "fast", "--pack")
    expect(rc == 0, f"exit code {rc}")
    target = os.path.join(os.path.dirname(src), "simple_box_baked.blend")
    images = _baked_images(target)
    unpacked = [i.name for i in images if i.packed_file is None]
    expect(not unpacked, f"not packed: {unpacked}")


def test_cli_bakes_several_files_into_output():
    harness.open_sample("museum.blend")
    harness.open_sample("cornell_box.blend")
    out = os.path.join(TMP, "cli_out")
    rc, lines, _ = _cli(os.path.join(TMP, "cornell_box.blend"), "--preset", "fast", "--output",
                        out, os.path.join(TMP, "museum.blend"))
    expect(rc == 0, f"exit code {rc}")
    exrs = [os.path.basename(p) for p in _exrs(out)]
    for name, obj in (("cornell_box", "floor"), ("museum", "gallery")):
        expect(os.path.isfile(os.path.join(out, name + ".blend")), f"{name}.blend saved")
        expect(any(e.startswith(f"RadBake_{obj}") for e in exrs),
               f"RadBake_{obj}*.exr under {out}/radbake/")
    expect(any("done: 2 baked, 0 failed" in l for l in lines), "summary line")
    expect(any("iteration" in l for l in lines), "progress lines")


def test_cli_fails_on_bad_file_and_empty_scene():
    path = os.path.join(TMP, "bad_museum.blend")
    harness.open_sample("museum.blend")
    bpy.data.objects["wall washer"].data.radbake.photometry_file = os.path.join(TMP,
                                                                               "garbage.ldt")
    with open(os.path.join(TMP, "garbage.ldt"), "w") as f:
        f.write("garbage\n")
    bpy.ops.wm.save_as_mainfile(filepath=path)
    rc, lines, _ = _cli(path, "--preset", "fast")
    expect(rc != 0 and any("FAILED" in l and "photometric" in l for l in lines), str(lines))
    expect(not any(f.startswith("RadBake_gallery")
                   for f in map(os.path.basename, _exrs(TMP))), "nothing written for it")
    expect(not os.path.exists(os.path.join(TMP, "bad_museum_baked.blend")), "_baked written")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    empty = os.path.join(TMP, "empty.blend")
    bpy.ops.wm.save_as_mainfile(filepath=empty)
    rc, lines, _ = _cli(empty)
    expect(rc != 0 and any("nothing to bake" in l for l in lines), str(lines))




def test_blender_command_and_python_expr_bake_the_same():
    """Blender 4.2+: `blender -b -c radbake ... a.blend` (registered by the add-on) bakes as
    the --python-expr path does, same exit code and the same lightmap values. Before 4.2
    Blender has no such command: the add-on must not register one."""
    if not hasattr(bpy.utils, "register_cli_command"):
        r = subprocess.run([bpy.app.binary_path, "-b", "-c", "radbake"], capture_output=True,
                           text=True, timeout=120)
        expect("radbake:" not in r.stdout, "a radbake command ran on a Blender without commands")
        return
    results = []
    for how in ("command", "expr"):
        src = _sample("cornell_box.blend", f"cmd_{how}")
        out = os.path.join(os.path.dirname(src), "out")
        if how == "command":
            cmd = [bpy.app.binary_path, "-b", "-c", "radbake", "--preset", "fast", "--output", out, src]
            r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
            rc, log = r.returncode, r.stdout + r.stderr
            print("\n".join(l for l in r.stdout.splitlines() if l.startswith("radbake:")))
        else:
            rc, _, log = _cli(src, "--preset", "fast", "--output", out)
        expect(rc == 0, f"{how}: exit code {rc}\n{log[-2000:]}")
        expect("radbake: done: 1 baked, 0 failed" in log, f"{how}: no 'done' line")
        images = _baked_images(os.path.join(out, "cornell_box.blend"))
        results.append({i.name: float(np.mean(np.asarray(i.pixels[:]).reshape(-1, 4)[:, :3])) for i in images})
    expect(results[0].keys() == results[1].keys(), f"different images {results}")
    for name, v in results[0].items():
        expect(abs(v / results[1][name] - 1.0) < 1e-6, f"{name}: command {v} vs expr {results[1][name]}")
    # A failing run through the command returns its exit code to the shell.
    r = subprocess.run([bpy.app.binary_path, "-b", "-c", "radbake", "/nonexistent.blend"],
                       capture_output=True, text=True, timeout=120)
    expect(r.returncode == 1, f"exit code {r.returncode} for a missing file")


harness.run(globals())
