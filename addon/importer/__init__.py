"""Solver result -> UV layer "RadBake", image "RadBake_<object>", optional preview nodes.

Three phases, so a failure leaves the scene as it was: (1) lay out and sample every object and
write its EXR under a temporary name — nothing in Blender changes; (2) rename the files into
place; (3) only then touch datablocks (UV layer, image, preview nodes).
"""
import os

import bpy
import numpy as np

from .. import core_loader, texel_density
from .. import lightmap_quantity as quantity
from . import charts, illuminance, images, lux_preview, names, output_paths, preview, uvs
from .images import OutputOptions  # noqa: F401  (re-exported for bake_job)


def import_results(desc, result, mids, chart_size, options):
    """Write the bake onto every receiver object; returns (objects written, warnings,
    illuminance statistics per object, the CSV they were written to or None, every chart's
    texel edge in metres)."""
    warnings = []
    targets = _targets(desc, warnings)
    staged = images.StagedFiles(core_loader.load(), bpy.data.filepath, options)
    loop_uvs, stats, points, lux_maps, texel_edges = {}, [], {}, {}, []
    # Objects sharing a mesh share its UV layer, so its charts: the finest density asked.
    shared = texel_density.shared_densities(
        (ob.data.name, rmap.texel_density * rmap.world_scale) for ob, rmap in targets)
    try:
        metadata = _metadata(result, options.quantity)
        for ob, rmap in targets:
            lay = charts.layout(rmap.tri_polys, rmap.tri_corners, rmap.tri_loops,
                                rmap.loop_count, chart_size, density=shared[ob.data.name])
            texel_edges.append(lay.texel_edge * rmap.world_scale)
            st, pts = _illuminance(result, desc, mids, rmap)
            stats.append(st)
            if pts is not None:
                points[ob.name] = pts
            extra = {"radbake:object": ob.name, **_stats_metadata(st)}
            if st.calculation:
                extra["radbake:quantity"] = "irradiance (calculation surface)"
            rgba, lux = _sample(result, desc, mids, rmap, lay, options.lux and options.preview,
                                options.quantity)
            staged.write(ob.name, rgba, dict(metadata, **extra))
            del rgba
            if lux is not None:
                lux_maps[ob.name] = lux
            loop_uvs[ob.name] = lay.loop_uv
            del lay                   # one object's texel lists at a time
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
        written, orphans = _apply(targets, loop_uvs, lux_maps, staged, options, warnings)
    finally:
        staged.cleanup()
    for path in orphans:              # files of an earlier bake that now packs
        os.remove(path)
    edges = np.concatenate(texel_edges) if texel_edges else np.zeros(0)
    return written, warnings, stats, csv_path, edges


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


