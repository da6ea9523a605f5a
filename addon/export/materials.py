"""Blender materials -> reflectance, emission, albedo texture, normal map.

Read from the node tree the way Cycles would shade a Lambertian surface: the BSDF linked to
the Material Output Cycles uses.  RadBake's own preview nodes are never read: a rebake reads
the material as Cycles would render it with the preview removed.  Anything the add-on cannot
read falls back to a stated default and the material is listed in the bake report (never
guessed silently).
"""
from dataclasses import dataclass, field
from typing import List, Optional, Tuple

import numpy as np

from . import units
from ..importer import names
from .texture_math import srgb_to_linear

DEFAULT_REFLECTANCE = (0.5, 0.5, 0.5)   # unreadable material: mid grey, listed in the report
NO_MATERIAL_REFLECTANCE = (0.8, 0.8, 0.8)  # what Cycles renders a face without a material as
MAX_REFLECTANCE = 0.99                  # the solver needs ρ < 1; values ≥ 1 are clamped to this


@dataclass
class MaterialInfo:
    name: str
    reflectance: Tuple[float, float, float] = DEFAULT_REFLECTANCE
    emission: Optional[Tuple[float, float, float]] = None    # exitance W/m²
    albedo_texture: Optional[np.ndarray] = None              # (H,W,3), scaled to max 1
    albedo_uv: str = ""
    normal_map: Optional[np.ndarray] = None                  # (H,W,3) in [0,1]
    normal_uv: str = ""
    normal_strength: float = 1.0
    notes: List[str] = field(default_factory=list)
    defaulted: bool = False                                  # fell back to DEFAULT_REFLECTANCE

    def uv_name(self):
        return self.albedo_uv or self.normal_uv


def read_material(mat, desc):
    """MaterialInfo for a material (cached per material within one export)."""
    cache = desc.__dict__.setdefault("_material_cache", {})
    key = mat.name if mat is not None else None
    if key in cache:
        return cache[key]
    info = _read(mat)
    cache[key] = info
    for note in info.notes:
        desc.warnings.append(f"material {info.name}: {note}")
    if info.defaulted:
        desc.defaulted_materials.append(info.name)
    return info


def _read(mat):
    if mat is None:
        return MaterialInfo(name="(none)", reflectance=NO_MATERIAL_REFLECTANCE)
    info = MaterialInfo(name=mat.name)
    if not mat.use_nodes or mat.node_tree is None:
        info.reflectance = _clamp(tuple(mat.diffuse_color[:3]), info)
        return info
    shader = _surface_node(mat)
    if shader is None:
        _fallback(info, "no shader on the Material Output")
        return info
    _read_shader(shader, info, weight=1.0)
    return info


def _ours(node):
    return node.name.startswith(names.NODE_PREFIX)


def _output_node(mat):
    """The Material Output Cycles renders with RadBake's preview taken away.

    Cycles prefers an output targeting Cycles to one targeting All, and among those the
    active one, else the first.  While the preview's output is active, the user's "active"
    one is the output the preview remembered (mat[PREV_OUTPUT_KEY]), as Clear Bake restores.
    """
    outputs = [n for n in mat.node_tree.nodes if n.type == 'OUTPUT_MATERIAL' and not _ours(n)]
    preview_active = any(n.type == 'OUTPUT_MATERIAL' and _ours(n) and n.is_active_output
                         for n in mat.node_tree.nodes)
    remembered = mat.get(names.PREV_OUTPUT_KEY) if preview_active else None

    def active(n):
        return n.name == remembered if preview_active else n.is_active_output

    cycles = [n for n in outputs if n.target in {'ALL', 'CYCLES'}]
    if cycles:
        # max() keeps the first of equals: node order breaks ties as in Cycles.
        return max(cycles, key=lambda n: (n.target == 'CYCLES', active(n)))
    return outputs[0] if outputs else None


def _surface_node(mat):
    out = _output_node(mat)
    if out is None or not out.inputs['Surface'].is_linked:
        return None
    return follow(out.inputs['Surface'])


