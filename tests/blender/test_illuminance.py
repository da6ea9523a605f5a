"""Illuminance readouts (issue 15): lux per baked object in the report, the CSV next to the
lightmaps and each EXR's header, checked against the closed form of a point lamp over a
plane, E = I cos θ / d² (I = P / 4π W/sr, 683 lm/W), at the add-on's own calculation points.
"""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

radbake = harness.addon()
from radbake.importer import illuminance, output_paths  # noqa: E402

HEIGHT, POWER, HALF = 2.0, 1000.0, 2.0   # lamp 2 m over the centre of a 4 x 4 m plane


def _scene(rho_white=0.8, rho_black=0.0):
    scene = harness.empty_dark_scene()
    planes = []
    for name, rho, x in (("white", rho_white, 0.0), ("black", rho_black, 50.0)):
        bpy.ops.mesh.primitive_grid_add(x_subdivisions=9, y_subdivisions=9, size=2 * HALF, location=(x, 0, 0))
        ob = bpy.context.active_object
        ob.name = name
        mat = bpy.data.materials.new(name)
        mat.diffuse_color = (rho, rho, rho, 1.0)
        ob.data.materials.append(mat)
        lamp = bpy.data.lights.new(f"lamp_{name}", 'POINT')
        lamp.energy, lamp.shadow_soft_size = POWER, 0.0
        lob = bpy.data.objects.new(f"lamp_{name}", lamp)
        lob.location = (x, 0.0, HEIGHT)
        scene.collection.objects.link(lob)
        planes.append(ob)
    s = scene.radbake
    s.preset, s.tile_size, s.shoot_level, s.target_convergence = "custom", "32", 3, 0.999
    s.preview = False
    tmp = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
    os.makedirs(tmp, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tmp, "illuminance.blend"))
    return planes


def _points(ob):
    """The add-on's calculation points on the object (world), and their weights (m²)."""
    mesh = ob.data
    mesh.calc_loop_triangles()
    P = np.array([ob.matrix_world @ v.co for v in mesh.vertices])
    T = np.array([t.vertices for t in mesh.loop_triangles])
    tri, bary, w = illuminance.surface_points(P, T)
    return illuminance.point_positions(P, T, tri, bary), w


def _closed_form(ob):
    """Lux at the add-on's calculation points of the object, and their weights."""
    x, w = _points(ob)
    lamp = np.array([ob.location.x, 0.0, HEIGHT])
    d2 = ((x - lamp) ** 2).sum(axis=1)
    intensity = POWER / (4 * math.pi)
    return illuminance.LUMENS_PER_WATT * intensity * HEIGHT / d2 ** 1.5, w


def test_lux_statistics_match_the_closed_form():
    planes = _scene()
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    path = os.path.join(output_paths.folder(bpy.data.filepath), illuminance.CSV_NAME)
    expect(os.path.isfile(path), f"no table at {path}")
    rows = {r["object"]: r for r in illuminance.read_csv(path)}
    expect(sorted(rows) == ["black", "white"], f"rows {sorted(rows)}")
    for ob in planes:
        e, w = _closed_form(ob)
        want = dict(E_min_lx=e.min(), E_avg_lx=(e @ w) / w.sum(), E_max_lx=e.max())
        got = {k: float(rows[ob.name][k]) for k in want}
        print(f"LUX {ob.name}: " + ", ".join(f"{k} {got[k]:.2f} (closed form {want[k]:.2f})" for k in want))
        for k in want:
            expect(abs(got[k] / want[k] - 1.0) < 0.01, f"{ob.name} {k}: {got[k]} vs {want[k]}")
        expect(abs(float(rows[ob.name]["area_m2"]) - 16.0) < 1e-3, rows[ob.name]["area_m2"])
        u0 = float(rows[ob.name]["U0"])
        expect(abs(u0 - got["E_min_lx"] / got["E_avg_lx"]) < 2e-3, f"U0 {u0}")
        # The area average over the whole square: I Ω / A, Ω = 4 asin(a² / (a² + h²)).
        omega = 4 * math.asin(HALF * HALF / (HALF * HALF + HEIGHT * HEIGHT))
        exact_avg = illuminance.LUMENS_PER_WATT * POWER / (4 * math.pi) * omega / (4 * HALF * HALF)
        expect(abs(got["E_avg_lx"] / exact_avg - 1.0) < 0.01, f"{ob.name} E_avg {got['E_avg_lx']} vs {exact_avg}")
    # Illuminance does not depend on reflectance: a black plane reads what a white one does.
    for k in ("E_min_lx", "E_avg_lx", "E_max_lx"):
        b, wh = float(rows["black"][k]), float(rows["white"][k])
        expect(abs(b / wh - 1.0) < 1e-3, f"black {b} vs white {wh} ({k})")
    # Each lightmap's EXR header carries its object's row.
    rb = radbake.core_loader.load()
    for ob in planes:
        img = next(i for i in bpy.data.images if i.get("radbake_object") == ob.name)
        _, meta = rb.read_exr(bpy.path.abspath(img.filepath))
        stated = meta["radbake:illuminance_lx"].split()
        expect(abs(float(stated[stated.index("avg") + 1]) / float(rows[ob.name]["E_avg_lx"]) - 1) < 1e-3,
               f"EXR header {meta['radbake:illuminance_lx']} vs CSV {rows[ob.name]}")


