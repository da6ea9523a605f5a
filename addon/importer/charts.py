"""Lightmap layout for one object: one square chart per polygon.  bpy-free.

Why not the solver's atlas UVs directly: the core gives every *triangle* its own tile, but a
Blender UV layer stores one UV per *loop*, and the loops of a quad or n-gon are shared by
its triangles — two tiles cannot both own them.  So each polygon gets its own chart (its
loops are used by no other polygon), laid out in a grid, and every texel is filled by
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


def layout(tri_polys, tri_corners, tri_loops, loop_count, chart_size, margin=1.0):
    polys, chart_of_tri = np.unique(tri_polys, return_inverse=True)
    n_charts = len(polys)
    cols = int(np.ceil(np.sqrt(n_charts)))
    rows = int(np.ceil(n_charts / cols))
    s = int(chart_size)
    xy = _project(chart_of_tri, n_charts, tri_corners)        # (T,3,2) in the chart plane
    lo = np.full((n_charts, 2), np.inf)
    hi = np.full((n_charts, 2), -np.inf)
    np.minimum.at(lo, chart_of_tri, xy.min(axis=1))
    np.maximum.at(hi, chart_of_tri, xy.max(axis=1))
    extent = np.maximum(hi - lo, 1e-12)
    origin = np.stack([chart_of_tri % cols, chart_of_tri // cols], axis=1) * s   # (T,2) texels
    # Texel coordinates of each corner: bbox -> [margin, s - margin] inside the chart.
    local = (xy - lo[chart_of_tri][:, None, :]) / extent[chart_of_tri][:, None, :]
    texel_xy = origin[:, None, :] + margin + local * (s - 2 * margin)
    loop_uv = np.zeros((loop_count, 2))
    size = np.array([cols * s, rows * s], dtype=np.float64)
    loop_uv[tri_loops.reshape(-1)] = (texel_xy / size).reshape(-1, 2)
    tri, bary, index = _fill(chart_of_tri, n_charts, cols, s, texel_xy, cols * s)
    return ChartLayout(width=cols * s, height=rows * s, loop_uv=loop_uv,
                       texel_tri=tri, texel_bary=bary, texel_index=index)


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


def _fill(chart_of_tri, n_charts, cols, s, texel_xy, width):
    """For every texel of every chart: the polygon's triangle it lies in (or is nearest)."""
    j, i = np.mgrid[0:s, 0:s]
    centres = np.stack([i.ravel() + 0.5, j.ravel() + 0.5], axis=1)        # (s²,2)
    best = np.full((n_charts, s * s), -np.inf)
    best_tri = np.zeros((n_charts, s * s), dtype=np.int64)
    best_bary = np.zeros((n_charts, s * s, 2))
    # Triangles of one polygon share a chart: handle them rank by rank so that within a
    # pass every chart is written by at most one triangle (plain vectorised assignment).
    order = np.argsort(chart_of_tri, kind='stable')
    sorted_charts = chart_of_tri[order]
    starts = np.searchsorted(sorted_charts, sorted_charts, side='left')
    rank = np.empty(len(order), dtype=np.int64)
    rank[order] = np.arange(len(order)) - starts
    for r in range(int(rank.max()) + 1):
        tris = np.nonzero(rank == r)[0]
        c = chart_of_tri[tris]
        origin = np.stack([c % cols, c // cols], axis=1) * s
        b = _barycentric(texel_xy[tris] - origin[:, None, :], centres)   # (t,s²,3)
        score = b.min(axis=2)
        better = score > best[c]
        b = np.clip(b, 0.0, None)
        b /= np.maximum(b.sum(axis=2, keepdims=True), 1e-30)
        best[c] = np.where(better, score, best[c])
        best_tri[c] = np.where(better, tris[:, None], best_tri[c])
        best_bary[c] = np.where(better[..., None], b[..., 1:], best_bary[c])
    chart = np.repeat(np.arange(n_charts), s * s)
    x = (chart % cols) * s + np.tile(i.ravel(), n_charts)
    y = (chart // cols) * s + np.tile(j.ravel(), n_charts)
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
