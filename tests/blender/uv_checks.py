"""Checks of a lightmap laid out on a UV map of islands (the user's own, or Smart UV
Project's): bilinear reads as a renderer's filter makes them, the step across UV seams, and
the gutter texels around the islands.  Independent of the add-on's rasteriser."""
import numpy as np


def uvs(ob, name):
    uv = np.empty(len(ob.data.loops) * 2, dtype=np.float32)
    ob.data.uv_layers[name].data.foreach_get("uv", uv)
    return uv.reshape(-1, 2).astype(np.float64)


def bilinear(px, uv):
    """(N,3) bilinear reads at UVs, as a renderer's linear filter does (texel centres at +0.5)."""
    h, w = px.shape[:2]
    x = uv[:, 0] * w - 0.5
    y = uv[:, 1] * h - 0.5
    x0 = np.clip(np.floor(x).astype(int), 0, w - 2)
    y0 = np.clip(np.floor(y).astype(int), 0, h - 2)
    fx = np.clip(x - x0, 0.0, 1.0)[:, None]
    fy = np.clip(y - y0, 0.0, 1.0)[:, None]
    c = px[..., :3]
    return ((c[y0, x0] * (1 - fx) + c[y0, x0 + 1] * fx) * (1 - fy)
            + (c[y0 + 1, x0] * (1 - fx) + c[y0 + 1, x0 + 1] * fx) * fy)


def seam_steps(ob, px, name, smooth_within_deg=180.0):
    """Step across every UV seam edge, relative to the object's brightest texel: a point of
    the edge read through the UVs of the polygon on each side (the same surface point), and
    the same across non-seam edges.  Only edges whose two polygons' normals lie within
    smooth_within_deg: across a crease (a box's edge) the light itself steps."""
    scale = float(px[..., :3].max())
    uv = uvs(ob, name)
    me = ob.data
    sides = {}
    for p in me.polygons:
        loops = list(p.loop_indices)
        for k, li in enumerate(loops):
            lj = loops[(k + 1) % len(loops)]
            a, b = me.loops[li].vertex_index, me.loops[lj].vertex_index
            key = (min(a, b), max(a, b))
            ua, ub = (uv[li], uv[lj]) if a < b else (uv[lj], uv[li])
            sides.setdefault(key, []).append((ua, ub, np.array(p.normal)))
    seam, inner = [], []
    cos_limit = np.cos(np.radians(smooth_within_deg))
    for pair in sides.values():
        if len(pair) != 2 or np.dot(pair[0][2], pair[1][2]) < cos_limit:
            continue
        (a0, b0, _), (a1, b1, _) = pair
        # A quarter of the way along the edge (not at its middle, where a triangle corner may sit).
        m0, m1 = 0.75 * a0 + 0.25 * b0, 0.75 * a1 + 0.25 * b1
        v = bilinear(px, np.stack([m0, m1]))[:, 0]
        step = abs(v[0] - v[1]) / scale
        is_seam = np.abs(a0 - a1).max() > 1e-5 or np.abs(b0 - b1).max() > 1e-5
        (seam if is_seam else inner).append(step)
    return np.array(seam), np.array(inner)


def gutter_filled(ob, px, name, gutter=2):
    """Texels within `gutter` texels of the UV triangles that the EXR leaves empty, found from
    points scattered in every UV triangle (independent of the add-on's rasteriser)."""
    h, w = px.shape[:2]
    uv = uvs(ob, name)
    tris = np.array([tuple(t.loops) for t in ob.data.loop_triangles])
    rng = np.random.default_rng(3)
    r = rng.random((400, 2))
    r = np.where(r.sum(axis=1, keepdims=True) > 1.0, 1.0 - r, r)
    pts = (uv[tris[:, 0]][:, None] * (1 - r.sum(axis=1))[None, :, None]
           + uv[tris[:, 1]][:, None] * r[None, :, 0:1] + uv[tris[:, 2]][:, None] * r[None, :, 1:2])
    pts = pts.reshape(-1, 2)
    inside = np.zeros((h, w), dtype=bool)
    inside[np.clip((pts[:, 1] * h).astype(int), 0, h - 1), np.clip((pts[:, 0] * w).astype(int), 0, w - 1)] = True
    need = inside.copy()
    for dy in range(-gutter, gutter + 1):
        for dx in range(-gutter, gutter + 1):
            need |= np.roll(np.roll(inside, dy, axis=0), dx, axis=1)
    need[:gutter] = need[-gutter:] = False
    need[:, :gutter] = need[:, -gutter:] = False
    # The light's own change over one texel inside the islands: what a seam is measured by.
    both = inside[:, 1:] & inside[:, :-1]
    texel_step = np.abs(px[:, 1:, 0] - px[:, :-1, 0])[both] / float(px[..., :3].max())
    return (int(np.count_nonzero(need & (px[..., 3] < 1.0))), int(np.count_nonzero(need)),
            float(np.percentile(texel_step, 95)))


def island_gap(obs, name, size):
    """Smallest distance (texels of an image of `size`) between two different UV islands of
    the objects obs on one image: islands are polygons joined by edges whose two sides have
    the same UVs; the distance is between their outline segments."""
    segs, ids, base = [], [], 0
    for ob in obs:
        uv = uvs(ob, name) * np.array(size, dtype=np.float64)
        me = ob.data
        parent = list(range(len(me.polygons)))

        def find(i):
            while parent[i] != i:
                parent[i] = parent[parent[i]]
                i = parent[i]
            return i
        edges = {}
        for p in me.polygons:
            loops = list(p.loop_indices)
            for k, li in enumerate(loops):
                lj = loops[(k + 1) % len(loops)]
                key = tuple(sorted((tuple(np.round(uv[li], 4)), tuple(np.round(uv[lj], 4)))))
                if key in edges:
                    parent[find(p.index)] = find(edges[key][0])
                    edges[key].append(p.index)
                else:
                    edges[key] = [p.index]
        for key, polys in edges.items():
            if len(polys) == 1:                      # an island's outline
                segs.append(key)
                ids.append(base + find(polys[0]))
        base += len(me.polygons)
    s = np.array(segs, dtype=np.float64)             # (N, 2 ends, 2)
    ids = np.array(ids)
    best = np.inf
    for i in range(len(s)):
        other = ids != ids[i]
        if np.any(other):
            best = min(best, float(_segment_distance(s[i], s[other]).min()))
    return best, len(set(ids.tolist()))


def _segment_distance(a, b):
    """Distance between segment a (2,2) and each segment of b (M,2,2)."""
    def point_segment(p, s0, s1):
        e = s1 - s0
        t = np.clip(np.sum((p - s0) * e, axis=-1) / np.maximum(np.sum(e * e, axis=-1), 1e-30), 0.0, 1.0)
        return np.linalg.norm(p - (s0 + t[..., None] * e), axis=-1)
    return np.minimum.reduce([point_segment(a[0], b[:, 0], b[:, 1]), point_segment(a[1], b[:, 0], b[:, 1]),
                              point_segment(b[:, 0], a[0], a[1]), point_segment(b[:, 1], a[0], a[1])])