def test_report_lists_lux_and_clear_removes_the_table():
    _scene()
    from radbake import bake_job
    job = bake_job.BakeJob(bpy.context, bpy.context.scene.radbake)
    job.start()
    while not job.wait(1.0):
        pass
    lines = job.finish()
    text = "\n".join(lines)
    print(text)
    line = next((l for l in lines if l.startswith("illuminance: ")), None)
    expect(line is not None, f"no illuminance line in {lines}")
    path = os.path.join(output_paths.folder(bpy.data.filepath), illuminance.CSV_NAME)
    rows = {r["object"]: r for r in illuminance.read_csv(path)}
    for name, row in rows.items():
        expect(f"{name} E_avg {float(row['E_avg_lx']):.0f} lx" in line, f"{name}: {row} not in {line}")
    expect(any(l.startswith("illuminance units: ") and "683 lm/W" in l for l in lines), "units not stated")
    # Clearing one object drops its row; clearing everything removes the table.
    from radbake import importer
    importer.clear_results(["black"])
    expect([r["object"] for r in illuminance.read_csv(path)] == ["white"], "row of the cleared object kept")
    importer.clear_results()
    expect(not os.path.exists(path), "table left after Clear")


def _lightmap(rb, name):
    img = next(i for i in bpy.data.images if i.get("radbake_object") == name)
    return rb.read_exr(bpy.path.abspath(img.filepath))


