"""Light leaks at walls of zero thickness (issue 13: rows of bright dots along the edges of an
open scene's rooms). A closed room under a sun or beside a point lamp receives nothing, at any
of 136 points per triangle, 2 mm from its edges included; a room whose walls stand on a ground
that runs on outside keeps its floor dark beyond the texels the wall crosses, while the ground
outside takes the open sun.

The map alone could not tell: its depth tolerance is a fraction of the whole map's depth range
(10 cm in a 60 m scene), and the receiver's plane at its texel's centre can lie outside the
wall, where the same plane is in the open. Lamp and sun shots now test each receiver point's
ray against the triangles its texel and the 8 around it show, and those continuing their
surfaces (gather.comp ray_blocked). Measured before that (llvmpipe): under the sun 1 001 of
the room's 23 040 points lit, up to 74% of the sun; the lamp beside the wall 1 874 (up to 2.3%
of its light on the wall); the lamp over the roof 13. Now none."""

import numpy as np
import pytest

import radbake_core as rb
from scenes import box, grid, locate

LO, HI = (-2.0, -2.0, 0.0), (2.0, 2.0, 3.0)
SUN = (0.6, 0.3, -0.74)
SETTINGS = dict(tile_size=16, shoot_level=2, ambient=False, max_iterations=1)


def _far_boxes(scene):
    # Two small boxes 30 m away make the scene (and the sun map's depth range) large, as an
    # open scene's ground does: the depth tolerance grows with it.
    for lo, hi in (((30, 30, 0), (31, 31, 1)), ((-30, -30, 0), (-29, -29, 1))):
        P, T = box(lo, hi, 1, inward=False)
        scene.add_mesh(P, T, reflectance=0.0)


def _room_points(result, mesh, triangles):
    """Irradiance at 136 points of every triangle: a barycentric grid whose outer rows lie
    2 mm (of a 1 m edge) from the edges, where leaks show as bright dots."""
    g = np.concatenate([[0.002], np.linspace(0.05, 0.95, 14), [0.998]])
    uv = np.array([(u, v) for u in g for v in g if u + v <= 0.998 + 1e-9])
    tri = np.repeat(np.arange(triangles), len(uv))
    bary = np.tile(uv, (triangles, 1))
    return np.asarray(result.sample_irradiance(mesh, tri, bary))[:, 0]


@pytest.mark.parametrize("light", ["sun", "lamp beside the wall", "lamp over the roof"])
def test_a_closed_room_of_thin_walls_stays_dark(light):
    scene = rb.Scene()
    P, T = box(LO, HI, 4, inward=True)           # walls of 1 x 0.75 m quads: many edges
    room = scene.add_mesh(P, T, reflectance=0.0)
    _far_boxes(scene)
    if light == "sun":
        scene.add_directional_light(SUN, 100.0)
        unshadowed = 100.0
    else:
        at = (2.3, 0.4, 1.2) if light == "lamp beside the wall" else (0.3, -0.2, 3.3)
        scene.add_point_light(at, 100.0)
        unshadowed = 100.0 / 0.3 ** 2            # on the wall or roof 0.3 m away, head on
    result = rb.bake(scene, rb.Settings(**SETTINGS))
    e = _room_points(result, room, len(T))
    dots = int(np.count_nonzero(e > 1e-4 * unshadowed))
    print(f"{light}: {dots} of {e.size} points inside the room lit, brightest {e.max():.3g} W/m² "
          f"({e.max() / unshadowed:.2e} of the light outside)")
    assert dots == 0


def _ground_and_walls():
    """A 12 m ground of 7 x 7 quads (its triangles run under the walls) and the four walls
    and roof of a room standing on it, one-sided, facing in."""
    scene = rb.Scene()
    Pg, Tg = grid(6.0, 7)
    ground = scene.add_mesh(Pg, Tg, reflectance=0.0)
    P, T = box(LO, HI, 4, inward=True)
    walls = T[len(T) // 6:]                      # the floor's faces are the first sixth
    scene.add_mesh(P, walls, reflectance=0.0)
    _far_boxes(scene)
    scene.add_directional_light(SUN, 100.0)
    return scene, Pg, Tg, ground


def test_ground_under_a_wall_is_dark_inside_and_lit_outside():
    # The ground's texels are 10.7 cm (16 per 1.71 m triangle leg): a texel the wall crosses
    # holds the mean of both sides, and bilinear reading spreads it a texel further, so near
    # the wall both sides blend (measured: 0.81 of the sun 1 cm inside, 0.24% at 2 texels,
    # nothing from 2.2 texels on; outside 0.988 at 2 texels). Beyond 2.5 texels the room is
    # exactly dark and the ground outside takes the open sun. Before the ray test: 1388 of
    # those inside points lit, up to 42% of the sun.
    scene, Pg, Tg, ground = _ground_and_walls()
    result = rb.bake(scene, rb.Settings(**SETTINGS))
    sun = np.asarray(SUN) / np.linalg.norm(SUN)
    open_sun = 100.0 * -sun[2]
    texel = 12.0 / 7.0 / 16.0
    xs = np.linspace(-1.995, 1.995, 267)                 # 1.5 cm steps
    X, Y = np.meshgrid(xs, xs)
    inside = np.stack([X.ravel(), Y.ravel()], 1)
    to_wall = np.minimum(2.0 - np.abs(inside[:, 0]), 2.0 - np.abs(inside[:, 1]))
    e_in = np.asarray(result.sample_irradiance(ground, *locate(Pg, Tg, inside)))[:, 0] / open_sun
    # Outside the wall the sun strikes (x = -2), beyond the corners' shadows (|y| < 1.5).
    D, Yo = np.meshgrid(np.array([2.5, 3.0, 4.0, 6.0]) * texel, np.linspace(-1.5, 1.5, 31))
    outside = np.stack([-2.0 - D.ravel(), Yo.ravel()], 1)
    e_out = np.asarray(result.sample_irradiance(ground, *locate(Pg, Tg, outside)))[:, 0] / open_sun
    far = to_wall > 2.5 * texel
    dots = int(np.count_nonzero(e_in[far] > 1e-4))
    print(f"inside, beyond 2.5 texels of the walls: {dots} of {far.sum()} points lit, brightest "
          f"{e_in[far].max():.2e} of the sun (within them up to {e_in[~far].max():.3f}); outside, "
          f"2.5-6 texels from the wall: E / open sun {e_out.min():.4f} ... {e_out.max():.4f}")
    assert dots == 0
    assert np.abs(e_out - 1.0).max() < 0.005
    assert e_in.max() < 1.005
