"""Lightmap UVs made with Blender's own tools (Lightmap UVs: Smart UV Project, issue 13):
Smart UV Project, Average Islands Scale and Pack Islands lay out one page's objects together.

They run on temporary copies of the meshes in a temporary scene, moved into world space and
scaled by each object's texel density over the page's highest, so that Blender's island scale
(which reads the mesh's own coordinates) gives every object of the page the same texels per
metre whatever its object scale, and the objects share one 0-1 square.  The copies, their
objects and the scene are removed afterwards, also on an error; the user's meshes, objects,
scene, modes and selection are never touched (the UVs read back are written into the "RadBake"
UV layer later, with the rest of the bake).

Gutters: Pack Islands' margin is MARGIN texels at the density, in the islands' own units
(margin_method ADD: added before the packing is scaled into the square, so it scales with the
islands), so islands lie at least 2·MARGIN texels apart: every texel
within GUTTER 8-neighbour steps of an island (its centre within (GUTTER + 1/2)·√2 texels, the
ring uv_raster.py dilates) is nearer to it than to any other island, so each island owns its
ring and bilinear filtering or a mip level at its border reads its own light.
"""
import math
from dataclasses import dataclass

import bpy
import numpy as np


GUTTER = 2                  # texels of dilation around every island (uv_raster's gutter)
MARGIN = GUTTER + 1         # texels Pack Islands keeps around every island
ROTATE = False              # Pack Islands' rotation: 5x its time (31 s for 6 000 islands, 3.4)
ANGLE_LIMIT = math.radians(66.0)   # Smart UV Project's default


@dataclass
class SmartPage:
    edge: int               # the square image's edge, texels
    loop_uvs: list          # per member object: (L,2) UV of its mesh's loops, [0,1]²
    texel: np.ndarray       # per member object: its mean texel edge, metres
    covered: float = 0.0    # share of the square the islands cover
    needed: int = 0         # the edge the density asked for (above edge: capped at MAX_EDGE)
    packing: float = 0.0    # share of their own packed square the islands cover


def layout(members, densities, chart_size, page_edge=0):
    """members: [(ob, rmap)] of one page (distinct meshes); densities: texels per metre of
    each (0 for all: as many texels as RadBake's charts of chart_size would use).  page_edge:
    an atlas page of that edge (atlas.py), the islands in its corner at the density, or
    filling it, coarser, where the density asks more; 0: the edge the density asks."""
    tmp = bpy.data.scenes.new("RadBake temporary UV layout")
    copies = []
    try:
        d = np.asarray(densities, dtype=np.float64)
        scale = d / d.max() if np.all(d > 0.0) else np.ones(len(members))
        world_area = np.zeros(len(members))
        for k, (ob, _) in enumerate(members):
            me = ob.data.copy()
            t = bpy.data.objects.new(me.name, me)
            tmp.collection.objects.link(t)
            copies.append(t)
            # Shape keys move too: edit mode may read the basis key's positions.
            me.transform(ob.matrix_world, shape_keys=True)
            world_area[k] = _area(me)
            me.transform(np.diag([scale[k]] * 3 + [1.0]).tolist(), shape_keys=True)
            while len(me.uv_layers):
                me.uv_layers.remove(me.uv_layers[0])
            # Smart UV Project and Pack Islands stretch UVs by the aspect of the material's
            # active image (a non-square earlier lightmap page): square texels need none.
            me.materials.clear()
            me.uv_layers.new(name="RadBake")
            for items in (me.vertices, me.edges, me.polygons):   # all in, whatever the user's
                items.foreach_set("select", [True] * len(items))
                items.foreach_set("hide", [False] * len(items))
        if np.all(d > 0.0):
            target = math.sqrt(float(np.sum(world_area * scale ** 2))) * float(d.max())
        else:
            polys = sum(len(ob.data.polygons) for ob, _ in members)
            target = math.sqrt(polys) * chart_size
        _unwrap_and_pack(tmp, copies, target)
        uvs = [_uvs(t.data) for t in copies]
        uv_area = np.array([_uv_area(t.data, uv) for t, uv in zip(copies, uvs)])
        packing = float(uv_area.sum())
        needed = image_edge(target, packing, maximum=1 << 30)
        edge = int(page_edge) or image_edge(target, packing)
        shrink = min(needed / edge, 1.0)        # an atlas page larger than the islands need
        uvs = [uv * shrink for uv in uvs]
        uv_area = uv_area * shrink * shrink
        texel = np.sqrt(world_area / np.maximum(uv_area * edge * edge, 1e-30))
        return SmartPage(edge=edge, loop_uvs=uvs, texel=texel, covered=float(uv_area.sum()),
                         needed=needed, packing=packing)
    finally:
        for t in copies:
            me = t.data
            bpy.data.objects.remove(t)
            bpy.data.meshes.remove(me)
        bpy.data.scenes.remove(tmp)


