"""Stability suite (issue 6): hard inputs for the GPU solver.

Every case checks (1) finite output, (2) no energy gained (a bound the scene permits),
(3) the residual (unshot power) never increasing while the solver is stepped, and (4) the
answer against a closed form or the CPU double-precision reference solver, with the
tolerance and its reason next to each assert. Runs on whatever EGL device the machine has
(Mesa llvmpipe on CI); never skipped. Runtime: keep the whole file well under 90 s.
"""
import math

import numpy as np
import pytest

import radbake_core as rb
from scenes import box, grid, locate
from stability_helpers import (assert_energy_not_gained, assert_residual_never_increases,
                               cube_edge_distance, energy_balance, pathological_cube, polygon_ff, random_points,
                               rect, rel_rms, run_stepwise, bad_inputs, sliver_cube)

UP, DOWN = (0.0, 0.0, 1.0), (0.0, 0.0, -1.0)


def emitter_over_receiver(scene, s, z0=0.0, m=100.0, rho=0.5, n=12, x0=0.0):
    """Receiver grid(3s, n) at height z0 facing +Z, emitter [-s/2, s/2]^2 at z0 + s facing
    down, exitance m: the parallel-plates case of test_core_physics scaled by s (metres)."""
    P, T = grid(3.0 * s, n, z=z0, center=(x0, 0.0))
    rid = scene.add_mesh(P, T, reflectance=rho)
    Pe, Te = grid(0.5 * s, 1, z=z0 + s, down=True, center=(x0, 0.0))
    scene.add_mesh(Pe, Te, reflectance=0.0, emission=m)
    return rid, P, T


def parallel_expected(xy, s, z0, m, rho, x0=0.0):
    poly = rect(x0 - 0.5 * s, x0 + 0.5 * s, -0.5 * s, 0.5 * s, z0 + s)
    return np.array([rho * m * polygon_ff((x, y, z0), UP, poly) for x, y in xy])


# ---------------------------------------------------------------------------------------
# High reflectance: slow convergence, float accumulation over thousands of iterations.
# ---------------------------------------------------------------------------------------

def test_closed_cube_conserves_energy():
    """Closed cube furnace, rho = 0.5: after the solve, every watt emitted is absorbed or
    still unshot. The disc approximation (eq. 2) alone loses ~3% of each shot at this
    element size (its form factors from a receiver point sum to 0.968-0.978 over a closed
    cube of 54-216 elements: computed in closed form), so the balance must be within 5%."""
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 1)
    mid = scene.add_mesh(P, T, reflectance=0.5, emission=1.0)
    result, conv = run_stepwise(scene, rb.Settings(tile_size=8, target_convergence=0.999,
                                                   max_iterations=2000), 100, 20)
    assert_residual_never_increases(conv)
    s = result.stats
    assert_energy_not_gained(s)
    balance = energy_balance(s)
    pts = random_points(np.random.default_rng(5), len(T), 100)
    got = result.sample(mid, *pts)
    far = cube_edge_distance(P, T, *pts) > 0.5
    print(f"closed cube rho 0.5: balance {balance:.4f}, B mean {got.mean():.4f}, max "
          f"{got.max():.4f} (want 2); max over atlas texels {max(p[..., 0].max() for p in result.pages):.4f}")
    assert np.all(np.isfinite(got))
    # B <= E/(1-rho) pointwise. Away from the cube's edges (> 0.5 m, ~1.5 elements at
    # tile 8) 0.5% slack (float32; measured max 1.965 there). Within 0.5 m of an edge, where
    # two walls touch, eq. 2's cos_i cos_j A/(pi d^2 + A) over-estimates near, oblique
    # element pairs: 15% slack there (measured up to +6% at sampled points 0.05-0.25 m from
    # an edge, +10.6% at the hottest atlas texel).
    assert np.all(got[far] <= 2.0 * 1.005)
    assert np.all(got <= 2.0 * 1.15)
    assert balance > 0.95  # disc approximation loses <= ~3% of each shot (see docstring)
    assert abs(got.mean() / 2.0 - 1) < 0.05  # B = E/(1-rho) within the same 5%


@pytest.mark.parametrize("rho", [0.99, 0.999])
def test_high_reflectance_furnace_with_ambient(rho):
    """Closed cube, every face emits E = 1 and reflects rho: B = E/(1-rho) = 100 or 1000.
    With ambient=True the displayed estimate B + rho * ambient (eq. 4-6) is exact at
    iteration 0 for a furnace and must stay right while the solver runs thousands of float32
    iterations. The residual falls by only (1-rho) of each shot here, so this is the slow
    case; time_limit_s bounds the runtime. Tolerance 5% (0.99) / 10% (0.999): an estimate
    that stays within these needs form factors that sum to 1 within ~5e-4 / 1e-4, since a
    deficit d in their sum moves the converged B to E/(1 - rho(1-d))."""
    want = 1.0 / (1.0 - rho)
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 1)
    mid = scene.add_mesh(P, T, reflectance=rho, emission=1.0)
    settings = rb.Settings(tile_size=8, target_convergence=0.9999, max_iterations=3000,
                           time_limit_s=8.0, ambient=True)
    pts = random_points(np.random.default_rng(6), len(T), 60)
    result, conv = run_stepwise(scene, settings, 500, 6)
    s = result.stats
    got = result.sample(mid, *pts)
    err = float(np.max(np.abs(got / want - 1)))
    # The estimate along the way (Solver.result() runs to the end, so separate bakes stopped
    # after N iterations): it starts exact (ambient = E/(1-rho) at iteration 0) and must stay.
    trajectory = {}
    for n in (1, 10, 100):
        early = rb.bake(scene, rb.Settings(tile_size=8, max_iterations=n, ambient=True))
        v = early.sample(mid, *pts)
        assert np.all(np.isfinite(v))
        trajectory[n] = float(np.max(np.abs(v / want - 1)))
    print("estimate max rel err after N iterations: " + ", ".join(
        f"{n}: {100 * e:.2f}%" for n, e in trajectory.items()))
    print(f"furnace rho {rho}: {s['iterations']} iterations, B mean {got.mean():.4g} "
          f"(want {want:.4g}), max rel err {100 * err:.2f}%, balance {energy_balance(s):.4f}, "
          f"conv {conv}")
    assert np.all(np.isfinite(got))
    assert_residual_never_increases(conv)
    assert_energy_not_gained(s)
    assert np.all(got <= want * 1.02)  # no energy gained: B <= E/(1-rho), slack as rho=0.5 case
    # Effective form-factor sum f from the converged mean: B = E/(1 - rho f).
    f_eff = (1 - 1 / got.mean()) / rho
    tol = 0.05 if rho == 0.99 else 0.10  # see docstring
    for n, e in trajectory.items():
        assert e < tol, f"after {n} iterations the estimate is off by {100 * e:.1f}%"
    assert err < tol, f"effective form-factor sum {f_eff:.4f}"


