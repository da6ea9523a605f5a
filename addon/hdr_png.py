"""8-bit HDR encodings of a lightmap for engines without float textures (issue 13).  bpy-free.

The EXR stays the lightmap (Blender's preview loads it); these are extra copies, as PNG,
of the same linear values (what lightmap_quantity says: radiosity W/m² by default).  Each
PNG states its encoding, its range and the decode formula in tEXt chunks.  Both are data
textures: load them raw (no sRGB decoding, no premultiplied alpha) and decode before
filtering (or sample them with nearest filtering).

RGBM (the engines' RGB × multiplier convention, linear, no gamma): A = m = ceil(255 ·
max(c) / M) / 255 and RGB = c / (M · m), so decoding c = M · A · RGB never clips.  M is the
image's own peak (rounded up and written in the file), since a lightmap's units can be
hundreds of W/m²: a fixed M (Unity's 5 in gamma, 34.49 linear) would clip them.  Per
channel the 8-bit RGB rounds by at most half a step: |error| <= 0.5/255 · M · A.

LogLuv: Ward Larson's 32-bit LogLuv of TIFF (libtiff's LogLuv32, tif_luv.c) in the four
bytes R, G, B, A of each texel: the 32-bit word big-endian, i.e. R:G = 0 · Le (15 bits),
Le = floor(256 · (log2 Y + 64)); B = floor(410 · u'), A = floor(410 · v') (CIE 1976 u'v').
Decoding takes each code's centre (+0.5).  Y and XYZ come from linear Rec. 709 RGB (D65),
so Y is in the lightmap's own units.  Relative luminance error <= 2^(0.5/256) - 1 = 0.14 %
over 2^-64 … 2^64, and u'v' within 0.5/410 — at any brightness, no range to pick.
"""
import math

import numpy as np

NONE, RGBM, LOGLUV, BOTH = "NONE", "RGBM", "LOGLUV", "BOTH"
ENCODINGS = (RGBM, LOGLUV)
ITEMS = (
    (NONE, "No PNG", "Only the EXR lightmap"),
    (RGBM, "RGBM PNG", "Also an 8-bit RGBM PNG (c = M · A · RGB, M per file) for engines without float textures"),
    (LOGLUV, "LogLuv PNG", "Also an 8-bit LogLuv PNG (Ward's LogLuv32: log luminance, u'v') for engines without float textures"),
    (BOTH, "RGBM and LogLuv", "Both PNGs beside the EXR"),
)
CLI_NAMES = {"none": NONE, "rgbm": RGBM, "logluv": LOGLUV, "both": BOTH}
SUFFIX = {RGBM: ".rgbm.png", LOGLUV: ".logluv.png"}

# Rec. 709 / sRGB primaries, D65 white (IEC 61966-2-1); Y's row is illuminance.py's luminance.
RGB_TO_XYZ = np.array([[0.4124564, 0.3575761, 0.1804375],
                       [0.2126729, 0.7151522, 0.0721750],
                       [0.0193339, 0.1191920, 0.9503041]])
XYZ_TO_RGB = np.linalg.inv(RGB_TO_XYZ)
_UV_SCALE = 410.0                            # libtiff's UVSCALE: u', v' < 0.62 in 8 bits
_U_NEUTRAL, _V_NEUTRAL = 4.0 / 19.0, 9.0 / 19.0   # u'v' of equal-energy white, for black
_Y_MIN, _Y_MAX = 5.4136769e-20, 1.8371976e19      # 2^-64 … 2^64: Le's range

RGBM_DECODE = "c = M * (A/255) * (RGB/255), linear; M in radbake:rgbm_range"
LOGLUV_DECODE = ("Le = (R*256 + G) & 0x7fff; Y = 2^((Le + 0.5)/256 - 64) (0 where Le = 0); "
                 "u' = (B + 0.5)/410; v' = (A + 0.5)/410; x = 9u'/(6u' - 16v' + 12); "
                 "y = 4v'/(6u' - 16v' + 12); X = x/y Y; Z = (1 - x - y)/y Y; "
                 "linear Rec.709 RGB = inverse Rec.709 D65 matrix (XYZ)")


def check(choice):
    if choice not in CLI_NAMES.values():
        raise ValueError(f"unknown PNG encoding {choice!r}; choose one of {', '.join(CLI_NAMES.values())}")
    return choice


def encodings(choice):
    """The encodings a choice writes (NONE: none, BOTH: RGBM and LogLuv)."""
    check(choice)
    return ENCODINGS if choice == BOTH else () if choice == NONE else (choice,)


def _rgb(rgb):
    return np.maximum(np.nan_to_num(np.asarray(rgb, dtype=np.float64)[..., :3]), 0.0)


