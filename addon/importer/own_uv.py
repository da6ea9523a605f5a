"""The user's own lightmap UV map (Lightmap UVs: Own UV Map): which objects have it, and
their texels on it (uv_raster.py), at the density asked."""
import numpy as np

from . import uv_raster


def split_targets(targets, uv_map, warnings):
    """(targets laid out on the user's UV map, the others): with no map asked, all others;
    an object lacking the map gets RadBake's charts, said."""
    if not uv_map:
        return [], targets
    own = [(ob, r) for ob, r in targets if uv_map in ob.data.uv_layers]
    lacking = [ob.name for ob, r in targets if uv_map not in ob.data.uv_layers]
    if lacking:
        warnings.append(f"no UV map {uv_map!r} on {', '.join(lacking)}: RadBake charts used there")
    return own, [(ob, r) for ob, r in targets if ob.name in lacking]


def raster(ob, rmap, uv_map, density, chart_size, warnings):
    """The object's texels on its own UV map (uv_raster.py) and their mean edge in the mesh's
    units. Image edge: the power of two giving `density` texels per unit on average, or
    without a density as many texels as the RadBake charts would use."""
    layer = ob.data.uv_layers[uv_map]
    uv = np.empty(len(ob.data.loops) * 2, dtype=np.float32)
    layer.data.foreach_get("uv", uv)
    tri_uv = uv.reshape(-1, 2)[rmap.tri_loops].astype(np.float64)
    c = rmap.tri_corners
    area = float(np.sum(0.5 * np.linalg.norm(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), axis=1)))
    e1, e2 = tri_uv[:, 1] - tri_uv[:, 0], tri_uv[:, 2] - tri_uv[:, 0]
    uv_area = float(np.sum(0.5 * np.abs(e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0])))
    if density > 0.0:
        edge = uv_raster.image_edge(area, uv_area, density)
    else:
        edge = uv_raster.image_edge(1.0, 1.0, np.sqrt(len(np.unique(rmap.tri_polys))) * chart_size)
    raster = uv_raster.rasterize(tri_uv, edge, edge)
    if raster.overlapping:
        warnings.append(f"{ob.name}: UV map {uv_map!r} overlaps itself on {raster.overlapping} texels "
                        f"(each shows one of the surfaces there)")
    if raster.outside:
        warnings.append(f"{ob.name}: {raster.outside} triangles of UV map {uv_map!r} reach outside "
                        f"0-1 (cut off at the image's border)")
    texel = np.sqrt(area / max(uv_area * edge * edge, 1e-30))
    return raster, texel
