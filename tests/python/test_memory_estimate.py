"""Memory estimate before allocating (issue 14; core/memory_estimate.h): a bake that would
not fit is refused at once with a MemoryError naming the estimate, the limit and the
setting to change; the estimate's counts follow the solver's own, its bytes the process's
measured growth; refinement at shadow boundaries stops short of the limit instead of
failing mid-solve."""
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest

import radbake_core as rb
from scenes import add_meshes, box_grid_room, grid

HERE = os.path.dirname(os.path.abspath(__file__))


def room(split=3):
    return add_meshes(rb, box_grid_room(10, split))  # 2 930 triangles at split 3


def _rss():
    with open("/proc/self/status") as f:
        return next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmRSS"))


@pytest.mark.parametrize("tile,level", [(8, 1), (16, 1), (16, 2), (32, 3)])
def test_counts_follow_the_solver(tile, level):
    s = room()
    # The estimate is of the atlas before any refinement at shadow boundaries (the engine
    # checks the refined atlas itself before it allocates), so none here.
    st = rb.Settings(tile_size=tile, shoot_level=3, receiver_level=level, max_iterations=1, subdivision_levels=0)
    est = rb.estimate_memory(s, st)
    got = rb.bake(s, st).stats
    print(f"tile {tile}, level {level}: elements {est['elements']} est / {got['elements']}, coarse "
          f"{est['coarse_receivers']} / {got['coarse_receivers']}")
    assert est["triangles"] == got["triangles"]
    # An upper bound within a few %: elements whose clipped area is zero are dropped.
    assert got["elements"] <= est["elements"] <= 1.05 * got["elements"]
    assert got["coarse_receivers"] > 0
    assert abs(est["coarse_receivers"] / got["coarse_receivers"] - 1.0) < 0.1
    assert got["memory_estimate_bytes"] > 0.0


