"""Solver result -> UV layer "RadBake", image "RadBake_<object>" (one per page: objects
sharing a material share one, pages.py), optional preview nodes.

Three phases, so a failure leaves the scene as it was: (1) lay out and sample every object and
write its EXR under a temporary name — nothing in Blender changes; (2) rename the files into
place; (3) only then touch datablocks (UV layer, image, preview nodes).
"""
import os

import bpy
import numpy as np

from .. import core_loader, texel_density
from .. import lightmap_quantity as quantity
from . import (atlas, illuminance, images, lux_preview, names, output_paths, own_uv,
               page_layout, pages, preview, sampling, uvs)
from .clear import clear_results  # noqa: F401  (the operators' Clear Bake)
from .images import OutputOptions  # noqa: F401  (re-exported for bake_job)


def import_results(desc, result, mids, chart_size, options):
    """Write the bake onto every receiver object; returns (objects written, warnings,
    illuminance statistics per object, the CSV they were written to or None, every chart's
    texel edge in metres, (width, height, texels used) of every image)."""
    warnings = []
    targets = _targets(desc, warnings)
    staged = images.StagedFiles(core_loader.load(), bpy.data.filepath, options)
    page_uvs, stats, points, lux_maps, texel_edges, sizes = [], [], {}, {}, [], []
    # Objects sharing a mesh share its UV layer, so its charts: the finest density asked.
    shared = texel_density.shared_densities(
        (ob.data.name, rmap.texel_density * rmap.world_scale) for ob, rmap in targets)
    try:
        metadata = _metadata(result, options.quantity)
        with_lux = options.lux and options.preview

        def stage(members, rgba, lux, loop_uvs, extra=None):
            """A page's EXR under its temporary name, its header stating each object's lux."""
            sizes.append((rgba.shape[1], rgba.shape[0], int(np.count_nonzero(rgba[..., 3] > 0.0))))
            page_stats = [_object_stats(result, desc, mids, rmap, points) for _, rmap in members]
            stats.extend(page_stats)
            owner = members[0][0].name
            staged.write(owner, rgba, dict(metadata, **_page_header(members, page_stats), **(extra or {})))
            if lux is not None:
                lux_maps[owner] = lux
            page_uvs.append((members, loop_uvs))

        on_own_uv, targets_charts = own_uv.split_targets(targets, options.uv_map, warnings)
        for ob, rmap in on_own_uv:
            raster, edge = own_uv.raster(ob, rmap, options.uv_map, shared[ob.data.name], chart_size, warnings)
            texel_edges.append(np.array([edge * rmap.world_scale]))
            stage([(ob, rmap)], *sampling.sample(result, desc, mids, rmap, raster, with_lux, options.quantity),
                  None, {"radbake:uv_map": options.uv_map})
            del raster
        linked = page_layout.LinkedMeshes(targets_charts)
        smart = options.layout == page_layout.SMART_UV
        header = {"radbake:uv_layout": "Smart UV Project + Pack Islands"} if smart else {}
        for members, planned in _planned_pages(desc, targets_charts, chart_size, shared, options, warnings):
            made = linked.page_for(members)
            if made is None:
                edge = options.atlas if planned is not None else 0
                made = (page_layout.smart_page(members, chart_size, warnings, edge, planned) if smart else
                        page_layout.chart_page(members, chart_size, shared, edge, planned))
                linked.remember(members, made[0])
            page, edges = made
            texel_edges.append(edges)
            stage(members, *sampling.sample_page(result, desc, mids, members, page, with_lux, options.quantity),
                  page.loop_uvs, header)
            del page, made            # one page's texel lists at a time
        staged.commit()
    except BaseException:
        staged.discard()
        raise
    csv_path = None if staged.packing else os.path.join(staged.dir, illuminance.CSV_NAME)
    if csv_path:
        try:   # this bake's objects replace their rows; others keep theirs while they exist
            illuminance.update_csv(csv_path, stats, keep=lambda name: name in bpy.data.objects)
        except OSError as e:
            warnings.append(f"illuminance table not written: {e}")
            csv_path = None
        for name, (xyz, e, w) in points.items():
            try:
                illuminance.write_points(os.path.join(staged.dir, output_paths.points_file_name(name)), xyz, e, w)
            except OSError as err:
                warnings.append(f"{name}: point readout not written: {err}")
    try:
        written, orphans = _apply(page_uvs, lux_maps, staged, options, warnings)
    finally:
        staged.cleanup()
    for path in orphans:              # files of an earlier bake that now packs
        os.remove(path)
        images.remove_pngs_beside(staged.blend, path)
    edges = np.concatenate(texel_edges) if texel_edges else np.zeros(0)
    return written, warnings, stats, csv_path, edges, sizes


def _pages(desc, targets):
    """The targets grouped into lightmap pages (importer/pages.py): objects that share a
    material share one image. A calculation surface holds irradiance, not the page's
    quantity, and its material is ignored: it keeps its own image."""
    groups = pages.group([(ob.name, ob.data.name, [] if _calculation(desc, rmap) else
                           [s.material.name for s in ob.material_slots if s.material is not None])
                          for ob, rmap in targets])
    return [[targets[i] for i in g] for g in groups]


def _calculation(desc, rmap):
    return any(desc.meshes[i].calculation_surface for i in rmap.parts)


