"""The baked scene as glTF 2.0, with Blender's own exporter (io_scene_gltf2), each lightmap
wired in where that exporter carries it (issue 13).

glTF has no lightmap slot, and Blender's exporter writes what a Principled BSDF shows.  So
each baked object is exported with its materials' base colour, roughness and textures as
they are, plus the lightmap as their emissive texture: the radiance B/π (W/m²/sr, the units
of Blender's Emission; gltf_lightmap.py), 8-bit sRGB scaled by 1/S, read through the UV map
the lightmap was laid out on ("RadBake", or the user's own lightmap UVs) — TEXCOORD_n at
that map's place among the mesh's UV maps — and S as the emissive strength
(KHR_materials_emissive_strength above 1).

The user's scene is never changed: each baked object gets, for the export only, a copy of
its mesh whose material slots hold copies of its materials with the lightmap wired in (the
exporter finds a texture's UV map through the meshes' material lists, so slots alone would
not do); the copies borrow the originals' names so the glTF reads as the scene, and every
step is undone in reverse afterwards, whatever happened in between.
"""
import os
import re
import shutil
import tempfile

import bpy

from . import gltf_lightmap, lightmap_quantity, png_file
from .importer import images, names, preview

FORMATS = {".glb": "GLB", ".gltf": "GLTF_SEPARATE"}


class GltfExportError(Exception):
    """An export that cannot run; the message is meant for the user."""


def export(context, path):
    """Export context.scene to path (.glb, or .gltf with its .bin and textures beside it);
    returns the report lines.  Files are written into a temporary folder beside the target
    and moved into place only once the exporter has finished."""
    fmt = FORMATS.get(os.path.splitext(path)[1].lower())
    if fmt is None:
        raise GltfExportError(f"{path}: a glTF file must end in .glb or .gltf")
    if context.mode != 'OBJECT':
        raise GltfExportError("switch to Object Mode to export")
    _ensure_exporter()
    folder = os.path.dirname(os.path.abspath(path))
    try:
        os.makedirs(folder, exist_ok=True)
        work = tempfile.mkdtemp(prefix=".radbake_gltf_", dir=folder)
    except OSError as e:
        raise GltfExportError(f"cannot write to {folder}: {e.strerror or e}") from None
    textures = tempfile.mkdtemp(prefix="radbake_gltf_textures_")
    undo, notes = [], []
    try:
        wired = _wire_scene(context.scene, textures, undo, notes)
        only_selected = _leave_out_calculation_surfaces(context, undo, notes)
        run_exporter(os.path.join(work, os.path.basename(path)), fmt, only_selected)
        written = sorted(os.listdir(work))
        for name in written:
            os.replace(os.path.join(work, name), os.path.join(folder, name))
    finally:
        failures = _undo(undo)
        shutil.rmtree(work, ignore_errors=True)
        shutil.rmtree(textures, ignore_errors=True)
    if failures:
        raise GltfExportError("the scene could not be put back exactly: " + "; ".join(failures))
    lines = [f"glTF {path} ({', '.join(written)}): {len(wired)} object(s) with their lightmap as "
             f"emissive texture (radiance W/m²/sr, 8-bit sRGB × emissive strength) on "
             + ", ".join(sorted({f"UV map {uv!r}" for uv in wired.values()}))]
    return lines + [f"warning: {n}" for n in notes]


def _leave_out_calculation_surfaces(context, undo, notes):
    """A calculation surface is a measuring plane (camera-invisible in renders), not part of
    what a viewer should show: where there are any, every other object is selected for the
    export (the selection is put back afterwards). Returns whether to export the selection."""
    layer = context.view_layer
    calc = [ob for ob in layer.objects if ob.type == 'MESH' and ob.radbake.calculation_surface]
    if not calc:
        return False
    before = {ob.name: ob.select_get() for ob in layer.objects}

    def restore():
        for ob in layer.objects:
            ob.select_set(before.get(ob.name, False))
    undo.append(restore)
    for ob in layer.objects:
        ob.select_set(ob not in calc)
    notes.append(f"calculation surfaces not exported: {', '.join(ob.name for ob in calc)}")
    return True


