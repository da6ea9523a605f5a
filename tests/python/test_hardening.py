"""Hostile or careless input gets a clear error, never a crash, a hang or a wrong file
(issue 14, first items): a Result used with another scene, waits that never end or cannot
be interrupted, photometry paths that are not regular files or too large, NUL bytes in
paths, out-of-range triangle ids, and output files that a failed write would truncate."""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import radbake_core as rb
import scenes
from scenes import grid


def _plane_bake():
    scene = rb.Scene()
    P, T = grid(1.0, 2)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0, 0, 1), 2.0)
    return scene, mid, rb.bake(scene, rb.Settings(max_iterations=1, tile_size=8))


def test_render_preview_refuses_a_result_of_another_scene():
    _, _, result = _plane_bake()
    bigger = rb.Scene()
    P, T = grid(1.0, 5)  # same mesh count, more triangles: used to read tiles out of bounds
    bigger.add_mesh(P, T, reflectance=0.5)
    with pytest.raises(ValueError, match="triangles"):
        rb.render_preview(bigger, result, (0, -3, 2), (0, 0, 0), width=32, height=24)


def test_waits_of_any_length_end():
    scene, _, _ = _plane_bake()
    solver = rb.Solver(scene, rb.Settings(max_iterations=2, tile_size=8))
    solver.start()
    t0 = time.perf_counter()
    assert solver.wait(float("inf")) is True  # used to overflow the deadline and spin forever
    assert solver.wait(1e300) is True
    assert solver.wait(float("nan")) is True  # done: NaN waits not at all
    assert time.perf_counter() - t0 < 60


def _long_solver():
    scene, _ = scenes.demo_room(rb, 6)
    return rb.Solver(scene, rb.Settings(tile_size=8, max_iterations=10 ** 6, target_convergence=0.999999))


@pytest.mark.parametrize("call", ["wait", "result"])
def test_ctrl_c_cancels_a_blocking_call(call):
    solver = _long_solver()
    if call == "wait":
        solver.start()
    # Python's own Ctrl-C handler, whatever this process inherited: a shell starts background
    # jobs with SIGINT ignored, and Python then installs none (the chroot runs of CI did).
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    timer = threading.Timer(0.5, os.kill, (os.getpid(), signal.SIGINT))
    timer.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            solver.wait(float("inf")) if call == "wait" else solver.result()
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    assert time.perf_counter() - t0 < 30
    p = solver.progress
    assert p["done"] and p["stop_reason"] == "cancelled"
    result = solver.result()  # what was solved until then is kept
    assert result.stats["stop_reason"] == "cancelled" and result.stats["iterations"] >= 1


def test_photometry_reads_only_regular_files_of_bounded_size(tmp_path):
    fifo = tmp_path / "lamp.ldt"
    os.mkfifo(fifo)
    with pytest.raises(rb.PhotometryError, match="not a regular file"):
        rb.load_photometry(str(fifo))  # used to block forever
    with pytest.raises(rb.PhotometryError, match="not a regular file"):
        rb.load_photometry("/dev/zero")  # used to grow until out of memory
    big = tmp_path / "big.ies"
    with open(big, "wb") as f:
        f.truncate(17 << 20)  # sparse: no disk used
    with pytest.raises(rb.PhotometryError, match="limited to 16777216 bytes"):
        rb.load_photometry(str(big))
    with pytest.raises(rb.PhotometryError, match="NUL"):
        rb.load_photometry(str(tmp_path / "a.ldt") + "\0.ies")


def test_output_paths_with_nul_are_refused(tmp_path):
    _, _, result = _plane_bake()
    with pytest.raises(ValueError, match="NUL"):
        result.save_exr(str(tmp_path / "bake") + "\0x")
    with pytest.raises(ValueError, match="NUL"):
        rb.save_png(np.zeros((4, 4, 3), np.float32), str(tmp_path / "a.png") + "\0b")
    assert os.listdir(tmp_path) == []


def test_outputs_are_replaced_whole_and_failures_leave_no_temporaries(tmp_path):
    _, _, result = _plane_bake()
    png = tmp_path / "view.png"
    png.write_bytes(b"previous")
    rb.save_png(np.full((8, 8, 3), 0.5, np.float32), str(png))
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    paths = result.save_exr(str(tmp_path / "bake"))
    assert open(paths[0], "rb").read(4) == b"\x76\x2f\x31\x01"
    assert sorted(os.listdir(tmp_path)) == sorted(["view.png"] + [os.path.basename(p) for p in paths])
    # A target that cannot be replaced (a non-empty folder): the error says why, and neither
    # the folder nor a temporary file is left behind changed.
    blocker = tmp_path / "blocked.png"
    blocker.mkdir()
    (blocker / "keep").write_text("x")
    with pytest.raises(ValueError, match="blocked.png"):
        rb.save_png(np.zeros((4, 4, 3), np.float32), str(blocker))
    assert (blocker / "keep").read_text() == "x"
    assert not [n for n in os.listdir(tmp_path) if ".tmp-" in n]


