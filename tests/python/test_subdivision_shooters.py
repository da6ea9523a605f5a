"""Which shooters refine at shadow boundaries (paper 4; on by default, Settings.subdivision_levels
1): lamps, the sun and area lights, not reflecting surfaces (their shadows are soft, and
from a reflector's view most triangles near any object are partly hidden), not a shooter
with a negligible share of the light, and never for an edge no shot would cast."""
import re

import numpy as np
import pytest

import radbake_core as rb
import scenes
from scenes import box, grid


def _refined(scene, **kw):
    st = rb.bake(scene, rb.Settings(tile_size=16, max_iterations=60, **kw)).stats
    return st["refined_triangles"], st


def test_on_by_default_and_reported_with_its_cost():
    assert rb.Settings().subdivision_levels == 1 and not rb.Settings().subdivision_reflected
    n, st = _refined(scenes.demo_room(rb, 2)[0])
    eff = st["effects"]["adaptive_subdivision"]
    print(eff["reason"])
    assert n > 0 and eff["on"]
    # The reason states the growth it caused (from the tile sizes) and the time it took.
    m = re.search(r"(\d+) elements, \+(\d+)% for the refined tiles; ([\d.]+) s to detect and refine", eff["reason"])
    assert m, eff["reason"]
    plain = rb.bake(scenes.demo_room(rb, 2)[0], rb.Settings(tile_size=16, max_iterations=60, subdivision_levels=0))
    assert int(m.group(1)) == st["elements"] > plain.stats["elements"]  # the refined atlas's count
    assert abs(int(m.group(2)) / 100 - (st["elements"] / plain.stats["elements"] - 1)) < 0.03
    assert float(m.group(3)) == pytest.approx(st["seconds"]["subdivision"], abs=0.01)


def test_reflected_light_alone_refines_nothing_unless_asked():
    """A spot at mid-height aims at the ceiling: its hemisphere holds only the ceiling and the
    walls' upper halves, all in full view. The box on the floor is shadowed only from the
    ceiling's reflected light."""
    s = rb.Scene()
    P, T = box((-1, -1, 0), (1, 1, 2), 2)
    s.add_mesh(P, T, reflectance=0.7)
    Pb, Tb = box((-0.3, -0.3, 0.0), (0.3, 0.3, 0.5), 1, inward=False)
    s.add_mesh(Pb, Tb, reflectance=0.7)
    s.add_spot_light((0.0, 0.0, 1.2), (0.0, 0.0, 1.0), 20.0, 1.2, 0.2)
    n, st = _refined(s)
    assert n == 0, st["effects"]["adaptive_subdivision"]["reason"]
    assert "no lamp, sun or emissive triangle saw a shadow boundary" in st["effects"]["adaptive_subdivision"]["reason"]
    n_all, _ = _refined(s, subdivision_reflected=True)  # the paper's: every first shot looks
    print(f"refined: direct light only {n}, every shooter {n_all}")
    assert n_all > 0


def test_direct_light_refines_fewer_than_every_shooter():
    scene = scenes.demo_room(rb, 2)[0]
    n, _ = _refined(scene)
    n_all, _ = _refined(scene, subdivision_reflected=True)
    print(f"demo room: area light {n}, every shooter {n_all} triangles refined")
    assert 0 < n < n_all



def test_refining_a_lit_triangle_keeps_the_unshot_power_selection_ranks_by():
    """A reflector's refinement resamples the residual of triangles that hold unshot light.
    Selection reads each element's area beside its residual (select_triangles.comp), so the
    refined elements must carry theirs: the selection's unshot power (1 - shot_fraction) and
    the one summed from the elements after the solve (unshot_power) are the same sum. With
    the old, larger elements' areas left there it read 100% unshot after 5 iterations."""
    scene = scenes.demo_room(rb)[0]
    for iterations in (5, 20):
        st = rb.bake(scene, rb.Settings(tile_size=8, max_iterations=iterations, subdivision_reflected=True)).stats
        assert st["refined_triangles"] > 0
        selected = 1.0 - st["shot_fraction"]
        summed = st["unshot_power"] / st["emitted_power"]
        print(f"{iterations} iterations: {st['refined_triangles']} refined, unshot {selected:.9f} / {summed:.9f}")
        assert 0.3 < summed < 0.7
        assert selected == pytest.approx(summed, rel=1e-5)