def run_exporter(filepath, fmt, only_selected=False):
    """Blender's glTF exporter with the options this export relies on (those this Blender
    has: the exporter's options differ between 3.4 and 5.x)."""
    wanted = {"filepath": filepath, "export_format": fmt, "use_active_scene": True,
              "export_texcoords": True, "export_materials": 'EXPORT', "export_image_format": 'AUTO',
              "use_selection": bool(only_selected)}
    known = bpy.ops.export_scene.gltf.get_rna_type().properties.keys()
    result = bpy.ops.export_scene.gltf(**{k: v for k, v in wanted.items() if k in known})
    if 'FINISHED' not in result:
        raise GltfExportError(f"Blender's glTF exporter did not finish ({', '.join(result)})")


def _ensure_exporter():
    if "gltf" in dir(bpy.ops.export_scene):
        return
    import addon_utils
    addon_utils.enable("io_scene_gltf2", default_set=False)
    if "gltf" not in dir(bpy.ops.export_scene):
        raise GltfExportError("Blender's glTF exporter (the add-on io_scene_gltf2) is not available")


def _undo(undo):
    """Run the recorded undo steps in reverse; returns what could not be undone."""
    failures = []
    while undo:
        step = undo.pop()
        try:
            step()
        except Exception as e:           # go on: every other step must still be undone
            failures.append(str(e))
    return failures


def lightmaps(scene):
    """{object: (image, UV map)} of the scene's baked mesh objects (a shared page's image for
    each object on it); calculation surfaces (irradiance, not what a surface shows) left out."""
    out = {}
    for img in bpy.data.images:
        if img.get(names.IMAGE_MARKER) is None:
            continue
        for name in images.page_members(img):
            ob = scene.objects.get(name)
            if ob is None or ob.type != 'MESH' or ob.radbake.calculation_surface:
                continue
            uv = _uv_map_of(ob, img)
            if uv is not None:
                out[ob] = (img, uv)
    return out


def _uv_map_of(ob, img):
    """The UV map the object's lightmap was laid out on: the image's record of it, or (images
    baked before it was recorded, all on RadBake's charts) RadBake's own map."""
    for uv in (img.get(names.UV_MAP_MARKER), names.UV_LAYER):
        if uv and uv in ob.data.uv_layers:
            return uv
    return None


def _wire_scene(scene, textures, undo, notes):
    maps = lightmaps(scene)
    if not maps:
        raise GltfExportError("nothing baked in this scene: bake first (Render ▸ RadBake ▸ Bake)")
    emissive = {}                      # lightmap image -> (temporary 8-bit image, S)
    wired = {}
    state = {"materials": {}, "borrowed": set()}   # export copies, originals whose name is lent
    for ob, (img, uv) in maps.items():
        if img not in emissive:
            emissive[img] = _emissive_image(img, textures, undo, notes)
        if emissive[img] is not None:
            wired[ob.name] = uv
    for ob in scene.objects:
        if ob.type != 'MESH':
            continue
        img, uv = maps.get(ob, (None, None))
        tex = emissive.get(img)
        if tex is None and not any(preview.preview_nodes(s.material) for s in ob.material_slots):
            continue                   # neither baked nor showing a preview: exported as it is
        _swap_mesh(ob, tex, uv, state, undo, notes)
    return wired


def _emissive_image(img, textures, undo, notes):
    """(temporary sRGB PNG image of the lightmap's radiance / S, S), or None for a lightmap
    whose pixels cannot be read."""
    w, h = img.size                    # loads a file image that was not loaded yet
    if w == 0 or h == 0:
        notes.append(f"{img.name}: its lightmap file cannot be read, exported without it")
        return None
    import numpy as np
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    what = img.get(names.IMAGE_QUANTITY, lightmap_quantity.RADIOSITY)
    if what == lightmap_quantity.LIGHT:
        notes.append(f"{img.name} holds the light E/π (Lightmap Holds: Light): its emissive "
                     f"texture is the light a white surface would show, not times the base colour")
    rgb, scale = gltf_lightmap.emissive_texture(px.reshape(h, w, 4), lightmap_quantity.emission_strength(what))
    stem = re.sub(r"[^A-Za-z0-9._-]", "_", img.name) + "_emissive"
    path, n = os.path.join(textures, stem + ".png"), 1
    while os.path.exists(path):        # "a/b" and "a?b" make one stem; the exporter reads the file late
        n += 1
        path = os.path.join(textures, f"{stem}_{n}.png")
    png_file.write_png(path, rgb)
    tex = bpy.data.images.load(path, check_existing=False)
    undo.append(lambda: bpy.data.images.remove(tex))
    tex.name = f"{img.name} emissive"
    return tex, scale


