"""8-bit HDR lightmap encodings (addon/hdr_png.py), the PNG writer (addon/png_file.py) and the
glTF emissive copy (addon/gltf_lightmap.py), all bpy-free: encode, write, read back with an
independent decoder (tests/blender/png_reader.py), decode, and hold every texel to the bound
its 8-bit quantisation allows."""
import importlib.util
import itertools
import os

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _load(name, *path):
    spec = importlib.util.spec_from_file_location(name, os.path.join(REPO, *path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


hdr = _load("hdr_png", "addon", "hdr_png.py")
png = _load("png_file", "addon", "png_file.py")
reader = _load("png_reader", "tests", "blender", "png_reader.py")
gl = _load("gltf_lightmap", "addon", "gltf_lightmap.py")


def _lightmap(h=48, w=64, seed=1):
    """Radiosity-like values: log-uniform 1e-3 … 600 W/m² in tinted greys, a saturated texel,
    black texels (outside the charts), one channel at zero."""
    rng = np.random.default_rng(seed)
    grey = 10.0 ** rng.uniform(-3.0, np.log10(600.0), (h, w, 1))
    rgb = grey * rng.uniform(0.5, 1.0, (h, w, 3))
    rgb[:4] = 0.0
    rgb[5, 5] = (600.0, 3.0, 0.0)
    rgb[6, 6] = (0.0, 2.0, 7.0)
    return rgb.astype(np.float32)


def _round_trip(pixels, text):
    got, got_text = reader.decode(png.encode_png(pixels, text))
    assert np.array_equal(got, pixels)
    assert got_text == text
    return got, got_text


def test_png_bytes_and_text_survive_the_file():
    rng = np.random.default_rng(0)
    for c in (1, 3, 4):
        px = rng.integers(0, 256, (7, 5, c), dtype=np.uint8)
        _round_trip(px, {"radbake:object": "Stuhl ü 椅子", "radbake:encoding": "RGBM"})


def test_pillow_agrees_with_the_writer_and_the_reader():
    """A third PNG implementation (Pillow: .ci/install_deps.sh installs python3-pil; the
    chroot runs deselect this test) reads our files' bytes and text as we do, and our reader
    decodes its filtered rows (Sub, Up, Paeth...)."""
    import io
    from PIL import Image as image
    px, text = hdr.encode(hdr.RGBM, _lightmap(), {"radbake:object": "Stuhl ü 椅子"})
    im = image.open(io.BytesIO(png.encode_png(px, text)))
    assert im.mode == "RGBA" and np.array_equal(np.asarray(im)[::-1], px) and im.info == text
    out = io.BytesIO()
    image.fromarray(np.ascontiguousarray(px[::-1])).save(out, "PNG", optimize=True)
    assert np.array_equal(reader.decode(out.getvalue())[0], px)


def test_rgbm_holds_every_texel_within_half_a_step_and_never_clips():
    rgb = _lightmap().astype(np.float64)
    px, text = hdr.encode(hdr.RGBM, rgb, {"radbake:units": "W/m2"})
    px, text = _round_trip(px, text)
    m_range = float(text["radbake:rgbm_range"])
    got = hdr.decode_rgbm(px, m_range)
    err = np.abs(got - rgb)
    bound = hdr.rgbm_bound(px, m_range)[..., None]
    peak = np.unravel_index(np.argmax(rgb.max(axis=-1)), rgb.shape[:2])
    print(f"RGBM M = {m_range:.6g}: max |err| {err.max():.4g} W/m2, max err/bound "
          f"{(err / np.maximum(bound, 1e-300)).max():.3f}, peak {rgb[peak].max():.6g} -> "
          f"{got[peak].max():.6g} (A = {px[peak][3]})")
    assert (err <= bound * (1 + 1e-9) + 1e-12).all()
    assert px[peak][3] == 255 and px[peak][:3].max() == 255
    assert got[peak].max() >= rgb[peak].max()           # the brightest texel is not clipped
    assert (got[:4] == 0.0).all()                       # black stays black
    # The bound is what 8 bits give: half a step of M·A/255 per channel, ≤ (max c + M/255)/510.
    assert (bound[..., 0] <= (rgb.max(axis=-1) + m_range / 255.0) / 510.0 + 1e-12).all()


def test_logluv_keeps_luminance_to_0_14_percent_over_any_range():
    rgb = _lightmap().astype(np.float64)
    rgb[10, :30] = 10.0 ** np.linspace(-15, 15, 30)[:, None]     # far beyond a lightmap's range
    px, text = hdr.encode(hdr.LOGLUV, rgb)
    px, text = _round_trip(px, text)
    assert text["radbake:encoding"] == "LogLuv32"
    got = hdr.decode_logluv(px)
    y_true = rgb @ hdr.RGB_TO_XYZ[1]
    y_got = got @ hdr.RGB_TO_XYZ[1]
    lit = y_true > 0
    rel_y = np.abs(y_got[lit] / y_true[lit] - 1.0)
    # Each channel within the decode of its code cell's corners (the cell holds the truth).
    corners = np.stack([hdr.decode_logluv(px, off) for off in itertools.product((0.0, 1.0), repeat=3)])
    bound = np.abs(corners - got).max(axis=0)
    err = np.abs(got - rgb)
    rel_err = err[lit].max(axis=-1) / rgb[lit].max(axis=-1)
    print(f"LogLuv: max relative Y error {rel_y.max():.5f} (bound {hdr.LOGLUV_LUMINANCE_BOUND:.5f}), "
          f"max channel error / peak channel {rel_err.max():.4f} (median {np.median(rel_err):.4f}), "
          f"max err/cell bound {(err[lit] / np.maximum(bound[lit], 1e-300)).max():.3f}")
    assert rel_y.max() <= hdr.LOGLUV_LUMINANCE_BOUND * (1 + 1e-6)
    assert (err <= bound * 1.001 + 1e-300).all()
    assert (got[~lit] == 0.0).all()


def test_gltf_emissive_copy_is_the_radiance_within_half_an_srgb_step():
    rgb = _lightmap().astype(np.float64)
    factor = 1.0 / np.pi                                 # radiosity -> radiance
    px, scale = gl.emissive_texture(rgb, factor)
    px, _ = _round_trip(px, {})
    got = scale * gl.srgb_decode(px / 255.0)
    err = np.abs(got - rgb * factor)
    bound = gl.radiance_bound(px, scale)
    print(f"glTF emissive: S = {scale:.6g} W/m2/sr, max |err| {err.max():.4g}, "
          f"max err/bound {(err / np.maximum(bound, 1e-300)).max():.3f}, "
          f"bound at the top {bound.max() / scale:.5f} S")
    assert abs(scale - rgb.max() * factor) < 1e-9 * scale and px.max() == 255
    assert (err <= bound * (1 + 1e-9) + 1e-12).all()
    assert np.allclose(gl.srgb_decode(gl.srgb_encode(np.linspace(0, 1, 101))), np.linspace(0, 1, 101))