def test_high_reflectance_room_float_vs_double_reference():
    """Closed room rho = 0.99 lit by a panel hanging 1 cm below the ceiling (its black back
    faces the ceiling across the gap), thousands of GPU iterations (float32 accumulation)
    against the CPU double-precision reference. Default settings: the planner turns shot
    normalisation on at this reflectance (without it the few-tenths-of-a-per-cent gain of
    each shot comes back x1/(1-rho): +7% mean here, +18% on 16-texel tiles). With ambient
    the displayed estimate must match the reference although the run is time-limited.
    Tolerances: mean 5%, 10% RMS over the room except the ceiling right over the panel,
    where an 8-texel tile (25 cm texels) cannot resolve the 1 cm gap's shadow (the
    reference's 12 cm elements barely do: 0.01 there against ~6 elsewhere)."""
    rho = 0.99
    scene = rb.Scene()
    P, T = box((-1, -1, 0), (1, 1, 2), 1)
    room = scene.add_mesh(P, T, reflectance=rho)
    Pe, Te = grid(0.3, 1, z=1.99, down=True)
    scene.add_mesh(Pe, Te, reflectance=0.0, emission=10.0)
    ref = rb.reference_solve(scene, subdivisions=8, source_samples=8)
    assert ref.stats["converged"]
    tri, bary = random_points(np.random.default_rng(7), len(T), 120)
    want = ref.sample(room, tri, bary)[:, 0]
    settings = rb.Settings(tile_size=8, target_convergence=0.9999, max_iterations=3000,
                           time_limit_s=8.0, ambient=True)
    result, conv = run_stepwise(scene, settings, 500, 6)
    s = result.stats
    assert s["effects"]["shot_normalisation"]["on"], s["effects"]["shot_normalisation"]
    got = result.sample(room, tri, bary)[:, 0]
    x = np.einsum("k,kj->kj", 1 - bary.sum(1), P[T[tri, 0]]) + bary[:, :1] * P[T[tri, 1]] \
        + bary[:, 1:] * P[T[tri, 2]]
    over_panel = (x[:, 2] > 1.999) & (np.abs(x[:, 0]) < 0.45) & (np.abs(x[:, 1]) < 0.45)
    err = rel_rms(got[~over_panel], want[~over_panel])
    mean_err = got.mean() / want.mean() - 1
    print(f"rho 0.99 room: ref mean {want.mean():.4g} (sweeps {ref.stats['sweeps']}), GPU "
          f"{got.mean():.4g} ({100 * mean_err:+.2f}%) after {s['iterations']} it, shot "
          f"{100 * conv[-1]:.1f}%, RMS {100 * err:.2f}% over {int((~over_panel).sum())} points")
    assert np.all(np.isfinite(got))
    assert_residual_never_increases(conv)
    assert_energy_not_gained(s)
    # Bound: 3.6 W emitted; the panel front (0.36 m^2, black) and 1% of the 24 m^2 room absorb,
    # so the mean irradiance is below 3.6 / 0.24 = 15 W/m^2; no point may exceed a few times it.
    assert got.max() <= 3 * 15.0
    assert abs(mean_err) < 0.05  # see docstring
    assert err < 0.10  # see docstring


# ---------------------------------------------------------------------------------------
# Scale: radiosity from an emissive mesh depends on form factors only (dimensionless).
# ---------------------------------------------------------------------------------------

def _irradiance_pair_errors(result, pairs, rng, k=100):
    """RMS relative error of the irradiance on each black receiver vs M * F (closed form)."""
    errs = []
    for rid, P, T, s, z0, m, *x0 in pairs:
        x0 = x0[0] if x0 else 0.0
        xy = rng.uniform(-1.5, 1.5, (k, 2)) * s + (x0, 0.0)
        got = result.sample_irradiance(rid, *locate(P, T, xy))[:, 0]
        assert np.all(np.isfinite(got)) and np.all(got >= 0)
        assert np.all(got <= m * 1.001)  # F <= 1: E <= M, no energy gained
        errs.append((rel_rms(got, parallel_expected(xy, s, z0, m, 1.0, x0)), got / m))
    return errs


