"""The add-on's sphere lamp (addon/export/sphere_lamps.py, bpy-free): an emissive icosphere
that radiates a point lamp's intensity in every direction, and the rule that bakes it only
where its penumbra can show.  (Its agreement with Cycles' shadows is checked in Blender by
tests/blender/test_units_cycles.py.)"""
import math
from types import SimpleNamespace

import numpy as np

import scenes

sl = scenes.addon_module("export", "sphere_lamps.py")


def _projected_area(pos, tris, d):
    """Area of the mesh's front faces projected on a plane normal to d (what a far
    receiver in direction d sees of a one-sided Lambertian emitter)."""
    n = 0.5 * np.cross(pos[tris[:, 1]] - pos[tris[:, 0]], pos[tris[:, 2]] - pos[tris[:, 0]])
    return float(np.clip(n @ d, 0.0, None).sum())


def test_sphere_shines_the_point_lamps_intensity_in_every_direction():
    intensity = (2.0, 1.0, 0.5)
    pos, tris, m = sl.sphere_mesh((1.0, 2.0, 3.0), 0.25, intensity)
    rng = np.random.default_rng(7)
    dirs = rng.normal(size=(200, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    # I(d) = radiance × projected area = (M / π) · A_proj(d), per channel.
    got = np.array([[mc / math.pi * _projected_area(pos, tris, d) for mc in m] for d in dirs])
    rel = got / np.array(intensity) - 1.0
    print(f"intensity over 200 directions: mean {rel.mean():+.4f}, worst {np.abs(rel).max():.4f}")
    assert abs(rel.mean()) < 0.005 and np.abs(rel).max() < 0.03


def test_sphere_is_closed_outward_and_centred():
    pos, tris, _ = sl.sphere_mesh((0.0, 0.0, 1.0), 0.1, (1.0, 1.0, 1.0))
    assert len(tris) == 80
    assert np.allclose(np.linalg.norm(pos - (0.0, 0.0, 1.0), axis=1), 0.1)
    c = pos[tris].mean(axis=1) - (0.0, 0.0, 1.0)
    n = np.cross(pos[tris[:, 1]] - pos[tris[:, 0]], pos[tris[:, 2]] - pos[tris[:, 0]])
    assert (np.einsum("ij,ij->i", c, n) > 0.0).all()
    edges = np.sort(np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]]), axis=1)
    _, counts = np.unique(edges, axis=0, return_counts=True)
    assert (counts == 2).all()          # every edge shared by two faces: watertight


def test_median_texel_and_when_a_radius_shows():
    # A 4 m square of two triangles (area 8 m² each) at tile 32: texel sqrt(16)/32 = 0.125 m;
    # a tiny far triangle must not move the area-weighted median.
    big = SimpleNamespace(positions=np.array([[0, 0, 0], [4, 0, 0], [4, 4, 0], [0, 4, 0.0]]),
                          triangles=np.array([[0, 1, 2], [0, 2, 3]]))
    tiny = SimpleNamespace(positions=np.array([[9, 9, 0], [9.01, 9, 0], [9, 9.01, 0.0]]),
                           triangles=np.array([[0, 1, 2]]))
    texel = sl.median_texel([big, tiny], 32)
    assert abs(texel - 0.125) < 1e-9
    assert sl.visible(0.0625, texel) and not sl.visible(0.06, texel)
    assert not sl.visible(0.0, texel) and not sl.visible(0.1, 0.0)
    assert sl.median_texel([], 32) == 0.0
