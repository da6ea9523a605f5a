"""The world as RadBake's uniform sky: its radiance from the Background node (W/m²/sr, the
colour times the strength, as Cycles emits it), or from world.color where nodes are off.
An Environment Texture is reduced to its mean over the sphere (said in the report); a world
RadBake cannot read (a Sky Texture, shaders mixed by Light Path tricks) is skipped with a
warning.  Reads only."""
import math

import numpy as np

from . import materials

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
        node = materials.follow(out.inputs["Surface"])
        if node is not None and node.type == 'BACKGROUND':
            return node
    return None


def _colour(socket, desc):
    src = materials.follow(socket)
    if src is None:
        return tuple(float(c) for c in socket.default_value[:3])
    rgb = materials.image_rgb(src.image) if src.type == 'TEX_ENVIRONMENT' and src.image else None
    if rgb is not None:
        mean = _sphere_mean(rgb, src.projection)
        desc.lamp_notes.append(f"world: environment image {src.image.name} reduced to its mean "
                               f"colour ({', '.join(f'{c:.3g}' for c in mean)}), a uniform sky")
        return mean
    desc.warnings.append(f"world: its colour comes from a {src.bl_idname} node, which RadBake "
                         f"does not read: the world lights nothing in the bake")
    return None


def _sphere_mean(rgb, projection):
    """Mean radiance over the sphere of an (H,W,3) environment image: equirectangular rows
    weighted by their solid angle."""
    h, w = rgb.shape[:2]
    rgb = rgb.astype(np.float64)
    if projection == 'EQUIRECTANGULAR':
        lat = (np.arange(h) + 0.5) / h * math.pi - math.pi / 2   # row 0 = bottom
        wgt = np.cos(lat)[:, None, None]
        return tuple(float(c) for c in (rgb * wgt).sum(axis=(0, 1)) / (wgt.sum() * w))
    return tuple(float(c) for c in rgb.reshape(-1, 3).mean(axis=0))
