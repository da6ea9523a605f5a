"""What the input loses on its way in is said, per mesh, in stats["warnings"] (and as a
UserWarning from bake()), never dropped silently (issue 14): triangles float32 cannot resolve
far from the origin, zero-area triangles, reflectance x albedo texture above 1."""
import warnings

import numpy as np
import pytest

import radbake_core as rb
from scenes import grid

T1 = np.array([[0, 1, 2]], np.int32)


def _bake(scene):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        r = rb.bake(scene, rb.Settings(max_iterations=2, tile_size=8))
    return r, [str(w.message) for w in caught if issubclass(w.category, UserWarning)]


def _lit_floor(s):
    P, T = grid(1.0, 2)
    floor = s.add_mesh(P, T, name="floor")
    s.add_point_light((0, 0, 1), 1.0)
    return floor


def test_far_triangles_are_named_with_the_remedy():
    s = rb.Scene()
    _lit_floor(s)
    # A 1 mm triangle 100 km out: float32 rounds two of its vertices together (ulp ~8 mm).
    far = np.array([[1e5, 0, 0], [1e5 + 1e-3, 0, 0], [1e5, 1e-3, 0]], np.float32)
    s.add_mesh(far, T1, name="far detail")
    r, caught = _bake(s)
    st = r.stats
    print(st["warnings"])
    assert st["skipped_triangles"] == 1 and len(st["warnings"]) == 1
    w = st["warnings"][0]
    assert "'far detail'" in w and "1 of 1 triangles" in w and "float32" in w and "origin" in w
    assert caught == st["warnings"]


def test_zero_area_triangles_are_counted_apart():
    s = rb.Scene()
    _lit_floor(s)
    P = np.array([[0, 0, 0.5], [1, 0, 0.5], [2, 0, 0.5], [0, 1, 0.5]], np.float32)
    s.add_mesh(P, np.array([[0, 1, 2], [0, 1, 3]], np.int32), name="strip")  # one collinear
    r, _ = _bake(s)
    assert r.stats["skipped_triangles"] == 1
    assert r.stats["warnings"] == ["mesh 'strip': 1 of 2 triangles skipped: zero area, not finite, or "
                                   "slivers thinner than 1e-6 of their length"]


def test_albedo_above_one_is_clamped_and_said():
    def floor_with(albedo):
        s = rb.Scene()
        P, T = grid(1.0, 1)
        uv = np.zeros((len(T), 3, 2), np.float32)
        s.add_mesh(P, T, reflectance=0.8, name="bright", texcoords=uv,
                   albedo_texture=np.full((2, 2, 3), albedo, np.float32))
        s.add_point_light((0, 0, 1), 1.0)
        return s
    r, caught = _bake(floor_with(1.5))  # 0.8 x 1.5 = 1.2
    st = r.stats
    assert len(st["warnings"]) == 1 and "'bright'" in st["warnings"][0] and "clamped to 1" in st["warnings"][0]
    assert f"at {st['elements']} elements" in st["warnings"][0] and caught == st["warnings"]
    # At 1.25 (0.8 x 1.25 = 1.0) nothing is above 1: no warning, and the same light.
    r1, caught1 = _bake(floor_with(1.25))
    assert r1.stats["warnings"] == [] and caught1 == []
    np.testing.assert_allclose(r.pages[0], r1.pages[0], rtol=1e-4)


def test_a_clean_scene_has_no_warnings():
    s = rb.Scene()
    _lit_floor(s)
    r, caught = _bake(s)
    assert r.stats["warnings"] == [] and caught == [] and r.stats["skipped_triangles"] == 0


@pytest.mark.parametrize("offset", [1e3, 1e5])
def test_large_triangles_far_out_are_kept(offset):
    # A 2 m floor 100 km out is resolved (ulp ~8 mm): kept, not skipped, no warning.
    s = rb.Scene()
    P, T = grid(1.0, 2)
    s.add_mesh(P + np.float32(offset), T)
    s.add_point_light((offset, offset, offset + 1), 1.0)
    r, caught = _bake(s)
    assert r.stats["skipped_triangles"] == 0 and r.stats["warnings"] == [] and caught == []
