"""Lightmap texels of a UV map the user made (their own lightmap UVs), bpy-free.

For every texel of a (height, width) image: the triangle whose UV triangle holds the texel's
centre, with the centre's barycentrics (the surface point it shows); texels within `gutter`
8-neighbour steps of a triangle but in none (the gutter between UV islands) take the nearest point of
the nearest triangle, so bilinear filtering and mip levels at an island's border read that
island's own light extended outward (a dilation by nearest surface point, not a blur of the
neighbour's texels).  Texels two triangles both hold (an overlapping UV map) are counted.
"""
from dataclasses import dataclass

import numpy as np

# Candidate texels per pass: ~100 bytes each in the temporaries.
CHUNK_TEXELS = 1 << 20


@dataclass
class UvRaster:
    width: int
    height: int
    texel_tri: np.ndarray      # (N,) triangle of each texel shown
    texel_bary: np.ndarray     # (N,2) (u, v): point = (1-u-v)·p0 + u·p1 + v·p2
    texel_index: np.ndarray    # (N,) flat index into the (height, width) image
    overlapping: int = 0       # texels inside two or more triangles
    outside: int = 0           # triangles with a corner outside [0, 1]²


def rasterize(tri_uv, width, height, gutter=2):
    """tri_uv: (T,3,2) UV of every triangle's corners, [0,1]², v up (row 0 = bottom).  The
    gutter: every texel up to `gutter` 8-neighbour steps from a texel a triangle touches,
    i.e. whose centre is within (gutter + 1/2)·√2 texels of it (nearest triangle wins)."""
    tri_uv = np.asarray(tri_uv, dtype=np.float64)
    gutter = (gutter + 0.5) * np.sqrt(2.0)
    outside = int(np.count_nonzero(np.any((tri_uv < 0.0) | (tri_uv > 1.0), axis=(1, 2))))
    xy = tri_uv * np.array([width, height], dtype=np.float64)
    lo = np.floor(xy.min(axis=1) - gutter - 0.5).astype(np.int64)
    hi = np.ceil(xy.max(axis=1) + gutter - 0.5).astype(np.int64)
    lo = np.maximum(lo, 0)
    hi = np.minimum(hi, np.array([width - 1, height - 1]))
    span = np.maximum(hi - lo + 1, 0)
    counts = span[:, 0] * span[:, 1]
    found = []                                  # (texel, distance, triangle, u, v, strictly inside)
    start = 0
    while start < len(counts):
        stop = start + 1
        total = counts[start]
        while stop < len(counts) and total + counts[stop] <= CHUNK_TEXELS:
            total += counts[stop]
            stop += 1
        found.append(_candidates(xy, lo, span, counts, start, stop, width, gutter))
        start = stop
    texel, dist, tri, u, v, strict = (np.concatenate(a) for a in zip(*found)) if found else \
        (np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64), np.zeros(0), np.zeros(0), np.zeros(0, bool))
    inside_per_texel = np.bincount(texel[strict], minlength=width * height) if len(texel) else np.zeros(1)
    order = np.lexsort((tri, dist, texel))      # nearest first; ties: the lower triangle
    texel, dist, tri, u, v = texel[order], dist[order], tri[order], u[order], v[order]
    first = np.ones(len(texel), dtype=bool)
    first[1:] = texel[1:] != texel[:-1]
    return UvRaster(width=width, height=height, texel_tri=tri[first],
                    texel_bary=np.stack([u[first], v[first]], axis=1), texel_index=texel[first],
                    overlapping=int(np.count_nonzero(inside_per_texel > 1)), outside=outside)


def _candidates(xy, lo, span, counts, start, stop, width, gutter):
    """Every texel of the triangles start..stop's bounding boxes (grown by the gutter) that
    lies within the gutter of its triangle, with the nearest point's barycentrics."""
    n = counts[start:stop]
    tri = np.repeat(np.arange(start, stop), n)
    k = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)
    w = span[tri, 0]
    px = lo[tri, 0] + k % w
    py = lo[tri, 1] + k // w
    p = np.stack([px + 0.5, py + 0.5], axis=1)
    a, b, c = xy[tri, 0], xy[tri, 1], xy[tri, 2]
    v0, v1 = b - a, c - a
    det = v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0]
    d = p - a
    ok = np.abs(det) > 1e-12
    sdet = np.where(ok, det, 1.0)
    u = (d[:, 0] * v1[:, 1] - d[:, 1] * v1[:, 0]) / sdet
    v = (v0[:, 0] * d[:, 1] - v0[:, 1] * d[:, 0]) / sdet
    inside = ok & (u >= 0.0) & (v >= 0.0) & (u + v <= 1.0)
    strict = ok & (u > 1e-6) & (v > 1e-6) & (u + v < 1.0 - 1e-6)
    # Outside: the nearest point on the three edges (as barycentrics of that edge's ends).
    best = np.full(len(p), np.inf)
    bu, bv = np.zeros(len(p)), np.zeros(len(p))
    for e0, e1, corner in ((a, b, (0, 1)), (b, c, (1, 2)), (c, a, (2, 0))):
        e = e1 - e0
        t = np.clip(np.sum((p - e0) * e, axis=1) / np.maximum(np.sum(e * e, axis=1), 1e-30), 0.0, 1.0)
        dist = np.linalg.norm(p - (e0 + t[:, None] * e), axis=1)
        better = dist < best
        best = np.where(better, dist, best)
        w3 = np.zeros((len(p), 3))
        w3[:, corner[0]] = 1.0 - t
        w3[:, corner[1]] = t
        bu = np.where(better, w3[:, 1], bu)
        bv = np.where(better, w3[:, 2], bv)
    dist = np.where(inside, 0.0, best)
    u = np.where(inside, u, bu)
    v = np.where(inside, v, bv)
    keep = dist <= gutter
    return py[keep] * width + px[keep], dist[keep], tri[keep], u[keep], v[keep], strict[keep]


def image_edge(world_area, uv_area, density, minimum=16, maximum=8192):
    """Power-of-two image edge giving `density` texels per metre on average over a surface of
    `world_area` m² that covers `uv_area` of the unit UV square."""
    if uv_area <= 0.0 or world_area <= 0.0:
        return minimum
    need = np.sqrt(world_area / uv_area) * float(density)
    return int(np.clip(2 ** np.ceil(np.log2(max(need, 1.0))), minimum, maximum))
