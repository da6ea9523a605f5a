"""False-colour illuminance pictures (issue 15): lux mapped to a fixed, readable scale, with
a legend that states the scale and the units, and iso-lux lines on request.  bpy-free,
numpy only (cli.py renders the lux image with radbake_core.render_preview).

Stepped (the default, as lighting reports draw it): each band [step_i, step_i+1) one colour,
the last band open above.  Logarithmic: a continuous ramp over log10(lux) between the first
non-zero and the last step.  Images are (H, W, 3) uint8 sRGB, row 0 = top.
"""
import math

import numpy as np

DEFAULT_STEPS = (0, 50, 100, 200, 300, 500, 750, 1000, 2000)
DEFAULT_STEPS_TEXT = ",".join(str(s) for s in DEFAULT_STEPS)   # as the CLI and the panel take them
# One colour per band (sRGB), dark blue for the darkest to magenta above the last step.
PALETTE = np.array([(20, 20, 120), (0, 70, 230), (0, 170, 240), (0, 190, 90), (150, 210, 0),
                    (250, 225, 0), (250, 150, 0), (225, 35, 30), (190, 0, 190)], dtype=np.uint8)
BACKGROUND = np.array((48, 48, 48), dtype=np.uint8)   # where nothing baked is seen
CONTOUR = np.array((0, 0, 0), dtype=np.uint8)

# 3 x 5 glyphs, rows top to bottom.
_GLYPHS = {
    "0": ("111", "101", "101", "101", "111"), "1": ("010", "110", "010", "010", "111"),
    "2": ("111", "001", "111", "100", "111"), "3": ("111", "001", "111", "001", "111"),
    "4": ("101", "101", "111", "001", "001"), "5": ("111", "100", "111", "001", "111"),
    "6": ("111", "100", "111", "101", "111"), "7": ("111", "001", "010", "010", "010"),
    "8": ("111", "101", "111", "101", "111"), "9": ("111", "101", "111", "001", "111"),
    "l": ("010", "010", "010", "010", "010"), "x": ("000", "101", "010", "101", "000"),
    "+": ("000", "010", "111", "010", "000"), ".": ("000", "000", "000", "000", "010"),
    "-": ("000", "000", "111", "000", "000"), " ": ("000", "000", "000", "000", "000"),
}


def parse_steps(text):
    """'0,50,100' -> (0.0, 50.0, 100.0): at least two, increasing, non-negative."""
    try:
        steps = tuple(float(s) for s in str(text).split(","))
    except ValueError:
        raise ValueError(f"lux steps must be numbers separated by commas, got {text!r}") from None
    if len(steps) < 2 or any(not math.isfinite(s) or s < 0 for s in steps) or \
            any(b <= a for a, b in zip(steps, steps[1:])):
        raise ValueError(f"lux steps must be at least two increasing values >= 0, got {text!r}")
    if len(steps) > len(PALETTE):
        raise ValueError(f"at most {len(PALETTE)} lux steps, got {len(steps)}")
    return steps


def palette(steps):
    """One colour per band of `steps`, spread over PALETTE so few bands stay distinct."""
    idx = np.round(np.linspace(0, len(PALETTE) - 1, len(steps))).astype(int)
    return PALETTE[idx]


def bands(lux, steps):
    """Band index of each value: i where steps[i] <= lux < steps[i+1] (the last band open)."""
    return np.clip(np.searchsorted(np.asarray(steps, dtype=np.float64), lux, side="right") - 1, 0, len(steps) - 1)


def log_colours(lux, steps):
    """A continuous ramp through the palette over log10(lux) from the first non-zero step."""
    lo = next(s for s in steps if s > 0)
    hi = steps[-1]
    t = (np.log10(np.maximum(lux, 1e-9)) - math.log10(lo)) / max(math.log10(hi) - math.log10(lo), 1e-9)
    x = np.clip(t, 0.0, 1.0) * (len(PALETTE) - 1)
    i = np.minimum(x.astype(int), len(PALETTE) - 2)
    f = (x - i)[..., None]
    return np.round(PALETTE[i] * (1 - f) + PALETTE[i + 1] * f).astype(np.uint8)


def colourise(lux, covered, steps=DEFAULT_STEPS, scale="stepped", contours=False):
    """(H, W) lux and coverage mask -> (H, W, 3) uint8; iso-lux lines at the band edges."""
    lux = np.asarray(lux, dtype=np.float64)
    out = np.empty(lux.shape + (3,), dtype=np.uint8)
    band = bands(lux, steps)
    out[:] = palette(steps)[band] if scale == "stepped" else log_colours(lux, steps)
    if contours:
        edge = np.zeros(lux.shape, dtype=bool)
        edge[:, :-1] |= (band[:, :-1] != band[:, 1:]) & covered[:, :-1] & covered[:, 1:]
        edge[:-1, :] |= (band[:-1, :] != band[1:, :]) & covered[:-1, :] & covered[1:, :]
        out[edge] = CONTOUR
    out[~covered] = BACKGROUND
    return out