def test_calculation_surface_measures_without_shading():
    """A 1 x 1 m desk plane 0.75 m over the white plane, under its lamp, marked as a
    calculation surface: the plane's lightmap is the same texel for texel as with no desk
    (a desk that shadowed would darken ~1/16 of it), and the desk's row in the CSV is marked
    "calculation" with the closed form's lux at its points (h = 1.25 m); its lightmap holds
    the irradiance it receives, its header says so."""
    _scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=5, y_subdivisions=5, size=1.0, location=(0.3, -0.2, 0.75))
    desk = bpy.context.active_object
    desk.name = "desk"
    desk.radbake.calculation_surface = True
    desk.radbake.bake_target = False          # first bake: as if there were no desk
    rb = radbake.core_loader.load()
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake without the desk")
    before, _ = _lightmap(rb, "white")
    before = np.array(before, copy=True)
    expect(not any(i.get("radbake_object") == "desk" for i in bpy.data.images), "desk baked while not a target")
    desk.radbake.bake_target = True
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake with the desk")
    after, _ = _lightmap(rb, "white")
    lit = before[..., 3] > 0
    rel = np.abs(after[..., :3][lit] / np.maximum(before[..., :3][lit], 1e-9) - 1.0)
    print(f"CALC white plane with / without the desk: largest change {rel.max():.2e}")
    expect(after.shape == before.shape and rel.max() < 1e-3, f"the desk changed the plane by {rel.max()}")
    path = os.path.join(output_paths.folder(bpy.data.filepath), illuminance.CSV_NAME)
    rows = {r["object"]: r for r in illuminance.read_csv(path)}
    expect(rows["desk"]["surface"] == "calculation" and rows["white"]["surface"] == "object", str(rows))
    x, w = _points(desk)
    h = HEIGHT - 0.75
    d2 = ((x - np.array([0.0, 0.0, HEIGHT])) ** 2).sum(axis=1)
    e = illuminance.LUMENS_PER_WATT * POWER / (4 * math.pi) * h / d2 ** 1.5
    got, want = float(rows["desk"]["E_avg_lx"]), float(e @ w / w.sum())
    print(f"CALC desk E_avg {got:.1f} lx, closed form {want:.1f}")
    expect(abs(got / want - 1.0) < 0.01, f"desk E_avg {got} vs {want}")
    # The point readout: every calculation point with its lux, as the statistics saw them.
    pts_path = os.path.join(output_paths.folder(bpy.data.filepath), output_paths.points_file_name("desk"))
    pts = np.loadtxt(pts_path, delimiter=",", skiprows=1)
    expect(pts.shape == (len(x), 5), f"points {pts.shape}, {len(x)} wanted")
    expect(np.abs(pts[:, :3] - x).max() < 1e-3, f"points off by {np.abs(pts[:, :3] - x).max()}")
    err = np.abs(pts[:, 3] / e - 1.0)
    print(f"CALC desk points: {len(pts)}, |E / closed form - 1| max {err.max():.4f}")
    expect(err.max() < 0.01 and abs(pts[:, 4].sum() - 1.0) < 1e-3, f"point lux off by {err.max()}")
    importer_mod = sys.modules["radbake.importer"]
    importer_mod.clear_results(["desk"])
    expect(not os.path.exists(pts_path), "point readout left after Clear")
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake with the desk again")
    pixels, meta = _lightmap(rb, "desk")
    expect(meta["radbake:quantity"] == "irradiance (calculation surface)", meta["radbake:quantity"])
    texels = np.asarray(pixels)[np.asarray(pixels)[..., 3] > 0][:, :3]
    lux = illuminance.lux(texels)
    expect(abs(lux.mean() / want - 1.0) < 0.05 and lux.min() > 0.8 * e.min(), f"desk lightmap {lux.min()}..{lux.max()} lx")


def test_luminaire_lux_on_a_calculation_surface():
    """The museum's wall washer (EULUMDAT, asymmetric) 2.5 m over a 6 x 6 m work plane (a
    calculation surface): every calculation point of its readout against the file's own
    I(C, γ) cos θ / d² in lux — photometric units end to end, no 1/683 for the user to undo."""
    scene = harness.empty_dark_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=13, y_subdivisions=13, size=6.0)
    plane = bpy.context.active_object
    plane.name = "work plane"
    plane.radbake.calculation_surface = True
    ldt = os.path.join(harness.SAMPLES, "museum_wallwasher.ldt")
    lamp = bpy.data.lights.new("washer", 'POINT')
    lamp.energy, lamp.shadow_soft_size = 0.0, 0.0
    lamp.radbake.photometry_file = ldt
    lob = bpy.data.objects.new("washer", lamp)
    lob.location = (0.4, -0.3, 2.5)
    lob.rotation_euler = (0.0, 0.0, 0.6)
    scene.collection.objects.link(lob)
    s = scene.radbake
    s.preset, s.tile_size, s.target_convergence = "custom", "16", 0.999
    tmp = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tmp, "luminaire_lux.blend"))
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    rb = radbake.core_loader.load()
    desc = radbake.export.export_scene(bpy.context, scene.radbake)
    radbake.export.cleanup(desc)
    light = next(l for l in desc.lights if l.kind == "luminaire")
    frame = np.asarray(light.orientation)
    pts = np.loadtxt(os.path.join(output_paths.folder(bpy.data.filepath),
                                  output_paths.points_file_name("work plane")), delimiter=",", skiprows=1)
    d = pts[:, :3] - np.asarray(light.position)
    r = np.linalg.norm(d, axis=1)
    w = d / r[:, None]
    gamma = np.degrees(np.arccos(np.clip(w @ frame[:, 0], -1, 1)))
    c = np.degrees(np.arctan2(w @ frame[:, 2], w @ frame[:, 1])) % 360.0
    want = rb.load_photometry(ldt).intensity(c, gamma) * -w[:, 2] / r ** 2     # cd -> lux
    lit = want > 0.05 * want.max()
    err = pts[lit, 3] / want[lit] - 1.0
    print(f"LUX luminaire over a work plane: {lit.sum()} points, RMS {100 * np.sqrt(np.mean(err ** 2)):.2f}%, "
          f"max {100 * np.abs(err).max():.2f}%, peak {want.max():.0f} lx")
    # (measured RMS 0.15%, max 3.2% where the beam's edge is steep between the file's angles)
    expect(lit.sum() > 100 and np.sqrt(np.mean(err ** 2)) < 0.01 and np.abs(err).max() < 0.05,
           f"lux against the file: RMS {np.sqrt(np.mean(err ** 2))}, max {np.abs(err).max()}")
    avg = float(pts[:, 3] @ pts[:, 4] / pts[:, 4].sum())
    exact = float(want @ pts[:, 4] / pts[:, 4].sum())
    expect(abs(avg / exact - 1.0) < 0.01, f"E_avg {avg} vs the file's {exact}")


