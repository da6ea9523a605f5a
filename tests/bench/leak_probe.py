"""A known light leak, measured (issue 13: bright dots along wall edges). Not a test: it
fails today, and is here so the fix can be measured.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/leak_probe.py

A closed room of zero-thickness walls (one inward-facing box, 4 x 4 x 3 m) under a sun;
nothing can reach its inside. Two small boxes 30 m away only make the scene (and so the
sun map's depth range) large, as an open scene's ground does. Printed: the share of interior
floor points lit above 0.1 W/m² (of 74 W/m² in the open) and a map of them: the leak is a
~10 cm band of floor along the wall the sun strikes. Measured 2026-12-21 (llvmpipe): 6.9% of
the floor points lit, up to 68 W/m² (6.1% before the four-point hard-shadow test, 7.1% while
its points could come within an eighth of a texel of the triangle's edge); with
Settings(depth_tolerance=1e-5) 1.8%; without the far boxes (a 5 m scene) 0.0%. So the depth
tolerance, a fraction of the map's depth range, lets an occluder within ~1e-3 of the range
in front of a receiver pass (10 cm in a 100 m scene); what is left at 1e-5 comes from
comparing the receiver's plane at its map texel's centre, which can lie beyond the wall's
foot, where the same plane (the floor extended outside) is in the open.
"""
import sys

import numpy as np

import radbake_core as rb

sys.path.insert(0, __file__.rsplit("/", 2)[0] + "/python")
from scenes import box, locate  # noqa: E402

LO, HI = (-2.0, -2.0, 0.0), (2.0, 2.0, 3.0)


def probe(far=True, **settings):
    scene = rb.Scene()
    P, T = box(LO, HI, 4, inward=True)
    inside = scene.add_mesh(P, T, reflectance=0.0)
    if far:
        for lo, hi in (((30, 30, 0), (31, 31, 1)), ((-30, -30, 0), (-29, -29, 1))):
            Pb, Tb = box(lo, hi, 1, inward=False)
            scene.add_mesh(Pb, Tb, reflectance=0.0)
    scene.add_directional_light((0.6, 0.3, -0.74), 100.0)
    kw = dict(tile_size=16, shoot_level=2, ambient=False, max_iterations=1)
    kw.update(settings)
    result = rb.bake(scene, rb.Settings(**kw))
    xs = np.linspace(-1.95, 1.95, 40)
    X, Y = np.meshgrid(xs, xs)
    tri, bary = locate(P, T[:len(T) // 6], np.stack([X.ravel(), Y.ravel()], 1))
    e = np.asarray(result.sample_irradiance(inside, tri, bary))[:, 0].reshape(40, 40)
    return e


if __name__ == "__main__":
    print(rb.gpu_info()["renderer"])
    for label, kw in (("default", {}), ("depth_tolerance=1e-5", dict(depth_tolerance=1e-5)),
                      ("no far boxes", dict(far=False))):
        e = probe(**kw)
        print(f"{label}: {np.mean(e > 0.1):.1%} of the interior floor lit, max {e.max():.3g} W/m²")
    for row in probe()[::-4]:
        print("".join("#" if v > 30 else ("+" if v > 0.1 else ".") for v in row))
