"""Edit Mode around a bake: the objects being edited are taken to Object Mode (which writes
their edits into their meshes, as Blender's own bake does) while the bake reads the scene or
writes its result, and put back into Edit Mode after.

Why: an object in Edit Mode keeps its geometry in an edit mesh; its mesh data is stale (the
export would read the last saved shape, and a mesh with other loops than the exported ones
is skipped), and a UV layer written into it then is lost when Edit Mode ends and the edit
mesh is written back (writing it even failed: "Array length mismatch").
"""
import contextlib

import bpy


@contextlib.contextmanager
def object_mode(context):
    view_layer = getattr(context, "view_layer", None)
    editing = [ob for ob in (view_layer.objects if view_layer else []) if ob.mode == 'EDIT']
    if not editing:
        yield
        return
    active = view_layer.objects.active
    bpy.ops.object.mode_set(mode='OBJECT')
    try:
        yield
    finally:
        if active is not None and active.name in view_layer.objects and active.mode != 'EDIT':
            view_layer.objects.active = active
            for ob in editing:
                if ob.name in view_layer.objects:
                    ob.select_set(True)
            bpy.ops.object.mode_set(mode='EDIT')
