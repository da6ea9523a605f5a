"""Scene and lamp settings stored in the .blend (so batch bakes use the scene's settings)."""
import bpy
from bpy.props import (BoolProperty, EnumProperty, FloatProperty, IntProperty, PointerProperty,
                       StringProperty)

from . import hdr_png, lightmap_quantity, lux_view, presets


def _recolour(settings, context):
    """The lux view's colours follow the steps, the scale and Lit / Lux at once."""
    from .importer import lux_preview
    lux_preview.refresh(settings)


class RadBakeSettings(bpy.types.PropertyGroup):
    preset: EnumProperty(
        name="Quality", default=presets.DEFAULT,
        items=[("fast", "Fast", "16×16 tiles, shoot from 4×4 elements, 90% convergence"),
               ("balanced", "Balanced", "32×32 tiles, shoot level 3, 98% (the paper's setup)"),
               ("high", "High", "64×64 tiles, shoot level 4, 99.5%"),
               ("custom", "Custom", "Use the values below")])
    tile_size: EnumProperty(
        name="Tile Size", default="32",
        description="Radiosity texels per triangle side (2^n, paper section 3)",
        items=[(str(2 ** n), f"{2 ** n}", "") for n in range(2, 9)])
    # Issue 13: the peers' primary control. 0 keeps the paper's one tile per triangle (and one
    # Tile Size chart per polygon), whose texels vary with the polygon's size.
    texel_density: FloatProperty(
        name="Texel Density", default=0.0, min=0.0, max=4096.0, soft_max=256.0,
        description="Lightmap texels per metre, the same on every surface: the solver's elements "
                    "and each polygon's chart follow it (0 = one Tile Size tile per triangle and "
                    "chart per polygon, whatever its size)")
    # Issue 13: the layout the lightmap images use. The solve is the same either way (its own
    # per-triangle tiles); only the resampling into images differs.
    lightmap_layout: EnumProperty(
        name="Lightmap UVs", default='CHARTS',
        items=[('CHARTS', "RadBake Charts", "A chart per polygon on the \"RadBake\" UV map, packed "
                "without overlap; objects sharing a material share one image"),
               ('SMART_UV', "Smart UV Project", "Blender's Smart UV Project, Average Islands Scale "
                "and Pack Islands make the \"RadBake\" UV map at the texel density (islands of many "
                "polygons, 2-texel gutters); objects sharing a material share one image"),
               ('UV_MAP', "Own UV Map", "Your lightmap UV map, named below (one image per object; "
                "objects without it get RadBake charts)")])
    # Issue 13: many objects on a few square images of a size engines expect.
    atlas_size: EnumProperty(
        name="Atlas Size", default='AUTO',
        description="Edge of the lightmap images RadBake's UV maps are packed into",
        items=[('AUTO', "Per Material Group", "One image per group of objects sharing materials, "
                "sized to its charts at the texel density")] +
              [(str(e), f"{e} × {e}", f"Square {e}-texel pages, as many objects on each as fit (objects "
                "sharing a material stay on one page; a group too large for one is made coarser)")
               for e in presets.ATLAS_EDGES])
    lightmap_uv_map: StringProperty(
        name="UV Map", default="",
        description="Name of your lightmap UV map (non-overlapping, inside 0-1)")
    max_elements: IntProperty(
        name="Element Budget", default=presets.MAX_ELEMENTS[presets.DEFAULT], min=0,
        description="Most solver elements a bake at Texel Density 0 may have: a scene whose tiles "
                    "would make more is baked at the highest uniform texel density that fits (the "
                    "report says which); 0 = no budget, Tile Size on every triangle")
    shoot_level: IntProperty(name="Shoot Level", default=3, min=0, max=8,
                             description="Mip level of the shooter's tile it shoots from")
    target_convergence: FloatProperty(name="Target Convergence", default=0.98, min=0.0,
                                      max=1.0, subtype='FACTOR',
                                      description="Stop once this share of the emitted "
                                                  "power has been shot")
    max_iterations: IntProperty(name="Max Iterations", default=0, min=0,
                                description="0 = no cap beyond the solver's own")
    time_limit_s: FloatProperty(name="Time Limit", default=0.0, min=0.0, unit='TIME_ABSOLUTE',
                                description="Stop after this many seconds (0 = none)")
    memory_limit_mb: IntProperty(name="Memory Limit (MiB)", default=0, min=0,
                                 description="Memory the bake may use; one estimated above it is refused "
                                             "before anything is allocated (0 = what the machine has "
                                             "available)")
    selection: EnumProperty(
        name="Objects", default='VISIBLE',
        items=[('VISIBLE', "All Visible", "Every visible, renderable mesh"),
               ('SELECTED', "Selected", "Only the selected meshes"),
               ('COLLECTION', "Collection", "The meshes of one collection")])
    collection: PointerProperty(name="Collection", type=bpy.types.Collection)
    preview: BoolProperty(name="Preview in Materials", default=True,
                          description="Add nodes that show the bake in the objects' materials")
    lux_view: BoolProperty(
        name="Lux View", default=True,
        description="Also keep each object's illuminance (a float image packed in the .blend, "
                    "the lightmap's size) so the preview can show lux in false colour")
    preview_view: EnumProperty(
        name="Preview Shows", default='LIT', update=_recolour,
        items=[('LIT', "Lit", "The lightmap: the scene as the bake lights it"),
               ('LUX', "Lux", "Illuminance in false colour, on the steps below")])
    lux_steps: StringProperty(
        name="Lux Steps", default=lux_view.DEFAULT_STEPS_TEXT, update=_recolour,
        description="Band edges in lux, increasing (up to 9); the last band is open above")
    lux_scale: EnumProperty(
        name="Lux Scale", default='STEPPED', update=_recolour,
        items=[('STEPPED', "Stepped", "One colour per band, as lighting reports draw it"),
               ('LOG', "Logarithmic", "A continuous ramp over log lux")])
    lightmap_quantity: EnumProperty(
        name="Lightmap Holds", default='RADIOSITY', items=list(lightmap_quantity.ITEMS),
        description="What the lightmap images store (the preview shows each right)")
    pack_lightmaps: BoolProperty(
        name="Pack Lightmaps", default=False,
        description="Store the lightmap EXRs inside the .blend (it can then be moved alone); "
                    "otherwise they are files in //radbake/<blend name>/")
    exr_depth: EnumProperty(
        name="EXR Depth", default='32',
        items=[('32', "Float (32-bit)", "Full float: the solver's values exactly"),
               ('16', "Half (16-bit)", "Half float: half the size, ~3 significant digits")])
    exr_codec: EnumProperty(
        name="EXR Codec", default='ZIP',
        items=[('ZIP', "ZIP", "Lossless, good on smooth lightmaps"),
               ('PIZ', "PIZ", "Lossless wavelet, often smaller on noisy images")])
    # Issue 13: 8-bit copies for engines without float textures (hdr_png.py).
    png_encoding: EnumProperty(
        name="HDR PNG", default='NONE', items=list(hdr_png.ITEMS),
        description="Also write each lightmap as an 8-bit HDR PNG beside its EXR (not while packed); "
                    "each PNG states its encoding and decode formula in its text chunks")
    last_report: StringProperty(name="Last Bake", default="")


