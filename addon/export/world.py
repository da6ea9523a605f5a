"""The world as RadBake's uniform sky: its radiance from the Background node (W/m²/sr, the
colour times the strength, as Cycles emits it), or from world.color where nodes are off.
An Environment Texture is reduced to its mean over the sphere (said in the report); a world
RadBake cannot read (a Sky Texture, shaders mixed by Light Path tricks) is skipped with a
warning.  Reads only."""
import math

import numpy as np

SKY_DIRECTIONS = 256   # parallel lights the sky is shot as (radbake_core Scene.set_sky)


def sky_radiance(world, desc):
    """(r, g, b) W/m²/sr of the world's light, or None when it emits nothing or is unread."""
    if world is None:
        return None
    if not getattr(world, "use_nodes", True) or world.node_tree is None:
        rgb = tuple(float(c) for c in world.color[:3])
        return rgb if max(rgb) > 0.0 else None
    bg = _background(world.node_tree)
    if bg is None:
        desc.warnings.append("world: no Background node feeds the World Output, so the world "
                             "lights nothing in the bake")
        return None
    strength = bg.inputs["Strength"]
    if strength.is_linked:
        desc.warnings.append(f"world: Strength driven by nodes is not read, "
                             f"{strength.default_value:g} is used")
    colour = _colour(bg.inputs["Color"], desc)
    if colour is None:
        return None
    rgb = tuple(float(strength.default_value) * c for c in colour)
    return rgb if max(rgb) > 0.0 else None


def _background(tree):
    outs = [n for n in tree.nodes if n.type == 'OUTPUT_WORLD' and n.target in {'ALL', 'CYCLES'}]
    outs.sort(key=lambda n: (n.target == 'CYCLES', n.is_active_output), reverse=True)
    for out in outs:
        node = _source(out.inputs["Surface"])
        if node is not None and node.type == 'BACKGROUND':
            return node
    return None


def _source(socket):
    if not socket.is_linked:
        return None
    node = socket.links[0].from_node
    while node.type == 'REROUTE' and node.inputs[0].is_linked:
        node = node.inputs[0].links[0].from_node
    return node


def _colour(socket, desc):
    src = _source(socket)
    if src is None:
        return tuple(float(c) for c in socket.default_value[:3])
    if src.type == 'TEX_ENVIRONMENT' and src.image is not None and src.image.size[0] > 0:
        mean = _sphere_mean(src.image, src.projection)
        desc.lamp_notes.append(f"world: environment image {src.image.name} reduced to its mean "
                               f"colour ({', '.join(f'{c:.3g}' for c in mean)}), a uniform sky")
        return mean
    desc.warnings.append(f"world: its colour comes from a {src.bl_idname} node, which RadBake "
                         f"does not read: the world lights nothing in the bake")
    return None


def _sphere_mean(image, projection):
    """Mean radiance over the sphere: equirectangular rows weighted by their solid angle."""
    w, h = image.size
    px = np.empty(w * h * image.channels, dtype=np.float32)
    image.pixels.foreach_get(px)
    rgb = px.reshape(h, w, image.channels)[:, :, :3].astype(np.float64)
    if not image.is_float and image.colorspace_settings.name == 'sRGB':
        from .texture_math import srgb_to_linear
        rgb = srgb_to_linear(rgb)
    if projection == 'EQUIRECTANGULAR':
        lat = (np.arange(h) + 0.5) / h * math.pi - math.pi / 2   # row 0 = bottom
        wgt = np.cos(lat)[:, None, None]
        return tuple(float(c) for c in (rgb * wgt).sum(axis=(0, 1)) / (wgt.sum() * w))
    return tuple(float(c) for c in rgb.reshape(-1, 3).mean(axis=0))