def test_no_refinement_where_no_shot_casts_a_shadow():
    """A plane 4-6 m beside a point lamp, 0.5 m below it, near the lamp map's horizon: with
    an exact depth test its far triangle read 7% hidden behind its coplanar neighbour."""
    s = rb.Scene()
    P, T = grid(1.0, 1, z=0.5, center=(5.0, 0.0))
    s.add_mesh(P, T, reflectance=0.5)
    s.add_point_light((0.0, 0.0, 1.0), 1.0)
    n, st = _refined(s)
    assert n == 0, st["effects"]["adaptive_subdivision"]["reason"]


def test_a_negligible_shooter_refines_nothing():
    """The same occluder over a floor twice, far apart, under lamps 1e6 apart in power: only
    the bright lamp's scene refines (the dim lamp holds 1e-6 of the light)."""
    s = rb.Scene()
    ids = []
    for x0 in (0.0, 50.0):
        P, T = grid(2.0, 2, center=(x0, 0.0))
        ids.append(s.add_mesh(P, T, reflectance=0.5))
        Po, To = grid(0.3, 1, z=1.0, down=True, center=(x0, 0.0))
        s.add_mesh(Po, To, reflectance=0.0)
    s.add_point_light((0.0, 0.0, 2.0), 1e3)
    s.add_point_light((50.0, 0.0, 2.0), 1e-3)
    r = rb.bake(s, rb.Settings(tile_size=16, max_iterations=4))
    sizes = [set(np.asarray(r.tile_sizes(m)).tolist()) for m in ids]
    print("tile sizes under the bright and the dim lamp:", sizes)
    assert max(sizes[0]) > 16 and sizes[1] == {16}


def _panel_over_occluder(half):
    """A 4 m floor (1 m quads, 16-texel tiles: ~6 cm texels), a 0.6 m square occluder 1 m up
    and a downward panel of half-size `half` 2 m up, 20 W in all whatever its size. Its
    shadow's penumbra on the floor is about the panel's size across: 2·half·(1 m / 1 m)."""
    s = rb.Scene()
    P, T = grid(2.0, 4)
    s.add_mesh(P, T, reflectance=0.5)
    Po, To = grid(0.3, 1, z=1.0, down=True)
    s.add_mesh(Po, To, reflectance=0.5)
    Pe, Te = grid(half, 1, z=2.0, down=True)
    s.add_mesh(Pe, Te, reflectance=0.0, emission=np.full((len(Te), 3), 20.0 / (2 * half) ** 2))
    return s


def test_a_penumbra_wider_than_two_texels_is_not_refined():
    """A 1 m panel's shadow edge is a ~0.7 m penumbra, a dozen texels: already resolved, so
    not refined (and said); a 4 cm panel's is ~3 cm, under a texel: refined."""
    n_wide, st_wide = _refined(_panel_over_occluder(0.5))
    n_sharp, st_sharp = _refined(_panel_over_occluder(0.02))
    reason = st_wide["effects"]["adaptive_subdivision"]["reason"]
    print(f"1 m panel: {n_wide} refined, {st_wide['penumbra_resolved']} left ({reason}); "
          f"4 cm panel: {n_sharp} refined, {st_sharp['penumbra_resolved']} left")
    assert n_sharp > 0 and st_sharp["penumbra_resolved"] == 0
    assert n_wide == 0 and st_wide["penumbra_resolved"] > 0
    assert "left as they are (penumbra over 2 texels wide)" in reason
