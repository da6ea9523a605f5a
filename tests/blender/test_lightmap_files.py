"""Lightmap files: linear EXRs of the solver's values, one folder per .blend, names that never
collide, Clear Bake that deletes only its own files, packing, and failed writes that change
nothing.  Every check reads files or values back."""
import hashlib
import os
import shutil
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader, importer, missing_lightmaps  # noqa: E402
from radbake.bake_job import BakeJob  # noqa: E402
from radbake.importer import charts, sampling  # noqa: E402

TMP = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
rb = core_loader.load()


def _folder(name):
    path = os.path.join(TMP, "files", name)
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def _plane_scene(names=("floor",), energy=2000.0):
    """Planes side by side under one bright point lamp (peak radiosity well above 4.9)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    for i, name in enumerate(names):
        bpy.ops.mesh.primitive_plane_add(size=1.0, location=(1.2 * i, 0.0, 0.0))
        bpy.context.object.name = name
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.data.energy = energy
    lamp.location = (0.0, 0.0, 1.0)
    bpy.context.scene.collection.objects.link(lamp)
    bpy.context.scene.radbake.preset = "fast"


def _image(object_name):
    return next(i for i in bpy.data.images if i.get("radbake_object") == object_name)


def _sha(path):
    with open(path, "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def _files(folder):
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            out[os.path.relpath(os.path.join(root, f), folder)] = _sha(os.path.join(root, f))
    return out


def _bake():
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake finished")


def test_exr_holds_the_solvers_linear_values():
    _plane_scene()
    folder = _folder("linear")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "scene.blend"))
    s = bpy.context.scene.radbake
    job = BakeJob(bpy.context, s)
    job.start()
    while not job.wait(1.0):
        pass
    result = job.solver.result()
    importer.import_results(job.desc, result, job.mids, job.chart_size, job.output)
    rmap = job.desc.receivers[0]
    lay = charts.layout(rmap.tri_polys, rmap.tri_corners, rmap.tri_loops, rmap.loop_count,
                        job.chart_size)
    want, _ = sampling.sample(result, job.desc, job.mids, rmap, lay)
    img = _image("floor")
    path = bpy.path.abspath(img.filepath)
    expect(img.filepath.startswith("//radbake/scene/RadBake_floor_"), img.filepath)
    got, md = rb.read_exr(path)
    lit = want[..., 3] > 0
    rel = np.abs(got[lit, :3] - want[lit, :3]) / np.maximum(want[lit, :3], 1e-6)
    print("peak", want[..., :3].max(), "max rel", rel.max(), md["exr:compression"])
    expect(want[..., :3].max() > 20.0, "the scene is bright enough to catch clipping")
    expect(rel.max() <= 1e-4, f"EXR differs from result.sample by {rel.max():.2e}")
    expect(md["exr:pixel_type"] == "float" and md["exr:compression"] == "zip", str(md))
    expect(md["radbake:object"] == "floor" and md["radbake:units"] == "W/m2", str(md))
    # Save, reopen: Blender reads the same linear numbers (tagged linear, not sRGB).
    bpy.ops.wm.save_mainfile()
    bpy.ops.wm.open_mainfile(filepath=os.path.join(folder, "scene.blend"))
    img = _image("floor")
    expect(img.colorspace_settings.name in ("Linear", "Linear Rec.709"),
           img.colorspace_settings.name)
    px = harness.pixels(img)
    rel = np.abs(px[lit, :3] - want[lit, :3]) / np.maximum(want[lit, :3], 1e-6)
    expect(rel.max() <= 1e-4, f"reopened image differs by {rel.max():.2e}")


def test_half_float_and_piz():
    _plane_scene(energy=200.0)
    folder = _folder("half")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "h.blend"))
    s = bpy.context.scene.radbake
    _bake()
    full, _ = rb.read_exr(bpy.path.abspath(_image("floor").filepath))
    full_size = os.path.getsize(bpy.path.abspath(_image("floor").filepath))
    s.exr_depth, s.exr_codec = '16', 'PIZ'
    _bake()
    path = bpy.path.abspath(_image("floor").filepath)
    half, md = rb.read_exr(path)
    expect(md["exr:pixel_type"] == "half" and md["exr:compression"] == "piz", str(md))
    lit = full[..., 3] > 0
    rel = np.abs(half[lit, :3] - full[lit, :3]) / np.maximum(full[lit, :3], 1e-3)
    print("half size ratio", os.path.getsize(path) / full_size, "max rel", rel.max())
    expect(rel.max() < 1e-3, f"half differs by {rel.max():.2e}")


def test_two_blends_in_one_folder_keep_their_own_lightmaps():
    folder = _folder("two")
    _plane_scene(energy=100.0)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "a.blend"))
    _bake()
    a_path = bpy.path.abspath(_image("floor").filepath)
    a_hash = _sha(a_path)
    _plane_scene(energy=400.0)        # same object names, another lighting
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "b.blend"))
    _bake()
    b_path = bpy.path.abspath(_image("floor").filepath)
    expect(a_path != b_path, f"both write {a_path}")
    expect(_sha(a_path) == a_hash, "b.blend's bake overwrote a.blend's lightmap")
    a_val = rb.read_exr(a_path)[0][..., :3].max()
    b_val = rb.read_exr(b_path)[0][..., :3].max()
    expect(3.5 < b_val / a_val < 4.5, f"4x the lamp, {b_val / a_val:.2f}x the light")


def test_names_differing_in_punctuation_get_their_own_files():
    names = ("a/b", "a?b", "a_b")
    _plane_scene(names, energy=300.0)
    folder = _folder("punct")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "p.blend"))
    _bake()
    paths = {n: bpy.path.abspath(_image(n).filepath) for n in names}
    expect(len(set(paths.values())) == 3, f"shared files: {paths}")
    # Each file holds its own object's light: the planes sit at x = 0, 1.2, 2.4 from the lamp.
    peaks = [rb.read_exr(paths[n])[0][..., :3].max() for n in names]
    print("peaks", peaks)
    expect(peaks[0] > peaks[1] > peaks[2], f"peaks {peaks}")
    for n in names:
        expect(np.allclose(harness.pixels(_image(n)), rb.read_exr(paths[n])[0]), f"{n}: image = file")


def test_clear_in_a_copied_project_leaves_the_original_files():
    src = _folder("original")
    _plane_scene()
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(src, "proj.blend"))
    _bake()
    bpy.ops.wm.save_mainfile()
    originals = _files(os.path.join(src, "radbake"))
    # The lightmap and the illuminance table (importer/illuminance.py) of its one object.
    names = sorted(os.path.basename(p) for p in originals)
    expect(len(names) == 2 and names[1] == "RadBake_illuminance.csv" and names[0].endswith(".exr"), str(names))
    copy = os.path.join(TMP, "files", "copy")
    shutil.rmtree(copy, ignore_errors=True)
    shutil.copytree(src, copy)
    bpy.ops.wm.open_mainfile(filepath=os.path.join(copy, "proj.blend"))
    expect(bpy.ops.radbake.clear() == {'FINISHED'}, "clear")
    expect(_files(os.path.join(src, "radbake")) == originals, "the original's EXR is gone")
    expect(not os.path.exists(os.path.join(copy, "radbake")), "the copy's own files remain")


def test_clear_never_follows_a_crafted_path():
    victim_dir = os.path.join(_folder("victim"), "radbake")
    os.makedirs(victim_dir)
    victims = [os.path.join(victim_dir, "RadBake_floor.exr"),
               os.path.join(victim_dir, "RadBake_x_0123abcd.exr")]
    for v in victims:
        with open(v, "wb") as f:
            f.write(b"precious")
    folder = _folder("crafted")
    _plane_scene()
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "c.blend"))
    _bake()
    img = _image("floor")
    rel = os.path.relpath(victims[1], folder)
    link = os.path.join(folder, "radbake", "c", "RadBake_y_0123abcd.exr")
    os.symlink(victims[1], link)
    for stored in (victims[0], "//" + rel, "//radbake/c/../../../victim/radbake/"
                   "RadBake_x_0123abcd.exr", "//radbake/c/RadBake_y_0123abcd.exr"):
        img["radbake_file"] = stored
        img.filepath = stored
        bpy.ops.radbake.clear()
        expect(all(os.path.isfile(v) for v in victims), f"{stored!r} deleted a victim")
        _bake()
        img = _image("floor")
    expect(os.path.islink(link), "the symlink itself was left alone")


def test_pack_lets_the_blend_move_alone():
    folder = _folder("pack")
    _plane_scene(energy=500.0)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "m.blend"))
    _bake()
    file_path = bpy.path.abspath(_image("floor").filepath)
    want = rb.read_exr(file_path)[0]
    bpy.context.scene.radbake.pack_lightmaps = True
    _bake()
    img = _image("floor")
    expect(img.packed_file is not None, "packed")
    expect(not os.path.exists(file_path), "the earlier bake's file was removed once packed")
    bpy.ops.wm.save_mainfile()
    moved = _folder("moved")
    shutil.move(os.path.join(folder, "m.blend"), os.path.join(moved, "m.blend"))
    bpy.ops.wm.open_mainfile(filepath=os.path.join(moved, "m.blend"))
    expect(missing_lightmaps.missing() == [], str(missing_lightmaps.missing()))
    got = harness.pixels(_image("floor"))
    expect(np.allclose(got, want, rtol=1e-6, atol=0), "packed pixels survive the move")


def test_moving_an_unpacked_blend_reports_missing_lightmaps():
    folder = _folder("unpacked")
    _plane_scene()
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "u.blend"))
    _bake()
    bpy.ops.wm.save_mainfile()
    moved = _folder("unpacked_moved")
    shutil.move(os.path.join(folder, "u.blend"), os.path.join(moved, "u.blend"))
    bpy.ops.wm.open_mainfile(filepath=os.path.join(moved, "u.blend"))
    gone = missing_lightmaps.missing()
    expect(len(gone) == 1 and gone[0][0] == "RadBake_floor"
           and gone[0][1].startswith(os.path.join(moved, "radbake", "u")), str(gone))


def test_failed_write_changes_nothing():
    folder = _folder("failed")
    _plane_scene(energy=2.0e6)        # radiosity beyond half float's 65504
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "f.blend"))
    _bake()
    before_files = _files(folder)
    before = harness.snapshot()
    img = _image("floor")
    before_px = harness.pixels(img)
    bpy.context.scene.radbake.exr_depth = '16'
    try:
        bpy.ops.radbake.bake()
        raise AssertionError("a lightmap half float cannot hold was written")
    except RuntimeError as e:
        expect("half" in str(e), str(e))
    bpy.context.scene.radbake.exr_depth = '32'
    expect(harness.snapshot() == before, "the failed bake changed datablocks")
    expect(_files(folder) == before_files, "the failed bake changed or left files")
    expect(np.array_equal(harness.pixels(_image("floor")), before_px), "image pixels changed")
    # A file where the output folder should be: the very first write fails.
    _plane_scene()
    second = _folder("blocked")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(second, "g.blend"))
    with open(os.path.join(second, "radbake"), "w") as f:
        f.write("not a folder")
    before = harness.snapshot()
    try:
        bpy.ops.radbake.bake()
        raise AssertionError("bake into a blocked folder succeeded")
    except RuntimeError as e:
        print("blocked:", e)
    expect(harness.snapshot() == before, "scene changed after a failed first write")
    expect("RadBake" not in bpy.data.objects["floor"].data.uv_layers, "UV layer left behind")


def _corner_values(ob):
    """(L,3): the lightmap near every corner of every polygon (30 % of the way to its UV
    centre), read through the mesh's RadBake UV layer — a chart laid out for another object
    shows another place there, even where the polygon's centre agrees."""
    px, uv = probe.image_array(ob), probe.loop_uvs(ob)
    h, w = px.shape[:2]
    out = np.zeros((len(uv), 3))
    for p in ob.data.polygons:
        loops = list(p.loop_indices)
        centre = uv[loops].mean(axis=0)
        for l in loops:
            q = 0.7 * uv[l] + 0.3 * centre
            out[l] = px[min(int(q[1] * h), h - 1), min(int(q[0] * w), w - 1), :3]
    return out


