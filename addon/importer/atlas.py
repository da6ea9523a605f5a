"""Atlas pages of a chosen edge (issue 13): engines and the peers' lightmappers pack many
objects into a few square images of a size the user picks (1024, 2048, ...), where RadBake
otherwise gives each group of objects that share materials an image sized to its charts.

The groups of pages.group() stay whole (a material has one image node, so its objects must
share one image); several groups share a page where they fit, first-fit decreasing by the
texels they take (pages.fill).  A group that does not fit one page is made coarser until it
does, and the report says by how much.  Linked duplicates and calculation surfaces keep an
image of their own (they read other texels through the same UVs, or another quantity).

- RadBake's charts are power-of-two squares: any set whose area fits a power-of-two page
  packs into it with no gap (charts.pack_squares), so the texel count decides exactly.
- Smart UV Project islands are packed by Blender's Pack Islands, which covers an unknown
  share of its square: a page is first filled by an estimate, then packed; one whose islands
  need more than the page gives back its smallest groups to a later page and is packed again.
"""
import numpy as np

from . import charts, pages, smart_uv

COARSER_NOTED = 1.02    # a chart's texel this much above what the density asks is reported
PACKING_GUESS = 0.6     # share of its square Pack Islands covers, before a page has been packed


def chart_pages(groups, chart_size, edge, shared, keeps_own, rank, warnings):
    """groups: [[(ob, rmap)]] that each need one image; keeps_own(members) is True for one
    that keeps its own (auto-sized) image; rank: object name -> place in bake order.
    Returns [(members, fitted)] in bake order, fitted being each member's (density, chart
    edge) on its atlas page, or None for its own image."""
    own, packed, areas = [], [], []
    for members in groups:
        if keeps_own(members):
            own.append((members, None))
            continue
        objs = [(rmap.tri_polys, rmap.tri_corners, rmap.tri_loops, rmap.loop_count, shared[ob.data.name])
                for ob, rmap in members]
        fitted, coarser, first, area = charts.fit_page(objs, chart_size, edge)
        if area > edge * edge:        # too many polygons even at 4-texel charts
            warnings.append(f"{_names(members)}: too many polygons for one {edge} atlas page even at "
                            f"the smallest charts; given an image of its own")
            own.append((members, None))
            continue
        if coarser > COARSER_NOTED:
            side = int(np.ceil(np.sqrt(first)))
            warnings.append(f"{_names(members)}: {'their' if len(members) > 1 else 'its'} charts take "
                            f"{side}x{side} texels at the texel density, more than one {edge} atlas page "
                            f"holds; made coarser to fit (texels up to {coarser:.2g}x what it asks; a "
                            f"larger Atlas Size keeps the density)")
        packed.append((members, fitted))
        areas.append(area)
    paged = []
    for p in pages.fill(areas, edge * edge):
        fit = {m[0].name: f for g in p for m, f in zip(*packed[g])}
        members = _members([packed[g][0] for g in p], rank)
        paged.append((members, [fit[ob.name] for ob, _ in members]))
    return _in_bake_order(own + paged, rank)


def smart_pages(groups, chart_size, edge, keeps_own, rank):
    """As chart_pages for Smart UV Project: [(members, SmartPage or None)] in bake order, each
    SmartPage already laid out on an atlas page of `edge`."""
    own, estimate, todo = [], {}, []
    for members in groups:
        if keeps_own(members):
            own.append((members, None))
        else:
            estimate[id(members)] = _smart_texels(members, chart_size)
            todo.append(members)
    est = [estimate[id(g)] for g in todo]
    queue = [[todo[g] for g in p] for p in pages.fill(est, edge * edge * PACKING_GUESS)]
    done = []
    while queue:
        page = queue.pop(0)
        members = _members(page, rank)
        made = smart_uv.layout(members, [rmap.texel_density for _, rmap in members], chart_size, edge)
        if made.needed > edge and len(page) > 1:
            # Keep the largest groups the measured packing lets fit; the rest go to a new page.
            room = edge * edge * made.packing
            page.sort(key=lambda g: -estimate[id(g)])
            keep = 1
            while keep < len(page) and sum(estimate[id(g)] for g in page[:keep + 1]) <= room:
                keep += 1
            queue.insert(0, page[:keep])
            queue.append(page[keep:])
            continue
        done.append((members, made))
    return _in_bake_order(own + done, rank)


def _smart_texels(members, chart_size):
    """Texels the group's islands take at their density (what Smart UV's target edge squares
    to): world area times density squared, or a chart_size square per polygon at none."""
    dens = [rmap.texel_density for _, rmap in members]
    if not all(d > 0.0 for d in dens):
        return float(sum(len(np.unique(rmap.tri_polys)) for _, rmap in members) * chart_size ** 2)
    total = 0.0
    for (_, rmap), d in zip(members, dens):
        c = np.asarray(rmap.tri_corners, dtype=np.float64)
        area = 0.5 * np.linalg.norm(np.cross(c[:, 1] - c[:, 0], c[:, 2] - c[:, 0]), axis=1).sum()
        total += area * (d * rmap.world_scale) ** 2
    return total


def _names(members):
    names = [ob.name for ob, _ in members]
    return ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")


def _in_bake_order(entries, rank):
    """Pages ordered by their first object in bake order (rank: object name -> its place):
    a linked duplicate's image then follows the page that placed its mesh
    (page_layout.LinkedMeshes)."""
    return sorted(entries, key=lambda e: rank[e[0][0][0].name])


def _members(groups, rank):
    """The objects of several groups in bake order (a page's, laid out in that order)."""
    return sorted((m for g in groups for m in g), key=lambda m: rank[m[0].name])
