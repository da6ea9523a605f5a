"""Lightmap layout for one object: one square chart per polygon.  bpy-free.

Why not the solver's atlas UVs directly: the core gives every *triangle* its own tile, but a
Blender UV layer stores one UV per *loop*, and the loops of a quad or n-gon are shared by
its triangles — two tiles cannot both own them.  So each polygon gets its own chart (its
loops are used by no other polygon), laid out in a grid (or, at a texel density, sized by
the polygon and packed: pack_squares), and every texel is filled by
sampling the solver's result at the surface point it shows (result.sample).  This works for
any polygon, any number of atlas pages, and linked duplicates (the layout depends only on
the polygon's shape, not its placement).

Each chart maps the polygon's bounding box in its own plane onto the chart's inner square
(a `margin`-texel border is left around it); border texels sample the polygon's nearest
point, so bilinear filtering at the polygon's edge never mixes in a neighbour's light.
"""
from dataclasses import dataclass

import numpy as np


@dataclass
class ChartLayout:
    width: int
    height: int
    loop_uv: np.ndarray        # (L,2) UV of every loop in [0,1], v up
    texel_tri: np.ndarray      # (N,) object-level triangle index per chart texel
    texel_bary: np.ndarray     # (N,2) (u,v): point = (1-u-v)·p0 + u·p1 + v·p2
    texel_index: np.ndarray    # (N,) flat index into the (height, width) image
    texel_edge: np.ndarray = None  # (charts,) texel edge of each chart, units of the corners


