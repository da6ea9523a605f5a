"""GPU solver physics against closed forms (issue 2). Runs on whatever EGL device the
machine has (Mesa llvmpipe on CI); tolerances are written next to each check."""

import numpy as np
import pytest

import radbake_core as rb
from scenes import box, grid, locate, parallel_rect_ff


def rel_rms(got, want):
    return float(np.sqrt(np.mean(((got - want) / want) ** 2)))


def test_point_light_over_plane():
    rho, h, intensity = 0.5, 1.0, 10.0
    scene = rb.Scene()
    P, T = grid(4.0, 16)
    mid = scene.add_mesh(P, T, reflectance=rho)
    scene.add_point_light((0, 0, h), intensity)
    result = rb.bake(scene, rb.Settings(max_iterations=1))
    xy = np.random.default_rng(1).uniform(-2.5, 2.5, (300, 2))
    tri, bary = locate(P, T, xy)
    got = result.sample(mid, tri, bary)[:, 0]
    want = rho * intensity * h / (h * h + (xy ** 2).sum(1)) ** 1.5
    err = rel_rms(got, want)
    print(f"point light: RMS relative error {100 * err:.3f}%")
    assert err < 0.01  # issue 2: <= 1% RMS away from the borders


def test_emissive_square_over_parallel_receiver():
    rho, m, h = 0.6, 100.0, 1.0
    scene = rb.Scene()
    P, T = grid(3.0, 12)
    mid = scene.add_mesh(P, T, reflectance=rho)
    Pe, Te = grid(0.5, 1, z=h, down=True)
    scene.add_mesh(Pe, Te, reflectance=0.0, emission=m)
    # Only the emitter's two triangles shoot light that matters: the receiver is flat and
    # the emitter black.
    result = rb.bake(scene, rb.Settings(max_iterations=2))
    xy = np.random.default_rng(2).uniform(-1.5, 1.5, (300, 2))
    tri, bary = locate(P, T, xy)
    got = result.sample(mid, tri, bary)[:, 0]
    want = np.array([rho * m * parallel_rect_ff(x, y, h, -0.5, 0.5, -0.5, 0.5) for x, y in xy])
    err = rel_rms(got, want)
    print(f"emissive square: RMS relative error {100 * err:.3f}%")
    assert err < 0.02  # issue 2: <= 2% RMS


def test_furnace_closed_cube():
    e, rho = 1.0, 0.5
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 2)
    mid = scene.add_mesh(P, T, reflectance=rho, emission=e)
    result = rb.bake(scene, rb.Settings(target_convergence=0.999, max_iterations=5000))
    rng = np.random.default_rng(3)
    tri = rng.integers(0, len(T), 200)
    bary = rng.dirichlet((2, 2, 2), 200)[:, 1:]
    got = result.sample(mid, tri, bary)
    want = e / (1 - rho)
    err = float(np.sqrt(np.mean((got / want - 1) ** 2)))
    print(f"furnace: RMS relative error {100 * err:.3f}%, stop {result.stats['stop_reason']}")
    assert np.all(np.isfinite(got))
    assert err < 0.01  # issue 2: furnace within 1%


def test_energy_balance_closed_room():
    scene = rb.Scene()
    P, T = box((-1, -1, 0), (1, 1, 2), 3)
    scene.add_mesh(P, T, reflectance=0.6)
    Pe, Te = grid(0.3, 1, z=1.99, down=True)
    scene.add_mesh(Pe, Te, reflectance=0.0, emission=50.0)
    result = rb.bake(scene, rb.Settings(target_convergence=0.95, max_iterations=3000))
    s = result.stats
    balance = (s["absorbed_power"] + s["unshot_power"]) / s["emitted_power"]
    print(f"energy balance: (absorbed + unshot) / emitted = {balance:.4f}")
    assert abs(balance - 1) < 0.02  # form factors of a closed room sum to 1 within 2%
    assert s["shot_fraction"] >= 0.95


