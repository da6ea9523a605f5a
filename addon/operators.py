"""radbake.bake (modal, Esc cancels), radbake.clear and radbake.export_gltf."""
import os
import time

import bpy
from bpy.props import StringProperty

from . import edit_mode, gltf_export, importer, missing_lightmaps, report, retired_solvers
from .bake_job import BakeError, BakeJob

POLL_SECONDS = 0.25


class RADBAKE_OT_bake(bpy.types.Operator):
    """Bake diffuse global illumination with RadBake (Esc cancels; nothing changes until done)"""
    bl_idname = "radbake.bake"
    bl_label = "Bake"
    bl_options = {'REGISTER'}

    _running = False     # one bake at a time per Blender session
    _current = None      # the modal bake's BakeJob while it runs (the window test reads it)

    @classmethod
    def poll(cls, context):
        return (not RADBAKE_OT_bake._running and not retired_solvers.busy()
                and context.scene is not None)

    def execute(self, context):
        """Blocking bake (scripts, background mode)."""
        job = self._make_job(context)
        if job is None:
            return {'CANCELLED'}
        job.start()
        while not job.wait(1.0):
            pass
        return self._finish(context, job)

    def invoke(self, context, event):
        if context.window is None:          # no event loop (background): bake blocking
            return self.execute(context)
        job = self._make_job(context, background=True)
        if job is None:
            return {'CANCELLED'}
        self._job, self._solving, self._invoked = job, False, time.monotonic()
        RADBAKE_OT_bake._current = job
        wm = context.window_manager
        self._timer = wm.event_timer_add(POLL_SECONDS, window=context.window)
        wm.progress_begin(0, 1000)
        wm.modal_handler_add(self)
        RADBAKE_OT_bake._running = True
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        if event.type == 'ESC':
            if self._solving:
                self._job.cancel()
            else:
                solver, self._job.solver = self._job.solver, None
                retired_solvers.retire(solver)   # freed once its setup ends, not here
            self._end_modal(context)
            self.report({'WARNING'}, "RadBake: bake cancelled, the scene is unchanged")
            return {'CANCELLED'}
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}
        if not self._solving:
            return self._wait_for_setup(context)
        p = self._job.progress()
        context.window_manager.progress_update(int(1000 * min(report.shown_convergence(p), 1.0)))
        context.workspace.status_text_set("RadBake: " + report.progress_line(p)
                                          + " — Esc to cancel")
        if not self._job.done():
            return {'PASS_THROUGH'}
        self._end_modal(context)
        return self._finish(context, self._job)

    def _wait_for_setup(self, context):
        """The solver sets up on its own thread (seconds on a large scene); then it starts."""
        try:
            ready = self._job.ready()
        except BakeError as e:
            self._end_modal(context)
            self.report({'ERROR'}, f"RadBake: {e}")
            return {'CANCELLED'}
        if ready:
            self._job.start()
            self._solving = True
        else:
            context.workspace.status_text_set(
                f"RadBake: setting up the solver for {self._job.scene.triangle_count} triangles, "
                f"{time.monotonic() - self._invoked:.1f} s — Esc to cancel")
        return {'PASS_THROUGH'}

    def _end_modal(self, context):
        wm = context.window_manager
        wm.event_timer_remove(self._timer)
        wm.progress_end()
        context.workspace.status_text_set(None)
        RADBAKE_OT_bake._running = False
        RADBAKE_OT_bake._current = None

    def _make_job(self, context, background=False):
        try:
            with edit_mode.object_mode(context):     # the export reads the edits
                job = BakeJob(context, context.scene.radbake, prepare_solver=False)
            job.prepare(background)
            return job
        except BakeError as e:
            self.report({'ERROR'}, f"RadBake: {e}")
            return None

    def _finish(self, context, job):
        try:
            with edit_mode.object_mode(context):     # UV layers written into the meshes
                lines = job.finish()
        except Exception as e:       # the result could not be written: say so, in words
            self.report({'ERROR'}, f"RadBake: writing the result failed: {e}")
            return {'CANCELLED'}
        for line in lines:
            self.report({'WARNING'} if line.startswith("warning") else {'INFO'}, line)
        context.scene.radbake.last_report = "\n".join(lines)
        missing_lightmaps.check()
        return {'FINISHED'}


class RADBAKE_OT_clear(bpy.types.Operator):
    """Remove everything RadBake made: its UV layers, images, preview nodes and EXR files"""
    bl_idname = "radbake.clear"
    bl_label = "Clear Bake"
    bl_options = {'REGISTER', 'UNDO'}

    def execute(self, context):
        counts = importer.clear_results()
        context.scene.radbake.last_report = ""
        missing_lightmaps.check()
        self.report({'INFO'}, "RadBake: removed " + ", ".join(f"{v} {k.replace('_', ' ')}"
                                                               for k, v in counts.items()))
        return {'FINISHED'}


class RADBAKE_OT_export_gltf(bpy.types.Operator):
    """Export the baked scene as glTF 2.0 (Blender's exporter), each lightmap as its objects' emissive texture on the lightmap's UV map; the scene is left unchanged"""
    bl_idname = "radbake.export_gltf"
    bl_label = "Export glTF with Lightmaps"
    bl_options = {'REGISTER'}

    filepath: StringProperty(name="File", subtype='FILE_PATH', default="",
                             description=".glb (one file) or .gltf (with its .bin and textures beside it)")
    filter_glob: StringProperty(default="*.glb;*.gltf", options={'HIDDEN'})

    def invoke(self, context, event):
        if not self.filepath:
            stem = os.path.splitext(bpy.path.basename(bpy.data.filepath))[0] or "untitled"
            self.filepath = os.path.join(os.path.dirname(bpy.data.filepath), stem + ".glb") \
                if bpy.data.filepath else stem + ".glb"
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        try:
            lines = gltf_export.export(context, bpy.path.abspath(self.filepath))
        except gltf_export.GltfExportError as e:
            self.report({'ERROR'}, f"RadBake: {e}")
            return {'CANCELLED'}
        except Exception as e:       # the exporter's own failure; the scene was put back
            self.report({'ERROR'}, f"RadBake: the glTF export failed: {e}")
            return {'CANCELLED'}
        for line in lines:
            self.report({'WARNING'} if line.startswith("warning") else {'INFO'}, line)
        return {'FINISHED'}


CLASSES = (RADBAKE_OT_bake, RADBAKE_OT_clear, RADBAKE_OT_export_gltf)

register, unregister = bpy.utils.register_classes_factory(CLASSES)