def _swap_mesh(ob, tex, uv, state, undo, notes):
    """Give ob, for the export, a copy of its mesh whose slots hold the export materials."""
    original = ob.data
    copy = original.copy()
    undo.append(lambda: bpy.data.meshes.remove(copy))
    _borrow_name(original, copy, state, undo)
    slots = list(ob.material_slots)
    if not slots and tex is not None:
        copy.materials.append(_export_material(None, tex, uv, state, undo, notes))
    for i, slot in enumerate(slots):
        copy.materials[i] = _export_material(slot.material, tex, uv, state, undo, notes)
    ob.data = copy
    undo.append(lambda: setattr(ob, "data", original))
    for i, slot in enumerate(ob.material_slots):
        if slot.link == 'OBJECT':       # the object's own material wins over the mesh's
            own = slot.material
            slot.material = copy.materials[i]
            undo.append(lambda slot_index=i, mat=own: setattr(ob.material_slots[slot_index], "material", mat))


def _export_material(mat, tex, uv, state, undo, notes):
    """The export copy of mat showing the lightmap tex (one per material and lightmap)."""
    if mat is None and tex is None:
        return None
    materials = state["materials"]
    key = (mat, tex[0] if tex else None)
    if key not in materials:
        label = mat.name if mat else "(none)"
        made = mat.copy() if mat is not None else bpy.data.materials.new("RadBake lightmap")
        undo.append(lambda: bpy.data.materials.remove(made))
        if mat is not None:
            _borrow_name(mat, made, state, undo)
        _wire_material(made, label, tex, uv, notes)
        materials[key] = made
    return materials[key]


def _borrow_name(original, copy, state, undo):
    """The first copy of a local mesh or material takes the original's name for the export
    (the glTF then names the user's); the original gets it back afterwards."""
    if original.library is not None or original in state["borrowed"]:
        return
    state["borrowed"].add(original)
    name = original.name
    original.name = "RadBake export original"   # Blender suffixes it: unique
    copy.name = name

    def give_back():
        copy.name = "RadBake export copy"
        original.name = name
    undo.append(give_back)


def _wire_material(made, label, tex, uv, notes):
    """Remove RadBake's preview from the copy and feed the lightmap into its Principled
    BSDF's emission (a Diffuse BSDF becomes a Principled one of its colour)."""
    if not made.use_nodes or made.node_tree is None:
        colour = tuple(made.diffuse_color)
        made.use_nodes = True
        bsdf = next(n for n in made.node_tree.nodes if n.type == 'BSDF_PRINCIPLED')
        bsdf.inputs["Base Color"].default_value = colour
    preview.remove_preview(made)
    tree = made.node_tree
    out = next((n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL' and n.is_active_output), None) \
        or tree.nodes.new("ShaderNodeOutputMaterial")
    bsdf = out.inputs["Surface"].links[0].from_node if out.inputs["Surface"].is_linked else None
    if bsdf is None or bsdf.type != 'BSDF_PRINCIPLED':
        bsdf = _principled_for(tree, bsdf, out, label, notes)
    if tex is None:
        return
    image, strength = tex
    uv_node = tree.nodes.new("ShaderNodeUVMap")
    uv_node.uv_map = uv
    tex_node = tree.nodes.new("ShaderNodeTexImage")
    tex_node.image = image
    tex_node.interpolation = 'Linear'
    tree.links.new(uv_node.outputs["UV"], tex_node.inputs["Vector"])
    emission = bsdf.inputs.get("Emission Color") or bsdf.inputs["Emission"]   # 4.0+ / 3.x
    tree.links.new(tex_node.outputs["Color"], emission)
    bsdf.inputs["Emission Strength"].default_value = strength


def _principled_for(tree, shader, out, label, notes):
    principled = tree.nodes.new("ShaderNodeBsdfPrincipled")
    if shader is not None and shader.type == 'BSDF_DIFFUSE':
        src = shader.inputs["Color"]
        if src.is_linked:
            tree.links.new(src.links[0].from_socket, principled.inputs["Base Color"])
        else:
            principled.inputs["Base Color"].default_value = tuple(src.default_value)
        principled.inputs["Roughness"].default_value = 1.0
    else:
        notes.append(f"material {label}: not a Principled or Diffuse BSDF, exported as a grey "
                     f"Principled BSDF with the lightmap")
    tree.links.new(principled.outputs[0], out.inputs["Surface"])
    return principled
