"""The "RadBake" UV layer on a mesh; the user's own UV layers and their active flags are kept."""
import numpy as np

from . import names


def write_uv_layer(mesh, loop_uv):
    layers = mesh.uv_layers
    active = layers.active.name if layers.active else None
    render = next((l.name for l in layers if l.active_render), None)
    layer = layers.get(names.UV_LAYER) or layers.new(name=names.UV_LAYER, do_init=False)
    layer.data.foreach_set("uv", np.ascontiguousarray(loop_uv, dtype=np.float32).ravel())
    # New layers may take the active/render flags when they are the first: give them back.
    if active and active != names.UV_LAYER:
        layers.active = layers[active]
    if render and render != names.UV_LAYER:
        layers[render].active_render = True
    mesh.update()
    return layer


def remove_uv_layer(mesh):
    layer = mesh.uv_layers.get(names.UV_LAYER)
    if layer is None:
        return False
    mesh.uv_layers.remove(layer)
    return True