def follow(socket):
    """The node feeding a socket, through reroutes; None when unlinked or fed by one of
    RadBake's own nodes (the bake must never read its own result back)."""
    if not socket.is_linked:
        return None
    node = socket.links[0].from_node
    while node.type == 'REROUTE':
        if not node.inputs[0].is_linked:
            return None
        node = node.inputs[0].links[0].from_node
    return None if _ours(node) else node


def _read_shader(node, info, weight):
    t = node.type
    if t == 'BSDF_PRINCIPLED':
        _read_base(node, node.inputs['Base Color'], info, weight * _diffuse_share(node, info))
        colour = node.inputs.get('Emission Color') or node.inputs.get('Emission')  # 4.x / 3.x
        _add_emission(colour, node.inputs.get('Emission Strength'), info, weight)
        _read_normal(node.inputs.get('Normal'), info)
    elif t == 'BSDF_DIFFUSE':
        _read_base(node, node.inputs['Color'], info, weight)
        _read_normal(node.inputs.get('Normal'), info)
    elif t == 'EMISSION':
        info.reflectance = (0.0, 0.0, 0.0)
        _add_emission(node.inputs['Color'], node.inputs['Strength'], info, weight)
    elif t == 'ADD_SHADER':
        for sock in node.inputs:
            sub = follow(sock)
            if sub is not None:
                _read_shader(sub, info, weight)
    elif t == 'MIX_SHADER' and not node.inputs[0].is_linked:
        fac = float(node.inputs[0].default_value)
        for sock, w in ((node.inputs[1], 1.0 - fac), (node.inputs[2], fac)):
            sub = follow(sock)
            if sub is not None and w > 0.0:
                _read_shader(sub, info, weight * w)
    else:
        _fallback(info, f"shader node {node.bl_idname} is not read")


def _diffuse_share(node, info):
    """The share of a Principled BSDF's light that is diffuse: (1 − metallic)(1 − transmission)
    (Transmission Weight from 4.0, Transmission before).  An approximation, said in the
    report: the metal's or glass's specular bounce, which RadBake does not trace, is left out
    rather than bounced as diffuse light."""
    values = {}
    for label, names_ in (("Metallic", ("Metallic",)),
                          ("Transmission", ("Transmission Weight", "Transmission"))):
        sock = next((node.inputs[n] for n in names_ if n in node.inputs), None)
        if sock is None:
            continue
        if sock.is_linked:
            info.notes.append(f"Principled {label} driven by nodes is not read, "
                              f"{sock.default_value:g} is used")
        values[label] = min(max(float(sock.default_value), 0.0), 1.0)
    m, t = values.get("Metallic", 0.0), values.get("Transmission", 0.0)
    share = (1.0 - m) * (1.0 - t)
    if share < 1.0:
        info.notes.append(f"Metallic {m:g}, Transmission {t:g}: diffuse reflectance scaled by "
                          f"(1 - metallic)(1 - transmission) = {share:.3g}, an approximation "
                          f"(RadBake bakes diffuse light only; the specular bounce is left out)")
    return share


def _read_base(node, socket, info, weight):
    src = follow(socket)
    if src is None:
        rgb = tuple(weight * c for c in socket.default_value[:3])
        info.reflectance = _clamp(rgb, info)
        return
    if src.type == 'TEX_IMAGE' and src.image is not None:
        tex = _image_rgb(src.image, info)
        if tex is not None:
            peak = np.maximum(tex.reshape(-1, 3).max(axis=0), 1e-6) * weight
            # reflectance × texture = the image: reflectance carries the peak (< 1), the
            # texture the variation, so ρ = image exactly wherever it is below the clamp.
            info.reflectance = _clamp(tuple(float(p) for p in peak), info)
            info.albedo_texture = np.clip(tex * weight / peak, 0.0, 1.0).astype(np.float32)
            info.albedo_uv = _uv_of(src)
            return
        _fallback(info, f"image {src.image.name} could not be read")
        return
    _fallback(info, f"Base Color driven by a {src.bl_idname} node")


