"""Blender lamps -> LightDesc (point, spot, sun, luminaire) or emissive MeshDesc (area)."""
import math
import os
import tempfile

import bpy
import numpy as np

from . import area_shapes, objects, sphere_lamps, units
from .scene_desc import ExportError, LightDesc, MeshDesc


def candidate_lights(context):
    """Every lamp a render would light with, hidden in the viewport or instanced too
    (objects.Item: the original lamp object and its world matrix)."""
    return objects.lamps(context)


def export_lights(items, desc, temp_dir, texel=0.0):
    """texel: the receivers' median texel edge (m), against which a lamp radius shows."""
    for item in items:
        before = (len(desc.lights), len(desc.meshes))
        _export_one(item.ob, item.matrix, desc, temp_dir, texel)
        desc.lamp_count += (len(desc.lights), len(desc.meshes)) != before


def _frame(m):
    """Position, nadir (-Z), C0 (+X), C90 (+Y) of a lamp in world space, unit vectors."""
    axes = [m[:3, i] / max(np.linalg.norm(m[:3, i]), 1e-20) for i in range(3)]
    return tuple(m[:3, 3]), -axes[2], axes[0], axes[1]


def _export_one(ob, m, desc, temp_dir, texel):
    lamp = ob.data
    pos, nadir, c0, c90 = _frame(m)
    colour = light_colour(lamp)
    gain = units.exposure_gain(getattr(lamp, "exposure", 0.0))
    path = photometry_path(ob, temp_dir)
    if path:
        props = getattr(lamp, "radbake", None)
        scale = float(props.photometry_scale) if props is not None else 1.0
        desc.lights.append(LightDesc(kind="luminaire", name=ob.name, position=pos,
                                     photometry_path=path, scale=scale * gain, color=colour,
                                     orientation=np.stack([nadir, c0, c90], axis=1)))
        return
    power = lamp.energy * gain
    if lamp.type in ('POINT', 'SPOT'):
        _point_or_spot(ob, lamp, pos, nadir, power, colour, desc, texel)
    elif lamp.type == 'SUN':
        desc.lights.append(LightDesc(kind="sun", name=ob.name, direction=tuple(nadir),
                                     value=units.sun_irradiance(power, colour)))
    elif lamp.type == 'AREA':
        desc.meshes.append(_area_mesh(ob, m, lamp, power, colour))
    else:
        desc.warnings.append(f"lamp {ob.name}: type {lamp.type} is not supported, skipped")


def _point_or_spot(ob, lamp, pos, nadir, power, colour, desc, texel):
    """A point or spot lamp: its sphere where its radius shows in the lightmaps, else a point.
    A spot's sphere is masked by its cone, as Cycles masks a spot's sphere light (by the
    direction from the sampled light point)."""
    radius = float(getattr(lamp, "shadow_soft_size", 0.0))
    power *= units.unnormalized_sphere_factor(getattr(lamp, "normalize", True), radius)
    intensity = units.point_intensity(power, colour)
    spot = lamp.type == 'SPOT'
    cone = (tuple(nadir), float(lamp.spot_size), float(lamp.spot_blend),
            units.spot_cosine_falloff(bpy.app.version)) if spot else None
    what = "spot radius" if spot else "radius"
    if sphere_lamps.visible(radius, texel):
        p, tris, exitance = sphere_lamps.sphere_mesh(pos, radius, intensity)
        desc.meshes.append(MeshDesc(name=f"{ob.name}/sphere lamp", positions=p,
                                    triangles=tris, reflectance=(0.0, 0.0, 0.0),
                                    emission=exitance, tile_size=sphere_lamps.TILE, spot=cone))
        desc.lamp_notes.append(f"{ob.name}: {what} {radius:g} m baked as a sphere"
                               f"{' in its cone' if spot else ''} (soft shadows; the lightmaps' "
                               f"nominal texel is {texel:.3g} m)")
        return
    if radius > 0.0:
        desc.lamp_notes.append(f"{ob.name}: {what} {radius:g} m below half the lightmaps' "
                               f"nominal texel ({texel:.3g} m), baked as a point (the penumbra would not show)")
    if spot:
        desc.lights.append(LightDesc(kind="spot", name=ob.name, position=pos, direction=cone[0],
                                     value=intensity, spot_size=cone[1], spot_blend=cone[2],
                                     spot_cosine=cone[3]))
    else:
        desc.lights.append(LightDesc(kind="point", name=ob.name, position=pos, value=intensity))


def light_colour(lamp):
    """The lamp's colour as Cycles shines it: Color, times the blackbody colour of its
    Temperature when that is on (Blender 4.5+; temperature_color is Blender's own RGB)."""
    colour = tuple(lamp.color)
    if getattr(lamp, "use_temperature", False):
        colour = tuple(c * t for c, t in zip(colour, lamp.temperature_color))
    return colour


def _area_mesh(ob, m, lamp, power, colour):
    p, tris, _ = area_shapes.shape_triangles(lamp.shape, lamp.size, lamp.size_y)
    world = p @ m[:3, :3].T + m[:3, 3]
    if np.linalg.det(m[:3, :3]) < 0.0:
        tris = tris[:, [0, 2, 1]]
    area = area_shapes.world_area(world, tris)
    # Normalize off (Blender 4.5+): Cycles shines P as if the lamp were 1 m² whatever its size.
    area_for_power = area if getattr(lamp, "normalize", True) else 1.0
    # One-sided emitter, reflectance 0: it shines like the lamp and reflects nothing back;
    # Spread (3.0+) narrows its lobe as Cycles' soft-box profile does, power kept.
    spread = float(getattr(lamp, "spread", math.pi))
    return MeshDesc(name=f"{ob.name}/area lamp", positions=world, triangles=tris,
                    reflectance=(0.0, 0.0, 0.0), spread=min(max(spread, 1e-4), math.pi),
                    emission=units.area_exitance(power, area_for_power, colour,
                                                 bpy.app.version))


def photometry_path(ob, temp_dir):
    """Absolute path of the lamp's photometric file, '' if it has none.

    Sources, in order: the RadBake light property (.ldt or .ies: Blender cannot read
    EULUMDAT), then an IES Texture node in the lamp's node tree (internal text is written
    to temp_dir).  A named file that does not exist is an ExportError naming the lamp.
    """
    lamp = ob.data
    props = getattr(lamp, "radbake", None)
    if props is not None and props.photometry_file:
        path = bpy.path.abspath(props.photometry_file)
        if not os.path.isfile(path):
            raise ExportError(f"lamp {ob.name}: photometric file {path!r} does not exist")
        return path
    if not (lamp.use_nodes and lamp.node_tree):
        return ""
    node = next((n for n in lamp.node_tree.nodes if n.type == 'TEX_IES'), None)
    if node is None:
        return ""
    if node.mode == 'INTERNAL':
        if node.ies is None:
            raise ExportError(f"lamp {ob.name}: its IES Texture node has no text block")
        # A file of its own per lamp: names like "a/b" and "a?b" are one name once made
        # file-safe, and must not read each other's distribution.
        fd, path = tempfile.mkstemp(dir=temp_dir, prefix=_safe(ob.name)[:40] + "_",
                                    suffix=".ies")
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(node.ies.as_string())
        return path
    path = bpy.path.abspath(node.filepath)
    if not os.path.isfile(path):
        raise ExportError(f"lamp {ob.name}: IES file {path!r} does not exist")
    return path


def _safe(name):
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in name)


def make_temp_dir():
    return tempfile.mkdtemp(prefix="radbake_")