def test_sample_rejects_triangle_ids_past_int_range():
    _, mid, result = _plane_bake()
    with pytest.raises(ValueError, match="out of range"):
        result.sample(mid, np.array([2 ** 32], np.int64), np.array([[0.2, 0.2]]))
    good = result.sample(mid, np.array([0], np.int64), np.array([[0.2, 0.2]]))
    assert np.all(np.isfinite(good)) and good[0, 0] > 0


def test_sample_clamps_barycentrics_onto_the_triangle():
    # Outside its triangle a point would read the neighbouring tiles of the atlas (other
    # triangles' light): it is clamped onto the triangle, as API.md says.
    _, mid, result = _plane_bake()
    t = np.zeros(4, np.int64)
    outside = result.sample(mid, t, np.array([[0.9, 0.9], [-0.5, 0.2], [0.3, -2.0], [-1.0, -1.0]]))
    inside = result.sample(mid, t, np.array([[0.5, 0.5], [0.0, 0.2], [0.3, 0.0], [0.0, 0.0]]))
    np.testing.assert_array_equal(outside, inside)
    with pytest.raises(IndexError, match="out of range"):
        result.page_mesh(len(result.pages))
    assert result.page_mesh(0) == mid


def _ies(tilt):
    return ("IESNA:LM-63-2002\n[TEST] pytest\nTILT=" + tilt + "\n"
            "1 1000 1 3 1 1 2 0 0 0\n1 1 100\n0 45 90\n0\n100 80 10\n")


def test_tilt_files_only_next_to_the_ies_file_and_their_content_never_echoed(tmp_path):
    secret = tmp_path / "secret.txt"
    secret.write_text("root:hunter2:0:0\n")
    lamp_dir = tmp_path / "lamps"
    lamp_dir.mkdir()
    for tilt in ("../secret.txt", str(secret), "..", "sub/x.tlt"):
        (lamp_dir / "a.ies").write_text(_ies(tilt))
        with pytest.raises(rb.PhotometryError, match="without folders") as e:
            rb.load_photometry(str(lamp_dir / "a.ies"))
        assert "hunter2" not in str(e.value)
    (lamp_dir / "bad.tlt").write_text("root:hunter2:0:0\n")
    (lamp_dir / "a.ies").write_text(_ies("bad.tlt"))
    with pytest.raises(rb.PhotometryError, match="not a valid tilt block") as e:
        rb.load_photometry(str(lamp_dir / "a.ies"))
    assert "hunter2" not in str(e.value)
    (lamp_dir / "good.tlt").write_text("1\n2\n0 90\n1 1\n")
    (lamp_dir / "a.ies").write_text(_ies("good.tlt"))
    p = rb.load_photometry(str(lamp_dir / "a.ies"))  # a real tilt file next to it still loads
    assert p.intensity(0.0, 0.0) > 0


def test_huge_normals_keep_their_direction():
    # A normal of length 1e20 used to overflow the float dot product, normalise to zero and
    # make a black receiver; its direction is what shading uses.
    P, T = grid(1.0, 2)
    values = []
    for scale in (1.0, 1e20, 1e30):
        scene = rb.Scene()
        mid = scene.add_mesh(P, T, reflectance=0.5, normals=np.tile([0.0, 0.0, scale], (len(P), 1)))
        scene.add_point_light((0.1, 0.2, 1.0), 2.0)
        r = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=8))
        values.append(r.sample(mid, np.array([0, 3, 5]), np.array([[0.3, 0.3]] * 3)))
    assert values[0].min() > 0.1
    np.testing.assert_allclose(values[1], values[0], rtol=1e-6)
    np.testing.assert_allclose(values[2], values[0], rtol=1e-6)


@pytest.mark.parametrize("exposure", [float("nan"), -1.0, 0.0, float("inf")])
def test_save_png_refuses_exposures_that_make_no_picture(tmp_path, exposure):
    with pytest.raises(ValueError, match="exposure"):
        rb.save_png(np.full((4, 4, 3), 0.5, np.float32), str(tmp_path / "a.png"), exposure=exposure)
    assert os.listdir(tmp_path) == []


