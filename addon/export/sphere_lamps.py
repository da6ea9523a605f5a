"""Point lamps with a radius as the spheres Cycles shines them from (soft shadows).  bpy-free.

Cycles' point lamp of radius r is a uniformly bright sphere: above a receiver it lights
exactly as a point of the same intensity, but an occluder casts a penumbra as wide as r times
(receiver distance − occluder distance) / occluder distance.  RadBake bakes the sphere as a
one-sided emissive icosphere (outward normals, reflectance 0) only where that penumbra can be
seen: when r reaches half a texel of the lightmaps (the area-weighted median texel of the
receivers).  Below that the shadow edge is sharper than a texel either way and the cheaper
point (one shot instead of one per emitter block) is kept; the report says which and why.
"""
import math

import numpy as np

SUBDIVISIONS = 1           # 80 triangles: a penumbra profile within ~1% of the sphere's
VISIBLE_TEXELS = 0.5       # radius / median texel edge from which the sphere is baked
# Its own tile edge: nobody reads the sphere's lightmap, and a small tile shoots from one
# block per face (80 shots) instead of a receiver tile's ~10 (800 at tile 32).
TILE = 8


def icosphere(subdivisions=SUBDIVISIONS):
    """Unit icosphere: (V,3) points on the sphere, (T,3) triangles wound outward."""
    t = (1.0 + math.sqrt(5.0)) / 2.0
    p = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    tris = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
            (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
            (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    pts = [np.array(v, dtype=np.float64) / np.linalg.norm(v) for v in p]
    for _ in range(subdivisions):
        mid = {}

        def middle(a, b):
            key = (min(a, b), max(a, b))
            if key not in mid:
                m = pts[a] + pts[b]
                pts.append(m / np.linalg.norm(m))
                mid[key] = len(pts) - 1
            return mid[key]
        tris = [n for a, b, c in tris for n in
                ((a, middle(a, b), middle(c, a)), (b, middle(b, c), middle(a, b)),
                 (c, middle(c, a), middle(b, c)),
                 (middle(a, b), middle(b, c), middle(c, a)))]
    return np.array(pts), np.array(tris, dtype=np.int32)


def _areas(pos, tris):
    """Per-triangle areas (m²).  (area_shapes.world_area sums the same; this module stays
    importable on its own, for tests/python/test_sphere_lamps.py.)"""
    return 0.5 * np.linalg.norm(np.cross(pos[tris[:, 1]] - pos[tris[:, 0]],
                                         pos[tris[:, 2]] - pos[tris[:, 0]]), axis=1)


def median_texel(meshes, tile):
    """Area-weighted median texel edge (m) of the receivers: a triangle fills half of its
    tile × tile texel square, so its texel edge is sqrt(2 A) / tile."""
    areas = [_areas(m.positions, m.triangles) for m in meshes]
    if not areas:
        return 0.0
    a = np.concatenate(areas)
    a = a[a > 0.0]
    if a.size == 0:
        return 0.0
    edge = np.sqrt(2.0 * a) / float(tile)
    order = np.argsort(edge)
    cum = np.cumsum(a[order])
    return float(edge[order][np.searchsorted(cum, 0.5 * cum[-1])])


def visible(radius, texel):
    """Whether a lamp of this radius casts penumbrae the lightmaps can show."""
    return radius > 0.0 and texel > 0.0 and radius >= VISIBLE_TEXELS * texel


def sphere_mesh(centre, radius, intensity):
    """(positions, triangles, exitance) of the emissive sphere for a lamp of `intensity`
    (W/sr per channel): it radiates the point lamp's power 4π I over the mesh's own area
    (the inscribed polyhedron is a few percent smaller than the sphere)."""
    unit, tris = icosphere()
    pos = np.asarray(centre, dtype=np.float64) + radius * unit
    a = _areas(pos, tris).sum()
    exitance = tuple(4.0 * math.pi * i / a for i in intensity)
    return pos, tris, exitance
