"""Solver result -> UV layer "RadBake", image "RadBake_<object>", optional preview nodes."""
import os

import bpy
import numpy as np

from . import charts, images, names, preview, uvs


def import_results(desc, result, mids, chart_size, with_preview=True):
    """Write the bake onto every receiver object; returns (objects written, warnings)."""
    written, warnings = [], []
    owners = {}
    for rmap in desc.receivers:
        ob = bpy.data.objects.get(rmap.object_name)
        if ob is None or ob.type != 'MESH' or len(ob.data.loops) != rmap.loop_count:
            warnings.append(f"{rmap.object_name}: changed or removed during the bake, "
                            f"not written")
            continue
        if names.UV_LAYER not in ob.data.uv_layers and len(ob.data.uv_layers) >= 8:
            warnings.append(f"{ob.name}: its mesh already has 8 UV maps, not written")
            continue
        lay = charts.layout(rmap.tri_polys, rmap.tri_corners, rmap.tri_loops,
                            rmap.loop_count, chart_size)
        rgba = _sample(result, mids, rmap, lay)
        uvs.write_uv_layer(ob.data, lay.loop_uv)
        img = images.write_image(ob.name, rgba)
        images.store_image(img, ob.name)
        if with_preview:
            for slot in ob.material_slots:
                if slot.material is None:
                    continue
                users = owners.setdefault(slot.material.name, [])
                users.append(ob.name)
                if len(users) == 1:
                    preview.add_preview(slot.material, img)
        written.append(ob.name)
    for mat, users in owners.items():
        if len(users) > 1:   # one image node per material: it can show one object's bake
            warnings.append(f"material {mat} is shared by {', '.join(users)}: its preview "
                            f"shows {users[0]}'s bake (give each object its own material)")
    return written, warnings


def _sample(result, mids, rmap, lay):
    """(H,W,4) image: radiosity W/m² at the surface point each chart texel shows."""
    rgba = np.zeros((lay.height * lay.width, 4), dtype=np.float32)
    part_of = rmap.tri_part[lay.texel_tri]
    for part_no, mesh_index in enumerate(rmap.parts):
        sel = np.nonzero(part_of == part_no)[0]
        if len(sel) == 0:
            continue
        tri = rmap.tri_local[lay.texel_tri[sel]].astype(np.int64)
        bary = lay.texel_bary[sel]
        if rmap.flipped:
            bary = np.ascontiguousarray(bary[:, ::-1])
        value = np.asarray(result.sample(mids[mesh_index], tri, bary))
        rgba[lay.texel_index[sel], :3] = value
        rgba[lay.texel_index[sel], 3] = 1.0
    return rgba.reshape(lay.height, lay.width, 4)


def clear_results(object_names=None):
    """Remove what RadBake made (all of it, or only for the named objects).

    Only datablocks and nodes carrying RadBake's names/markers are touched, and the EXR
    files RadBake wrote; returns a count per kind.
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
    for img in [i for i in bpy.data.images if i.get(names.IMAGE_MARKER) is not None]:
        if wanted is not None and img[names.IMAGE_MARKER] not in wanted:
            continue
        path = img.get(names.IMAGE_FILE_MARKER)
        if path and os.path.basename(os.path.dirname(path)) == names.IMAGE_DIR \
                and os.path.isfile(path):
            os.remove(path)
            counts["files"] += 1
        bpy.data.images.remove(img)
        counts["images"] += 1
    return counts
