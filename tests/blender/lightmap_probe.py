"""Read baked values back from an object's "RadBake" UV layer and image (for assertions)."""
import bpy
import numpy as np


def lightmap_image(ob):
    """The image holding ob's lightmap: its own, or the page it shares (importer/pages.py)."""
    def members(i):
        return [n for n in (i.get("radbake_page_objects") or "").split("\n") if n] or [i["radbake_object"]]
    return next(i for i in bpy.data.images if i.get("radbake_object") is not None and ob.name in members(i))


def image_array(ob):
    img = lightmap_image(ob)
    w, h = img.size
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    return px.reshape(h, w, 4)


def loop_uvs(ob):
    layer = ob.data.uv_layers["RadBake"]
    uv = np.empty(len(ob.data.loops) * 2, dtype=np.float32)
    layer.data.foreach_get("uv", uv)
    return uv.reshape(-1, 2)


def polygon_values(ob):
    """(P,3) radiosity at each polygon's UV centroid (nearest texel)."""
    px, uv = image_array(ob), loop_uvs(ob)
    h, w = px.shape[:2]
    out = np.zeros((len(ob.data.polygons), 3))
    for p in ob.data.polygons:
        c = uv[list(p.loop_indices)].mean(axis=0)
        out[p.index] = px[min(int(c[1] * h), h - 1), min(int(c[0] * w), w - 1), :3]
    return out


def polygon_centres(ob):
    m = np.array(ob.matrix_world)
    c = np.array([tuple(p.center) for p in ob.data.polygons])
    return c @ m[:3, :3].T + m[:3, 3]


def value_at(ob, point):
    """Radiosity at a world point lying on one of ob's planar polygons (nearest texel)."""
    m = np.array(ob.matrix_world)
    inv = np.linalg.inv(m)
    local = (inv @ np.append(point, 1.0))[:3]
    me = ob.data
    uv = loop_uvs(ob)
    for p in me.polygons:
        loops = list(p.loop_indices)
        co = np.array([tuple(me.vertices[me.loops[l].vertex_index].co) for l in loops])
        # Affine map from the polygon's first three corners (planar quads/triangles).
        a = np.column_stack([co[1] - co[0], co[2] - co[0], np.array(p.normal)])
        x = np.linalg.solve(a, local - co[0])
        if abs(x[2]) > 1e-4:
            continue
        q = uv[loops[0]] + x[0] * (uv[loops[1]] - uv[loops[0]]) + \
            x[1] * (uv[loops[2]] - uv[loops[0]])
        inside = _point_in_polygon(local, co, np.array(p.normal))
        if inside:
            px = image_array(ob)
            h, w = px.shape[:2]
            return px[min(int(q[1] * h), h - 1), min(int(q[0] * w), w - 1), :3]
    raise ValueError(f"{point} is not on {ob.name}")


def _point_in_polygon(p, co, n):
    for i in range(len(co)):
        e = co[(i + 1) % len(co)] - co[i]
        if np.dot(np.cross(e, p - co[i]), n) < -1e-9:
            return False
    return True


def luminance(rgb):
    rgb = np.asarray(rgb)
    return 0.3 * rgb[..., 0] + 0.59 * rgb[..., 1] + 0.11 * rgb[..., 2]
