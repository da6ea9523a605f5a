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

import sys  # noqa: E402

import bpy  # noqa: E402

from . import operators, panel_object, panels, properties  # noqa: E402  (bl_info first)

_MODULES = (properties, operators, panels, panel_object)
_cli_commands = []
_aliased = False


def register():
    for m in _MODULES:
        m.register()
    # Blender 4.2+: `blender -b -c radbake [options] a.blend ...`.
    if hasattr(bpy.utils, "register_cli_command"):
        from . import cli
        _cli_commands.append(bpy.utils.register_cli_command("radbake", cli.command))
    # An extension's package is bl_ext.<repository>.radbake: make the documented
    # `--python-expr "import radbake.cli; radbake.cli.main()"` find it under that name too.
    global _aliased
    if __package__ != "radbake" and "radbake" not in sys.modules:
        from . import cli
        sys.modules["radbake"] = sys.modules[__package__]
        sys.modules["radbake.cli"] = cli
        _aliased = True


def unregister():
    global _aliased
    if _aliased:
        for name in ("radbake", "radbake.cli"):
            sys.modules.pop(name, None)
        _aliased = False
    while _cli_commands:
        bpy.utils.unregister_cli_command(_cli_commands.pop())
    for m in reversed(_MODULES):
        m.unregister()