def _stats_metadata(st):
    return {"radbake:illuminance_lx": f"min {st.e_min:.4g} avg {st.e_avg:.4g} max {st.e_max:.4g} "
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


def _apply(targets, loop_uvs, lux_maps, staged, options, warnings):
    written, orphans, owners = [], [], {}
    for ob, _ in targets:
        uvs.write_uv_layer(ob.data, loop_uvs[ob.name])
        img, orphan = images.load_image(ob.name, staged)
        if orphan:
            orphans.append(orphan)
        lux = lux_maps.pop(ob.name, None)
        lux_img = lux_preview.store_image(ob.name, *lux) if lux is not None else None
        if options.preview:
            for slot in ob.material_slots:
                if slot.material is None:
                    continue
                users = owners.setdefault(slot.material.name, [])
                users.append(ob.name)
                if len(users) == 1 and preview.add_preview(slot.material, img, options.quantity, warnings) \
                        and lux_img is not None:
                    lux_preview.add_nodes(slot.material, lux_img, options)
        written.append(ob.name)
    if options.preview and options.lux:
        lux_preview.legend_image(options)
    for mat, users in owners.items():
        if len(users) > 1:   # one image node per material: it can show one object's bake
            warnings.append(f"material {mat} is shared by {', '.join(users)}: its preview "
                            f"shows {users[0]}'s bake (give each object its own material)")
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


def _sample(result, desc, mids, rmap, lay, with_lux=False, what=quantity.RADIOSITY):
    """(H,W,4) image: the chosen quantity (lightmap_quantity.py: radiosity W/m² by default)
    at the surface point each chart texel shows; on a calculation surface (which reflects
    nothing) the irradiance it receives. With with_lux also ((H,W) lux, (H,W) coverage) at
    the same texels for the lux view, else None."""
    rgba = np.zeros((lay.height * lay.width, 4), dtype=np.float32)
    lux = np.zeros(lay.height * lay.width, dtype=np.float32) if with_lux else None
    part_of = rmap.tri_part[lay.texel_tri]
    for part_no, mesh_index in enumerate(rmap.parts):
        sel = np.nonzero(part_of == part_no)[0]
        if len(sel) == 0:
            continue
        tri = rmap.tri_local[lay.texel_tri[sel]].astype(np.int64)
        bary = lay.texel_bary[sel]
        if rmap.flipped:
            bary = np.ascontiguousarray(bary[:, ::-1])
        calc = desc.meshes[mesh_index].calculation_surface
        irradiance = calc or quantity.uses_irradiance(what)
        # Seamless: continuous across the smooth edges between triangles (and so between
        # polygons' charts), as the one surface it is (core Result.sample).
        value = np.asarray((result.sample_irradiance if irradiance else result.sample)(
            mids[mesh_index], tri, bary, seamless=True))
        rgba[lay.texel_index[sel], :3] = value if calc else value * quantity.scale(what)
        rgba[lay.texel_index[sel], 3] = 1.0
        if with_lux:
            irr = value if irradiance else result.sample_irradiance(mids[mesh_index], tri, bary, seamless=True)
            lux[lay.texel_index[sel]] = illuminance.lux(irr)
    rgba = rgba.reshape(lay.height, lay.width, 4)
    if not with_lux:
        return rgba, None
    return rgba, (lux.reshape(lay.height, lay.width), rgba[..., 3].copy())


def clear_results(object_names=None):
    """Remove what RadBake made (all of it, or only for the named objects).

    Only datablocks and nodes carrying RadBake's names/markers are touched, and only the EXR
    files this .blend's bakes wrote inside its own output folder (output_paths.owned_file:
    a path stored in the .blend is never followed anywhere else); returns a count per kind.
    """
    counts = {"uv_layers": 0, "images": 0, "materials": 0, "files": 0}
    wanted = None if object_names is None else set(object_names)
    meshes = {ob.data for ob in bpy.data.objects if ob.type == 'MESH'
              and (wanted is None or ob.name in wanted)}
    materials = set()
    for ob in bpy.data.objects:
        if ob.type == 'MESH' and (wanted is None or ob.name in wanted):
            materials.update(s.material for s in ob.material_slots if s.material)
    if wanted is None:
        meshes.update(bpy.data.meshes)
        materials.update(bpy.data.materials)
    for mesh in meshes:
        counts["uv_layers"] += uvs.remove_uv_layer(mesh)
    for mat in materials:
        counts["materials"] += preview.remove_preview(mat)
    blend = bpy.data.filepath
    for img in [i for i in bpy.data.images if i.get(names.IMAGE_MARKER) is not None]:
        if wanted is not None and img[names.IMAGE_MARKER] not in wanted:
            continue
        path = images.owned_file_of(img, blend)
        if path is not None:
            os.remove(path)
            counts["files"] += 1
        bpy.data.images.remove(img)
        counts["images"] += 1
    counts["images"] += lux_preview.remove_images(wanted)
    _clear_illuminance(blend, wanted)
    _remove_empty_folder(blend)
    return counts


def _clear_illuminance(blend, wanted):
    """The illuminance table goes with the bake: all of it, or the cleared objects' rows; and
    so do the calculation surfaces' point readouts."""
    if not blend:
        return
    folder = output_paths.folder(blend)
    if os.path.isdir(folder):   # calculation surfaces' point readouts (only our own names)
        mine = None if wanted is None else {output_paths.points_file_name(n) for n in wanted}
        for name in os.listdir(folder):
            path = os.path.join(folder, name)
            if (output_paths.POINTS_RE.match(name) and (mine is None or name in mine)
                    and os.path.isfile(path) and not os.path.islink(path)):
                os.remove(path)
    path = os.path.join(folder, illuminance.CSV_NAME)
    if os.path.islink(path) or not os.path.isfile(path):
        return
    if wanted is None:
        os.remove(path)
    else:
        illuminance.drop_rows(path, wanted)


def _remove_empty_folder(blend):
    """//radbake/<blend name>/ and //radbake/ go once nothing is left in them."""
    if not blend:
        return
    for path in (output_paths.folder(blend), os.path.dirname(output_paths.folder(blend))):
        try:
            if os.path.isdir(path) and not os.path.islink(path) and not os.listdir(path):
                os.rmdir(path)
        except OSError:
            pass