def _planned_pages(desc, targets, chart_size, shared, options, warnings):
    """[(members, planned)] of every image: planned is None for a page sized to its charts,
    else its place on an atlas page of options.atlas (atlas.py): the members' (density,
    chart edge), or their Smart UV layout.  A linked duplicate after its mesh's first user,
    and a calculation surface, keep an image of their own."""
    groups = _pages(desc, targets)
    if not options.atlas:
        return [(members, None) for members in groups]
    first_user = {}
    for ob, _ in targets:
        first_user.setdefault(ob.data.name, ob.name)
    rank = {ob.name: i for i, (ob, _) in enumerate(targets)}

    def keeps_own(members):
        ob, rmap = members[0]
        return len(members) == 1 and (first_user[ob.data.name] != ob.name or _calculation(desc, rmap))
    if options.layout == page_layout.SMART_UV:
        return atlas.smart_pages(groups, chart_size, options.atlas, keeps_own, rank)
    return atlas.chart_pages(groups, chart_size, options.atlas, shared, keeps_own, rank, warnings)


def _object_stats(result, desc, mids, rmap, points):
    """The object's illuminance statistics; a calculation surface's points go into points."""
    st, pts = _illuminance(result, desc, mids, rmap)
    if pts is not None:
        points[rmap.object_name] = pts
    return st


def _page_header(members, page_stats):
    """EXR header attributes of a page: one object's name and lux (and, on a calculation
    surface, that it holds irradiance), or several objects' names and each one's lux."""
    header = {"radbake:object": members[0][0].name}
    if len(members) == 1:
        header.update(_stats_metadata(page_stats[0]))
        if page_stats[0].calculation:
            header["radbake:quantity"] = "irradiance (calculation surface)"
        return header
    header["radbake:objects"] = ", ".join(ob.name for ob, _ in members)
    for st in page_stats:
        header.update(_stats_metadata(st, st.object))
    return header


def _illuminance(result, desc, mids, rmap):
    """Lux over the object's surface at stratified points (importer/illuminance.py), and
    for a calculation surface the points themselves: (world xyz, lux, area), else None."""
    parts, xyz = [], []
    calc = any(desc.meshes[i].calculation_surface for i in rmap.parts)
    for mesh_index in rmap.parts:
        m = desc.meshes[mesh_index]
        tri, bary, weight = illuminance.surface_points(m.positions, m.triangles)
        if len(tri):
            e = illuminance.lux(result.sample_irradiance(mids[mesh_index], tri, bary, seamless=True))
            parts.append((e, weight))
            if calc:
                xyz.append(illuminance.point_positions(m.positions, m.triangles, tri, bary))
    st = illuminance.merge(rmap.object_name, parts, calculation=calc)
    if not (calc and parts):
        return st, None
    return st, (np.concatenate(xyz), np.concatenate([e for e, _ in parts]),
                np.concatenate([w for _, w in parts]))


def _stats_metadata(st, object_name=None):
    key = "radbake:illuminance_lx" + (f":{object_name}" if object_name else "")
    return {key: f"min {st.e_min:.4g} avg {st.e_avg:.4g} max {st.e_max:.4g} "
                                      f"U0 {st.u0:.3f} area {st.area_m2:.4f} m2"}


def _targets(desc, warnings):
    out = []
    for rmap in desc.receivers:
        ob = bpy.data.objects.get(rmap.object_name)
        if ob is None or ob.type != 'MESH' or len(ob.data.loops) != rmap.loop_count:
            warnings.append(f"{rmap.object_name}: changed or removed during the bake, "
                            f"not written")
            continue
        if names.UV_LAYER not in ob.data.uv_layers and len(ob.data.uv_layers) >= 8:
            warnings.append(f"{ob.name}: its mesh already has 8 UV maps, not written")
            continue
        out.append((ob, rmap))
    return out


def _apply(page_uvs, lux_maps, staged, options, warnings):
    written, orphans, owners = [], [], {}
    for members, loop_uvs in page_uvs:
        names_on_page = [ob.name for ob, _ in members]
        owner = names_on_page[0]
        uv_map = options.uv_map if loop_uvs is None else names.UV_LAYER
        for k, (ob, _) in enumerate(members):
            if loop_uvs is not None:      # the user's own UV map is read, never written
                uvs.write_uv_layer(ob.data, loop_uvs[k])
            else:
                uvs.remove_uv_layer(ob.data)   # an earlier charts bake's, now unused
        img, old_files = images.load_image(owner, staged, names_on_page)
        img[names.UV_MAP_MARKER] = uv_map
        orphans.extend(old_files)
        lux = lux_maps.pop(owner, None)
        lux_img = lux_preview.store_image(owner, *lux, names_on_page) if lux is not None else None
        slots = [(ob, s) for ob, _ in members for s in ob.material_slots] if options.preview else []
        for ob, slot in slots:
            if slot.material is None:
                continue
            users = owners.setdefault(slot.material.name, [])
            users.append((ob.name, owner))
            if len(users) == 1 and preview.add_preview(slot.material, img, options.quantity, warnings,
                                                       uv_map) \
                    and lux_img is not None:
                lux_preview.add_nodes(slot.material, lux_img, options)
        written.extend(names_on_page)
    if options.preview and options.lux:
        lux_preview.legend_image(options)
    for mat, users in owners.items():
        if len({page for _, page in users}) > 1:   # one image node: one page
            warnings.append(f"material {mat} is shared by {', '.join(o for o, _ in users)}: its "
                            f"preview shows {users[0][0]}'s bake (give each object its own "
                            f"material, or its own mesh)")
    return written, orphans


def _metadata(result, what=quantity.RADIOSITY):
    """Header attributes of every lightmap EXR: how it was made, what it holds, in which units."""
    stats = dict(result.stats)
    name, units = quantity.metadata(what, stats.get("units") == "photometric")
    md = {"radbake:units": units, "radbake:quantity": name}
    for key in ("iterations", "shot_fraction", "stop_reason", "elements"):
        if key in stats:
            md[f"radbake:{key}"] = str(stats[key])
    for key, value in (stats.get("gpu") or {}).items():
        md[f"radbake:gpu_{key}"] = str(value)
    return md


