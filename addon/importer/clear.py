"""Clear Bake: remove what RadBake made (all of it, or the named objects'), and nothing else."""
import os

import bpy

from . import illuminance, images, lux_preview, names, output_paths, preview, uvs


def clear_results(object_names=None):
    """Remove what RadBake made (all of it, or only for the named objects).

    Only datablocks and nodes carrying RadBake's names/markers are touched, and only the EXR
    files this .blend's bakes wrote inside its own output folder (output_paths.owned_file:
    a path stored in the .blend is never followed anywhere else); returns a count per kind.
    """
    counts = {"uv_layers": 0, "images": 0, "materials": 0, "files": 0}
    wanted = None if object_names is None else set(object_names)
    if wanted is not None:   # a shared page goes as a whole: its objects share materials
        for marker in (names.IMAGE_MARKER, lux_preview.LUX_MARKER):
            for img in images.images_of(wanted, marker=marker):
                wanted.update(images.page_members(img, marker))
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
        counts["files"] += images.remove_pngs(blend, img[names.IMAGE_MARKER])   # its HDR PNGs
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
