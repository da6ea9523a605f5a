"""On opening a .blend: say which lightmap EXRs are missing (moved .blend, deleted folder).

Without this a moved .blend just renders pink in the preview.  The list is kept for the
panel and printed once to the console (batch logs see it too).
"""
import bpy
from bpy.app.handlers import persistent

from .importer import images

_missing = []     # [(image name, path)] found when the current file was opened


def missing():
    return list(_missing)


def check():
    _missing[:] = images.missing_files()
    for name, path in _missing:
        print(f"radbake: warning: lightmap {name}: file {path} is missing (bake again, or "
              f"pack lightmaps into the .blend before moving it)")
    return missing()


@persistent
def _on_load(_dummy=None):
    check()


def register():
    if _on_load not in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.append(_on_load)


def unregister():
    if _on_load in bpy.app.handlers.load_post:
        bpy.app.handlers.load_post.remove(_on_load)
    _missing.clear()
