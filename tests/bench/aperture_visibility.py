"""How wrong is one visibility point for a cluster that lights a room through its windows?
(issue 10, the open scene's converged ceiling excess). Not a test; numpy only, ~1 min.

    /usr/bin/python3 tests/bench/aperture_visibility.py

Geometry of tests/python/open_house.py: ground cells in front of the house's south wall (0.2 m thick,
three windows, sill 0.9 m, head 2.2 m), the ceiling 3 m up. For each cell, the power its
uniform radiosity (B = 1) sends onto the ceiling through the windows, by Monte Carlo over
cell and ceiling points with exact visibility, against what a cluster shot computes:
- one point: the form factor and visibility from the cell's centre (one disc);
- sub-discs: the 4 x 4 cells' form factors, the centre's visibility (RadBake's near field);
- 2 x 2 points: four visibility points, each with its quarter's sub-discs;
- per sub-disc: each of the 16 cells with its own visibility.
And the one-point estimate for the same ground split into smaller cells.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "python"))
import open_house as osc  # noqa: E402  (tests/python/open_house.py)

RNG = np.random.default_rng(1)
H = osc.HOUSE[2]
CEILING_AREA = osc.HOUSE[0] * osc.HOUSE[1]


def visible(g, c):
    """(N, M): does the segment from ground point g to ceiling point c pass a south window?"""
    ok = np.ones((len(g), len(c)), bool)
    for yw in (-osc.WALL, 0.0):                       # both faces of the wall
        t = (yw - g[:, None, 1]) / (c[None, :, 1] - g[:, None, 1])
        x = g[:, None, 0] + t * (c[None, :, 0] - g[:, None, 0])
        z = g[:, None, 2] + t * (c[None, :, 2] - g[:, None, 2])
        in_window = np.zeros_like(ok)
        for a, b in osc.SOUTH_WINDOWS:
            in_window |= (x > a) & (x < b)
        ok &= in_window & (z > osc.SILL) & (z < osc.HEAD)
    return ok


def point_ff(g, c):
    """(N, M) differential form-factor kernel cos cos / (π r²) between facing planes."""
    d = c[None, :, :] - g[:, None, :]
    r2 = (d ** 2).sum(-1)
    cos = d[..., 2] / np.sqrt(r2)
    return cos * cos / (np.pi * r2)


def ceiling_points(n=6000):
    return np.stack([RNG.uniform(0, osc.HOUSE[0], n), RNG.uniform(0, osc.HOUSE[1], n), np.full(n, H)], 1)


def cell_power(x0, x1, y0, y1, ceiling, samples=2000):
    """Exact (Monte Carlo) power onto the ceiling, and the four cluster-shot estimates."""
    area = (x1 - x0) * (y1 - y0)
    per_ceiling = CEILING_AREA / len(ceiling)
    g = np.stack([RNG.uniform(x0, x1, samples), RNG.uniform(y0, y1, samples), np.zeros(samples)], 1)
    exact = sum((point_ff(g[k:k + 500], ceiling) * visible(g[k:k + 500], ceiling)).sum()
                for k in range(0, samples, 500)) / samples * per_ceiling * area
    centre = np.array([[(x0 + x1) / 2, (y0 + y1) / 2, 0.0]])
    bx = x0 + (np.arange(4) + 0.5) * (x1 - x0) / 4
    by = y0 + (np.arange(4) + 0.5) * (y1 - y0) / 4
    bins = np.array([[a, b, 0.0] for a in bx for b in by])
    vis_c = visible(centre, ceiling)[0]
    one = (point_ff(centre, ceiling)[0] * vis_c).sum() * per_ceiling * area
    sub = (point_ff(bins, ceiling).mean(0) * vis_c).sum() * per_ceiling * area
    quad = 0.0
    for qx in range(2):
        for qy in range(2):
            idx = [i * 4 + j for i in range(2 * qx, 2 * qx + 2) for j in range(2 * qy, 2 * qy + 2)]
            vis_q = visible(bins[idx].mean(0, keepdims=True), ceiling)[0]
            quad += (point_ff(bins[idx], ceiling).sum(0) * vis_q).sum()
    quad *= per_ceiling * area / 16
    per_bin = (point_ff(bins, ceiling) * visible(bins, ceiling)).mean(0).sum() * per_ceiling * area
    return exact, one, sub, quad, per_bin


def main():
    ceiling = ceiling_points()
    print("5 m ground cells (the default grid) against the exact power onto the ceiling:")
    print("cell x, y (m)           one point  sub-discs  2x2 points  per sub-disc")
    for cell in ((0, 5, -5, -0.2), (5, 10, -5, -0.2), (0, 5, -10, -5)):
        exact, *est = cell_power(*cell, ceiling)
        print(f"{cell[0]:3}..{cell[1]:3}, {cell[2]:5}..{cell[3]:5}   " + "  ".join(f"{e / exact:9.3f}" for e in est))
    print("The ground x 0..10, y -5..-0.2 as n x 2n cells, one visibility point each:")
    for n in (1, 2, 4):
        xs, ys = np.linspace(0, 10, 2 * n + 1), np.linspace(-5, -0.2, n + 1)
        tot = np.zeros(5)
        for i in range(2 * n):
            for j in range(n):
                tot += np.array(cell_power(xs[i], xs[i + 1], ys[j], ys[j + 1], ceiling, samples=1000))
        print(f"  {5 / n:.2f} m cells: one point {tot[1] / tot[0]:.3f}, sub-discs {tot[2] / tot[0]:.3f}")


if __name__ == "__main__":
    main()
