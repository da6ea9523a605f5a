"""RadBake: GPU progressive radiosity lightmaps for Blender.  This file only registers."""

bl_info = {
    "name": "RadBake",
    "author": "RadBake developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "Properties ▸ Render ▸ RadBake",
    "description": "Bake diffuse global illumination (progressive radiosity on the GPU) "
                   "into lightmaps",
    "category": "Render",
}

from . import operators, panel_object, panels, properties  # noqa: E402  (bl_info first)

_MODULES = (properties, operators, panels, panel_object)


def register():
    for m in _MODULES:
        m.register()


def unregister():
    for m in reversed(_MODULES):
        m.unregister()
