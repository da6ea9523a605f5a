"""Where each page's texels lie: RadBake's charts (charts.py) or Blender's Smart UV Project
(smart_uv.py), and the place a linked duplicate takes.

Objects sharing a mesh share its "RadBake" UV layer, so only the first of them is on a page
(pages.py); each further one keeps an image of its own.  That image must use the same UVs,
hence the same layout as the first user's page (the same size, the mesh's texels where that
page has them), or writing the duplicate's UVs would move the first user's off its page.
"""
from collections import Counter

import numpy as np

from . import charts, smart_uv, uv_raster

SMART_UV = "SMART_UV"     # OutputOptions.layout: Blender's Smart UV Project (smart_uv.py)


def chart_page(members, chart_size, shared, page_edge=0, fitted=None):
    """RadBake's charts of the page's objects packed together: (PageLayout, texel edges m).
    page_edge, fitted: an atlas page (atlas.py) and each member's (density, chart edge) on it."""
    page = charts.layout_page([(rmap.tri_polys, rmap.tri_corners, rmap.tri_loops, rmap.loop_count,
                                fitted[k] if fitted else shared[ob.data.name])
                               for k, (ob, rmap) in enumerate(members)], chart_size, page_edge=page_edge)
    scale = np.array([rmap.world_scale for _, rmap in members])
    return page, page.layout.texel_edge * scale[page.chart_object]


def smart_page(members, chart_size, warnings, page_edge=0, made=None):
    """The page laid out by Smart UV Project and Pack Islands, its texels found by
    uv_raster.py: (PageLayout, each object's texel edge m).  page_edge: an atlas page's edge
    (atlas.py); made: its smart_uv.layout() when atlas.py made it already."""
    made = made or smart_uv.layout(members, [rmap.texel_density for _, rmap in members], chart_size, page_edge)
    tri_uv = np.concatenate([uv[rmap.tri_loops] for uv, (_, rmap) in zip(made.loop_uvs, members)])
    raster = uv_raster.rasterize(tri_uv, made.edge, made.edge, gutter=smart_uv.GUTTER)
    if made.needed > made.edge:
        warnings.append(f"{members[0][0].name}: its lightmap page would take {made.needed} texels across at "
                        f"the texel density; made {made.edge} (texels {made.needed / made.edge:.1f}x coarser)")
    if raster.overlapping:      # Pack Islands does not overlap islands: say so if it did
        warnings.append(f"{members[0][0].name}: Smart UV Project's layout overlaps itself on "
                        f"{raster.overlapping} texels")
    counts = [len(rmap.tri_loops) for _, rmap in members]
    page = charts.PageLayout(layout=raster, tri_start=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64),
                             loop_uvs=made.loop_uvs, chart_object=np.zeros(0, dtype=np.int64))
    return page, made.texel


class LinkedMeshes:
    """The place on its page of every mesh that several targets use, kept (only for those)
    so that its later users get an image of the same layout with their own light."""

    def __init__(self, targets):
        users = Counter(ob.data.name for ob, _ in targets)
        self._linked = {m for m, n in users.items() if n > 1}
        self._placed = {}

    def page_for(self, members):
        """(PageLayout, texel edges) of a duplicate alone on its image, else None."""
        if len(members) != 1 or members[0][0].data.name not in self._placed:
            return None
        width, height, tri, bary, index, loop_uv = self._placed[members[0][0].data.name]
        layout = uv_raster.UvRaster(width=width, height=height, texel_tri=tri, texel_bary=bary,
                                    texel_index=index)
        ntri = len(members[0][1].tri_loops)
        return charts.PageLayout(layout=layout, tri_start=np.array([0, ntri], dtype=np.int64),
                                 loop_uvs=[loop_uv], chart_object=np.zeros(0, dtype=np.int64)), np.zeros(0)

    def remember(self, members, page):
        lay = page.layout
        member_of = page.object_of(lay.texel_tri) if len(self._linked) else None
        for k, (ob, _) in enumerate(members):
            mesh = ob.data.name
            if mesh not in self._linked or mesh in self._placed:
                continue
            mine = np.nonzero(member_of == k)[0]
            self._placed[mesh] = (lay.width, lay.height, lay.texel_tri[mine] - page.tri_start[k],
                                  lay.texel_bary[mine], lay.texel_index[mine], page.loop_uvs[k])
