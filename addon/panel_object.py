"""Object Properties ▸ RadBake: the roles an object can have in a bake."""
import bpy


class RADBAKE_PT_object(bpy.types.Panel):
    bl_label = "RadBake"
    bl_space_type = 'PROPERTIES'
    bl_region_type = 'WINDOW'
    bl_context = "object"

    @classmethod
    def poll(cls, context):
        ob = context.object
        return ob is not None and ob.type == 'MESH'

    def draw(self, context):
        props = context.object.radbake
        col = self.layout.column()
        col.prop(props, "light_transport")
        row = col.row()
        # An object RadBake ignores cannot receive a lightmap either.
        row.active = props.light_transport
        row.prop(props, "bake_target")
        row = col.row()
        row.active = props.light_transport and props.bake_target  # measured only when baked
        row.prop(props, "calculation_surface")
        col = self.layout.column(align=True)
        col.active = props.light_transport and props.bake_target
        row = col.row()
        row.active = context.scene.radbake.texel_density > 0.0 and props.texel_density_override <= 0.0
        row.prop(props, "texel_density_scale")
        col.prop(props, "texel_density_override")


CLASSES = (RADBAKE_PT_object,)

register, unregister = bpy.utils.register_classes_factory(CLASSES)
