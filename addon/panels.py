"""Render Properties ▸ RadBake, and Light Properties ▸ RadBake (photometric file)."""
import bpy

from . import core_loader, missing_lightmaps


class RADBAKE_PT_render(bpy.types.Panel):
    bl_label = "RadBake"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "render"

    def draw(self, context):
        layout = self.layout
        s = context.scene.radbake
        ok, message = core_loader.status()
        if not ok:
            box = layout.box()
            box.alert = True
            for chunk in _wrap(message, 60):
                box.label(text=chunk)
        layout.prop(s, "preset")
        layout.prop(s, "texel_density")
        layout.prop(s, "lightmap_layout")
        if s.lightmap_layout == 'UV_MAP':
            layout.prop(s, "lightmap_uv_map")
        else:
            layout.prop(s, "atlas_size")
        col = layout.column(align=True)
        col.active = s.preset == "custom"
        col.prop(s, "tile_size")
        col.prop(s, "max_elements")
        col.prop(s, "shoot_level")
        col.prop(s, "target_convergence")
        col.prop(s, "max_iterations")
        layout.prop(s, "time_limit_s")
        layout.prop(s, "memory_limit_mb")
        layout.prop(s, "selection")
        if s.selection == 'COLLECTION':
            layout.prop(s, "collection")
        layout.prop(s, "preview")
        _draw_lux(layout, s)
        col = layout.column(align=True)
        col.prop(s, "lightmap_quantity")
        col.prop(s, "pack_lightmaps")
        row = col.row(align=True)
        row.prop(s, "exr_depth", text="")
        row.prop(s, "exr_codec", text="")
        col.prop(s, "png_encoding", text="")
        if s.png_encoding != 'NONE' and (s.pack_lightmaps or not bpy.data.filepath):
            col.label(text="HDR PNGs: not written while the lightmaps are packed")
        if not s.pack_lightmaps:
            col.label(text="Lightmaps: " + (_folder_text() if bpy.data.filepath
                                            else "packed (the .blend is not saved yet)"))
        _draw_missing(layout)
        row = layout.row(align=True)
        row.enabled = ok
        row.operator("radbake.bake", icon='RENDER_STILL')
        row.operator("radbake.clear", icon='TRASH')
        layout.operator("radbake.export_gltf", icon='EXPORT')
        for line in s.last_report.splitlines()[:6]:
            layout.label(text=line)


class RADBAKE_PT_light(bpy.types.Panel):
    bl_label = "RadBake"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "data"

    @classmethod
    def poll(cls, context):
        return context.light is not None

    def draw(self, context):
        props = context.light.radbake
        self.layout.prop(props, "photometry_file")
        self.layout.prop(props, "photometry_scale")


def _folder_text():
    from .importer import output_paths
    return output_paths.relative_folder(bpy.data.filepath) + "/"


def _draw_lux(layout, s):
    col = layout.column(align=True)
    col.active = s.preview
    col.prop(s, "lux_view")
    if not s.lux_view:
        return
    col.row(align=True).prop(s, "preview_view", expand=True)
    col.prop(s, "lux_steps", text="")
    col.prop(s, "lux_scale", text="")
    from . import lux_view
    try:
        lux_view.parse_steps(s.lux_steps)
    except ValueError as e:
        box = layout.box()
        box.alert = True
        for chunk in _wrap(str(e), 60):
            box.label(text=chunk)
    if s.preview_view == 'LUX':
        col.label(text="Legend: image 'RadBake lux legend' (Image Editor)")


def _draw_missing(layout):
    gone = missing_lightmaps.missing()
    if not gone:
        return
    box = layout.box()
    box.alert = True
    box.label(text=f"{len(gone)} lightmap file(s) missing: bake again or pack them",
              icon='ERROR')
    for name, path in gone[:4]:
        box.label(text=f"{name}: {path}")


def _wrap(text, width):
    words, line, out = text.split(), "", []
    for w in words:
        if len(line) + len(w) + 1 > width:
            out.append(line)
            line = w
        else:
            line = f"{line} {w}".strip()
    return out + [line] if line else out


CLASSES = (RADBAKE_PT_render, RADBAKE_PT_light)

_register_classes, _unregister_classes = bpy.utils.register_classes_factory(CLASSES)


def register():
    _register_classes()
    missing_lightmaps.register()


def unregister():
    missing_lightmaps.unregister()
    _unregister_classes()