def text_image(text, scale=3, colour=(255, 255, 255)):
    """(5 scale, 4 scale len - scale, 3) uint8 of the text on black (unknown characters blank)."""
    w = max(4 * len(text) - 1, 1)
    mask = np.zeros((5, w), dtype=bool)
    for k, ch in enumerate(text):
        for r, row in enumerate(_GLYPHS.get(ch, _GLYPHS[" "])):
            for c, bit in enumerate(row):
                mask[r, 4 * k + c] = bit == "1"
    mask = np.kron(mask, np.ones((scale, scale), dtype=bool))
    img = np.zeros(mask.shape + (3,), dtype=np.uint8)
    img[mask] = colour
    return img


def label(v):
    return str(int(v)) if float(v).is_integer() else f"{v:g}"


def legend(steps=DEFAULT_STEPS, height=None, scale="stepped", scale_px=3):
    """The legend column: 'lx' on top, then one box per band from the highest down, each
    labelled with its lower bound (the last '+'). Stepped: the boxes show the colours the
    picture uses; logarithmic: the ramp's colour at each step."""
    cols = palette(steps) if scale == "stepped" else log_colours(np.maximum(np.asarray(steps, float), 1e-9), steps)
    box_h, box_w, gap = 8 * scale_px, 8 * scale_px, 2 * scale_px
    labels = [label(s) + ("+" if i == len(steps) - 1 else "") for i, s in enumerate(steps)]
    text_w = max(text_image(t, scale_px).shape[1] for t in labels + ["lx"])
    width = gap + box_w + gap + text_w + gap
    rows = [np.zeros((gap, width, 3), np.uint8)]
    head = np.zeros((box_h, width, 3), np.uint8)
    t = text_image("lx", scale_px)
    y0 = (box_h - t.shape[0]) // 2
    head[y0:y0 + t.shape[0], gap:gap + t.shape[1]] = t
    rows.append(head)
    for i in reversed(range(len(steps))):
        row = np.zeros((box_h, width, 3), np.uint8)
        row[1:-1, gap:gap + box_w] = cols[i]
        t = text_image(labels[i], scale_px)
        y0 = (box_h - t.shape[0]) // 2
        row[y0:y0 + t.shape[0], 2 * gap + box_w:2 * gap + box_w + t.shape[1]] = t
        rows.append(row)
    img = np.concatenate(rows + [np.zeros((gap, width, 3), np.uint8)])
    if height is not None and height > img.shape[0]:
        img = np.concatenate([img, np.zeros((height - img.shape[0], width, 3), np.uint8)])
    return img


def with_legend(picture, steps=DEFAULT_STEPS, scale="stepped"):
    """The picture with the legend column at its right (the legend's top aligned)."""
    lg = legend(steps, picture.shape[0], scale)
    if lg.shape[0] > picture.shape[0]:
        pad = np.zeros((lg.shape[0] - picture.shape[0],) + picture.shape[1:], np.uint8)
        picture = np.concatenate([picture, pad])
    return np.concatenate([picture, lg], axis=1)



# The viewport's lux view (importer/lux_preview.py) maps lux to a colour with shader nodes:
# f = E / (E + c) (two Math nodes, monotone, bounded), then a Color Ramp whose stops sit at
# f of each step: constant interpolation gives exactly the stepped bands above whatever the
# steps; the log scale samples log_colours at RAMP_LOG_STOPS lux values, linearly between.
RAMP_LOG_STOPS = 31       # a Color Ramp holds at most 32 stops


def ramp_constant(steps):
    """c of f = E / (E + c): the middle of the positive steps, so the bands spread over f."""
    positive = [s for s in steps if s > 0]
    return float(np.sqrt(positive[0] * positive[-1])) if positive else 1.0


def ramp_factor(lux, c):
    lux = np.maximum(np.asarray(lux, dtype=np.float64), 0.0)
    return lux / (lux + c)


def ramp_stops(steps, scale="stepped"):
    """(c, [(position, sRGB uint8 colour)], interpolation) of the lux view's Color Ramp."""
    c = ramp_constant(steps)
    if scale == "stepped":
        pos = ramp_factor(steps, c)
        pos[0] = 0.0                       # below the first step: the first band (bands())
        return c, list(zip(pos.tolist(), palette(steps).tolist())), "CONSTANT"
    lo = next(s for s in steps if s > 0)
    lux = np.geomspace(lo, steps[-1], RAMP_LOG_STOPS)
    stops = [(0.0, log_colours(np.array([0.0]), steps)[0].tolist())]
    stops += list(zip(ramp_factor(lux, c).tolist(), log_colours(lux, steps).tolist()))
    return c, stops, "LINEAR"
