"""8-bit HDR PNGs beside the lightmap EXRs (issue 13): RGBM and LogLuv, read back with a pure
Python PNG decoder (png_reader.py), decoded by the formula their tEXt states and compared per
texel with the EXR within the bound of their 8-bit quantisation; staged like the EXRs (a
failed bake leaves them), only the chosen encodings kept, none while packed, and Clear Bake
removes them."""
import hashlib
import os
import shutil
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import png_reader  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake import core_loader, hdr_png  # noqa: E402

TMP = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
rb = core_loader.load()
COLOUR = (0.8, 0.3, 0.1)


def _scene(folder_name, energy=2000.0):
    """A white and an orange plane under a point lamp (radiosity up to hundreds of W/m²),
    saved in its own folder."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    bpy.context.scene.world = harness.black_world()
    for i, name in enumerate(("white", "orange")):
        bpy.ops.mesh.primitive_plane_add(size=1.0, location=(1.1 * i, 0.0, 0.0))
        bpy.context.object.name = name
    mat = bpy.data.materials.new("orange paint")
    mat.use_nodes = True
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (*COLOUR, 1.0)
    bpy.data.objects["orange"].data.materials.append(mat)
    folder = os.path.join(TMP, "hdr", folder_name)
    shutil.rmtree(folder, ignore_errors=True)
    os.makedirs(folder)
    s = harness.hard_lamp_and_save(energy, (0.3, 0.0, 0.8), "x.blend")
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(folder, "scene.blend"))
    return s, folder


def _exr_path(name):
    img = next(i for i in bpy.data.images if i.get("radbake_object") == name)
    return bpy.path.abspath(img.filepath)


def _png(name, encoding):
    return _exr_path(name)[:-len(".exr")] + hdr_png.SUFFIX[encoding]


def _bake():
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake finished")
    return bpy.context.scene.radbake.last_report


def _files(folder):
    out = {}
    for root, _, files in os.walk(folder):
        for f in files:
            with open(os.path.join(root, f), "rb") as fh:
                out[f] = hashlib.sha256(fh.read()).hexdigest()
    return out


def test_rgbm_and_logluv_decode_to_the_exr_within_their_quantisation():
    s, folder = _scene("decode")
    s.png_encoding = 'BOTH'
    report = _bake()
    expect("RGBM and LogLuv PNGs beside the EXRs in //radbake/scene/" in report, report)
    for name in ("white", "orange"):
        exr, md = rb.read_exr(_exr_path(name))
        c = exr[..., :3].astype(np.float64)
        peak = np.unravel_index(np.argmax(c.max(axis=-1)), c.shape[:2])
        # RGBM: |error| <= half an 8-bit step of RGB times M * A / 255, per channel.
        px, text = png_reader.read(_png(name, hdr_png.RGBM))
        expect(px.shape == exr.shape[:2] + (4,), f"{px.shape} vs {exr.shape}")
        expect(text["radbake:encoding"] == "RGBM" and text["radbake:object"] == name
               and text["radbake:units"] == md["radbake:units"] == "W/m2", str(text))
        m_range = float(text["radbake:rgbm_range"])
        got = m_range * px[..., 3:4] / 255.0 * px[..., :3] / 255.0      # the decode text's formula
        err = np.abs(got - c)
        bound = 0.5 / 255.0 * m_range * px[..., 3:4] / 255.0 + 1e-6 * m_range
        print(f"RGBM {name}: M {m_range:.6g} W/m2 (peak {c.max():.6g}), max |err| {err.max():.4g}, "
              f"max err/bound {(err / bound).max():.3f}; peak texel {c[peak].max():.6g} -> {got[peak].max():.6g}")
        expect(c.max() > 100.0, f"peak {c.max()}: bright enough to need a range")
        expect((err <= bound).all(), f"RGBM off by {(err / bound).max():.3f} of its bound")
        expect(px[peak][3] == 255 and got[peak].max() >= c[peak].max() * (1 - 1e-6),
               f"brightest texel clipped: {c[peak]} -> {got[peak]}")
        # LogLuv: relative luminance within half an Le step; each channel within its code
        # cell's corners, the cell being 1/256 of log2 Y by 1/410 of u' and of v'.
        px, text = png_reader.read(_png(name, hdr_png.LOGLUV))
        expect(text["radbake:encoding"] == "LogLuv32", str(text))
        got = hdr_png.decode_logluv(px)
        y, y_got = c @ hdr_png.RGB_TO_XYZ[1], got @ hdr_png.RGB_TO_XYZ[1]
        lit = y > 1e-6 * y.max()
        rel_y = np.abs(y_got[lit] / y[lit] - 1.0)
        corners = np.stack([hdr_png.decode_logluv(px, (a, b, d)) for a in (0, 1) for b in (0, 1) for d in (0, 1)])
        cell = np.abs(corners - got).max(axis=0)
        err = np.abs(got - c)
        rel_c = (err[lit].max(axis=-1) / c[lit].max(axis=-1))
        print(f"LogLuv {name}: max rel Y {rel_y.max():.5f} (bound {hdr_png.LOGLUV_LUMINANCE_BOUND:.5f}), "
              f"max channel err / peak channel {rel_c.max():.4f}, max err/cell {(err[lit] / np.maximum(cell[lit], 1e-30)).max():.3f}")
        expect(rel_y.max() <= hdr_png.LOGLUV_LUMINANCE_BOUND * 1.0001 + 1e-6, f"LogLuv Y {rel_y.max()}")
        expect((err[lit] <= cell[lit] * 1.001 + 1e-6 * c.max()).all(), "LogLuv outside its code cell")
        expect(np.abs(got[~lit]).max(initial=0.0) <= 2e-6 * c.max(), "dark texels")
        # The orange plane's colour survives: its chromaticity is within a u'v' step.
        if name == "orange":
            ratio = (got[lit, 0] / got[lit, 1]).mean() / (c[lit, 0] / c[lit, 1]).mean()
            expect(abs(ratio - 1.0) < 0.02, f"orange R/G ratio {ratio:.4f}")
    # Blender's own PNG reader, told the file is data (Non-Color), sees the same bytes.
    img = bpy.data.images.load(_png("orange", hdr_png.RGBM), check_existing=False)
    img.colorspace_settings.name = "Non-Color"
    blender = np.rint(harness.pixels(img) * 255.0).astype(np.uint8)
    expect(np.array_equal(blender, png_reader.read(_png("orange", hdr_png.RGBM))[0]),
           "Blender reads other bytes than png_reader")
    bpy.data.images.remove(img)


def test_pngs_follow_the_choice_the_staging_and_clear_bake():
    s, folder = _scene("lifecycle", energy=2.0e6)      # radiosity beyond half float's 65504
    s.png_encoding = 'BOTH'
    _bake()
    logluv = _png("white", hdr_png.LOGLUV)
    expect(os.path.isfile(logluv), "LogLuv PNG written")
    s.png_encoding = 'RGBM'
    _bake()
    expect(not os.path.exists(logluv), "the LogLuv PNG of an encoding no longer chosen stayed")
    expect(os.path.isfile(_png("white", hdr_png.RGBM)), "RGBM PNG")
    # A bake that fails while writing (half float cannot hold the values) leaves every file.
    before = _files(folder)
    s.exr_depth = '16'
    try:
        bpy.ops.radbake.bake()
        raise AssertionError("a lightmap half float cannot hold was written")
    except RuntimeError as e:
        expect("half" in str(e), str(e))
    s.exr_depth = '32'
    expect(_files(folder) == before, "the failed bake changed or left files (staged PNGs?)")
    # Packed: no PNG, the earlier ones removed with the EXRs, and the report says so.
    s.pack_lightmaps = True
    report = _bake()
    expect("RGBM PNGs not written: the lightmaps are packed (Pack Lightmaps is on)" in report, report)
    pngs = [f for f in _files(folder) if f.endswith(".png")]
    expect(pngs == [], f"PNGs left while packed: {pngs}")
    s.pack_lightmaps = False
    _bake()
    expect(len([f for f in _files(folder) if f.endswith(".png")]) == 2, str(_files(folder)))
    with open(os.path.join(folder, "radbake", "scene", "RadBake_user_00000000.rgbm.png.keep"), "w") as f:
        f.write("not ours")                          # a name outside RadBake's pattern
    expect(bpy.ops.radbake.clear() == {'FINISHED'}, "clear")
    left = sorted(_files(folder))
    print("after Clear Bake:", left)
    expect(left == ["RadBake_user_00000000.rgbm.png.keep", "scene.blend"], str(left))


def test_unsaved_blend_writes_no_png_and_says_so():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    bpy.ops.mesh.primitive_plane_add(size=1.0)
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.location = (0, 0, 1)
    bpy.context.scene.collection.objects.link(lamp)
    s = bpy.context.scene.radbake
    s.preset, s.png_encoding = "fast", 'LOGLUV'
    report = _bake()
    expect("LogLuv PNGs not written: the lightmaps are packed (the .blend is not saved yet)" in report, report)


harness.run(globals())
