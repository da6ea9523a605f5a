"""The lux view inside Blender (issue 15): the preview nodes show illuminance in false colour.

Per baked object a float image "RadBake lux <object>" holds the lux at every lightmap texel
(R = G = B = lux, A = coverage; packed into the .blend, no file). Beside the preview's
lightmap node, shader nodes map it to colour: f = E / (E + c), then a Color Ramp with a stop
at f of every step (lux_view.ramp_stops), constant for stepped bands, linear for the log
ramp. The scene's Preview setting (Lit / Lux) picks which feeds the preview's Emission, and
changing the steps or the scale re-colours every material at once: nothing is baked again.
A legend image "RadBake lux legend" (lux_view.legend, the CLI's) states the scale. Iso-lux
lines are the CLI's alone (they need neighbouring pixels, which a shader does not see).
"""
import bpy
import numpy as np

from .. import lux_view
from ..export.texture_math import srgb_to_linear
from . import images, names, preview

LUX_MARKER = "radbake_lux_object"     # custom property on our lux images: the object's name
LUX_PREFIX = "RadBake lux "
LEGEND = "RadBake lux legend"
LEGEND_MARKER = "radbake_lux_legend"


def store_image(object_name, lux, covered, members=None):
    """Create or replace the lux image of the page owned by object_name (holding `members`,
    by default that object alone) from (H, W) lux and coverage (row 0 = bottom, as the
    lightmap); a re-bake remaps every old lux image of a member to the new one."""
    members = list(members or [object_name])
    h, w = lux.shape
    img = bpy.data.images.new(LUX_PREFIX + object_name, w, h, alpha=True, float_buffer=True)
    img.colorspace_settings.name = "Non-Color"
    px = np.zeros((h, w, 4), dtype=np.float32)
    px[..., :3] = lux[..., None]
    px[..., 3] = covered
    img.pixels.foreach_set(px.ravel())
    img.pack()
    img[LUX_MARKER] = object_name
    if len(members) > 1:
        img[names.PAGE_MARKER] = "\n".join(members)
    img.use_fake_user = True
    for old in images.images_of(members, exclude=img, marker=LUX_MARKER):
        old.user_remap(img)
        bpy.data.images.remove(old)
    img.name = LUX_PREFIX + object_name
    return img


def find_image(object_name, exclude=None):
    return images.find_image(object_name, exclude, marker=LUX_MARKER)


def remove_images(object_names=None):
    """Clear Bake: the lux images (all, or the named objects'), and the legend with the last."""
    n = 0
    for img in [i for i in bpy.data.images if i.get(LUX_MARKER) is not None]:
        if object_names is None or set(object_names).intersection(images.page_members(img, LUX_MARKER)):
            bpy.data.images.remove(img)
            n += 1
    if not any(i.get(LUX_MARKER) is not None for i in bpy.data.images):
        for img in [i for i in bpy.data.images if i.get(LEGEND_MARKER) is not None]:
            bpy.data.images.remove(img)
    return n


def add_nodes(mat, image, settings):
    """The lux branch beside the preview's nodes (importer/preview.py made them first)."""
    tree = mat.node_tree
    frame = tree.nodes.get(names.NODE_PREFIX + "Frame")
    uv = tree.nodes.get(names.NODE_PREFIX + "UV")
    tex = preview.node(tree, "LuxImage", "ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = 'Closest'       # bands stay crisp; no blend with the empty gutter
    add = preview.node(tree, "LuxAdd", "ShaderNodeMath")
    add.operation = 'ADD'
    div = preview.node(tree, "LuxDivide", "ShaderNodeMath")
    div.operation = 'DIVIDE'
    ramp = preview.node(tree, "LuxRamp", "ShaderNodeValToRGB")
    x0 = uv.location.x if uv is not None else 0.0
    for i, node in enumerate((tex, add, div, ramp)):
        node.parent = frame
        node.location = (x0 + 250.0 + 200.0 * i, -900.0)
    if uv is not None:
        tree.links.new(uv.outputs['UV'], tex.inputs['Vector'])
    tree.links.new(tex.outputs['Color'], add.inputs[0])      # R = G = B = lux
    tree.links.new(tex.outputs['Color'], div.inputs[0])
    tree.links.new(add.outputs['Value'], div.inputs[1])
    tree.links.new(div.outputs['Value'], ramp.inputs['Fac'])
    colour_material(mat, settings)


def _steps(settings):
    try:
        return lux_view.parse_steps(settings.lux_steps)
    except ValueError:
        return lux_view.DEFAULT_STEPS      # the panel shows the error; keep a readable view


def colour_material(mat, settings):
    """Set the ramp from the scene's steps and scale; link Lit or Lux into the Emission."""
    tree = mat.node_tree if mat is not None else None
    if tree is None:
        return False
    ramp = tree.nodes.get(names.NODE_PREFIX + "LuxRamp")
    add = tree.nodes.get(names.NODE_PREFIX + "LuxAdd")
    emit = tree.nodes.get(names.NODE_PREFIX + "Emission")
    lit = tree.nodes.get(names.NODE_PREFIX + "Image")
    if ramp is None or add is None or emit is None or lit is None:
        return False
    c, stops, interpolation = lux_view.ramp_stops(_steps(settings), settings.lux_scale.lower())
    add.inputs[1].default_value = c
    cr = ramp.color_ramp
    cr.interpolation = interpolation
    while len(cr.elements) > 1:
        cr.elements.remove(cr.elements[-1])
    cr.elements[0].position = 0.0
    for i, (pos, rgb) in enumerate(stops):
        el = cr.elements[0] if i == 0 else cr.elements.new(float(pos))
        el.color = (*srgb_to_linear(np.asarray(rgb) / 255.0).tolist(), 1.0)
    lux = settings.preview_view == 'LUX'
    tree.links.new((ramp.outputs['Color'] if lux else preview.lit_output(tree)), emit.inputs['Color'])
    # Lit: as the image's quantity asks (preview.py); Lux: the palette's colour itself.
    emit.inputs['Strength'].default_value = 1.0 if lux else preview.lit_strength(tree)
    return True


def refresh(settings):
    """Every material with RadBake's lux nodes, after a change of view, steps or scale."""
    n = sum(colour_material(m, settings) for m in bpy.data.materials
            if m.node_tree is not None and m.node_tree.nodes.get(names.NODE_PREFIX + "LuxRamp"))
    if any(i.get(LUX_MARKER) is not None for i in bpy.data.images):
        legend_image(settings)
    return n


def legend_image(settings):
    """The legend of the current scale as an image (view it in the Image Editor)."""
    steps = _steps(settings)
    rgb = lux_view.legend(steps, scale=settings.lux_scale.lower())    # row 0 = top, sRGB
    h, w = rgb.shape[:2]
    img = bpy.data.images.get(LEGEND)
    if img is None or img.get(LEGEND_MARKER) is None or tuple(img.size) != (w, h):
        if img is not None and img.get(LEGEND_MARKER) is not None:
            bpy.data.images.remove(img)
        img = bpy.data.images.new(LEGEND, w, h, alpha=True)
        img[LEGEND_MARKER] = 1
        img.use_fake_user = True
    px = np.ones((h, w, 4), dtype=np.float32)
    px[..., :3] = rgb[::-1] / 255.0                    # Blender's row 0 is the bottom
    img.pixels.foreach_set(px.ravel())
    img.pack()
    return img