def _read_normal(socket, info):
    src = follow(socket) if socket is not None else None
    if src is None:
        return
    if src.type != 'NORMAL_MAP' or src.space != 'TANGENT':
        info.notes.append(f"Normal input driven by a {src.bl_idname} node is ignored")
        return
    img_node = follow(src.inputs['Color'])
    if img_node is None or img_node.type != 'TEX_IMAGE' or img_node.image is None:
        info.notes.append("Normal Map node without an Image Texture is ignored")
        return
    image = img_node.image
    # Read the colour the Image Texture node hands the Normal Map node, i.e. in the image's
    # own colour space as Cycles does (Non-Color: the stored values), so the bake matches
    # Blender's shading even where the image is mis-tagged; say so where it is.
    nmap = _image_rgb(image, info)
    if nmap is None:
        return
    _check_normal_image(image, nmap, info)
    info.normal_map = np.clip(nmap, 0.0, 1.0).astype(np.float32)
    info.normal_uv = src.uv_map or _uv_of(img_node)
    strength = src.inputs['Strength']
    if strength.is_linked:
        info.notes.append("Normal Map strength driven by nodes is not read, "
                          f"{strength.default_value:g} is used")
    info.normal_strength = float(strength.default_value)


def _check_normal_image(image, nmap, info):
    """Notes for normal map images that cannot be what the artist meant."""
    if image.source == 'GENERATED':
        # A script that writes pixels into a generated image and then changes its colour
        # space (or saves without packing) loses them: the .blend stores only the generator.
        info.notes.append(f"normal map image {image.name} is a generated "
                          f"{image.generated_type} image without saved pixels (pack or "
                          f"save it after painting)")
    if not image.is_float and image.colorspace_settings.name == 'sRGB':
        info.notes.append(f"normal map image {image.name} has Color Space sRGB, which bends "
                          f"its normals (baked as Blender shades it); set it to Non-Color")
    below = float(np.mean(nmap[..., 2] < 0.5))      # tangent-space z < 0: into the surface
    if below > 0.5:
        info.notes.append(f"normal map image {image.name}: {100 * below:.0f}% of its pixels "
                          f"point into the surface (blue < 0.5)")


def _add_emission(colour_socket, strength_socket, info, weight):
    if colour_socket is None or strength_socket is None:
        return
    if colour_socket.is_linked or strength_socket.is_linked:
        info.notes.append("emission driven by nodes is not read, the unlinked values are used")
    strength = float(strength_socket.default_value) * weight
    if strength <= 0.0:
        return
    e = units.emission_exitance(strength, tuple(colour_socket.default_value[:3]))
    old = info.emission or (0.0, 0.0, 0.0)
    info.emission = tuple(a + b for a, b in zip(old, e))


def _uv_of(img_node):
    src = follow(img_node.inputs['Vector'])
    if src is None:
        return ""
    if src.type == 'UVMAP':
        return src.uv_map
    return ""   # Texture Coordinate ▸ UV and unlinked both mean the active render UV map


def _image_rgb(image, info):
    """image_rgb, with a note in the report when the image has no pixels."""
    rgb = image_rgb(image)
    if rgb is None:
        info.notes.append(f"image {image.name} has no pixels (missing file?)")
    return rgb


def image_rgb(image):
    """(H,W,3) float32 linear, row 0 = bottom (Blender's pixel order); None without pixels."""
    w, h = image.size
    if w == 0 or h == 0:
        return None
    px = np.empty(w * h * image.channels, dtype=np.float32)
    image.pixels.foreach_get(px)
    rgb = px.reshape(h, w, image.channels)[:, :, :3]
    if not image.is_float and image.colorspace_settings.name == 'sRGB':
        rgb = srgb_to_linear(rgb)      # byte images hold display-encoded values
    return rgb


def _fallback(info, why):
    info.reflectance = DEFAULT_REFLECTANCE
    info.defaulted = True
    info.notes.append(f"{why}; used the default reflectance {DEFAULT_REFLECTANCE[0]}")


def _clamp(rgb, info):
    if max(rgb) >= 1.0:
        info.notes.append(f"reflectance {tuple(round(c, 3) for c in rgb)} ≥ 1 clamped to "
                          f"{MAX_REFLECTANCE}")
    return tuple(MAX_REFLECTANCE if c >= 1.0 else max(float(c), 0.0) for c in rgb)
