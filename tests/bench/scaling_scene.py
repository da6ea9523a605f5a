"""Scene family and ground truth of bench_scaling.py (not a test).

scenes.box_grid_room(split): the same closed room with 16 boxes for every split, so one CPU
reference (room split 10, box split 2, 4x4 elements per triangle: 31.5 k elements, 833 s on
2 cores; against 3x3 it differs by 0.68% RMS, bias -0.08%; 3x3 against split 10 / box
split 1 / 2x2: 1.5%) serves every tessellation.
Sample points: on the room's six faces, at least EDGE m from every edge where the lighting
is discontinuous (room corners, box footprints on the floor, the lamp's outline on the
ceiling): there the error is the texel size's, whatever the solver does, and it would
hide the solver's convergence that this bench measures.
"""
import os
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import scenes  # noqa: E402  (tests/python/scenes.py)

LUM = np.array([0.3, 0.59, 0.11])
EDGE = 0.15
ROOM = ((-3, -3, 0), (3, 3, 3))
REFERENCE = dict(split=10, box_split=2, subdivisions=4, source_samples=4)


def _world(face, s, t):
    lo, hi = np.array(ROOM[0], float), np.array(ROOM[1], float)
    d = hi - lo
    X, Y, Z = np.array([d[0], 0, 0]), np.array([0, d[1], 0]), np.array([0, 0, d[2]])
    o, u, v = [(lo, X, Y), (lo + Z, Y, X), (lo, Z, X), (lo + Y, X, Z), (lo, Y, Z), (lo + X, Z, Y)][face]
    return o + u * s + v * t, np.linalg.norm(u), np.linalg.norm(v)


def _keep(face, p):
    if face == 0:  # floor: away from every box footprint
        for c in scenes.BOX_GRID_CELLS:
            for r in scenes.BOX_GRID_CELLS:
                x0, y0 = -3 + 0.6 * c, -3 + 0.6 * r
                if x0 - EDGE < p[0] < x0 + 0.6 + EDGE and y0 - EDGE < p[1] < y0 + 0.6 + EDGE:
                    return False
    if face == 1 and abs(p[0]) < 0.5 + EDGE and abs(p[1]) < 0.5 + EDGE:
        return False  # ceiling: away from the lamp's outline (the lamp hangs 1 mm under it)
    return True


def sample_points(count=400, seed=7):
    """(face, s, t) rows: uniform on the room's faces, EDGE m from their edges and from
    box footprints and the lamp."""
    rng = np.random.default_rng(seed)
    rows = []
    while len(rows) < count:
        f = int(rng.integers(0, 6))
        s, t = rng.uniform(0, 1, 2)
        p, lu, lv = _world(f, s, t)
        if min(s, 1 - s) * lu < EDGE or min(t, 1 - t) * lv < EDGE or not _keep(f, p):
            continue
        rows.append((f, s, t))
    return np.array(rows)


def locate(split, st):
    return scenes.box_face_points(ROOM[0], ROOM[1], split, st)


def lit_truth(rb):
    """The sample points, the reference luminance there (cached in results/) and which of them
    are lit (above 5% of its peak: the points the benches' errors are taken over)."""
    st = sample_points()
    truth, _ = reference_truth(rb, st, os.path.join(HERE, "results", "scaling_reference.npz"))
    return st, truth, truth > 0.05 * truth.max()


def reference_truth(rb, st, cache):
    """Luminance of the CPU reference at the sample points, cached in `cache` (.npz)."""
    settings = np.array([REFERENCE[k] for k in ("split", "box_split", "subdivisions", "source_samples")])
    if os.path.exists(cache):
        z = np.load(cache)
        same = "settings" in z and np.array_equal(z["settings"], settings)
        if same and z["st"].shape == st.shape and np.allclose(z["st"], st):
            return z["truth"], float(z["seconds"])
    t0 = time.perf_counter()
    m = scenes.box_grid_room(REFERENCE["split"], REFERENCE["box_split"])
    ref = rb.reference_solve(scenes.add_meshes(rb, m), subdivisions=REFERENCE["subdivisions"],
                             source_samples=REFERENCE["source_samples"])
    tri, bary = locate(REFERENCE["split"], st)
    truth = ref.sample(0, tri, bary) @ LUM
    seconds = time.perf_counter() - t0
    np.savez(cache, st=st, truth=truth, seconds=seconds, settings=settings)
    return truth, seconds
