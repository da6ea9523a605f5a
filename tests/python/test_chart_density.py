"""Lightmap charts at a texel density (addon/importer/charts.py, bpy-free; issue 13): every
polygon's chart follows its size, the charts pack without overlap, and one density gives one
texel size within the power-of-two rounding, where fixed charts give each polygon the same
texel count whatever its size."""
import importlib.util
import os

import numpy as np
from scenes import chart_quads

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_spec = importlib.util.spec_from_file_location("charts", os.path.join(REPO, "addon", "importer", "charts.py"))
charts = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(charts)


SIDES = [4.0, 0.6, 0.15, 2.0, 0.6, 1.1, 0.05]


def test_one_density_gives_one_texel_size_within_rounding():
    polys, corners, loops, n = chart_quads(SIDES)
    fixed = charts.layout(polys, corners, loops, n, 32)
    dense = charts.layout(polys, corners, loops, n, 32, density=32.0)
    spread_fixed = fixed.texel_edge.max() / fixed.texel_edge.min()
    inner = np.array(SIDES) * 32.0 + 2.0  # what each chart needs, texels
    free = (inner > 4.0) & (inner < 1024.0)  # not held at the smallest or largest chart
    e = dense.texel_edge[free]
    print(f"texel edge: fixed charts {fixed.texel_edge.min():.4f}-{fixed.texel_edge.max():.4f} "
          f"(x{spread_fixed:.0f}), at 32/m {e.min():.4f}-{e.max():.4f} (x{e.max() / e.min():.2f})")
    assert spread_fixed > 50.0                       # the issue's ~30x, here 80x
    assert np.all(e <= 1.0 / 32.0 + 1e-12)           # rounded up: never coarser than asked
    assert np.all(e > 0.5 / 32.0)                    # and within one power of two of it
    assert e.max() / e.min() < 2.0
    # The 5 cm quad sits at the smallest chart (4 texels): its texel is finer still.
    assert dense.texel_edge[6] < 1.0 / 32.0


def test_packed_charts_cover_distinct_texels_inside_the_image():
    polys, corners, loops, n = chart_quads(SIDES)
    lay = charts.layout(polys, corners, loops, n, 32, density=32.0)
    idx = lay.texel_index
    assert len(np.unique(idx)) == len(idx)           # no texel owned twice
    assert idx.min() >= 0 and idx.max() < lay.width * lay.height
    assert np.all((lay.loop_uv >= 0.0) & (lay.loop_uv <= 1.0))
    sizes = charts.chart_sizes(np.array(SIDES), 32.0)
    assert len(idx) == int((sizes ** 2).sum())      # every chart's texels, once
    # Gapless packing: the image is at most the charts' area rounded to the packing square.
    assert lay.width * lay.height <= 2 * int((sizes ** 2).sum()) + int(sizes.max()) ** 2


def test_pack_squares_never_overlaps():
    rng = np.random.default_rng(3)
    sizes = 2 ** rng.integers(2, 8, size=300)
    origins, w, h = charts.pack_squares(sizes)
    owner = np.full((h, w), -1)
    for k, (o, s) in enumerate(zip(origins, sizes)):
        block = owner[o[1]:o[1] + s, o[0]:o[0] + s]
        assert block.shape == (s, s) and np.all(block == -1), k
        block[:] = k
    # Each chart starts at a multiple of its own edge: a 4x4 compression block or a mip level
    # up to the smallest chart's edge never mixes two charts.
    assert np.all(origins % sizes[:, None] == 0)
    used = (owner >= 0).sum()
    assert used == int((sizes ** 2).sum())
    print(f"300 charts: {used} texels in a {w} x {h} image ({used / (w * h):.0%} used)")
    assert used / (w * h) > 0.8


def test_density_zero_keeps_the_fixed_grid():
    polys, corners, loops, n = chart_quads(SIDES)
    lay = charts.layout(polys, corners, loops, n, 16)
    cols = int(np.ceil(np.sqrt(len(SIDES))))
    assert (lay.width, lay.height) == (cols * 16, int(np.ceil(len(SIDES) / cols)) * 16)
    assert len(lay.texel_index) == len(SIDES) * 16 * 16


def test_filling_in_runs_gives_the_same_layout():
    # FILL_TEXELS bounds the memory of one pass; runs of one chart must give the same texels.
    polys, corners, loops, n = chart_quads(SIDES * 4)
    whole = charts.layout(polys, corners, loops, n, 32, density=32.0)
    saved = charts.FILL_TEXELS
    try:
        charts.FILL_TEXELS = 1
        runs = charts.layout(polys, corners, loops, n, 32, density=32.0)
    finally:
        charts.FILL_TEXELS = saved
    order_w, order_r = np.argsort(whole.texel_index), np.argsort(runs.texel_index)
    assert np.array_equal(whole.texel_index[order_w], runs.texel_index[order_r])
    assert np.array_equal(whole.texel_tri[order_w], runs.texel_tri[order_r])
    assert np.allclose(whole.texel_bary[order_w], runs.texel_bary[order_r])