def rgbm_range(rgb):
    """M for this image: its peak channel, rounded up by 1e-6 so the brightest texel gets
    A = 255 unclipped even after M is written as 9 digits of text and read back."""
    peak = float(_rgb(rgb).max(initial=0.0))
    if peak <= 0.0:
        return 1.0
    return float(f"{peak * (1.0 + 1e-6):.9g}")


def encode_rgbm(rgb, m_range):
    """(H, W, 4) uint8 RGBM of linear (H, W, 3+) values at range M."""
    c = _rgb(rgb)
    m = np.clip(np.ceil(c.max(axis=-1) * 255.0 / m_range), 0.0, 255.0)
    scale = np.where(m > 0.0, m_range * m / 255.0, 1.0)[..., None]
    out = np.empty(c.shape[:-1] + (4,), np.uint8)
    out[..., :3] = np.rint(np.clip(c / scale, 0.0, 1.0) * 255.0)
    out[..., 3] = m
    return out


def decode_rgbm(px, m_range):
    px = np.asarray(px, dtype=np.float64)
    return m_range * (px[..., 3:4] / 255.0) * (px[..., :3] / 255.0)


def encode_logluv(rgb):
    """(H, W, 4) uint8 LogLuv32 of linear Rec. 709 (H, W, 3+) values."""
    xyz = _rgb(rgb) @ RGB_TO_XYZ.T
    y = xyz[..., 1]
    lit = y > _Y_MIN
    le = np.zeros(y.shape, np.int64)
    le[lit] = np.minimum(np.floor(256.0 * (np.log2(np.minimum(y[lit], _Y_MAX)) + 64.0)), 0x7FFF)
    s = xyz[..., 0] + 15.0 * y + 3.0 * xyz[..., 2]
    ok = (le > 0) & (s > 0.0)
    safe = np.where(ok, s, 1.0)
    u = np.where(ok, 4.0 * xyz[..., 0] / safe, _U_NEUTRAL)
    v = np.where(ok, 9.0 * y / safe, _V_NEUTRAL)
    out = np.empty(y.shape + (4,), np.uint8)
    out[..., 0] = le >> 8
    out[..., 1] = le & 0xFF
    out[..., 2] = np.clip(np.floor(_UV_SCALE * u), 0, 255)
    out[..., 3] = np.clip(np.floor(_UV_SCALE * v), 0, 255)
    return out


def decode_logluv(px, offsets=(0.5, 0.5, 0.5)):
    """Linear Rec. 709 RGB of LogLuv32 bytes; `offsets` picks the point inside each code's
    cell (Le, u', v'), the centre by default (the test bounds the error by the cell's corners)."""
    px = np.asarray(px, dtype=np.int64)
    le = ((px[..., 0] << 8) | px[..., 1]) & 0x7FFF
    y = np.where(le > 0, np.exp2((le + offsets[0]) / 256.0 - 64.0), 0.0)
    u = (px[..., 2] + offsets[1]) / _UV_SCALE
    v = (px[..., 3] + offsets[2]) / _UV_SCALE
    d = 6.0 * u - 16.0 * v + 12.0
    x, yy = 9.0 * u / d, 4.0 * v / d
    xyz = np.stack([x / yy * y, y, (1.0 - x - yy) / yy * y], axis=-1)
    return xyz @ XYZ_TO_RGB.T


def encode(encoding, rgb, metadata=None):
    """(pixels, tEXt dict) of one encoding of a lightmap; `metadata`: the EXR's radbake:*
    attributes (object, quantity, units), carried over so the PNG says what it holds."""
    text = {k: v for k, v in (metadata or {}).items()
            if k in ("radbake:object", "radbake:quantity", "radbake:units")}
    if encoding == RGBM:
        m_range = rgbm_range(rgb)
        text.update({"radbake:encoding": "RGBM", "radbake:rgbm_range": f"{m_range:.9g}",
                     "radbake:decode": RGBM_DECODE})
        return encode_rgbm(rgb, m_range), text
    if encoding == LOGLUV:
        text.update({"radbake:encoding": "LogLuv32", "radbake:decode": LOGLUV_DECODE})
        return encode_logluv(rgb), text
    raise ValueError(f"unknown PNG encoding {encoding!r}")


def rgbm_bound(px, m_range):
    """Largest |decoded - original| per channel the 8-bit RGB rounding allows: half a step of
    RGB/255 times M · A (the bound the tests hold each texel to)."""
    return 0.5 / 255.0 * m_range * np.asarray(px, dtype=np.float64)[..., 3] / 255.0


LOGLUV_LUMINANCE_BOUND = math.pow(2.0, 0.5 / 256.0) - 1.0   # relative, half an Le step
