"""What a texel density's few large triangles cost (issue 10): an open court of 36 large
triangles (ground, two facades, a bus) lit by a point lamp and a spot lamp's 80-face sphere,
at a texel density that gives them ~3 M elements.  Each reflected shot is a gather over every
element; the receiver hierarchy (on from 2^20 elements since 2026-12-24, before only from
2 000 triangles) gathers reflected light per 2x2 block; batched selection (on from 2^20
elements) lets one reduction over every element pick up to 16 shooters.  Measured in one run:
time to 90% shot with both off, with the hierarchy alone, and with both (Auto), and how far
the results are apart per texel.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_density.py   # ~2.5 min, llvmpipe

Writes results/density.md and density.csv.
"""
import csv
import datetime
import importlib.util
import math
import os
import platform
import sys

import numpy as np

import radbake_core as rb

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(REPO, "tests", "python"))
from scenes import box, grid  # noqa: E402

_spec = importlib.util.spec_from_file_location("sphere_lamps", os.path.join(REPO, "addon", "export", "sphere_lamps.py"))
sl = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(sl)

DENSITY = 24.0


def _wall(y, facing):
    """A 16 x 6 m facade at y, its front toward +y (facing 1) or -y (-1), 8 triangles."""
    P, T = grid(1.0, 2)
    x, z = P[:, 0] * 8.0, (P[:, 1] + 1.0) * 3.0
    Q = np.stack([x, np.full_like(x, y), z], axis=1)
    tri = T if facing < 0 else T[:, ::-1]
    return Q, tri


def court():
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    scene.add_mesh(P * np.array([8.0, 4.0, 1.0]), T, reflectance=0.3)          # ground 16 x 8 m
    for y, facing in ((4.0, -1), (-4.0, 1)):
        Q, U = _wall(y, facing)
        scene.add_mesh(Q, U, reflectance=0.6)
    B, U = box((-4.0, -1.0, 0.2), (3.0, 1.3, 3.0), inward=False)               # a bus
    scene.add_mesh(B, U, reflectance=0.5)
    scene.add_point_light((4.0, 3.0, 5.5), 400.0)
    p, t, exitance = sl.sphere_mesh((3.3, 0.0, 0.8), 0.25, (60.0, 60.0, 60.0))  # a headlight
    scene.add_mesh(p, t, reflectance=0.0, emission=exitance, tile_size=sl.TILE,
                   spot_axis=(1.0, 0.0, -0.1), spot_size=math.radians(50.0), spot_blend=0.3)
    return scene


def bake(hierarchy, batched):
    # max_tile_size as the add-on sets it at a density (bake_job.py): tiles up to 1024.
    s = rb.Settings(texels_per_metre=DENSITY, max_tile_size=1024, target_convergence=0.9, max_iterations=100000,
                    receiver_hierarchy=hierarchy, batched_selection=batched)
    result = rb.bake(court(), s)
    st = result.stats
    pages = [np.array(p[..., :3], dtype=np.float64) for p in result.pages]
    return st, pages


def main():
    rows, pages = [], {}
    cases = (("hierarchy off, a reduction per shot", False, False),
             ("hierarchy on, a reduction per shot", True, False),
             ("hierarchy and batched selection Auto (on)", None, None))
    for label, hierarchy, batched in cases:
        st, pages[label] = bake(hierarchy, batched)
        ph = st["seconds"]["gpu_phases"]
        rows.append({"case": label, "triangles": st["triangles"], "elements": st["elements"],
                     "iterations": st["iterations"], "shot": round(st["shot_fraction"], 4),
                     "coarse receivers": st["coarse_receivers"],
                     "solve s": round(st["seconds"]["solve"], 1), "gather s": round(ph["gather"], 1),
                     "select s": round(ph["select"], 1), "selections": st["selections"],
                     "mean radiosity": round(st["mean_radiosity"], 6)})
        print(rows[-1], flush=True)
    flat = {k: np.concatenate([p.ravel() for p in v]) for k, v in pages.items()}
    a = flat[cases[0][0]]
    lit = a > 0.0
    diffs = []
    for label, _, _ in cases[1:]:
        d = (flat[label] - a)[lit] / a[lit].mean()
        diffs.append(f"{label}: RMS {np.sqrt(np.mean(d * d)):.3%} of the mean, p99 |diff| "
                     f"{np.percentile(np.abs(d), 99):.3%}, max {np.abs(d).max():.2%}")
    diff = "per texel channel against the first row's result: " + "; ".join(diffs)
    t = [max(r["solve s"], 1e-9) for r in rows]
    speed = (f"the hierarchy {t[0] / t[1]:.2f}x faster than neither, batched selection on top "
             f"{t[1] / t[2]:.2f}x, both {t[0] / t[2]:.2f}x")
    info = rb.gpu_info()
    out = os.path.join(HERE, "results")
    with open(os.path.join(out, "density.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(out, "density.md"), "w") as f:
        f.write(f"# Texel density: few large triangles, millions of elements\n\n"
                f"Run {datetime.datetime.now().isoformat(timespec='seconds')} on {platform.node()} "
                f"({os.cpu_count()} CPUs), device: {info['renderer']} ({info['version']}); "
                f"{DENSITY:g} texels/m, target 90% shot.\n\n")
        f.write("| " + " | ".join(rows[0]) + " |\n|" + "---|" * len(rows[0]) + "\n")
        for r in rows:
            f.write("| " + " | ".join(str(v) for v in r.values()) + " |\n")
        f.write(f"\nTime to 90%, measured in this run: {speed}. Results {diff}.\n")
    print(f"{speed}; {diff}")


if __name__ == "__main__":
    main()