def test_estimate_tracks_the_measured_growth():
    # In a fresh process, so that the peak (VmHWM) is this bake's alone.
    code = f"""
import json, sys
sys.path.insert(0, {HERE!r})
import radbake_core as rb
from scenes import add_meshes, box_grid_room
s = add_meshes(rb, box_grid_room(10, 7))
st = rb.Settings(tile_size=8, shoot_level=3, ambient=True, max_iterations=10, subdivision_levels=0)
est = rb.estimate_memory(s, st)  # of the atlas before refinement (which checks again)
base = next(int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmRSS"))
open("/proc/self/clear_refs", "w").write("5")
r = rb.bake(s, st)
for k in range(len(r.pages)):
    r.pages[k]
peak = next(int(l.split()[1]) * 1024 for l in open("/proc/self/status") if l.startswith("VmHWM"))
print(json.dumps(dict(est=est, growth=peak - base, software=rb.gpu_info()["software"], n=r.stats["elements"])))
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True,
                         env=dict(os.environ))
    r = json.loads(out.stdout.strip().splitlines()[-1])
    est = r["est"]
    ratio = est["peak_bytes_software"] / r["growth"]
    print(f"{r['n']} elements: measured growth {r['growth'] / 1e6:.0f} MB, estimated "
          f"{est['peak_bytes_software'] / 1e6:.0f} MB (device {est['device_bytes'] / 1e6:.0f}, host "
          f"{est['host_bytes'] / 1e6:.0f}, fixed {est['fixed_bytes'] / 1e6:.0f}): {ratio:.2f}x")
    if r["software"]:
        assert 0.7 < ratio < 1.4  # llvmpipe: the GPU's buffers are host memory too
    else:
        assert r["growth"] < est["peak_bytes_software"] * 1.4


def test_over_the_limit_is_refused_before_allocating():
    s = room()
    need = rb.estimate_memory(s, rb.Settings(tile_size=8, shoot_level=3))["peak_bytes_software"]
    limit = int(need / 2 ** 20 / 2)
    before, t0 = _rss(), time.monotonic()
    with pytest.raises(rb.MemoryLimitError) as err:
        rb.Solver(s, rb.Settings(tile_size=8, shoot_level=3, memory_limit_mb=limit))
    msg = str(err.value)
    print(msg)
    assert isinstance(err.value, MemoryError)
    assert f"memory_limit_mb = {limit}" in msg and "tile_size" in msg and "elements" in msg
    assert f"{need / 1e6:.0f} MB" in msg
    # The same scene within its limit bakes.
    r = rb.bake(s, rb.Settings(tile_size=8, shoot_level=3, max_iterations=2, memory_limit_mb=int(2 * need / 2 ** 20)))
    assert r.stats["iterations"] == 2
    assert time.monotonic() - t0 < 60 and _rss() - before < 400e6


def _lit_grid(half, n):
    s = rb.Scene()
    P, T = grid(half, n)
    s.add_mesh(P, T)
    s.add_point_light((0, 0, 5), 1.0)
    return s


def test_a_scene_no_machine_holds_is_refused_at_once():
    # 20 000 triangles at 1024-texel tiles: 1e10 elements, about a terabyte.
    s = _lit_grid(50.0, 100)
    st = rb.Settings(tile_size=1024, max_tile_size=1024)
    est = rb.estimate_memory(s, st)
    assert est["elements"] == 20000 * 1023 * 1022 // 2
    before, t0 = _rss(), time.monotonic()
    with pytest.raises(rb.MemoryLimitError) as err:
        rb.bake(s, st)
    print(str(err.value), f"({time.monotonic() - t0:.1f} s)")
    assert "this machine has available" in str(err.value) and "GB" in str(err.value)
    assert time.monotonic() - t0 < 30 and _rss() - before < 200e6


def test_a_buffer_past_the_binding_limit_is_refused():
    # 200 triangles at 1024-texel tiles: 104 M elements, 4 GB in the one element buffer, past
    # what a shader may bind (llvmpipe: 2 GiB). The memory limit is set out of the way.
    s = _lit_grid(5.0, 10)
    st = rb.Settings(tile_size=1024, max_tile_size=1024, memory_limit_mb=2 ** 30)
    est = rb.estimate_memory(s, st)
    assert est["largest_buffer_bytes"] == est["elements"] * 40 > 2 ** 31
    t0 = time.monotonic()
    with pytest.raises(rb.MemoryLimitError, match="GL_MAX_SHADER_STORAGE_BLOCK_SIZE") as err:
        rb.Solver(s, st)
    print(err.value)
    assert "tile_size" in str(err.value) and time.monotonic() - t0 < 30


def _shadow_scene():
    s = rb.Scene()
    P, T = grid(2.0, 2)
    floor = s.add_mesh(P, T, reflectance=0.5)
    Po, To = grid(0.3, 1, z=1.0, down=True)
    s.add_mesh(Po, To, reflectance=0.0)
    s.add_point_light((0, 0, 2.0), 10.0)
    return s, floor


def test_refinement_stops_short_of_the_limit():
    s, _ = _shadow_scene()
    free = rb.Settings(max_iterations=3, tile_size=16, subdivision_levels=2)
    refined = rb.bake(s, free)
    assert refined.stats["refined_triangles"] > 0 and refined.stats["refinement_stopped"] == ""
    base = rb.estimate_memory(s, free)["peak_bytes_software"]
    # Room for the coarse atlas, not for the refined one (which adds a 64-texel tile at least).
    limit = int(base / 2 ** 20) + 1
    assert refined.stats["memory_estimate_bytes"] > limit * 2 ** 20
    stopped = rb.bake(s, rb.Settings(max_iterations=3, tile_size=16, subdivision_levels=2, memory_limit_mb=limit))
    st = stopped.stats
    print(st["effects"]["adaptive_subdivision"]["reason"])
    assert st["refined_triangles"] == 0 and "memory_limit_mb" in st["refinement_stopped"]
    assert "not refined" in st["effects"]["adaptive_subdivision"]["reason"]
    # The solve went on as if subdivision were off: the same floor, not a failure.
    plain = rb.bake(s, rb.Settings(max_iterations=3, tile_size=16, subdivision_levels=0))
    assert len(stopped.pages) == len(plain.pages)
    for k in range(len(plain.pages)):
        a, b = stopped.pages[k], plain.pages[k]
        assert a.shape == b.shape and np.isfinite(a).all()
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-6)


def test_memory_limit_is_validated():
    with pytest.raises(ValueError, match="memory_limit_mb"):
        rb.Settings(memory_limit_mb=-1)
    assert rb.Settings(memory_limit_mb=512).memory_limit_mb == 512


def test_gpu_info_reports_the_limits_it_checks():
    info = rb.gpu_info()
    assert info["max_storage_block_bytes"] >= 2 ** 24  # GL 4.5 guarantees 16 MiB
    assert info["free_device_bytes"] >= 0