def test_scale_invariance():
    """Parallel emitter (M = 100) over a black receiver, scaled by s = 1e-3, 1, 1e4 m: the
    irradiance is M * F and F is dimensionless, so the same relative points must give the
    same values at every scale. Black receivers: only the emitter shoots (the test is about
    geometry epsilons, not about the shooting order). Tolerances: 2% RMS vs the closed form
    (issue 2's emissive-square accuracy) and 0.1% between scales (float32 rounding only)."""
    m = 100.0
    per_scale = {}
    for s in (1e-3, 1.0, 1e4):
        scene = rb.Scene()
        rid, P, T = emitter_over_receiver(scene, s, m=m, rho=0.0, n=2)
        result, conv = run_stepwise(scene, rb.Settings(target_convergence=1.0,
                                                       max_iterations=20), 2, 10)
        assert_residual_never_increases(conv)
        assert_energy_not_gained(result.stats)
        (err, rel), = _irradiance_pair_errors(result, [(rid, P, T, s, 0.0, m)],
                                              np.random.default_rng(8))
        per_scale[s] = (err, rel)
    spread = max(float(np.max(np.abs(v[1] / per_scale[1.0][1] - 1))) for v in per_scale.values())
    print("scale invariance: RMS " + ", ".join(f"{s:g} m: {100 * v[0]:.3f}%"
                                               for s, v in per_scale.items())
          + f"; max spread between scales {100 * spread:.4f}%")
    assert max(v[0] for v in per_scale.values()) < 0.02  # issue 2 tolerance
    assert spread < 1e-3  # scale invariance


def test_mixed_scales_in_one_scene():
    """A 1e4 m emitter/receiver pair (below z = -1) and a 1 mm pair at the origin, above the
    big emitter's dark back: each sees only its own emitter, so each must match the closed
    form as if alone (7 decades of size in one atlas, one depth range). The millimetre pair
    sits near the origin because float32 world coordinates cannot resolve 1 mm at 1e4 m
    (ulp 1e-3 m). Black receivers (irradiance): see test_scale_invariance. 2% RMS each."""
    m, big, small = 100.0, 1e4, 1e-3
    scene = rb.Scene()
    pairs = []
    for s, z0 in ((big, -1.0 - big), (small, 0.0)):
        rid, P, T = emitter_over_receiver(scene, s, z0=z0, m=m, rho=0.0, n=2)
        pairs.append((rid, P, T, s, z0, m))
    result, conv = run_stepwise(scene, rb.Settings(target_convergence=1.0, max_iterations=20),
                                2, 10)
    assert_residual_never_increases(conv)
    assert_energy_not_gained(result.stats)
    (e_big, _), (e_small, _) = _irradiance_pair_errors(result, pairs, np.random.default_rng(9))
    print(f"mixed scales: RMS big {100 * e_big:.3f}%, small {100 * e_small:.3f}%")
    assert e_big < 0.02 and e_small < 0.02  # as single-scale


# ---------------------------------------------------------------------------------------
# Bad geometry.
# ---------------------------------------------------------------------------------------

def test_pathological_cube_furnace_matches_clean_cube():
    """The same closed furnace cube (rho 0.5, E 1) twice: once cleanly triangulated, once
    with T-junctions, slivers of aspect 1e4, zero-area and near-degenerate triangles. Bad
    triangulation must not change the answer: the pathological cube's mean radiosity over
    its clean faces matches the clean cube's mean (same solver, same settings) within 2%,
    and over its pathological faces within 3% (element layout differs; pointwise values vary
    by +-5% in the clean cube itself, so means are compared), and E/(1-rho) bounds both."""
    settings = rb.Settings(tile_size=16, target_convergence=0.995, max_iterations=1500)
    clean = rb.Scene()
    Pc, Tc = box((-1, -1, -1), (1, 1, 1), 1)
    cid = clean.add_mesh(Pc, Tc, reflectance=0.5, emission=1.0)
    rclean = rb.bake(clean, settings)
    ref_b = float(np.mean(rclean.sample(cid, *random_points(np.random.default_rng(1),
                                                            len(Tc), 100))))
    bad = rb.Scene()
    P, T, face = pathological_cube()
    bid = bad.add_mesh(P, T, reflectance=0.5, emission=1.0)
    result, conv = run_stepwise(bad, settings, 100, 15)
    s = result.stats
    area = 0.5 * np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1)
    ok = np.nonzero(area > 1e-3)[0]     # triangles big enough to sample at random points
    rng = np.random.default_rng(2)
    tri = rng.choice(ok, 200)
    bary = rng.dirichlet((2, 2, 2), 200)[:, 1:]
    got = result.sample(bid, tri, bary)[:, 0]
    # The slivers and degenerate triangles themselves: finite, non-negative, bounded.
    thin = np.nonzero(area <= 1e-3)[0]
    v_thin = result.sample(bid, thin, np.full((len(thin), 2), 1 / 3))
    clean_faces = np.isin(face[tri], (3, 4, 5))
    e_clean = abs(float(np.mean(got[clean_faces])) / ref_b - 1)
    e_bad = abs(float(np.mean(got[~clean_faces])) / ref_b - 1)
    print(f"pathological cube: clean-cube B {ref_b:.4f}; mean dev clean faces {100 * e_clean:.2f}%,"
          f" pathological faces {100 * e_bad:.2f}%; skipped {s['skipped_triangles']}; max B "
          f"{got.max():.4f}, thin triangles {v_thin[:, 0].round(4).tolist()}")
    assert np.all(np.isfinite(v_thin)) and np.all(v_thin >= 0)
    far = cube_edge_distance(P, T, tri, bary) > 0.5
    assert np.all(v_thin <= 2.0 * 1.15)  # B <= E/(1-rho), edge slack as the clean cube
    assert np.all(np.isfinite(got))
    assert np.all(got[far] <= 2.0 * 1.005)  # B <= E/(1-rho), as the clean cube
    assert np.all(got <= 2.0 * 1.15)  # near cube edges, as the clean cube
    assert_residual_never_increases(conv)
    assert_energy_not_gained(s)
    assert s["skipped_triangles"] >= 2  # the collinear and the repeated-index triangles
    assert e_clean < 0.02  # same solver, same face layout
    assert e_bad < 0.03  # different element layout on those faces


RHO, H, INTENSITY = 0.5, 1.0, 10.0
QUAD = np.array([(0, 1, 2), (0, 2, 3)], np.int64)
SQUARE = np.array([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], float)