def test_mirrored_linked_duplicate_matches_its_unshared_twin():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    bpy.ops.mesh.primitive_plane_add(size=8.0)
    bpy.context.object.name = "ground"
    bpy.ops.mesh.primitive_uv_sphere_add(segments=8, ring_count=5, radius=0.5,
                                         location=(-1.5, 0.0, 0.6))
    a = bpy.context.object
    a.name = "A"
    b = bpy.data.objects.new("B", a.data)          # linked duplicate, mirrored in x
    b.location, b.scale = (1.5, 0.3, 0.6), (-1.0, 1.0, 1.0)
    b.rotation_euler = (0.3, 0.0, 0.7)
    bpy.context.scene.collection.objects.link(b)
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.data.energy = 500.0
    lamp.location = (0.5, -1.0, 3.0)
    bpy.context.scene.collection.objects.link(lamp)
    bpy.context.scene.radbake.preset = "fast"
    _bake()
    shared = {ob.name: _corner_values(ob) for ob in (a, b)}
    # The twins: the same shapes and placements, each with a mesh of its own.
    for ob in (a, b):
        ob.data = ob.data.copy()
    expect(a.data != b.data, "unshared")
    _bake()
    for ob in (a, b):
        lum_s = probe.luminance(shared[ob.name])
        lum_t = probe.luminance(_corner_values(ob))
        lit = lum_t > 0.05 * lum_t.max()
        rel = np.abs(lum_s[lit] - lum_t[lit]) / lum_t[lit]
        print(f"{ob.name}: linked duplicate vs twin: mean {rel.mean():.4f}, "
              f"worst {rel.max():.4f}")
        expect(rel.mean() < 0.02 and rel.max() < 0.08,
               f"{ob.name}: mean {rel.mean():.3f} max {rel.max():.3f}")


harness.run(globals())
