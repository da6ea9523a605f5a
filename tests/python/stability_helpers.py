"""Helpers for the stability suite (tests/python/test_stability.py): closed-form form
factors, stepwise solver runs that watch the residual, and small pathological meshes."""
import numpy as np

import radbake_core as rb
from scenes import grid


def polygon_ff(x, n, poly):
    """Exact unoccluded form factor from a differential area at x (normal n) to the planar
    polygon `poly` (K,3), Lambert's contour integral:
        F = 1/(2 pi) * sum_i gamma_i * n . (r_i x r_{i+1}) / |r_i x r_{i+1}|,
    r_i = poly_i - x, gamma_i the angle between r_i and r_{i+1}. The polygon must lie fully in
    front of x (no clipping at the horizon); the sign is fixed by taking the absolute value,
    since a front-facing convex polygon gives one sign for all edges."""
    x, n = np.asarray(x, float), np.asarray(n, float)
    r = np.asarray(poly, float) - x
    total = 0.0
    for i in range(len(r)):
        a, b = r[i], r[(i + 1) % len(r)]
        c = np.cross(a, b)
        cn = np.linalg.norm(c)
        if cn == 0.0:
            continue
        gamma = np.arctan2(cn, np.dot(a, b))
        total += gamma * np.dot(n, c) / cn
    return abs(total) / (2 * np.pi)


def rect(x0, x1, y0, y1, z):
    return np.array([[x0, y0, z], [x1, y0, z], [x1, y1, z], [x0, y1, z]], float)


def rel_rms(got, want):
    return float(np.sqrt(np.mean(((np.asarray(got) - want) / want) ** 2)))


def run_stepwise(scene, settings, chunk, max_chunks):
    """Run a Solver in `chunk`-iteration steps, recording progress['convergence'] after
    each step (the shot fraction: 1 - unshot/emitted). Returns (result, convergences)."""
    solver = rb.Solver(scene, settings)
    conv = [solver.progress["convergence"]]
    for _ in range(max_chunks):
        more = solver.step(chunk)
        conv.append(solver.progress["convergence"])
        if not more:
            break
    if not solver.done:
        solver.cancel()
        assert solver.wait(60.0)
    return solver.result(), conv


def assert_residual_never_increases(conv, eps=1e-6):
    """The unshot power (residual) may only fall: convergence = 1 - unshot/emitted is
    non-decreasing. eps: float32 reduction noise of the unshot sum (relative)."""
    c = np.asarray(conv, float)
    assert np.all(np.isfinite(c)), c
    drops = np.diff(c)
    assert drops.min() >= -eps, f"residual increased: convergence went {c.tolist()}"


def assert_energy_not_gained(stats, tol=1e-3):
    """absorbed + unshot <= emitted * (1 + tol): nothing may create power. tol: float32
    sums over ~1e4 elements."""
    s = stats
    for k in ("emitted_power", "unshot_power", "absorbed_power", "arrived_power"):
        assert np.isfinite(s[k]), (k, s[k])
        assert s[k] >= 0, (k, s[k])
    assert s["absorbed_power"] + s["unshot_power"] <= s["emitted_power"] * (1 + tol), s


def energy_balance(stats):
    return (stats["absorbed_power"] + stats["unshot_power"]) / stats["emitted_power"]


def random_points(rng, tri_count, k):
    tri = rng.integers(0, tri_count, k)
    bary = rng.dirichlet((2, 2, 2), k)[:, 1:]
    return tri, bary


def pathological_cube(half=1.0):
    """A closed cube [-half, half]^3 with inward normals whose faces are triangulated badly:
    -Z: T-junctions (a vertex in the middle of a neighbour's edge); +Z: slivers of aspect
    ~1e4 next to ordinary triangles; -Y: zero-area (collinear, repeated-index) and
    near-degenerate (area ~1e-12 of the face) triangles added on top of a clean split;
    +Y, -X, +X: clean two-triangle quads. Returns (positions, triangles, face_of_triangle)."""
    h = half
    P, T, face = [], [], []

    def add(vs, tris, f):
        base = len(P)
        P.extend(vs)
        for t in tris:
            T.append([base + i for i in t])
            face.append(f)

    # -Z (floor, normal +Z): quad split at x = 0 into two halves; the right half is split
    # once more at y = 0, so (0, 0) is a T-junction on the left half's long edge.
    add([(-h, -h, -h), (0, -h, -h), (0, h, -h), (-h, h, -h), (h, -h, -h), (h, h, -h),
         (0, 0, -h), (h, 0, -h)],
        [(0, 1, 2), (0, 2, 3), (1, 4, 7), (1, 7, 6), (6, 7, 5), (6, 5, 2)], 0)
    # +Z (ceiling, normal -Z): slivers 2h long and 2h*1e-4 wide along y = 0.
    w = 2 * h * 1e-4
    add([(-h, -h, h), (h, -h, h), (h, 0, h), (-h, 0, h), (h, w, h), (-h, w, h), (h, h, h),
         (-h, h, h)],
        [(0, 2, 1), (0, 3, 2), (3, 4, 2), (3, 5, 4), (5, 6, 4), (5, 7, 6)], 1)
    # -Y (normal +Y): clean split plus degenerate extras.
    eps = 2 * h * 1e-6
    add([(-h, -h, -h), (h, -h, -h), (h, -h, h), (-h, -h, h), (0, -h, 0), (eps, -h, 0),
         (0, -h, eps)],
        [(0, 2, 1), (0, 3, 2), (0, 4, 2), (4, 4, 1), (4, 6, 5)], 2)
    # +Y, -X, +X: plain quads, wound so the normal points into the cube.
    add([(-h, h, -h), (h, h, -h), (h, h, h), (-h, h, h)], [(0, 1, 2), (0, 2, 3)], 3)
    add([(-h, -h, -h), (-h, h, -h), (-h, h, h), (-h, -h, h)], [(0, 1, 2), (0, 2, 3)], 4)
    add([(h, -h, -h), (h, h, -h), (h, h, h), (h, -h, h)], [(0, 2, 1), (0, 3, 2)], 5)
    return np.array(P, float), np.array(T, np.int64), np.array(face)