def _point_light_truth(xy):
    return RHO * INTENSITY * H / (H * H + (xy ** 2).sum(1)) ** 1.5


def _check_point_lit(result, mid, P, T, lo, hi, tol, label, seed):
    """Direct light of the point light (I at height H over the origin) on an up-facing
    z = 0 mesh: B = rho I h / (h^2 + r^2)^1.5; returns the RMS relative error."""
    xy = np.random.default_rng(seed).uniform(lo, hi, (150, 2))
    got = result.sample(mid, *locate(P, T, xy))[:, 0]
    assert np.all(np.isfinite(got)), label
    assert np.all(got <= RHO * INTENSITY / H ** 2 * 1.01), label  # E <= I / h^2 everywhere
    err = rel_rms(got, _point_light_truth(xy))
    print(f"{label}: RMS {100 * err:.3f}%, min ratio {np.min(got / _point_light_truth(xy)):.3f}")
    assert err < tol, f"{label}: RMS {100 * err:.2f}%"
    return err


def _bake_direct(scene):
    scene.add_point_light((0, 0, H), INTENSITY)
    result, conv = run_stepwise(scene, rb.Settings(max_iterations=1), 1, 1)
    assert_residual_never_increases(conv)
    assert_energy_not_gained(result.stats)
    return result


def test_slivers_nonmanifold_and_degenerate_receivers():
    """Point light (I = 10 W/sr at h = 1) over a 2 x 2 m plane cut into 2 m x 2e-4 m
    slivers (aspect 1e4) at y = 0 plus ordinary halves; next to it a non-manifold fin (three
    triangles on one edge, plus a repeated-index triangle) beyond the plane and an inverted
    (downward) copy 1 mm below that must stay black. Direct light only. Tolerances: 1% RMS on
    the plane (issue 2 point-light accuracy; measured 0.3% for this mesh alone); the sliver
    strip itself 10% (its few texels are all outline texels)."""
    w = 2e-4
    Ps = np.array([(-1, -1, 0), (1, -1, 0), (1, 0, 0), (-1, 0, 0), (1, w, 0), (-1, w, 0),
                   (1, 1, 0), (-1, 1, 0)], float)
    Ts = np.array([(0, 1, 2), (0, 2, 3), (3, 2, 4), (3, 4, 5), (5, 4, 6), (5, 6, 7)], np.int64)
    scene = rb.Scene()
    sl = scene.add_mesh(Ps, Ts, reflectance=RHO, name="slivers")
    inv = scene.add_mesh(SQUARE - (0, 0, 1e-3), QUAD[:, ::-1].copy(), reflectance=RHO,
                         name="inverted")
    Pf = np.array([(1.5, -1, 0), (1.5, 1, 0), (1.5, 0, 0.5), (2.0, 0, 0.3), (1.2, 0, 0.3)], float)
    Tf = np.array([(0, 1, 2), (0, 3, 1), (1, 0, 4), (0, 0, 1)], np.int64)
    fin = scene.add_mesh(Pf, Tf, reflectance=RHO, name="fin")
    result = _bake_direct(scene)
    assert result.stats["skipped_triangles"] >= 1  # the fin's repeated-index triangle
    _check_point_lit(result, sl, Ps, Ts, (-0.9, -0.9), (0.9, 0.9), 0.01, "plane with slivers", 10)
    xs = np.linspace(-0.8, 0.8, 9)
    xy = np.stack([xs, np.full_like(xs, w / 2)], 1)
    v = result.sample(sl, *locate(Ps, Ts, xy))[:, 0]
    want = _point_light_truth(xy)
    print(f"sliver strip: max rel err {100 * np.max(np.abs(v / want - 1)):.2f}%")
    assert np.all(np.isfinite(v)) and np.all(v <= want * 1.10)  # no energy gained
    assert np.max(np.abs(v / want - 1)) < 0.10  # see docstring
    vi = result.sample(inv, [0, 1], [[0.3, 0.3], [0.3, 0.3]])
    assert np.all(np.isfinite(vi)) and np.all(np.abs(vi) < 1e-6)  # back side: nothing
    vf = result.sample(fin, [0, 1, 2], np.full((3, 2), 1 / 3))
    assert np.all(np.isfinite(vf)) and np.all(vf >= 0)
    assert np.all(vf <= RHO * INTENSITY / 1.5 ** 2 * 1.01)  # E <= I / d_min^2, d >= 1.5 m


def test_sliver_cube_furnace_along_its_edges():
    """Issue 14: a closed cube, E = 1 and rho = 0.5 (B = 2 everywhere), its faces cut into
    strips of aspect 30 along the edges, 8-texel tiles, ambient on. The shooter block of
    the wall strip beside a floor sits 2 cm above it, so it sees the floor strips at a
    grazing angle; the floor's depth then changed by far more than the 1% the receiver's
    plane depth was trusted within across one map texel, and floor points 1 mm from the
    wall read as hidden behind the floor itself: 7.5% low at these points (12.5% 1 mm from
    a wall, 11.8% at aspect 100). Now within 0.5% at every point, the edges included
    (measured max 0.14%), and with rho = 0 the irradiance is 1 within 0.5% (0.06%)."""
    P, T = sliver_cube(30)
    pts = random_points(np.random.default_rng(3), len(T), 3000)
    edge = cube_edge_distance(P, T, *pts) < 2.0 / 30
    for rho, want in ((0.5, 2.0), (0.0, 1.0)):
        scene = rb.Scene()
        mid = scene.add_mesh(P, T, reflectance=rho, emission=1.0)
        # rho = 0: every triangle shoots once, and all must have (no ambient term stands in).
        result, conv = run_stepwise(scene, rb.Settings(tile_size=8, ambient=rho > 0,
                                                       target_convergence=0.99 if rho > 0 else 0.99999,
                                                       max_iterations=100000), 1000, 20)
        assert_residual_never_increases(conv)
        # Each element's irradiance is taken at one point of its 0.33 m x 2 mm sliver texel:
        # the sum of E A over the receivers is 0.12% above what was shot, at any map
        # resolution (0.000% for the cube of square faces).
        assert_energy_not_gained(result.stats, tol=2e-3)
        got = (result.sample(mid, *pts) if rho > 0 else result.sample_irradiance(mid, *pts))[:, 0]
        err = np.abs(got / want - 1)
        print(f"sliver cube rho {rho}: max error {100 * err.max():.2f}% ({100 * err[edge].max():.2f}% within "
              f"one strip of an edge, {edge.sum()} points), mean {got.mean():.4f} of {want}")
        assert np.all(np.isfinite(got)) and err.max() < 0.005


