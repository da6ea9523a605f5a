"""The false-colour lux view (addon/lux_view.py, bpy-free) and the core's irradiance render
it colours: bands, the legend's statement of them, iso-lux lines, and a point lamp's
I / h² read back from radbake_core.render_preview(irradiance=True)."""
import importlib.util
import math
import os

import numpy as np
import pytest

import radbake_core as rb
import scenes

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_spec = importlib.util.spec_from_file_location("lux_view", os.path.join(REPO, "addon", "lux_view.py"))
lv = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(lv)


def test_bands_follow_the_steps():
    steps = lv.DEFAULT_STEPS
    lux = np.array([0.0, 49.9, 50.0, 120.0, 299.0, 300.0, 1999.0, 2000.0, 1e6])
    assert lv.bands(lux, steps).tolist() == [0, 0, 1, 2, 3, 4, 7, 8, 8]
    img = lv.colourise(lux.reshape(1, -1), np.ones((1, len(lux)), bool), steps)
    assert (img[0, 3] == lv.PALETTE[2]).all()          # 120 lx: the 100-200 band's colour
    assert (lv.colourise(np.array([[120.0]]), np.array([[False]]))[0, 0] == lv.BACKGROUND).all()


def test_the_legend_states_the_scale_the_picture_uses():
    """Each legend row: the colour colourise() gives a value inside that band, next to the
    band's lower bound written out (compared glyph for glyph), highest band on top, 'lx'
    first."""
    steps = (0, 100, 300, 1000)
    img = lv.legend(steps)
    cols = lv.palette(steps)
    scale = 3
    box, gap = 8 * scale, 2 * scale
    labels = ["lx"] + [lv.label(s) + ("+" if i == len(steps) - 1 else "") for i, s in reversed(list(enumerate(steps)))]
    for row, text in enumerate(labels):
        y0 = gap + row * box
        t = lv.text_image(text, scale)
        ty = y0 + (box - t.shape[0]) // 2
        x0 = gap if row == 0 else 2 * gap + box
        assert (img[ty:ty + t.shape[0], x0:x0 + t.shape[1]] == t).all(), text
        if row:
            band = len(steps) - row
            inside = (steps[band] + (steps[band + 1] if band + 1 < len(steps) else 2 * steps[band])) / 2
            pic = lv.colourise(np.array([[inside]]), np.array([[True]]), steps)
            assert (img[y0 + box // 2, gap + box // 2] == pic[0, 0]).all(), (text, inside)
    with pytest.raises(ValueError):
        lv.parse_steps("0,100,50")
    with pytest.raises(ValueError):
        lv.parse_steps("a,b")
    assert lv.parse_steps("0,50,100") == (0.0, 50.0, 100.0)


def test_contours_only_where_the_band_changes():
    lux = np.tile(np.linspace(0, 400, 81), (5, 1))    # 5 lx per column
    img = lv.colourise(lux, np.ones(lux.shape, bool), (0, 100, 200, 300), contours=True)
    line = (img == lv.CONTOUR).all(axis=2)[2]
    edges = np.nonzero(line)[0]
    assert list(edges) == [19, 39, 59]                 # 95|100, 195|200, 295|300 lx
    log = lv.colourise(lux, np.ones(lux.shape, bool), (0, 10, 100, 1000), scale="log")
    assert len({tuple(c) for c in log[0]}) > 20        # a ramp, not bands


def test_core_irradiance_render_reads_the_point_lamps_lux():
    """A 4 x 4 m plane 2 m under a 10 W/sr lamp, seen from straight above: the centre pixel
    is E = I / h² (x 683 lm/W: 1 707.5 lx), what lies beyond the plane is uncovered."""
    P, T = scenes.grid(2.0, 8)
    scene = rb.Scene()
    scene.add_mesh(P, T, reflectance=0.0)    # black: illuminance all the same
    scene.add_point_light((0.0, 0.0, 2.0), 10.0)
    r = rb.bake(scene, rb.Settings(tile_size=32, target_convergence=0.999))
    img = np.asarray(rb.render_preview(scene, r, (0, 0, 6), (0, 0, 0), (0, 1, 0), 60.0, 101, 101, irradiance=True))
    lux = 683.0 * img[..., :3] @ np.array([0.2126, 0.7152, 0.0722])
    assert lux[50, 50] == pytest.approx(683.0 * 10.0 / 4.0, rel=0.01)
    assert img[0, 0, 3] == 0.0 and img[50, 50, 3] > 0.0
    # A point 1.2 m off-centre: I h / d³.
    half = 6.0 * math.tan(math.radians(30.0))
    px = int(round(50 + 1.2 / half * 50.5))
    want = 683.0 * 10.0 * 2.0 / (1.2 ** 2 + 4.0) ** 1.5
    assert lux[50, px] == pytest.approx(want, rel=0.03)
    radiosity = np.asarray(rb.render_preview(scene, r, (0, 0, 6), (0, 0, 0), (0, 1, 0), 60.0, 101, 101))
    assert radiosity[50, 50, :3].max() == 0.0          # black: radiosity 0, irradiance not
