"""Soft shadows of an area light (issue 10): a 1 m² lamp 3 m over a floor, a 0.6 m box on the
floor. The truth is a Monte Carlo integral over the lamp with an exact ray-box test (numpy,
fixed seed, 40 000 lamp points). The 8-neighbour visibility test (paper Fig. 3) must not
reach across a shadow edge: it used to accept a receiver whenever a neighbouring map texel
saw its plane, which moved every block's shadow edge one map texel toward the dark side
and made this penumbra 44-46% RMS wrong, 12% too bright on average and leaking 3.5% of full
light into the umbra, at every receiver resolution (the scaling bench's room: +3.4% on
average, +8% on its floor, converged)."""
import numpy as np
import pytest

import radbake_core as rb
from scenes import box, grid, locate

M = 60.0                      # lamp exitance, W/m²
BOX = (np.array([0.6, 0.6, 0.0]), np.array([1.2, 1.2, 0.72]))
LAMP_Z = 2.999


def _truth(points, samples=40000):
    rng = np.random.default_rng(0)
    lamp = np.column_stack([rng.uniform(-0.5, 0.5, samples), rng.uniform(-0.5, 0.5, samples),
                            np.full(samples, LAMP_Z)])
    lo, hi = BOX
    out = []
    for x, y in points:
        p = np.array([x, y, 0.0])
        d = lamp - p
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (lo - p) / d, (hi - p) / d
        tmin = np.nanmax(np.minimum(t1, t2), axis=1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=1)
        seen = ~((tmax >= np.maximum(tmin, 1e-6)) & (tmin < 1.0))
        r2 = np.sum(d * d, axis=1)
        cos2 = d[:, 2] ** 2 / r2  # cos at the floor = cos at the lamp (parallel planes)
        out.append(M * np.mean(seen * cos2 / (np.pi * r2)))  # lamp area 1 m²
    return np.array(out)


@pytest.mark.parametrize("tile", [16, 32])
def test_area_light_penumbra_behind_a_box(tile):
    scene = rb.Scene()
    P, T = grid(3.0, 10)
    floor = scene.add_mesh(P, T, reflectance=0.0)
    Pb, Tb = box(tuple(BOX[0]), tuple(BOX[1]), 1, inward=False)
    scene.add_mesh(Pb, Tb, reflectance=0.0)
    Pe, Te = grid(0.5, 1, z=LAMP_Z, down=True)
    scene.add_mesh(Pe, Te, reflectance=0.0, emission=M)
    result = rb.bake(scene, rb.Settings(tile_size=tile, shoot_level=3, ambient=False, max_iterations=2))
    # The shadow behind the box (from the lamp at the centre, the box's far side is y = 1.2):
    # umbra, penumbra and light, 5 cm and more from the box (a contact region is a texel's).
    pts = np.array([(x, y) for x in np.linspace(0.64, 1.16, 6) for y in np.linspace(1.25, 2.3, 15)])
    tri, bary = locate(P, T, pts)
    got = result.sample_irradiance(floor, tri, bary)[:, 0]
    want = _truth(pts)
    assert want.min() < 0.05 * want.max() and want.max() > 1.0  # umbra and full light both sampled
    err = got - want
    lit = want > 0.2 * want.max()
    rel = err[lit] / want[lit]
    # Texels of 3.75 (tile 16) and 1.9 cm (tile 32) across a penumbra ~20 cm wide: the texel
    # interpolation error, not a bias. Measured: RMS 7.9% / 3.3%, mean +1.3% / +0.6%, leak
    # 0.1% / -0.1%; before the fix 45.5% / 43.7%, +11.5% / +11.6%, 3.7% / 3.4%.
    limit = {16: 0.12, 32: 0.06}[tile]
    assert np.sqrt(np.mean(rel ** 2)) < limit, np.sqrt(np.mean(rel ** 2))
    assert abs(rel.mean()) < limit / 2, rel.mean()
    # In the dark part, light must not leak in: the absolute error against full light.
    dark = want < 0.2 * want.max()
    assert np.mean(err[dark]) / want.max() < 0.02, np.mean(err[dark]) / want.max()