def test_cube_with_faces_duplicated_in_place():
    """Issue 14: the closed furnace cube (E = 1, rho = 0.5, B = 2) with its floor and one
    wall added a second time in place. Both copies passed every visibility test, so each
    received, reflected and emitted as one surface: B reached 3.7 and the cube absorbed 1.9x
    what it emitted. A duplicate now shows the light at its place and adds none
    (atlas/passive_triangles.h): B = 2 on every face and on both copies within 0.5%, the
    balance within 1.5% (unshot included), and the report says which triangles."""
    P, T = sliver_cube(10)
    face = len(T) // 6
    doubled = np.concatenate([T, T[:face], T[3 * face:4 * face][:, [1, 2, 0]]])  # any vertex order
    scene = rb.Scene()
    mid = scene.add_mesh(P, doubled, reflectance=0.5, emission=1.0, name="cube")
    result, conv = run_stepwise(scene, rb.Settings(tile_size=8, ambient=True, target_convergence=0.99,
                                                   max_iterations=100000), 500, 20)
    assert_residual_never_increases(conv)
    s = result.stats
    assert_energy_not_gained(s)
    pts = random_points(np.random.default_rng(4), len(doubled), 3000)
    got = result.sample(mid, *pts)[:, 0]
    copies = pts[0] >= len(T)
    print(f"doubled cube: B {got.min():.4f} .. {got.max():.4f} (copies {got[copies].min():.4f} .. "
          f"{got[copies].max():.4f}), balance {energy_balance(s):.4f}, emitted {s['emitted_power']:.2f}")
    assert np.all(np.abs(got / 2.0 - 1) < 0.005)
    assert abs(s["emitted_power"] - 24.0) < 0.01  # six 4 m² faces, the copies add none
    assert abs(energy_balance(s) - 1) < 0.015
    assert s["warnings"] == ["mesh 'cube': 40 of 160 triangles duplicate triangles of the same mesh in place "
                             "(same vertices, same side): they show the light there but add none (no emission, "
                             "reflection or shadow of their own)"]


def test_glowing_copy_laid_over_a_face_keeps_its_light():
    """A duplicate that emits is the one that stays (atlas/passive_triangles.h): a glowing
    panel made by copying a ceiling face in place and giving it emission lights the floor
    as the same panel 1 mm below the ceiling does, whichever mesh comes first."""
    P, T = grid(0.5, 1, z=2.0, down=True)
    Pf, Tf = grid(2.0, 4)
    results = []
    for order, drop in (("ceiling first", 0.0), ("panel first", 0.0), ("panel 1 mm below", 1e-3)):
        scene = rb.Scene()
        floor = scene.add_mesh(Pf, Tf, reflectance=0.5)
        add = [lambda: scene.add_mesh(P, T, reflectance=0.5, name="ceiling"),
               lambda: scene.add_mesh(P - np.array([0, 0, drop]), T, reflectance=0.0, emission=10.0, name="panel")]
        for f in (add if order != "panel first" else add[::-1]):
            f()
        r = rb.bake(scene, rb.Settings(tile_size=8, max_iterations=4))
        results.append(r.sample(floor, *random_points(np.random.default_rng(9), len(Tf), 200))[:, 0])
        if drop == 0.0:
            assert len(r.stats["warnings"]) == 1 and "'ceiling'" in r.stats["warnings"][0], r.stats["warnings"]
    print("floor mean per variant:", [f"{v.mean():.4f}" for v in results])
    assert results[0].mean() > 0
    np.testing.assert_allclose(results[0], results[2], rtol=0.01)
    np.testing.assert_allclose(results[1], results[2], rtol=0.01)


def test_duplicated_faces_both_lit():
    """The same 2 x 2 m quad added twice (two meshes, identical vertices, same facing) under
    the point light: coplanar, neither can shadow the other, so each copy gets the full
    direct light. 1% RMS each (issue 2; a copy alone measures 0.3%)."""
    scene = rb.Scene()
    a = scene.add_mesh(SQUARE, QUAD, reflectance=RHO, name="a")
    b = scene.add_mesh(SQUARE.copy(), QUAD.copy(), reflectance=RHO, name="b")
    result = _bake_direct(scene)
    errs = [_check_point_lit(result, mid, SQUARE, QUAD, (-0.9, -0.9), (0.9, 0.9), np.inf,
                             f"duplicate {name}", 20) for mid, name in ((a, "a"), (b, "b"))]
    assert max(errs) < 0.01  # both copies, see docstring


