"""Optional preview nodes: show the bake in the object's materials (Material Preview/Rendered).

Added in one labelled frame, every node named "RadBake …"; the preview's Material Output is
made active and the one that was active is remembered on the material, so Clear Bake can put
the material back exactly.  What feeds the Emission follows what the image holds
(lightmap_quantity.py): radiosity B at strength 1/π (a Lambertian surface of exitance B has radiance
B/π, units.radiosity_to_radiance), radiance B/π at strength 1, or the light E/π times the
material's own base colour (the input of the BSDF the user's output shows, linked from the
same source when it is textured) at strength 1 — the lightmap × albedo an engine computes.
The user's BSDF and its links are left as they were.
"""
from .. import lightmap_quantity as quantity
from . import names

_NODES = ("Frame", "UV", "Image", "Albedo", "Emission", "Output") + names.LUX_NODES


def node(tree, key, bl_idname):
    """Our node named NODE_PREFIX + key, made if missing (lux_preview.py uses it too)."""
    name = names.NODE_PREFIX + key
    found = tree.nodes.get(name)
    if found is None:
        found = tree.nodes.new(bl_idname)
        found.name = name
    return found


def add_preview(mat, image, what=quantity.RADIOSITY, warnings=None, uv_map=names.UV_LAYER):
    """Add or refresh the preview nodes (reading the image through uv_map: RadBake's, or the
    user's own lightmap UVs); returns False for materials without a node tree."""
    if mat is None or not mat.use_nodes or mat.node_tree is None:
        return False
    tree = mat.node_tree
    frame = node(tree, "Frame", "NodeFrame")
    frame.label = names.FRAME_LABEL
    uv = node(tree, "UV", "ShaderNodeUVMap")
    uv.uv_map = uv_map
    tex = node(tree, "Image", "ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = 'Linear'
    emit = node(tree, "Emission", "ShaderNodeEmission")
    emit.inputs['Strength'].default_value = quantity.emission_strength(what)
    out = node(tree, "Output", "ShaderNodeOutputMaterial")
    chain = [uv, tex]
    old = tree.nodes.get(names.NODE_PREFIX + "Albedo")
    if old is not None:
        tree.nodes.remove(old)
    if what == quantity.LIGHT:
        mul = node(tree, "Albedo", "ShaderNodeVectorMath")
        mul.operation = 'MULTIPLY'
        mul.label = "lightmap × base colour"
        tree.links.new(tex.outputs['Color'], mul.inputs[0])
        if not _link_base_colour(mat, tree, out, mul.inputs[1]) and warnings is not None:
            warnings.append(f"material {mat.name}: no Principled or Diffuse BSDF on its output, "
                            f"its preview shows the light × white")
        chain.append(mul)
    x0 = max((n.location.x for n in tree.nodes if not n.name.startswith(names.NODE_PREFIX)),
             default=0.0) + 300.0
    for i, n in enumerate(chain + [emit, out]):
        n.parent = frame
        n.location = (x0 + 250.0 * i, -600.0)
    tree.links.new(uv.outputs['UV'], tex.inputs['Vector'])
    tree.links.new(lit_output(tree), emit.inputs['Color'])
    tree.links.new(emit.outputs['Emission'], out.inputs['Surface'])
    if names.PREV_OUTPUT_KEY not in mat:
        prev = next((n.name for n in tree.nodes if n.type == 'OUTPUT_MATERIAL'
                     and n.is_active_output and n != out), "")
        mat[names.PREV_OUTPUT_KEY] = prev
    out.is_active_output = True
    return True


def lit_output(tree):
    """The socket that shows the bake in the preview's Lit view (lux_preview.py links it)."""
    mul = tree.nodes.get(names.NODE_PREFIX + "Albedo")
    if mul is not None:
        return mul.outputs[0]
    return tree.nodes[names.NODE_PREFIX + "Image"].outputs['Color']


def lit_strength(tree):
    """The Emission strength of the Lit view for the image the preview shows."""
    tex = tree.nodes.get(names.NODE_PREFIX + "Image")
    what = tex.image.get(names.IMAGE_QUANTITY, quantity.RADIOSITY) if tex is not None and tex.image else quantity.RADIOSITY
    return quantity.emission_strength(what)


def _link_base_colour(mat, tree, ours, socket):
    """Feed `socket` the base colour of the BSDF on the user's active output (not ours):
    the source of its link where it is textured, else its value. False when there is none."""
    name = mat.get(names.PREV_OUTPUT_KEY)
    user_out = tree.nodes.get(name) if name else next(
        (n for n in tree.nodes if n.type == 'OUTPUT_MATERIAL' and n.is_active_output and n != ours), None)
    if user_out is None or not user_out.inputs['Surface'].is_linked:
        socket.default_value = (1.0, 1.0, 1.0)
        return False
    bsdf = user_out.inputs['Surface'].links[0].from_node
    colour = {"BSDF_PRINCIPLED": "Base Color", "BSDF_DIFFUSE": "Color"}.get(bsdf.type)
    if colour is None:
        socket.default_value = (1.0, 1.0, 1.0)
        return False
    src = bsdf.inputs[colour]
    if src.is_linked:
        tree.links.new(src.links[0].from_socket, socket)
    else:
        socket.default_value = tuple(src.default_value)[:3]
    return True


def preview_nodes(mat):
    """The preview's nodes in mat (ours by name), [] for none or no node tree."""
    if mat is None or mat.node_tree is None:
        return []
    return [n for n in mat.node_tree.nodes if n.name.startswith(names.NODE_PREFIX)
            and n.name[len(names.NODE_PREFIX):].split(".")[0] in _NODES]


def remove_preview(mat):
    """Remove our nodes and re-activate the user's output; True if anything was removed."""
    if mat is None or mat.node_tree is None:
        return False
    tree = mat.node_tree
    ours = preview_nodes(mat)
    for n in ours:
        tree.nodes.remove(n)
    prev = mat.get(names.PREV_OUTPUT_KEY)
    if prev is not None:
        user_output = tree.nodes.get(prev)
        if user_output is not None:
            user_output.is_active_output = True
        del mat[names.PREV_OUTPUT_KEY]
    return bool(ours) or prev is not None
