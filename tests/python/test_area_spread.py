"""An area lamp's Spread (issue 12): the emissive mesh's radiance follows Cycles' soft-box
profile, max(tan a - tan t, 0) / (tan a - a) at angle t to its normal (a = spread / 2), which
keeps the lamp's power.  Checked against a direct numerical integral of that profile over the
lamp, and for power: a plane that catches the whole cone receives what the lamp emits."""
import math

import numpy as np
import pytest

import radbake_core as rb
from scenes import grid, locate

H, HALF, M = 1.0, 0.25, 40.0   # lamp height, half edge (a 0.5 m square), exitance W/m²


def _profile(cos_t, spread):
    a = spread / 2.0
    tan_t = np.sqrt(np.maximum(1.0 - cos_t ** 2, 0.0)) / np.maximum(cos_t, 1e-12)
    return np.where(cos_t > 0.0, np.maximum(math.tan(a) - tan_t, 0.0) / (math.tan(a) - a), 0.0)


def _exact(xy, spread, n=80):
    """E at floor points xy: ∫ (M/π) f(t) cos t cos r / d² dA over the lamp (midpoint rule;
    80² points are within 8e-5 of 200², 200 points of the floor at a time)."""
    s = (np.arange(n) + 0.5) / n * 2 * HALF - HALF
    lx, ly = np.meshgrid(s, s)
    lp = np.stack([lx.ravel(), ly.ravel()], axis=1)
    da = (2 * HALF / n) ** 2
    out = []
    for k in range(0, len(xy), 200):
        d = xy[k:k + 200, None, :] - lp[None, :, :]
        d2 = (d ** 2).sum(axis=2) + H * H
        cos = H / np.sqrt(d2)          # the same angle at lamp and floor (parallel planes)
        out.append((M / math.pi * _profile(cos, spread) * cos * cos / d2).sum(axis=1) * da)
    return np.concatenate(out)


def _bake(spread, xy):
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    plane = scene.add_mesh(P, T, reflectance=0.0)
    Q, U = grid(HALF, 1)
    scene.add_mesh(Q + [0.0, 0.0, H], U[:, ::-1], reflectance=0.0, emission=M, spread=spread, tile_size=32)
    r = rb.bake(scene, rb.Settings(tile_size=32, shoot_level=3, target_convergence=0.999))
    tri, bary = locate(P, T, xy)
    return r.sample_irradiance(plane, tri, bary)[:, 1], r


@pytest.mark.parametrize("degrees", [60.0, 120.0])
def test_spread_follows_cycles_profile(degrees):
    spread = math.radians(degrees)
    xy = np.random.default_rng(2).uniform(-1.9, 1.9, (1500, 2))
    got, r = _bake(spread, xy)
    want = _exact(xy, spread)
    lit = want > 0.1 * want.max()
    rms = float(np.sqrt(np.mean((got[lit] / want[lit] - 1.0) ** 2)))
    dark = want < 1e-6
    lambert = _exact(xy, math.pi)
    print(f"spread {degrees:.0f}: RMS {rms:.4f} over {lit.sum()} points; peak {want.max():.2f} W/m² "
          f"(Lambertian {lambert.max():.2f}); outside the cone max {got[dark].max() if dark.any() else 0:.3g}")
    assert lit.sum() > 100 and rms < 0.02
    assert want.max() > 1.2 * lambert.max()   # the narrower lobe is brighter under the lamp
    if dark.any():
        assert got[dark].max() < 0.02 * want.max()


def test_spread_keeps_the_lamps_power():
    # A 60° cone from 1 m lands within 0.93 m: the 4 m floor catches it all.
    xy = np.stack(np.meshgrid(np.linspace(-1.99, 1.99, 200), np.linspace(-1.99, 1.99, 200)), axis=2).reshape(-1, 2)
    got, r = _bake(math.radians(60.0), xy)
    caught = got.mean() * 16.0
    emitted = M * (2 * HALF) ** 2
    print(f"spread 60: floor receives {caught:.3f} W of {emitted:.3f} W emitted")
    assert caught == pytest.approx(emitted, rel=0.01)