def test_duplicated_face_with_other_triangulation_lit():
    """The same 2 x 2 m square twice, once as 2 triangles and once as a 4 x 4 grid (32
    triangles): coplanar, same facing, so both get the full direct light (1% RMS, issue 2).
    Differs from test_duplicated_faces_both_lit only in the triangulation of the copy."""
    scene = rb.Scene()
    a = scene.add_mesh(SQUARE, QUAD, reflectance=RHO, name="quad")
    Pg, Tg = grid(1.0, 4)
    b = scene.add_mesh(Pg, Tg, reflectance=RHO, name="grid")
    result = _bake_direct(scene)
    e_a = _check_point_lit(result, a, SQUARE, QUAD, (-0.9, -0.9), (0.9, 0.9), np.inf, "quad copy", 40)
    e_b = _check_point_lit(result, b, Pg, Tg, (-0.9, -0.9), (0.9, 0.9), np.inf, "grid copy", 41)
    assert max(e_a, e_b) < 0.01  # see docstring


def test_coplanar_overlapping_faces_both_lit():
    """Two coplanar quads overlapping over a 1.5 x 1.5 m region (the second shifted by
    (0.5, 0.5)), same facing, under the point light: each gets the full direct light,
    including inside the overlap. 1% RMS each (issue 2)."""
    scene = rb.Scene()
    a = scene.add_mesh(SQUARE, QUAD, reflectance=RHO, name="a")
    Po = SQUARE + (0.5, 0.5, 0)
    b = scene.add_mesh(Po, QUAD, reflectance=RHO, name="b")
    result = _bake_direct(scene)
    e_a = _check_point_lit(result, a, SQUARE, QUAD, (-0.9, -0.9), (0.9, 0.9), np.inf, "overlap a", 30)
    e_b = _check_point_lit(result, b, Po, QUAD, (-0.4, -0.4), (1.4, 1.4), np.inf, "overlap b", 31)
    assert max(e_a, e_b) < 0.01  # see docstring


def test_inverted_normals_lit_from_behind():
    """A plane whose triangles face down, lit from below: B = rho I h / (h^2+r^2)^1.5 as for
    an up-facing plane lit from above (1% RMS, issue 2); lit from above it stays black."""
    rho, h, intensity = 0.5, 1.0, 10.0
    P, T = grid(3.0, 8, down=True)
    for side, want_lit in ((-h, True), (h, False)):
        scene = rb.Scene()
        mid = scene.add_mesh(P, T, reflectance=rho)
        scene.add_point_light((0, 0, side), intensity)
        result, conv = run_stepwise(scene, rb.Settings(max_iterations=1, tile_size=16), 1, 1)
        xy = np.random.default_rng(11).uniform(-2, 2, (150, 2))
        got = result.sample(mid, *locate(P, T, xy))[:, 0]
        assert np.all(np.isfinite(got))
        assert_residual_never_increases(conv)
        assert_energy_not_gained(result.stats)
        if want_lit:
            err = rel_rms(got, rho * intensity * h / (h * h + (xy ** 2).sum(1)) ** 1.5)
            print(f"inverted plane lit from behind: RMS {100 * err:.3f}%")
            assert err < 0.01  # issue 2
        else:
            assert np.all(np.abs(got) < 1e-6)  # one-sided receiver


# ---------------------------------------------------------------------------------------
# Near-singular transport: d -> 0 in eq. 2, a point light on a surface.
# ---------------------------------------------------------------------------------------

def test_emitter_touching_receiver():
    """A vertical emissive wall (x = 0, facing +X, 1 x 1 m, M = 100) standing on the floor
    it lights (d -> 0 along the contact edge). Exact answer by Lambert's contour integral.
    Away from the contact edge (x >= 0.2 m) 3% RMS; near it (x < 0.05 m) the disc
    approximation under-estimates (the paper's eq. 2 caps F at A/(pi d^2 + A)), so there we
    only ask: finite, within [0, rho M / 2] (a wall fills at most half the hemisphere) and at
    least 70% of the exact value (measured: worst 79% at x = 5 mm, 6% RMS over x in
    [5, 50] mm; the floor catches a collapse to 0 or NaN-to-0 clamping)."""
    rho, m = 0.5, 100.0
    scene = rb.Scene()
    P, T = grid(1.0, 8, center=(1.0, 0.0))   # floor x in [0, 2], y in [-1, 1]
    fid = scene.add_mesh(P, T, reflectance=rho)
    wall = np.array([(0, -0.5, 0), (0, 0.5, 0), (0, 0.5, 1), (0, -0.5, 1)], float)
    scene.add_mesh(wall, np.array([(0, 1, 2), (0, 2, 3)]), reflectance=0.0, emission=m)
    result, conv = run_stepwise(scene, rb.Settings(tile_size=32, max_iterations=6), 2, 3)
    rng = np.random.default_rng(12)
    far = np.stack([rng.uniform(0.2, 1.8, 150), rng.uniform(-0.9, 0.9, 150)], 1)
    near = np.stack([rng.uniform(0.005, 0.05, 60), rng.uniform(-0.4, 0.4, 60)], 1)
    res = {}
    for label, xy in (("far", far), ("near", near)):
        got = result.sample(fid, *locate(P, T, xy))[:, 0]
        want = np.array([rho * m * polygon_ff((x, y, 0), UP, wall) for x, y in xy])
        assert np.all(np.isfinite(got))
        assert np.all(got >= 0) and np.all(got <= rho * m / 2 * 1.001)  # F <= 1/2
        res[label] = (rel_rms(got, want), float(np.min(got / want)))
    print(f"touching emitter: far RMS {100 * res['far'][0]:.2f}%, near RMS "
          f"{100 * res['near'][0]:.2f}% (min ratio {res['near'][1]:.3f})")
    assert_residual_never_increases(conv)
    assert_energy_not_gained(result.stats)
    assert res["far"][0] < 0.03  # away from the contact edge
    assert res["near"][1] > 0.7  # see docstring


