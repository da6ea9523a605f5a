"""One bake from start to finish, shared by the modal operator and the batch CLI.

The Blender scene is only read until finish(): export, core scene, solver and the solve
itself leave every datablock as it was, so cancelling (or any error before finish) changes
nothing.
"""
import time

from . import (auto_density, core_loader, export, importer, lightmap_quantity, presets, report,
               texel_density)


class BakeError(Exception):
    """A bake that cannot run or finish; the message is meant for the user."""


def core_settings(rb, settings, desc=None):
    kwargs = core_kwargs(settings, desc)
    return rb.Settings(**kwargs), kwargs["tile_size"]


def core_kwargs(settings, desc=None):
    """radbake_core.Settings' keyword arguments; the density is the export's (desc) where
    given: the automatic one (auto_density.py) is not the panel's."""
    kwargs = presets.solver_settings(settings.preset, settings.tile_size, settings.shoot_level,
                                     settings.target_convergence, settings.time_limit_s,
                                     settings.max_iterations)
    memory = int(getattr(settings, "memory_limit_mb", 0) or 0)
    if memory > 0:
        kwargs["memory_limit_mb"] = memory
    density = (desc.texel_density if desc is not None
               else float(getattr(settings, "texel_density", 0.0) or 0.0))
    if density > 0.0:
        kwargs["texels_per_metre"] = density
    # A large polygon at a density (also an object's override) needs a large tile; what that
    # costs is the memory estimate's to refuse, not a silent coarser texel.
    if density > 0.0 or (desc is not None and any(m.texels_per_metre > 0.0 for m in desc.meshes)):
        kwargs["max_tile_size"] = 1024
    return kwargs