def test_ies_with_100000_horizontal_angles_expands_in_linear_time(tmp_path):
    """LM-63 allows 100 000 horizontal angles; each output plane used to search the stored
    ones linearly (80-115 s for this valid 1.5 MB file). Loaded in a child process with a
    60 s guard (a hang, not a timing: it takes well under a second now), every plane keeps
    its own candela values."""
    nh = 100000
    hz = [360.0 * i / (nh - 1) for i in range(nh)]
    cd = [(100 + i % 7, 50 + i % 5) for i in range(nh)]
    path = tmp_path / "many_planes.ies"
    path.write_text("IESNA:LM-63-2002\n[TEST] pytest\nTILT=NONE\n"
                    f"1 -1 1 2 {nh} 1 2 0 0 0\n1 1 100\n0 90\n"
                    + "\n".join(f"{h:.6f}" for h in hz) + "\n"
                    + "\n".join(f"{a} {b}" for a, b in cd) + "\n")
    code = ("import sys, numpy as np, radbake_core as rb\n"
            f"p = rb.load_photometry({str(path)!r})\n"
            "print(p.c_deg.size, p.candela.shape)\n"
            "np.save(sys.argv[1], p.candela)\n")
    out = tmp_path / "candela.npy"
    r = subprocess.run([sys.executable, "-c", code, str(out)], capture_output=True, text=True, timeout=60,
                       env=dict(os.environ))
    assert r.returncode == 0, r.stderr
    candela = np.load(out)
    want = np.array(cd, float)
    print(r.stdout.strip())
    # 0 and 360 are one plane: the full circle keeps the first nh - 1 planes in file order.
    assert candela.shape[0] == nh - 1
    np.testing.assert_array_equal(candela, want[:nh - 1])


def _child_bake(queue):
    try:
        scene = rb.Scene()
        P, T = grid(1.0, 2)
        mid = scene.add_mesh(P, T, reflectance=0.5)
        scene.add_point_light((0, 0, 1), 2.0)
        r = rb.bake(scene, rb.Settings(max_iterations=1, tile_size=8))
        queue.put(("ok", float(r.sample(mid, np.array([0], np.int64), np.array([[0.3, 0.3]]))[0, 0])))
    except Exception as e:  # noqa: BLE001 (the parent checks what it was)
        queue.put((type(e).__name__, str(e)))


@pytest.mark.parametrize("method", ["fork", "spawn"])
def test_worker_processes_get_a_bake_or_a_clear_error_never_a_hang(method):
    """After the parent used the GPU, a forked child's first context used to wait forever.
    Now a forked child gets a GpuError naming the remedy; a spawned child bakes."""
    import multiprocessing
    rb.gpu_info()                                   # the parent has used the GPU
    ctx = multiprocessing.get_context(method)
    queue = ctx.Queue()
    proc = ctx.Process(target=_child_bake, args=(queue,))
    proc.start()
    proc.join(120)
    if proc.is_alive():
        proc.kill()
        pytest.fail(f"the {method}ed child hung")
    kind, what = queue.get(timeout=10)
    print(method, kind, what)
    if method == "fork":
        assert kind == "GpuError" and "spawn" in what and "fork" in what
    else:
        assert kind == "ok" and what > 0


@pytest.mark.parametrize("name", ["neighbour_check", "ambient", "match_normal_maps", "coarse_reshots"])
def test_yes_no_settings_take_only_booleans(name):
    """None, 2 or "yes" were cast to a bool (neighbour_check=None turned the test off)."""
    for bad in (None, 2, 0, "yes", 1.0):
        with pytest.raises(ValueError, match=name):
            rb.Settings(**{name: bad})
    for good in (True, False, np.bool_(True)):
        assert getattr(rb.Settings(**{name: good}), name) == bool(good)


def test_settings_errors_name_the_field():
    """Settings(shot_cache_mb="big") dumped pybind11's whole signature; unknown names and
    positional arguments were a TypeError naming nothing useful."""
    cases = [(dict(shot_cache_mb="big"), "Settings.shot_cache_mb must be an integer, got 'big'"),
             (dict(tile_size=16.5), "Settings.tile_size must be an integer"),
             (dict(tile_size=True), "Settings.tile_size must be an integer"),
             (dict(target_convergence="x"), "Settings.target_convergence must be a number"),
             (dict(units=3), "Settings.units must be a string"),
             (dict(tile_sizes=16), "Settings has no field 'tile_sizes'")]
    for kwargs, message in cases:
        with pytest.raises(ValueError, match=message):
            rb.Settings(**kwargs)
    with pytest.raises(ValueError, match="keyword arguments only"):
        rb.Settings(16)
    s = rb.Settings(tile_size=np.int64(16), target_convergence=np.float32(0.5), time_limit_s=None)
    assert s.tile_size == 16 and abs(s.target_convergence - 0.5) < 1e-7
