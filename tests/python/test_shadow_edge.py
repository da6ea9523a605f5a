"""A hard shadow's edge (issue 13): a point lamp 1 m over a floor, a thin square occluder
turned 20° to the texel grid half way down. The shadow's edge is the occluder's outline
projected from the lamp (twice its size, exactly). Along one edge (corners left out), the
50% contour of irradiance / unshadowed irradiance is found per row and compared with that
line: its mean offset (edge position) and its wander about the best straight line (edge
roughness), both in receiver texels. Visibility tested once at each texel centre gives a
per-texel staircase whose 50% contour wanders by up to half a texel; tested at several
points of each texel's footprint it is the texel's lit share, whose contour is straight."""
import math

import numpy as np
import pytest

import radbake_core as rb
from scenes import box, grid, locate

H = 1.0            # lamp height
ZO = 0.5           # occluder height: the shadow is the outline scaled by H / (H - ZO) = 2
HALF = 0.2         # occluder half size
TURN = math.radians(20.0)
TILE = 16


def _occluder():
    P, T = box((-HALF, -HALF, ZO - 0.01), (HALF, HALF, ZO + 0.01), 1, inward=False)
    c, s = math.cos(TURN), math.sin(TURN)
    P = P @ np.array([[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]])
    return P, T


def _edge_profile(levels, neighbours=True):
    scene = rb.Scene()
    P, T = grid(1.5, 6)
    floor = scene.add_mesh(P, T, reflectance=0.0)
    Po, To = _occluder()
    scene.add_mesh(Po, To, reflectance=0.0)
    scene.add_point_light((0.0, 0.0, H), 1.0)
    result = rb.bake(scene, rb.Settings(tile_size=TILE, shoot_level=2, ambient=False, max_iterations=1,
                                        subdivision_levels=levels))
    # The shadow's edge at x' = +2·HALF (x' along the turned occluder's axis), rows along y'.
    c, s = math.cos(TURN), math.sin(TURN)
    e = HALF * H / (H - (ZO + 0.01))     # the occluder's top face's edge, seen from the lamp
    across = np.linspace(e - 0.12, e + 0.12, 241)         # 1 mm steps
    rows = np.linspace(-0.7 * e, 0.7 * e, 57)
    xp, yp = np.meshgrid(across, rows)
    xy = np.stack([xp.ravel() * c - yp.ravel() * s, xp.ravel() * s + yp.ravel() * c], axis=1)
    tri, bary = locate(P, T, xy)
    got = np.asarray(result.sample_irradiance(floor, tri, bary, seamless=True))[:, 0]
    r = np.sqrt(np.sum(xy ** 2, axis=1) + H * H)
    ratio = (got / (H / r ** 3)).reshape(len(rows), len(across))
    contour = []
    for row in ratio:
        k = np.nonzero((row[:-1] < 0.5) & (row[1:] >= 0.5))[0]
        if len(k) != 1:
            contour.append(np.nan)     # the row crosses 50% more than once: a ragged edge
            continue
        k = k[0]
        contour.append(across[k] + (0.5 - row[k]) / (row[k + 1] - row[k]) * (across[1] - across[0]))
    contour = np.array(contour)
    texel = 0.5 / TILE                 # a floor triangle's legs are 0.5 m over TILE texels
    ok = np.isfinite(contour)
    fit = np.polyval(np.polyfit(rows[ok], contour[ok], 1), rows[ok])
    offset = float(np.mean(contour[ok] - e)) / texel
    rough = float(np.sqrt(np.mean((contour[ok] - fit) ** 2))) / texel
    worst = float(np.max(np.abs(contour[ok] - fit))) / texel
    lit, dark = ratio[:, -1].mean(), ratio[:, 0].mean()
    return offset, rough, worst, int(np.count_nonzero(~ok)), lit, dark


@pytest.mark.parametrize("levels", [0, 1])
def test_hard_shadow_edge_is_straight_and_in_place(levels):
    offset, rough, worst, ragged, lit, dark = _edge_profile(levels)
    print(f"levels {levels}: offset {offset:+.3f} texel, roughness RMS {rough:.3f} max {worst:.3f} "
          f"texel, {ragged} rows crossing 50% more than once; lit {lit:.4f} dark {dark:.4f}")
    assert lit > 0.99 and dark < 0.01          # full light and umbra on either side
    assert ragged == 0
    # Measured (llvmpipe, map 512): levels 0 RMS 0.121, worst 0.244, offset -0.014 texel;
    # levels 1 0.102 / 0.222 / -0.036. With one visibility test per texel: 0.419 / 0.887 and
    # 0.244 / 0.338. What is left is the bilinear reconstruction of box-filtered texels (up to
    # ~1/4 texel where the edge crosses a texel off centre); a 4x finer map changes it by 0.02.
    assert rough < 0.15 and worst < 0.35
    assert abs(offset) < 0.1
