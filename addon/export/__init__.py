"""Blender scene -> SceneDesc.  The only module the operators call for export."""
import bpy
import shutil

from . import lights, meshes, objects, sphere_lamps, world
from .. import presets
from ..importer import names
from .scene_desc import ExportError, SceneDesc, to_core  # noqa: F401  (re-exported)


def export_scene(context, settings, texel_density=None):
    """Everything a render includes lights and shadows the bake; the chosen objects receive
    it (objects.py decides both).  Raises ExportError if nothing to bake.  texel_density:
    the scene's texels per metre if not the settings' (the automatic density, bake_job.py).

    Reads only: the Blender scene is never changed here (evaluated meshes are temporary).
    """
    desc = SceneDesc()
    desc.texel_density = float(texel_density if texel_density is not None
                               else getattr(settings, "texel_density", 0.0) or 0.0)
    desc.temp_dir = lights.make_temp_dir()
    try:
        lamps = []
        for item in objects.transport(context, settings, desc):
            if item.ob.type == 'LIGHT':
                lamps.append(item)        # the original lamp and a matrix: safe to keep
            else:
                meshes.export_surface(item, desc)
        if not desc.receivers:
            raise ExportError("nothing to bake: no visible mesh objects were chosen")
        _check_uv_map(settings, desc)
        lights.export_lights(lamps, desc, desc.temp_dir, _median_texel(desc, settings))
        desc.sky = world.sky_radiance(context.scene.world, desc)
        if desc.sky is not None:
            desc.lamp_notes.append(f"world: a uniform sky of radiance "
                                   f"({', '.join(f'{c:.3g}' for c in desc.sky)}) W/m²/sr from "
                                   f"{world.SKY_DIRECTIONS} directions")
        if not desc.has_emitters():
            raise ExportError("nothing to bake: the scene has no lamps, no emissive "
                              "materials and no world light")
    except BaseException:
        cleanup(desc)
        raise
    return desc


def _check_uv_map(settings, desc):
    """Own UV Map asks for a map by name: refused before the solve when none is named or no
    object to bake has it (the objects lacking it get RadBake's charts, with a warning)."""
    if getattr(settings, "lightmap_layout", 'CHARTS') != 'UV_MAP':
        return
    name = str(getattr(settings, "lightmap_uv_map", "") or "")
    if not name:
        raise ExportError("Lightmap UVs is set to Own UV Map, but no UV map is named")
    if name == names.UV_LAYER:
        raise ExportError(f"the UV map {name!r} is the one RadBake's charts write: name your own "
                          f"lightmap UV map")
    obs = [bpy.data.objects.get(r.object_name) for r in desc.receivers]
    if not any(ob is not None and name in ob.data.uv_layers for ob in obs):
        raise ExportError(f"no object to bake has a UV map named {name!r} (Lightmap UVs: Own UV Map)")


def _median_texel(desc, settings):
    """The receivers' nominal texel edge (m), for deciding whether a lamp's radius shows: 1 /
    their median texel density where they have one (the texels the density asks for; the
    smallest tile can make a small triangle's finer), else the area-weighted median texel."""
    densities = sorted(r.texel_density for r in desc.receivers if r.texel_density > 0.0)
    if densities:
        return 1.0 / densities[len(densities) // 2]
    try:
        tile = presets.solver_settings(settings.preset, settings.tile_size, settings.shoot_level,
                                       settings.target_convergence)["tile_size"]
    except (ValueError, AttributeError):
        tile = 32
    return sphere_lamps.median_texel(desc.meshes, tile)


def cleanup(desc):
    """Remove temporary files the export wrote (internal IES texts)."""
    path = getattr(desc, "temp_dir", None)
    if path:
        shutil.rmtree(path, ignore_errors=True)
        desc.temp_dir = None