def layout(tri_polys, tri_corners, tri_loops, loop_count, chart_size, margin=1.0, density=0.0,
           max_chart=1024, page_edge=0):
    """density > 0 (texels per unit of tri_corners): each polygon's chart edge is the power of
    two that gives its longer bounding-box side that many texels per unit (at least 4, at most
    max_chart), and the charts are packed by size (pack_squares); 0: every chart is
    chart_size, on a grid.  density and chart_size may also be one value per triangle
    (layout_page: the objects of a page each at their own).  page_edge > 0 (a power of two):
    the image is that square, the charts packed into it (their area must fit: fit_page)."""
    chart_of_tri, sizes, xy, lo, extent = _frame(tri_polys, tri_corners, chart_size, margin, density, max_chart)
    n_charts = len(sizes)
    if page_edge:
        origins, width, height = pack_squares(sizes, side=int(page_edge))
    elif np.ndim(density) or np.ndim(chart_size) or np.any(np.asarray(density) > 0.0):
        origins, width, height = pack_squares(sizes)
    else:
        cols = int(np.ceil(np.sqrt(n_charts)))
        rows = int(np.ceil(n_charts / cols))
        s = int(chart_size)
        origins = np.stack([np.arange(n_charts) % cols, np.arange(n_charts) // cols], axis=1) * s
        width, height = cols * s, rows * s
    # Texel coordinates of each corner: bbox -> [margin, s - margin] inside the chart.
    local = (xy - lo[chart_of_tri][:, None, :]) / extent[chart_of_tri][:, None, :]
    inner = (sizes[chart_of_tri] - 2 * margin)[:, None, None]
    texel_xy = origins[chart_of_tri][:, None, :] + margin + local * inner
    loop_uv = np.zeros((loop_count, 2))
    size = np.array([width, height], dtype=np.float64)
    loop_uv[tri_loops.reshape(-1)] = (texel_xy / size).reshape(-1, 2)
    parts = [_fill(chart_of_tri, chunk, int(s), origins, texel_xy, width)
             for s in np.unique(sizes) for chunk in _chunks(np.nonzero(sizes == s)[0], int(s))]
    tri, bary, index = (np.concatenate(a) for a in zip(*parts))
    return ChartLayout(width=width, height=height, loop_uv=loop_uv,
                       texel_tri=tri, texel_bary=bary, texel_index=index,
                       texel_edge=extent.max(axis=1) / (sizes - 2 * margin))


def _per_chart(value, chart_of_tri, n_charts):
    """A scalar, or one value per triangle taken per chart (a polygon's triangles agree)."""
    value = np.asarray(value, dtype=np.float64)
    if not value.ndim:
        return np.full(n_charts, float(value))
    out = np.zeros(n_charts)
    out[chart_of_tri] = value
    return out


def _frame(tri_polys, tri_corners, chart_size, margin, density, max_chart):
    """Each triangle's chart, each chart's edge (texels), and the corners in the chart plane
    with each chart's bounding box: (chart_of_tri, sizes, xy, lo, extent)."""
    polys, chart_of_tri = np.unique(tri_polys, return_inverse=True)
    n_charts = len(polys)
    density = _per_chart(density, chart_of_tri, n_charts)
    fixed = _per_chart(chart_size, chart_of_tri, n_charts)
    xy = _project(chart_of_tri, n_charts, tri_corners)        # (T,3,2) in the chart plane
    lo = np.full((n_charts, 2), np.inf)
    hi = np.full((n_charts, 2), -np.inf)
    np.minimum.at(lo, chart_of_tri, xy.min(axis=1))
    np.maximum.at(hi, chart_of_tri, xy.max(axis=1))
    extent = np.maximum(hi - lo, 1e-12)
    sizes = _sizes(extent.max(axis=1), density, fixed, margin, max_chart)
    return chart_of_tri, sizes, xy, lo, extent


def _sizes(side, density, fixed, margin, max_chart):
    """Chart edges of bounding-box sides `side`: chart_sizes where density > 0, else fixed."""
    return np.where(density > 0.0, chart_sizes(side, np.maximum(density, 1e-30), margin, max_chart),
                    fixed).astype(np.int64)


@dataclass
class PageLayout:
    """One image holding the charts of several objects (importer/pages.py)."""
    layout: ChartLayout        # texel_tri indexes the objects' triangles concatenated
    tri_start: np.ndarray      # (objects+1,) first triangle of each object in that order
    loop_uvs: list             # per object: (L,2) UV of its loops on the page
    chart_object: np.ndarray   # (charts,) which object each chart (texel_edge) belongs to

    def object_of(self, tri):
        return np.searchsorted(self.tri_start, tri, side='right') - 1


def layout_page(objects, chart_size, margin=1.0, max_chart=1024, page_edge=0):
    """objects: [(tri_polys, tri_corners, tri_loops, loop_count, density)] as layout() takes
    them, packed into one page, each at its density (> 0) or at chart_size (0); density may
    also be (density, chart edge) for an object fit_page made coarser.  page_edge: as layout()."""
    counts = [len(o[0]) for o in objects]
    tri_start = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    loop_start = np.concatenate([[0], np.cumsum([o[3] for o in objects])]).astype(np.int64)
    poly_start = np.concatenate([[0], np.cumsum([int(o[0].max()) + 1 if len(o[0]) else 0
                                                  for o in objects])]).astype(np.int64)
    polys = np.concatenate([o[0] + poly_start[k] for k, o in enumerate(objects)])
    corners = np.concatenate([o[1] for o in objects])
    loops = np.concatenate([o[2] + loop_start[k] for k, o in enumerate(objects)])
    pairs = [o[4] if isinstance(o[4], tuple) else (float(o[4]), chart_size) for o in objects]
    densities = [float(d) for d, _ in pairs]
    edges = [int(c) for _, c in pairs]
    if page_edge or len(set(edges)) > 1 or (any(d > 0.0 for d in densities) and
                                            not all(d > 0.0 for d in densities)):
        density, chart_size = np.repeat(densities, counts), np.repeat(edges, counts)
    else:         # the old page: all at their density, or all at chart_size on a grid
        density = np.repeat(densities, counts) if all(d > 0.0 for d in densities) else 0.0
    lay = layout(polys, corners, loops, int(loop_start[-1]), chart_size, margin=margin,
                 density=density, max_chart=min(max_chart, page_edge) if page_edge else max_chart,
                 page_edge=page_edge)
    used = np.unique(polys)                      # chart k is the k-th polygon id in use
    chart_object = np.searchsorted(poly_start, used, side='right') - 1
    loop_uvs = [lay.loop_uv[loop_start[k]:loop_start[k + 1]] for k in range(len(objects))]
    return PageLayout(layout=lay, tri_start=tri_start, loop_uvs=loop_uvs, chart_object=chart_object)


def fit_page(objects, chart_size, page_edge, margin=1.0, max_chart=1024):
    """objects as layout_page takes them (density plain numbers), together on one page of
    page_edge (a power of two; no chart above it): the (density, chart edge) pairs that fit,
    each halved together as often as needed (the charts are powers of two, so any set whose
    area fits a power-of-two square packs into it); how much coarser than asked the worst
    chart's texel is (its edge over 1/density, or over a chart_size chart's texel; up to 1
    where the power-of-two rounding still covers it); and the area (texels) at first and now
    (now still above page_edge² where even the smallest charts do not fit)."""
    pairs = [(float(o[4]), int(chart_size)) for o in objects]
    cap = min(max_chart, page_edge)
    # Each object's chart sides, projected once: the sizes at any density follow from them.
    sides = [_frame(o[0], o[1], chart_size, margin, 0.0, cap)[4].max(axis=1) if len(o[0]) else np.zeros(0)
             for o in objects]

    def sizes(p, most=cap):
        return [_sizes(side, d, c, margin, most) for side, (d, c) in zip(sides, p)]

    def area(s):
        return int(sum(int(np.sum(x * x)) for x in s))
    first = area(sizes(pairs, max_chart))
    now = sizes(pairs)
    while area(now) > page_edge * page_edge:
        smaller = [(d * 0.5, max(c // 2, 4)) for d, c in pairs]
        fewer = sizes(smaller)
        if area(fewer) >= area(now):     # at the smallest charts: it cannot shrink further
            break
        pairs, now = smaller, fewer
    coarser = 1.0
    for o, side, n in zip(objects, sides, now):
        if not len(side):
            continue
        asked = 1.0 / o[4] if o[4] > 0.0 else side / (chart_size - 2 * margin)
        coarser = max(coarser, float(np.max(side / (n - 2 * margin) / asked)))
    return pairs, coarser, first, area(now)


def chart_sizes(side, density, margin=1.0, max_chart=1024):
    """Power-of-two chart edges giving a bounding-box side `side` `density` texels per unit
    inside the margin: rounded up, so a chart's texel is at most 1/density (and, by the
    power of two, above half of it, unless the chart is at 4 or max_chart)."""
    need = np.asarray(side, dtype=np.float64) * np.asarray(density, dtype=np.float64) + 2.0 * margin
    exp = np.ceil(np.log2(np.maximum(need, 4.0)))
    return np.minimum(2 ** exp, max_chart).astype(np.int64)


def pack_squares(sizes, side=0):
    """Origins (N,2) of power-of-two squares packed without overlap, and the image's width
    and height.  The squares, largest first, follow a Z-order (Morton) curve in units of the
    smallest, so each starts where a square of its size is aligned (every earlier square is
    a whole multiple of it) and there are no gaps; the curve runs through square blocks of
    the image's width stacked downwards (width: the power of two whose block holds half the
    charts' area, at least the largest chart), and the image ends at the last row used.
    side > 0 (a power of two): the image is that square, which must hold the charts' area
    (it then does: the curve has no gaps)."""
    sizes = np.asarray(sizes, dtype=np.int64)
    unit = int(sizes.min())
    order = np.argsort(-sizes, kind="stable")
    cells = (sizes[order] // unit) ** 2
    start = np.concatenate([[0], np.cumsum(cells)[:-1]])
    if side and (int(sizes.max()) > side or int((sizes * sizes).sum()) > side * side):
        raise ValueError(f"charts of {int((sizes * sizes).sum())} texels do not fit a {side}-texel page")
    block = side // unit if side else int(sizes.max()) // unit
    while not side and 2 * block * block < int(cells.sum()):
        block *= 2
    x, y = _morton_decode(start % (block * block))
    y = y + (start // (block * block)) * block
    origins = np.zeros((len(sizes), 2), dtype=np.int64)
    origins[order] = np.stack([x, y], axis=1) * unit
    if side:
        return origins, int(side), int(side)
    width = int((origins[:, 0] + sizes).max())
    height = int((origins[:, 1] + sizes).max())
    return origins, width, height


def _morton_decode(code):
    """(x, y) of Z-order indices: x from the even bits, y from the odd ones."""
    code = np.asarray(code, dtype=np.int64)
    x = np.zeros_like(code)
    y = np.zeros_like(code)
    for bit in range(31):
        x |= ((code >> (2 * bit)) & 1) << bit
        y |= ((code >> (2 * bit + 1)) & 1) << bit
    return x, y


def _project(chart_of_tri, n_charts, corners):
    """2D coordinates of every corner in its polygon's plane (rigid-motion invariant)."""
    e1 = corners[:, 1] - corners[:, 0]
    e2 = corners[:, 2] - corners[:, 0]
    normal = np.zeros((n_charts, 3))
    np.add.at(normal, chart_of_tri, np.cross(e1, e2))     # area-weighted polygon normal
    first = np.full(n_charts, -1)
    first[chart_of_tri[::-1]] = np.arange(len(chart_of_tri))[::-1]
    n = normal / np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-30)
    u = e1[first] - n * np.sum(e1[first] * n, axis=1, keepdims=True)
    u /= np.maximum(np.linalg.norm(u, axis=1, keepdims=True), 1e-30)
    v = np.cross(n, u)
    rel = corners - corners[first, 0][chart_of_tri][:, None, :]
    return np.stack([np.einsum('tkc,tc->tk', rel, u[chart_of_tri]),
                     np.einsum('tkc,tc->tk', rel, v[chart_of_tri])], axis=2)


# Texels filled per _fill call: its barycentric arrays are ~24 bytes per texel per triangle of
# a pass, so a 10 000-polygon object at 64-texel charts would ask ~1 GB in one go.
FILL_TEXELS = 1 << 20


def _chunks(charts, s):
    """The charts of edge s in runs of at most FILL_TEXELS texels (at least one chart)."""
    n = max(1, FILL_TEXELS // (s * s))
    return [charts[k:k + n] for k in range(0, len(charts), n)]


def _fill(chart_of_tri, charts, s, origins, texel_xy, width):
    """For every texel of the charts `charts` (all of edge s): the polygon's triangle it lies
    in (or is nearest)."""
    j, i = np.mgrid[0:s, 0:s]
    centres = np.stack([i.ravel() + 0.5, j.ravel() + 0.5], axis=1)        # (s²,2)
    slot = np.full(len(origins), -1, dtype=np.int64)
    slot[charts] = np.arange(len(charts))
    best = np.full((len(charts), s * s), -np.inf)
    best_tri = np.zeros((len(charts), s * s), dtype=np.int64)
    best_bary = np.zeros((len(charts), s * s, 2))
    mine = np.nonzero(slot[chart_of_tri] >= 0)[0]
    # Triangles of one polygon share a chart: handle them rank by rank so that within a
    # pass every chart is written by at most one triangle (plain vectorised assignment).
    order = mine[np.argsort(chart_of_tri[mine], kind='stable')]
    sorted_charts = chart_of_tri[order]
    starts = np.searchsorted(sorted_charts, sorted_charts, side='left')
    rank = np.empty(len(chart_of_tri), dtype=np.int64)
    rank[order] = np.arange(len(order)) - starts
    for r in range(int(rank[mine].max()) + 1 if len(mine) else 0):
        tris = mine[rank[mine] == r]
        c = slot[chart_of_tri[tris]]
        b = _barycentric(texel_xy[tris] - origins[chart_of_tri[tris]][:, None, :], centres)   # (t,s²,3)
        score = b.min(axis=2)
        better = score > best[c]
        b = np.clip(b, 0.0, None)
        b /= np.maximum(b.sum(axis=2, keepdims=True), 1e-30)
        best[c] = np.where(better, score, best[c])
        best_tri[c] = np.where(better, tris[:, None], best_tri[c])
        best_bary[c] = np.where(better[..., None], b[..., 1:], best_bary[c])
    x = np.repeat(origins[charts, 0], s * s) + np.tile(i.ravel(), len(charts))
    y = np.repeat(origins[charts, 1], s * s) + np.tile(j.ravel(), len(charts))
    return best_tri.ravel(), best_bary.reshape(-1, 2), y * width + x


def _barycentric(tri_xy, p):
    """Barycentric coordinates (t,K,3) of points p (K,2) in 2D triangles tri_xy (t,3,2)."""
    a, b, c = tri_xy[:, 0], tri_xy[:, 1], tri_xy[:, 2]
    v0, v1 = b - a, c - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    det = np.where(np.abs(det) < 1e-30, 1e-30, det)
    d = p[None, :, :] - a[:, None, :]
    u = (d[..., 0] * v1[:, None, 1] - d[..., 1] * v1[:, None, 0]) / det[:, None]
    v = (v0[:, None, 0] * d[..., 1] - v0[:, None, 1] * d[..., 0]) / det[:, None]
    return np.stack([1.0 - u - v, u, v], axis=2)
