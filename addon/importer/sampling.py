"""Sampling the solver's result into lightmap images: each texel the chosen quantity at the
surface point it shows (charts.py, uv_raster.py give the points).  Seamless: continuous across
the smooth edges between triangles (core Result.sample)."""
import numpy as np

from .. import lightmap_quantity as quantity
from . import illuminance


def sample(result, desc, mids, rmap, lay, with_lux=False, what=quantity.RADIOSITY):
    """One object's image on its own: lay (a ChartLayout or a UvRaster) gives each texel's
    triangle, barycentrics and index; returns as sample_page."""
    return _image(result, desc, mids, lay, [(rmap, lay.texel_tri, lay.texel_bary, lay.texel_index)],
                  with_lux, what)


def sample_page(result, desc, mids, members, page, with_lux=False, what=quantity.RADIOSITY):
    """(H,W,4) image of a page: for each of its objects the chosen quantity
    (lightmap_quantity.py: radiosity W/m² by default) at the surface point each of its chart
    texels shows; on a calculation surface (which reflects nothing) the irradiance it
    receives. With with_lux also ((H,W) lux, (H,W) coverage) at the same texels for the lux
    view, else None."""
    lay = page.layout
    member_of = page.object_of(lay.texel_tri)
    parts = []
    for k, (_, rmap) in enumerate(members):
        mine = np.nonzero(member_of == k)[0]
        parts.append((rmap, lay.texel_tri[mine] - page.tri_start[k], lay.texel_bary[mine],
                      lay.texel_index[mine]))
    return _image(result, desc, mids, lay, parts, with_lux, what)


def _image(result, desc, mids, lay, parts, with_lux, what):
    """The (lay.height, lay.width) image of parts [(rmap, its triangles, barycentrics, texel
    indices)]: (rgba, (lux, coverage) or None)."""
    rgba = np.zeros((lay.height * lay.width, 4), dtype=np.float32)
    lux = np.zeros(lay.height * lay.width, dtype=np.float32) if with_lux else None
    for rmap, tri, bary, index in parts:
        sample_object(result, desc, mids, rmap, tri, bary, index, rgba, lux, what)
    rgba = rgba.reshape(lay.height, lay.width, 4)
    if not with_lux:
        return rgba, None
    return rgba, (lux.reshape(lay.height, lay.width), rgba[..., 3].copy())


def sample_object(result, desc, mids, rmap, texel_tri, texel_bary, texel_index, rgba, lux, what):
    """One object's texels (its own triangle indices) into the page's rgba and lux."""
    part_of = rmap.tri_part[texel_tri]
    for part_no, mesh_index in enumerate(rmap.parts):
        sel = np.nonzero(part_of == part_no)[0]
        if len(sel) == 0:
            continue
        tri = rmap.tri_local[texel_tri[sel]].astype(np.int64)
        bary = texel_bary[sel]
        if rmap.flipped:
            bary = np.ascontiguousarray(bary[:, ::-1])
        calc = desc.meshes[mesh_index].calculation_surface
        irradiance = calc or quantity.uses_irradiance(what)
        # Seamless: continuous across the smooth edges between triangles (and so between
        # polygons' charts), as the one surface it is (core Result.sample).
        value = np.asarray((result.sample_irradiance if irradiance else result.sample)(
            mids[mesh_index], tri, bary, seamless=True))
        index = texel_index[sel]
        rgba[index, :3] = value if calc else value * quantity.scale(what)
        rgba[index, 3] = 1.0
        if lux is not None:
            irr = value if irradiance else result.sample_irradiance(mids[mesh_index], tri, bary, seamless=True)
            lux[index] = illuminance.lux(irr)