def _unwrap_and_pack(scene, copies, target):
    """Smart UV Project + Average Islands Scale, then one Pack Islands whose margin is added
    to every island before the packing is scaled into the square (margin_method ADD), set in
    the islands' own units to MARGIN texels at the density: the packing's scale shrinks
    islands and margins alike, so at the edge that gives the density (a multiple of 16,
    rounded up: image_edge) the gutters are at least MARGIN texels. target: the edge (texels)
    the page's area would take if it filled the square. Leaves the meshes in Object Mode,
    their UVs written."""
    layer = scene.view_layers[0]
    # Pack Islands moves only islands whose UVs are selected; a copied mesh keeps the user's
    # UV selection flags (often none). With UV sync selection the face selection (all) counts.
    scene.tool_settings.use_uv_select_sync = True
    for t in copies:
        t.select_set(True, view_layer=layer)
    layer.objects.active = copies[0]
    with bpy.context.temp_override(scene=scene, view_layer=layer, active_object=copies[0],
                                   object=copies[0], edit_object=copies[0],
                                   selected_objects=copies, selected_editable_objects=copies):
        bpy.ops.object.mode_set(mode='EDIT')
        try:
            bpy.ops.uv.smart_project(angle_limit=ANGLE_LIMIT, island_margin=0.0, area_weight=0.0,
                                     correct_aspect=False, scale_to_bounds=False)
            bpy.ops.uv.average_islands_scale()
            bpy.ops.object.mode_set(mode='OBJECT')    # edit-mode UVs written to the meshes
            # The islands' units per texel: target texels span the page's area if it were full.
            unit = math.sqrt(sum(_uv_area(t.data, _uvs(t.data)) for t in copies)) / target
            bpy.ops.object.mode_set(mode='EDIT')
            bpy.ops.uv.pack_islands(rotate=ROTATE, margin_method='ADD', margin=MARGIN * unit)
        finally:
            bpy.ops.object.mode_set(mode='OBJECT')


MAX_EDGE = 8192


def image_edge(target, covered, step=16, maximum=None):
    """The image edge, a multiple of `step` (4x4 compression blocks, a few mip levels),
    that holds a layout covering `covered` of the square at `target` texels across, at most
    `maximum` (MAX_EDGE)."""
    need = target / math.sqrt(max(covered, 1e-12))
    return int(min(max(step * math.ceil(need / step), step), MAX_EDGE if maximum is None else maximum))


def _uvs(me):
    uv = np.empty(len(me.loops) * 2, dtype=np.float32)
    me.uv_layers[0].data.foreach_get("uv", uv)
    return uv.reshape(-1, 2).astype(np.float64)


def _area(me):
    a = np.empty(len(me.polygons), dtype=np.float32)
    me.polygons.foreach_get("area", a)
    return float(np.sum(a, dtype=np.float64))


def _uv_area(me, uv):
    """Area the mesh's polygons cover in UV space (shoelace per polygon)."""
    start = np.empty(len(me.polygons), dtype=np.int64)
    count = np.empty(len(me.polygons), dtype=np.int64)
    me.polygons.foreach_get("loop_start", start)
    me.polygons.foreach_get("loop_total", count)
    if len(start) == 0:
        return 0.0
    poly = np.repeat(np.arange(len(start)), count)
    k = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    loops = np.repeat(start, count) + k                       # each polygon's loops in order
    nxt = np.repeat(start, count) + (k + 1) % np.repeat(count, count)
    cross = uv[loops, 0] * uv[nxt, 1] - uv[nxt, 0] * uv[loops, 1]
    per_poly = np.zeros(len(start))
    np.add.at(per_poly, poly, cross)
    return float(np.sum(np.abs(per_poly)) * 0.5)