def test_bad_input_raises_value_error_naming_the_argument():
    scene = rb.Scene()
    P, T = grid(1.0, 1)
    with pytest.raises(ValueError, match="positions"):
        scene.add_mesh(P[:, :2], T)
    with pytest.raises(ValueError, match="triangles"):
        scene.add_mesh(P, T.astype(float))
    with pytest.raises(ValueError, match="triangles"):
        scene.add_mesh(P, T + 100)
    with pytest.raises(ValueError, match="reflectance"):
        scene.add_mesh(P, T, reflectance=1.0)
    with pytest.raises(ValueError, match="emission"):
        scene.add_mesh(P, T, emission=-1.0)
    bad = P.copy()
    bad[0, 0] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        scene.add_mesh(bad, T)
    with pytest.raises(ValueError, match="tile_size"):
        rb.Settings(tile_size=33)
    with pytest.raises(ValueError, match="form_factor must be 'polygon' or 'disc', got 'exact'"):
        rb.Settings(form_factor="exact")
    for bad_switch in ("yes", 1, 0.5):
        with pytest.raises(ValueError, match="normalize_shots must be None .* True or False"):
            rb.Settings(normalize_shots=bad_switch)
    assert scene.mesh_count == 0  # nothing half-added


def test_zero_area_triangles_are_skipped_and_zero():
    scene = rb.Scene()
    P = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [2, 0, 0]], float)
    T = np.array([[0, 1, 2], [0, 1, 3]])  # second one is degenerate (collinear)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0.2, 0.2, 1.0), 1.0)
    result = rb.bake(scene, rb.Settings(max_iterations=2))
    assert result.stats["skipped_triangles"] == 1
    v = result.sample(mid, [0, 1], [[0.3, 0.3], [0.3, 0.3]])
    assert np.all(np.isfinite(v)) and v[0, 0] > 0 and np.all(v[1] == 0)
    assert result.page_of(mid)[1] == -1


def test_solver_progress_cancel_and_gpu_info():
    info = rb.gpu_info()
    assert {"vendor", "renderer", "version", "device_index"} <= set(info)
    scene = rb.Scene()
    P, T = box((-1, -1, -1), (1, 1, 1), 2)
    scene.add_mesh(P, T, reflectance=0.9, emission=1.0)
    solver = rb.Solver(scene, rb.Settings(target_convergence=1.0, max_iterations=100000))
    assert solver.step(3) is True
    assert solver.progress["iteration"] == 3
    solver.start()
    solver.cancel()
    assert solver.wait(60.0)
    result = solver.result()
    assert result.stats["stop_reason"] == "cancelled"
    assert 3 <= result.stats["iterations"] < 100000


def test_exr_written_with_metadata(tmp_path):
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0, 0, 1), 2.0)
    result = rb.bake(scene, rb.Settings(max_iterations=1))
    paths = result.save_exr(str(tmp_path / "bake"))
    assert len(paths) == len(result.pages) == 1
    data = open(paths[0], "rb").read()
    assert data[:4] == b"\x76\x2f\x31\x01"  # OpenEXR magic
    assert b"radbake:convergence" in data and b"radbake:gpu_renderer" in data


def test_shooter_selection_reduction_picks_the_highest_residual_power():
    """Paper 3: the shooter is the triangle of highest residual power (occupied-only average
    luminance 0.3R+0.59G+0.11B times area), found by the GPU reduction. Coplanar triangles
    cannot light each other, so their residual powers stay as emitted and the order of shots
    must be exactly descending power, ties to the lower index."""
    scene = rb.Scene()
    P, T = grid(2.0, 4)  # 32 triangles of equal area in one plane
    rng = np.random.default_rng(11)
    emission = rng.uniform(0.0, 10.0, (len(T), 3))
    emission[5] = 0.0                       # one dark triangle: never shot
    mid = scene.add_mesh(P, T, reflectance=0.3, emission=emission)
    power = emission @ np.array([0.3, 0.59, 0.11])
    want = [int(i) for i in np.argsort(-power, kind="stable") if power[i] > 0]
    solver = rb.Solver(scene, rb.Settings(max_iterations=1000, target_convergence=1.0))
    order = []
    while solver.step(1):
        m, t = solver.progress["last_shooter"]
        assert m == mid
        order.append(t)
    m, t = solver.progress["last_shooter"]
    if len(order) < len(want):
        order.append(t)
    assert order == want
    assert solver.result().stats["stop_reason"] == "converged"