def cube_edge_distance(P, T, tri, bary, half=1.0):
    """Distance from points (triangle ids + barycentrics (u, v)) on the faces of the cube
    [-half, half]^3 to the nearest cube edge (where two walls meet: the contact edges where
    the disc approximation is least accurate)."""
    tri = np.asarray(tri)
    bary = np.asarray(bary, float)
    p0, p1, p2 = P[T[tri, 0]], P[T[tri, 1]], P[T[tri, 2]]
    x = p0 + bary[:, :1] * (p1 - p0) + bary[:, 1:2] * (p2 - p0)
    a = np.sort(np.abs(x), axis=1)      # the largest |coordinate| is the face's own axis
    return half - a[:, 1]


def bad_inputs():
    """(argument name, call(scene)) pairs: every call must raise ValueError naming it."""
    P, T = grid(1.0, 1)
    nan_p = P.copy(); nan_p[1, 2] = np.nan
    inf_p = P.copy(); inf_p[0, 0] = np.inf
    huge_p = P.copy(); huge_p[2, 1] = 1e300   # finite in double, inf in float32
    nrm = np.tile([0.0, 0.0, 1.0], (len(P), 1)); nrm[0] = np.nan
    yield "positions", lambda s: s.add_mesh(nan_p, T)
    yield "positions", lambda s: s.add_mesh(inf_p, T)
    yield "positions", lambda s: s.add_mesh(huge_p, T)
    yield "triangles", lambda s: s.add_mesh(P, T - 5)
    yield "reflectance", lambda s: s.add_mesh(P, T, reflectance=np.nan)
    yield "reflectance", lambda s: s.add_mesh(P, T, reflectance=(0.5, -0.1, 0.5))
    yield "reflectance", lambda s: s.add_mesh(P, T, reflectance=1.5)
    yield "emission", lambda s: s.add_mesh(P, T, emission=np.inf)
    yield "emission", lambda s: s.add_mesh(P, T, emission=(1.0, np.nan, 1.0))
    yield "emission", lambda s: s.add_mesh(P, T, emission=1e300)
    yield "normals", lambda s: s.add_mesh(P, T, normals=nrm)
    yield "position", lambda s: s.add_point_light((0, np.nan, 1), 1.0)
    yield "intensity", lambda s: s.add_point_light((0, 0, 1), np.inf)
    yield "intensity", lambda s: s.add_point_light((0, 0, 1), -1.0)
    yield "direction", lambda s: s.add_spot_light((0, 0, 1), (0, 0, 0), 1.0, 1.0, 0.1)
    yield "spot_size", lambda s: s.add_spot_light((0, 0, 1), (0, 0, -1), 1.0, np.nan, 0.1)
    yield "spot_size", lambda s: s.add_spot_light((0, 0, 1), (0, 0, -1), 1.0, -1.0, 0.1)
    yield "spot_blend", lambda s: s.add_spot_light((0, 0, 1), (0, 0, -1), 1.0, 1.0, 2.0)
    yield "direction", lambda s: s.add_directional_light((np.nan, 0, -1), (1, 1, 1))
    yield "irradiance", lambda s: s.add_directional_light((0, 0, -1), (1, np.inf, 1))
    yield "irradiance", lambda s: s.add_directional_light((0, 0, -1), (1, -1, 1))


def demo_room_error():
    """The demo room (faces split 2) and a function giving a Result's RMS relative error of
    luminance at 300 random room points against the 6x6 CPU reference, where the reference
    is above 5% of its maximum (the speed levers' tests: same answer, fewer shots)."""
    import scenes
    scene, ids = scenes.demo_room(rb, 2)
    tri, bary = random_points(np.random.default_rng(7), 48, 300)
    lum = np.array([0.3, 0.59, 0.11])
    truth = rb.reference_solve(scene, subdivisions=6, source_samples=4).sample(ids["room"], tri, bary) @ lum
    lit = truth > 0.05 * truth.max()

    def rms(result):
        got = result.sample(ids["room"], tri, bary) @ lum
        return float(np.sqrt(np.mean((got[lit] / truth[lit] - 1.0) ** 2)))
    return scene, rms


def all_pages(result):
    """Every radiosity page of a Result, flattened into one array."""
    return np.concatenate([p.ravel() for p in result.pages])


def sliver_cube(strips, half=1.0):
    """The cube [-half, half]^3 with every face cut into `strips` strips along one side, two
    triangles each (aspect ~strips): long slivers along every edge. Normals inward."""
    lo, d = np.full(3, -half), 2.0 * half
    X, Y, Z = np.array([d, 0, 0]), np.array([0, d, 0]), np.array([0, 0, d])
    P, T = [], []
    for o, u, v in ((lo, X, Y), (lo + Z, Y, X), (lo, Z, X), (lo + Y, X, Z), (lo, Y, Z), (lo + X, Z, Y)):
        base = len(P)
        for j in range(strips + 1):
            P += [o + v * j / strips, o + u + v * j / strips]
        for j in range(strips):
            a = base + 2 * j
            T += [[a, a + 1, a + 3], [a, a + 3, a + 2]]
    return np.array(P), np.array(T, np.int64)