@pytest.mark.parametrize("height", [0.0, 1e-6])
def test_point_light_on_surface(height):
    """A point light lying on (or 1 um above) a plane: cos(theta) -> 0 and r -> 0 meet.
    Exact irradiance I h / r^3 (0 for h = 0). Everything finite (no NaN spreading through
    dilation); the arrived power is at most the half of the light's 4 pi I that points into
    the plane's side; at r >= 0.1 m no halo: B <= rho I h / r^3 + 1e-4 W/m^2. Only an upper
    bound for h = 1e-6: a light 1 um above a texel is below the solver's positional
    resolution (measured: the GPU gives ~1e-13 where the exact value is ~1e-5, as if the
    receiver sat ~1e-6 m higher), so matching it is not asked."""
    rho, intensity = 0.5, 10.0
    scene = rb.Scene()
    P, T = grid(1.0, 8)
    mid = scene.add_mesh(P, T, reflectance=rho)
    scene.add_point_light((0.013, 0.007, height), intensity)
    result, conv = run_stepwise(scene, rb.Settings(max_iterations=3, tile_size=16), 1, 3)
    s = result.stats
    assert_residual_never_increases(conv)
    assert_energy_not_gained(s)
    assert s["arrived_power"] <= 2 * math.pi * intensity * 1.01  # half the sphere at most
    for page in result.pages:
        assert np.all(np.isfinite(page))
    xy = np.random.default_rng(13).uniform(-0.9, 0.9, (200, 2))
    r = np.hypot(xy[:, 0] - 0.013, xy[:, 1] - 0.007)
    xy, r = xy[r >= 0.1], r[r >= 0.1]
    got = result.sample(mid, *locate(P, T, xy))[:, 0]
    want = rho * intensity * height / r ** 3
    print(f"point light at h={height:g}: max |B - want| {np.max(np.abs(got - want)):.3g}, "
          f"arrived {s['arrived_power']:.4g} W")
    assert np.all(np.isfinite(got)) and np.all(got >= 0)
    assert np.all(got <= want * 1.05 + 1e-4)  # no halo, see docstring


# ---------------------------------------------------------------------------------------
# Dynamic range.
# ---------------------------------------------------------------------------------------

def test_emission_spanning_twelve_decades():
    """Three emitter/black-receiver pairs, M = 1e6, 1, 1e-6 W/m^2, in one scene: pair k at
    x = 10k m, z = 2k m, so each dimmer pair sits above the brighter ones' (downward)
    emitter planes and sees only its own emitter (cross-talk below 1e-9 relative). The
    solver must shoot the 1e-6 emitter too (12 decades below the brightest; needs
    target_convergence 1.0) and keep its relative accuracy: 2% RMS per pair vs the closed
    form, like a single pair, and the three relative answers equal within 0.1% (same
    geometry: any difference is precision lost to the dynamic range)."""
    scene = rb.Scene()
    pairs = []
    for k, m in enumerate((1e6, 1.0, 1e-6)):
        rid, P, T = emitter_over_receiver(scene, 1.0, z0=2.0 * k, m=m, rho=0.0, n=2,
                                          x0=10.0 * k)
        pairs.append((rid, P, T, 1.0, 2.0 * k, m, 10.0 * k))
    result, conv = run_stepwise(scene, rb.Settings(target_convergence=1.0, max_iterations=40),
                                2, 20)
    assert_residual_never_increases(conv, eps=1e-9)
    assert_energy_not_gained(result.stats)
    errs, rels = [], []
    for pair in pairs:   # the same relative points on each pair
        (e, rel), = _irradiance_pair_errors(result, [pair], np.random.default_rng(14))
        errs.append(e)
        rels.append(rel)
    spread = max(float(np.max(np.abs(r / rels[0] - 1))) for r in rels)
    print("twelve decades: RMS " + ", ".join(f"M={p[5]:g}: {100 * e:.3f}%"
                                             for p, e in zip(pairs, errs))
          + f"; spread {100 * spread:.4f}%")
    assert max(errs) < 0.02  # as the single pair
    assert spread < 1e-3  # no precision lost across 12 decades


def test_receiver_not_darkened_by_surface_behind_it():
    """Two identical emitter (M = 1) / black-receiver pairs stacked: the upper receiver
    (z = 1.5, facing up) has the lower emitter's dark back 0.5 m *behind* it. A surface
    behind a one-sided receiver cannot shadow it, so both pairs must match the closed form
    like a lone pair (measured alone: 1.2% RMS); 2% RMS each (issue 2)."""
    scene = rb.Scene()
    pairs = []
    for k in range(2):
        rid, P, T = emitter_over_receiver(scene, 1.0, z0=1.5 * k, m=1.0, rho=0.0, n=2)
        pairs.append((rid, P, T, 1.0, 1.5 * k, 1.0))
    result, conv = run_stepwise(scene, rb.Settings(target_convergence=1.0, max_iterations=20),
                                2, 10)
    assert_residual_never_increases(conv)
    assert_energy_not_gained(result.stats)
    (e_low, _), (e_up, rel) = _irradiance_pair_errors(result, pairs, np.random.default_rng(14))
    print(f"stacked pairs: RMS lower {100 * e_low:.3f}%, upper {100 * e_up:.3f}%")
    assert e_low < 0.02 and e_up < 0.02  # see docstring


def test_tiny_very_bright_emitter():
    """A 1 mm square emitter with M = 1e8 W/m^2 at h = 1 over a plane: a Lambertian point
    source of I(theta) = M A cos(theta) / pi, so B = rho M A h^2 / (pi (h^2 + r^2)^2).
    Tolerance 2% RMS (issue 2 emissive accuracy)."""
    rho, m, a = 0.5, 1e8, 1e-3
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    mid = scene.add_mesh(P, T, reflectance=rho)
    Pe, Te = grid(a / 2, 1, z=1.0, down=True)
    scene.add_mesh(Pe, Te, reflectance=0.0, emission=m)
    result, conv = run_stepwise(scene, rb.Settings(tile_size=16, max_iterations=4), 2, 2)
    xy = np.random.default_rng(15).uniform(-1.8, 1.8, (200, 2))
    got = result.sample(mid, *locate(P, T, xy))[:, 0]
    want = rho * m * a * a / (math.pi * (1 + (xy ** 2).sum(1)) ** 2)
    err = rel_rms(got, want)
    print(f"tiny bright emitter: RMS {100 * err:.3f}%")
    assert np.all(np.isfinite(got))
    assert_residual_never_increases(conv)
    assert_energy_not_gained(result.stats)
    assert got.max() <= rho * m * a * a / math.pi * 1.01  # the r = 0 peak
    assert err < 0.02  # issue 2


