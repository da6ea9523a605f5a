"""Solver(background_setup=True) (issue 10: a large scene's setup froze Blender's window for
16-29 s): the constructor returns at once and the setup runs on the solver's own thread
(Python's threads cannot run beside Blender's); the solve is then the synchronous one's,
value for value; a setup that fails raises its own error from wait_setup() and result();
a solver dropped mid-setup ends cleanly."""
import time

import numpy as np
import pytest

import radbake_core as rb
from scenes import add_meshes, box_grid_room


def room(split=6):
    return add_meshes(rb, box_grid_room(10, split))  # 8 114 triangles at split 6


SETTINGS = dict(tile_size=8, shoot_level=3, max_iterations=3)  # 200 k elements, setup ~0.3 s


def test_the_constructor_returns_before_the_setup_and_the_solve_is_the_same():
    s = room()
    t0 = time.monotonic()
    sync = rb.Solver(s, rb.Settings(**SETTINGS))
    setup_s = time.monotonic() - t0
    t0 = time.monotonic()
    bg = rb.Solver(s, rb.Settings(**SETTINGS), background_setup=True)
    returned_s = time.monotonic() - t0
    p = bg.progress
    print(f"setup {setup_s:.2f} s; the background constructor returned in {returned_s * 1e3:.1f} ms "
          f"(setting_up {p['setting_up']})")
    assert setup_s > 0.1, "the scene's setup too short to show anything"
    assert returned_s < 0.2 * setup_s and p["setting_up"] and not p["done"]
    assert not sync.progress["setting_up"]
    assert bg.wait_setup(60.0) and not bg.progress["setting_up"]
    a, b = sync.result(), bg.result()
    assert a.stats["elements"] == b.stats["elements"] and a.stats["iterations"] == b.stats["iterations"] == 3
    for i in range(len(a.pages)):
        assert np.array_equal(a.pages[i], b.pages[i]), f"page {i} differs"


def test_start_queues_behind_the_setup():
    bg = rb.Solver(room(), rb.Settings(**SETTINGS), background_setup=True)
    bg.start()                       # before the setup ended: runs after it
    assert bg.wait(120.0)
    assert bg.progress["stop_reason"] == "max_iterations" and bg.result().stats["iterations"] == 3


def test_a_failed_background_setup_raises_its_own_error():
    s = room()
    bg = rb.Solver(s, rb.Settings(tile_size=1024, max_tile_size=1024, memory_limit_mb=64),
                   background_setup=True)
    with pytest.raises(MemoryError, match="memory_limit_mb = 64"):
        bg.wait_setup(60.0)
    p = bg.progress
    assert p["done"] and p["stop_reason"] == "error" and "memory_limit_mb" in p["error"]
    bg.start()                       # nothing to run: done at once
    assert bg.wait(5.0)
    with pytest.raises(MemoryError):
        bg.result()
    with pytest.raises(MemoryError):
        bg.step(1)


def test_a_solver_dropped_during_its_setup_ends_cleanly():
    s = room()
    for _ in range(3):
        bg = rb.Solver(s, rb.Settings(**SETTINGS), background_setup=True)
        bg.cancel()
        del bg                       # joins its worker once the setup ends; nothing leaks or hangs
    bg = rb.Solver(s, rb.Settings(**SETTINGS), background_setup=True)
    assert bg.result().stats["iterations"] == 3