def test_cli_lux_view_shows_the_band_of_the_closed_form():
    """`--lux-render`: the camera's view in false colour with its legend. Looking straight
    down at the white plane's centre, the centre pixel shows the band of E = I / h²
    (13 590 lx), the legend column holds every band's colour from the highest down, and
    what shows no baked surface is the background."""
    import subprocess
    _scene()
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    cam.location = (0.0, 0.0, 6.0)
    bpy.context.scene.collection.objects.link(cam)
    scene = bpy.context.scene
    scene.camera = cam
    scene.render.resolution_x = scene.render.resolution_y = 120
    scene.render.resolution_percentage = 100
    bpy.ops.wm.save_mainfile()
    png = os.path.join(os.path.dirname(bpy.data.filepath), "lux_view.png")
    if os.path.exists(png):
        os.remove(png)
    steps = "0,2000,5000,10000,12000,15000,20000"
    cmd = [bpy.app.binary_path, "-b", bpy.data.filepath, "--python-exit-code", "1", "--python-expr",
           "import radbake.cli; radbake.cli.main()", "--", "--no-preview", "--lux-render", png, "--lux-steps", steps]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    print("\n".join(l for l in r.stdout.splitlines() if l.startswith("radbake:")))
    expect(r.returncode == 0 and os.path.isfile(png), f"CLI failed: {r.stdout[-2000:]} {r.stderr[-2000:]}")
    img = bpy.data.images.load(png)
    w, h = img.size
    px = np.round(np.array(img.pixels[:]).reshape(h, w, 4)[::-1, :, :3] * 255).astype(int)  # row 0 = top
    from radbake import lux_view
    st = lux_view.parse_steps(steps)
    colours = lux_view.palette(st)
    centre_lux = illuminance.LUMENS_PER_WATT * POWER / (4 * math.pi) / HEIGHT ** 2
    band = int(lux_view.bands(np.array([centre_lux]), st)[0])
    expect(band == 4, f"closed form {centre_lux:.0f} lx in band {band}")
    got = px[60, 60]
    expect(np.abs(got - colours[band].astype(int)).max() <= 2, f"centre pixel {got}, band colour {colours[band]}")
    expect(np.abs(px[2, 2] - lux_view.BACKGROUND.astype(int)).max() <= 2, f"background pixel {px[2, 2]}")
    expect(w > 120 and h >= 120, f"no legend column: {w}x{h}")
    rows_of = []
    for c in colours:
        hits = np.nonzero(np.abs(px[:, 120:] - c.astype(int)).max(axis=2) <= 2)[0]
        expect(len(hits) > 0, f"band colour {c} missing from the legend")
        rows_of.append(hits.mean())
    expect(all(a > b for a, b in zip(rows_of, rows_of[1:])), f"legend not ordered highest first: {rows_of}")


harness.run(globals())