# ---------------------------------------------------------------------------------------
# Invalid input: ValueError naming the argument, nothing computed, nothing lost.
# ---------------------------------------------------------------------------------------

def _counts(scene):
    return scene.mesh_count, scene.light_count, scene.triangle_count


def test_invalid_input_raises_and_loses_nothing():
    """Every NaN / Inf / out-of-range argument: ValueError whose message names it, and the
    scene is untouched (counts, and a bake afterwards gives bit-identical pages)."""
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0, 0, 1), 2.0)
    settings = rb.Settings(max_iterations=2, tile_size=16)
    before = rb.bake(scene, settings)
    counts = _counts(scene)
    failures = []
    for arg, call in bad_inputs():
        try:
            call(scene)
        except ValueError as e:
            if arg not in str(e):
                failures.append(f"{arg}: message does not name it: {e}")
        except Exception as e:  # noqa: BLE001 - any other type is itself the failure
            failures.append(f"{arg}: {type(e).__name__} instead of ValueError: {e}")
        else:
            failures.append(f"{arg}: accepted")
        if _counts(scene) != counts:
            failures.append(f"{arg}: scene changed to {_counts(scene)}")
            counts = _counts(scene)
    for arg, kwargs in (("target_convergence", dict(target_convergence=np.nan)),
                        ("target_convergence", dict(target_convergence=1.5)),
                        ("time_limit_s", dict(time_limit_s=-1.0)),
                        ("time_limit_s", dict(time_limit_s=np.nan)),
                        ("max_iterations", dict(max_iterations=-1)),
                        ("tile_size", dict(tile_size=0)),
                        ("depth_tolerance", dict(depth_tolerance=np.nan)),
                        ("visibility_resolution", dict(visibility_resolution=0)),
                        ("units", dict(units="furlongs"))):
        try:
            rb.Settings(**kwargs)
        except ValueError as e:
            if arg not in str(e):
                failures.append(f"Settings {arg}: message does not name it: {e}")
        except Exception as e:  # noqa: BLE001
            failures.append(f"Settings {arg}: {type(e).__name__} instead of ValueError: {e}")
        else:
            failures.append(f"Settings {arg}={kwargs[arg]!r}: accepted")
    after = rb.bake(scene, settings)
    assert not failures, "\n".join(failures)
    assert len(after.pages) == len(before.pages)
    for a, b in zip(after.pages, before.pages):
        assert np.array_equal(a, b)  # nothing lost: same scene, same answer
    v = after.sample(mid, [0], [[0.3, 0.3]])
    assert np.all(np.isfinite(v)) and v[0, 0] > 0


def test_zero_length_normals_rejected_or_flat():
    """All-zero vertex normals cannot be normalised: either a ValueError naming `normals`, or
    (what the module does) fall back to the flat face normal: then the bake must be finite and
    equal the flat bake (1e-5 relative: same elements, same arithmetic)."""
    P, T = grid(1.0, 2)
    results = []
    for normals in (None, np.zeros((len(P), 3))):
        scene = rb.Scene()
        try:
            mid = scene.add_mesh(P, T, reflectance=0.5, normals=normals)
        except ValueError as e:
            assert "normals" in str(e)
            assert scene.mesh_count == 0
            return
        scene.add_point_light((0.1, 0.2, 1.0), 2.0)
        r = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=16))
        assert all(np.all(np.isfinite(p)) for p in r.pages)
        results.append(r.sample(mid, np.arange(len(T)), np.full((len(T), 2), 0.3)))
    np.testing.assert_allclose(results[1], results[0], rtol=1e-5)


@pytest.mark.parametrize("rho", [0.99, 0.999])
def test_high_reflectance_furnace_with_normalised_shots(rho):
    """The same furnace as above with Settings(normalize_shots=True): every element shot is
    scaled to the front-facing coverage of its visibility map, so no shot gains or loses
    energy and 1/(1-rho) has nothing to amplify. Tolerances: mean 1%, every point 10%
    (the run stops at 1500 shots, so the last shots' local noise remains), balance 0.1%.
    The stop is a shot count, not a time: the balance drifts by ~5e-7 per shot at rho 0.999
    (float32 sums; 0.99947 / 0.99924 / 0.99902 after 1000 / 1500 / 2000 shots), so a time
    limit made the bound depend on how fast the machine shoots."""
    want = 1.0 / (1.0 - rho)
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 1)
    mid = scene.add_mesh(P, T, reflectance=rho, emission=1.0)
    settings = rb.Settings(tile_size=8, target_convergence=0.9999, max_iterations=1500,
                           time_limit_s=60.0, ambient=True, normalize_shots=True)
    result = rb.bake(scene, settings)
    got = result.sample(mid, *random_points(np.random.default_rng(6), len(T), 60))
    s = result.stats
    balance = energy_balance(s)
    print(f"normalised furnace rho {rho}: mean {got.mean():.5g} (want {want:.5g}), "
          f"max rel err {100 * np.max(np.abs(got / want - 1)):.2f}%, balance {balance:.5f}")
    assert np.all(np.isfinite(got))
    assert abs(got.mean() / want - 1) < 0.01
    assert np.max(np.abs(got / want - 1)) < 0.10
    assert abs(balance - 1) < 1e-3