class RadBakeLightSettings(bpy.types.PropertyGroup):
    photometry_file: StringProperty(
        name="Photometric File", subtype='FILE_PATH', default="",
        description="EULUMDAT (.ldt) or IES (.ies) file; replaces the lamp's own distribution")
    photometry_scale: FloatProperty(name="Intensity Scale", default=1.0, min=0.0,
                                    description="Multiplies the file's intensities")


class RadBakeObjectSettings(bpy.types.PropertyGroup):
    # The two roles a lightmapper gives an object: it may receive a lightmap, and it may take
    # part in the light transport (cast shadows, bounce light) without receiving one.
    bake_target: BoolProperty(
        name="Bake Lightmap", default=True,
        description="Receive a lightmap when the scene's object choice includes this object")
    light_transport: BoolProperty(
        name="Casts Shadows and Bounces Light", default=True,
        description="Take part in the light transport of every bake (off: RadBake ignores "
                    "the object entirely)")
    # Issue 13: the peers' per-object control of the scene's texel density.
    texel_density_scale: FloatProperty(
        name="Texel Density Scale", default=1.0, min=0.01, max=100.0,
        description="Multiplies the scene's Texel Density on this object (more texels on a hero "
                    "object, fewer on distant ones)")
    texel_density_override: FloatProperty(
        name="Texel Density Override", default=0.0, min=0.0, max=4096.0, soft_max=256.0,
        description="This object's own texels per metre, in place of the scene's (0 = the "
                    "scene's Texel Density times the scale)")
    # A lighting designer's third role (issue 15): a work plane where illuminance is read.
    calculation_surface: BoolProperty(
        name="Calculation Surface", default=False,
        description="Measure illuminance here (a work plane, a task area): the object receives "
                    "light but casts no shadow and bounces none (its material is ignored); its "
                    "lightmap holds the irradiance it receives and the report and the CSV its "
                    "lux. It must render to be baked: keep it out of the final image with "
                    "Object > Visibility > Camera off")


CLASSES = (RadBakeSettings, RadBakeLightSettings, RadBakeObjectSettings)


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    bpy.types.Scene.radbake = PointerProperty(type=RadBakeSettings)
    bpy.types.Light.radbake = PointerProperty(type=RadBakeLightSettings)
    bpy.types.Object.radbake = PointerProperty(type=RadBakeObjectSettings)


def unregister():
    del bpy.types.Object.radbake
    del bpy.types.Light.radbake
    del bpy.types.Scene.radbake
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
