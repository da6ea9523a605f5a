"""Atlas pages of a chosen edge (addon/importer/charts.py and pages.py, bpy-free; issue 13):
groups of objects fill as few square pages as first-fit finds, every chart of a page inside
it and apart from the others, and a group larger than a page is made coarser until it fits."""
import importlib.util
import os

import numpy as np
import pytest
from scenes import chart_quads

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(REPO, "addon", "importer", f"{name}.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


charts, pages = _load("charts"), _load("pages")


def test_fill_never_overfills_and_keeps_groups_whole():
    rng = np.random.default_rng(5)
    areas = [int(a) for a in rng.integers(1, 400, size=60)]
    capacity = 1000
    filled = pages.fill(areas, capacity)
    seen = sorted(g for p in filled for g in p)
    assert seen == list(range(len(areas)))                  # every group once
    assert all(sum(areas[g] for g in p) <= capacity for p in filled)
    # First-fit decreasing: within 11/9 OPT + 1 pages; OPT >= the area bound.
    bound = int(np.ceil(sum(areas) / capacity))
    print(f"60 groups, {sum(areas)} texels: {len(filled)} pages of {capacity} (area bound {bound})")
    assert len(filled) <= 11 * bound / 9 + 1
    assert [p[0] for p in filled] == sorted(p[0] for p in filled)


def test_objects_of_mixed_sizes_share_a_fixed_page_without_overlap():
    objs = []
    for k, sides in enumerate(([4.0, 2.0], [0.6, 0.6, 0.6], [0.15, 1.1, 0.05])):
        polys, corners, loops, n = chart_quads(sides, start=10.0 * k)
        objs.append((polys, corners, loops, n, 32.0))
    page = charts.layout_page(objs, 32, page_edge=512)
    lay = page.layout
    assert (lay.width, lay.height) == (512, 512)
    assert len(np.unique(lay.texel_index)) == len(lay.texel_index)
    assert lay.texel_index.max() < 512 * 512
    free = charts.layout_page(objs, 32)             # the same charts on a page sized to them
    assert np.allclose(np.sort(lay.texel_edge), np.sort(free.layout.texel_edge))
    for uv in page.loop_uvs:
        assert np.all((uv >= 0.0) & (uv <= 1.0))


def test_a_group_larger_than_a_page_is_made_coarser_until_it_fits():
    polys, corners, loops, n = chart_quads([4.0] * 8)
    objs = [(polys, corners, loops, n, 64.0)]          # 8 charts of 512 texels at 64/m
    fitted, coarser, first, area = charts.fit_page(objs, 32, 512)
    # 16/m gives 66-texel sides, rounded up to 128: texels 4/126 m, 2.03x what 64/m asks.
    assert first == 8 * 512 * 512 and area == 8 * 128 * 128 and abs(coarser - 64 * 4 / 126) < 1e-9
    assert fitted == [(16.0, 8)]
    page = charts.layout_page([o[:4] + (fitted[0],) for o in objs], 32, page_edge=512)
    assert page.layout.texel_edge.max() <= 1.0 / 16.0 + 1e-12
    with pytest.raises(ValueError):                     # pack_squares refuses what cannot fit
        charts.pack_squares([512] * 5, side=1024)
    # A chart larger than the page is held at the page's edge, and that counts as coarser.
    one = [(polys[:2], corners[:2], loops[:2], 4, 256.0)]     # a 4 m quad at 256/m: 1024 texels
    fitted, coarser, first, area = charts.fit_page(one, 32, 512)
    assert (first, area, fitted) == (1024 ** 2, 512 ** 2, [(256.0, 32)])
    assert abs(coarser - 256 * 4 / 510) < 1e-9
    # Halved where the power-of-two rounding had given twice the texels: 4 m at 32/m needs
    # 130, rounded to 256; halved, 128 (126 inside the margin): 1.6% coarser than asked only.
    fitted, coarser, _, area = charts.fit_page([(polys, corners, loops, n, 32.0)], 32, 512)
    assert fitted == [(16.0, 16)] and area == 8 * 128 ** 2 and abs(coarser - 32 * 4 / 126) < 1e-9
