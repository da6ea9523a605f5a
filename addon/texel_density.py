"""Texel density per object (issue 13), bpy-free: the scene's texels per metre times the
object's scale, or the object's own override; and the density in the mesh's own coordinates,
in which the lightmap charts are laid out (importer/charts.py)."""
import numpy as np


def object_density(scene_density, scale=1.0, override=0.0):
    """Texels per metre on one object; 0 = fixed tiles and charts (no density anywhere)."""
    if override and override > 0.0:
        return float(override)
    if scene_density and scene_density > 0.0:
        return float(scene_density) * float(scale if scale and scale > 0.0 else 1.0)
    return 0.0


def axis_scale(matrix3):
    """Metres per unit of the mesh's own coordinates along its most stretched axis (the 3x3
    part of the world matrix): a density in the mesh's units times this gives no direction
    a coarser texel than asked."""
    return float(np.max(np.linalg.norm(np.asarray(matrix3, dtype=np.float64), axis=0)))


def shared_densities(users):
    """{mesh name: local density} from (mesh name, local density) of every receiver: objects
    sharing one mesh share its UV layer, so they share one chart layout, the finest asked."""
    out = {}
    for mesh, d in users:
        out[mesh] = max(out.get(mesh, 0.0), d)
    return out


def describe(edges, what="charts"):
    """The report's line for the lightmaps' texel edges (metres, one per chart, or per object
    where Smart UV Project or the user's UV map lays them out), '' without any."""
    e = np.asarray(edges, dtype=np.float64)
    e = e[np.isfinite(e) & (e > 0.0)]
    if e.size == 0:
        return ""
    def cm(x):
        return f"{x * 100:.2g} cm" if x < 1.0 else f"{x:.3g} m"
    lo, mid, hi = np.min(e), np.median(e), np.max(e)
    return (f"lightmap texels {cm(lo)} – {cm(hi)} (median {cm(mid)}, {hi / lo:.1f}x) over "
            f"{e.size} {what}")
