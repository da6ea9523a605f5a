"""Optional preview nodes: show the bake in the object's materials (Material Preview/Rendered).

Added in one labelled frame, every node named "RadBake …"; the preview's Material Output is
made active and the one that was active is remembered on the material, so Clear Bake can put
the material back exactly.  The emission strength is 1/π: the image holds radiosity B (W/m²)
and a Lambertian surface of exitance B has radiance B/π (units.radiosity_to_radiance).
"""
import math

from . import names

_NODES = ("Frame", "UV", "Image", "Emission", "Output") + names.LUX_NODES


def node(tree, key, bl_idname):
    """Our node named NODE_PREFIX + key, made if missing (lux_preview.py uses it too)."""
    name = names.NODE_PREFIX + key
    found = tree.nodes.get(name)
    if found is None:
        found = tree.nodes.new(bl_idname)
        found.name = name
    return found


def add_preview(mat, image):
    """Add or refresh the preview nodes; returns False for materials without a node tree."""
    if mat is None or not mat.use_nodes or mat.node_tree is None:
        return False
    tree = mat.node_tree
    frame = node(tree, "Frame", "NodeFrame")
    frame.label = names.FRAME_LABEL
    uv = node(tree, "UV", "ShaderNodeUVMap")
    uv.uv_map = names.UV_LAYER
    tex = node(tree, "Image", "ShaderNodeTexImage")
    tex.image = image
    tex.interpolation = 'Linear'
    emit = node(tree, "Emission", "ShaderNodeEmission")
    emit.inputs['Strength'].default_value = 1.0 / math.pi
    out = node(tree, "Output", "ShaderNodeOutputMaterial")
    x0 = max((n.location.x for n in tree.nodes if not n.name.startswith(names.NODE_PREFIX)),
             default=0.0) + 300.0
    for i, n in enumerate((uv, tex, emit, out)):
        n.parent = frame
        n.location = (x0 + 250.0 * i, -600.0)
    tree.links.new(uv.outputs['UV'], tex.inputs['Vector'])
    tree.links.new(tex.outputs['Color'], emit.inputs['Color'])
    tree.links.new(emit.outputs['Emission'], out.inputs['Surface'])
    if names.PREV_OUTPUT_KEY not in mat:
        prev = next((n.name for n in tree.nodes if n.type == 'OUTPUT_MATERIAL'
                     and n.is_active_output and n != out), "")
        mat[names.PREV_OUTPUT_KEY] = prev
    out.is_active_output = True
    return True


def remove_preview(mat):
    """Remove our nodes and re-activate the user's output; True if anything was removed."""
    if mat is None or mat.node_tree is None:
        return False
    tree = mat.node_tree
    ours = [n for n in tree.nodes if n.name.startswith(names.NODE_PREFIX)
            and n.name[len(names.NODE_PREFIX):].split(".")[0] in _NODES]
    for n in ours:
        tree.nodes.remove(n)
    prev = mat.get(names.PREV_OUTPUT_KEY)
    if prev is not None:
        user_output = tree.nodes.get(prev)
        if user_output is not None:
            user_output.is_active_output = True
        del mat[names.PREV_OUTPUT_KEY]
    return bool(ours) or prev is not None