class BakeJob:
    """Export, solver setup, solve, finish. With prepare_solver=False the solver's setup
    (its atlas, elements and GPU buffers: seconds on a large scene) waits for prepare(),
    which the modal operator asks to run on the solver's own thread while Blender's window
    goes on."""

    def __init__(self, context, settings, prepare_solver=True):
        self.started = time.monotonic()
        self.preset = settings.preset
        # Export first: "nothing to bake" and missing files are reported even without a GPU.
        self.desc = _export(context, settings)
        try:
            rb = _load_core()
            self.scene, self.mids = _to_core(rb, self.desc)
            self.auto_density = _fit_density(rb, self.scene, self.desc, settings)
            if self.auto_density is not None:
                # Exported again at that density: the bake is the one Texel Density = d gives
                # (objects' multipliers, their charts and the lamps' texel test follow it).
                export.cleanup(self.desc)
                self.desc = _export(context, settings, self.auto_density.density)
                self.scene, self.mids = _to_core(rb, self.desc)
            self._rb = rb
            self.core_settings, self.chart_size = _checked(lambda: core_settings(rb, settings, self.desc))
        finally:
            export.cleanup(self.desc)
        self.solver = None
        if prepare_solver:
            self.prepare()
        self.output = importer.OutputOptions(
            preview=bool(getattr(settings, "preview", True)),
            pack=bool(getattr(settings, "pack_lightmaps", False)),
            half=getattr(settings, "exr_depth", "32") == "16",
            codec=str(getattr(settings, "exr_codec", "ZIP")).lower(),
            lux=bool(getattr(settings, "lux_view", True)),
            lux_steps=str(getattr(settings, "lux_steps", importer.OutputOptions.lux_steps)),
            lux_scale=str(getattr(settings, "lux_scale", importer.OutputOptions.lux_scale)),
            quantity=lightmap_quantity.check(str(getattr(settings, "lightmap_quantity", "RADIOSITY"))),
            preview_view=str(getattr(settings, "preview_view", importer.OutputOptions.preview_view)),
            png_encoding=str(getattr(settings, "png_encoding", "NONE")),
            uv_map=(str(getattr(settings, "lightmap_uv_map", "") or "")
                    if getattr(settings, "lightmap_layout", 'CHARTS') == 'UV_MAP' else ""),
            layout=str(getattr(settings, "lightmap_layout", 'CHARTS')),
            atlas=int(str(getattr(settings, "atlas_size", "AUTO")).replace("AUTO", "0")))

    def prepare(self, background=False):
        """The solver's setup; raises BakeError. background: it runs on the solver's own
        thread (ready() says when it is done) while Blender's window goes on."""
        self.solver = self._translated(lambda: self._rb.Solver(self.scene, self.core_settings,
                                                               background_setup=background))

    def ready(self):
        """True once the solver is set up; raises BakeError if its setup failed."""
        return self._translated(lambda: self.solver.wait_setup(0.0))

    def _translated(self, call):
        rb = self._rb
        try:
            return call()
        except rb.GpuError as e:
            raise BakeError(f"no usable GPU device: {e}") from None
        except MemoryError as e:  # rb.MemoryLimitError: refused before anything was allocated
            auto = self.auto_density
            chosen = f" ({auto.report_line(self.preset, self.chart_size)})" if auto is not None else ""
            raise BakeError(f"not enough memory: {e}{chosen}") from None
        except ValueError as e:
            raise BakeError(f"invalid settings or scene data: {e}") from None

    def start(self):
        self.solver.start()

    def progress(self):
        return dict(self.solver.progress)

    def done(self):
        return bool(self.solver.done)

    def wait(self, timeout_s):
        return bool(self.solver.wait(timeout_s))

    def cancel(self):
        """Stop the solver and wait for its thread; the Blender scene was never touched."""
        self.solver.cancel()
        self.solver.wait(30.0)

    def finish(self):
        """Write the result into the Blender scene; returns the report lines."""
        result = self.result = self.solver.result()   # kept for the CLI's lux view
        written, warnings, lux, csv_path, texel_edges, images = importer.import_results(
            self.desc, result, self.mids, self.chart_size, self.output)
        seconds = time.monotonic() - self.started
        stats = dict(result.stats)
        lines = [report.summary(stats, seconds, written), report.effects(stats)]
        if self.auto_density is not None:
            lines.append(self.auto_density.report_line(self.preset, self.chart_size))
        texels = texel_density.describe(texel_edges, "charts" if self.output.layout == 'CHARTS' else "objects")
        if texels:
            lines.append(texels + (f" at {self.desc.texel_density:g} texels/m"
                                   if self.desc.texel_density > 0.0 else " (fixed charts: Texel Density 0)"))
        lines.append(report.images_line(images, self.output.atlas))
        lines += importer.illuminance.report_lines(lux, csv_path)
        lines += importer.images.png_lines(self.output)
        if self.desc.lamp_notes:
            lines.append("lights: " + "; ".join(self.desc.lamp_notes))
        lines += [f"warning: {w}" for w in self.desc.warnings + warnings + list(stats.get("warnings") or [])]
        if self.desc.instance_count:
            lines.append(f"{self.desc.instance_count} instance(s) cast shadows and bounce "
                         f"light (instances receive no lightmap)")
        if self.desc.defaulted_materials:
            lines.append("materials read with the default reflectance: "
                         + ", ".join(self.desc.defaulted_materials))
        return lines


def _load_core():
    try:
        return core_loader.load()
    except core_loader.CoreUnavailable as e:
        raise BakeError(str(e)) from None


def _fit_density(rb, scene, desc, settings):
    """The automatic texel density where the preset's tiles exceed its element budget."""
    return _checked(lambda: auto_density.fit(rb, scene, core_kwargs(settings, desc), settings.preset,
                                             getattr(settings, "max_elements", 0), desc.texel_density))


def _checked(make):
    try:
        return make()
    except ValueError as e:
        raise BakeError(f"invalid settings or scene data: {e}") from None


def _export(context, settings, texel_density=None):
    try:
        return export.export_scene(context, settings, texel_density)
    except export.ExportError as e:
        raise BakeError(str(e)) from None


def _to_core(rb, desc):
    """Core scene from the export; a bad photometric file is a BakeError naming it."""
    try:
        return export.to_core(rb, desc)
    except rb.PhotometryError as e:
        raise BakeError(f"bad photometric file: {e}") from None
    except ValueError as e:
        raise BakeError(f"invalid scene data: {e}") from None
