"""Batch bakes: see cli_args.USAGE.  One log line per step, exit code 1 on any failure.

A file that fails is one 'FAILED: reason' line and the batch goes on with the next one.
"""
import contextlib
import math
import os
import sys
import time
import traceback

import bpy
import mathutils

from . import cli_args, core_loader, report
from .bake_job import BakeError, BakeJob

PREFIX = "radbake:"


def log(msg):
    print(f"{PREFIX} {msg}", flush=True)


def main(argv=None):
    """Entry point; exits Blender with status 1 when any file fails (0 otherwise)."""
    try:
        args = cli_args.parse(sys.argv if argv is None else argv)
        files = ([bpy.data.filepath] if bpy.data.filepath else []) + list(args.blends)
        if not files:
            raise cli_args.CliError("no .blend file given (open one before --python-expr "
                                    "or list them after --)")
        targets = cli_args.plan(files, args)
    except cli_args.CliError as e:
        log(f"error: {e}\nusage: {cli_args.USAGE}")
        sys.exit(1)
    _ensure_registered()
    failed = 0
    for n, (path, target) in enumerate(zip(map(os.path.abspath, files), targets), 1):
        tag = f"[{n}/{len(files)}] {os.path.basename(path)}"
        try:
            if os.path.abspath(bpy.data.filepath) != path:
                bpy.ops.wm.open_mainfile(filepath=path)
            _bake_file(tag, path, target, args, many=len(files) > 1)
        except (BakeError, RuntimeError, OSError) as e:
            # RuntimeError is how bpy.ops report errors (a corrupt .blend, a failed save).
            log(f"{tag}: FAILED: {_reason(e)}")
            failed += 1
        except Exception as e:           # a bug: say which file, show where, go on
            log(f"{tag}: FAILED: unexpected {type(e).__name__}: {_reason(e)}")
            traceback.print_exc()
            failed += 1
    log(f"done: {len(files) - failed} baked, {failed} failed")
    if failed:
        sys.exit(1)


def command(argv):
    """`blender -c radbake [options] [file.blend ...]` (Blender 4.2+, registered by the
    add-on with bpy.utils.register_cli_command): the same batch; returns its exit code."""
    try:
        main(["--", *argv])
    except SystemExit as e:
        return e.code if isinstance(e.code, int) else 1
    return 0


def _reason(e):
    text = " ".join(str(e).split()) or type(e).__name__
    return text[len("Error: "):] if text.startswith("Error: ") else text


def _ensure_registered():
    if hasattr(bpy.types.Scene, "radbake"):
        return
    import addon_utils
    addon_utils.enable(__package__, default_set=False)
    if not hasattr(bpy.types.Scene, "radbake"):
        raise RuntimeError(f"could not enable the add-on {__package__!r}")


def _bake_file(tag, path, target, args, many):
    scene = bpy.context.scene
    settings = scene.radbake
    png = cli_args.render_path(args.render, path, many)
    gltf = cli_args.render_path(args.gltf, path, many)
    lux_png = cli_args.render_path(args.lux_render, path, many)
    # Checks that need the open file, before the bake and before anything is saved.
    if png and scene.camera is None:
        raise BakeError("--render needs a camera in the scene")
    if lux_png and (scene.camera is None or scene.camera.type != 'CAMERA' or scene.camera.data.type != 'PERSP'):
        raise BakeError("--lux-render needs a perspective camera in the scene")
    if png and not settings.preview:
        raise BakeError("--render shows the preview materials, but the scene's RadBake "
                        "'Preview in Materials' is off")
    if args.preset != "scene":
        settings.preset = args.preset
    if args.time_limit is not None:
        settings.time_limit_s = args.time_limit
    if args.memory_limit is not None:
        settings.memory_limit_mb = args.memory_limit
    if args.texel_density is not None:
        settings.texel_density = args.texel_density
    if args.lightmap_uvs is not None:
        settings.lightmap_layout = 'SMART_UV' if args.lightmap_uvs == "smart" else 'CHARTS'
    if args.atlas_size is not None:
        settings.atlas_size = args.atlas_size.upper()
    if args.uv_map is not None:
        if args.uv_map or args.lightmap_uvs is None:
            settings.lightmap_layout = 'UV_MAP' if args.uv_map else 'CHARTS'
        settings.lightmap_uv_map = args.uv_map
    if args.lightmap is not None:
        settings.lightmap_quantity = args.lightmap.upper()
    if args.png_encoding is not None:
        settings.png_encoding = args.png_encoding.upper()
    if args.no_preview:
        settings.preview = False
    if args.pack:
        settings.pack_lightmaps = True
    log(f"{tag}: exporting")
    job = BakeJob(bpy.context, settings)
    log(f"{tag}: baking {job.desc.triangle_count()} triangles, {job.desc.lamp_count} lamps")
    job.start()
    while not job.wait(args.progress_seconds):
        log(f"{tag}: {report.progress_line(job.progress())}")
    log(f"{tag}: {report.progress_line(job.progress())}")
    _finish_and_save(tag, job, path, target)
    log(f"{tag}: saved {target}")
    if png:
        _render(tag, png)
    if lux_png:
        _render_lux(tag, job, lux_png, args)
    if gltf:
        _export_gltf(tag, gltf)


def _export_gltf(tag, path):
    """The saved, baked scene as glTF (gltf_export.py); the scene itself is left as saved."""
    from . import gltf_export
    try:
        lines = gltf_export.export(bpy.context, os.path.abspath(path))
    except gltf_export.GltfExportError as e:
        raise BakeError(f"glTF export: {e}") from None
    for line in lines:
        log(f"{tag}: {line}")


def _finish_and_save(tag, job, path, target):
    """Write the bake into the scene and save it to target.

    finish() writes the lightmaps relative to bpy.data.filepath, so the file is first saved
    as the target (the images then land next to it).  If anything fails before the final
    save, a target this run created is removed and one it overwrote is put back, so no
    half-baked copy is left; the input is only ever written with --in-place.
    """
    if target == path:                       # --in-place: one save, with Blender's .blend1
        for line in job.finish():
            log(f"{tag}: {line}")
        with _save_versions(max(1, _versions())):
            bpy.ops.wm.save_mainfile(filepath=target)
        return
    existed = os.path.exists(target)
    # With backups on, an existing target (an earlier bake) is kept as target.blend1.
    with _save_versions(max(1, _versions())):
        bpy.ops.wm.save_as_mainfile(filepath=target, relative_remap=True)
    try:
        for line in job.finish():
            log(f"{tag}: {line}")
        # This save overwrites our own unbaked copy: a backup of that would be useless and
        # would replace the earlier bake's .blend1, so it is the one save without one.
        with _save_versions(0):
            bpy.ops.wm.save_mainfile(filepath=target)
    except BaseException:
        backup = target + "1"
        if not existed:
            _remove(target)
        elif os.path.isfile(backup):
            os.replace(backup, target)
        raise


def _versions():
    return bpy.context.preferences.filepaths.save_version


@contextlib.contextmanager
def _save_versions(n):
    prefs = bpy.context.preferences.filepaths
    old = prefs.save_version
    prefs.save_version = n
    try:
        yield
    finally:
        prefs.save_version = old


def _remove(path):
    with contextlib.suppress(FileNotFoundError):
        os.remove(path)


def _render_lux(tag, job, png, args):
    """The camera's view of the bake's illuminance in false colour, legend at the right."""
    import numpy as np
    from . import lux_view
    from .export.texture_math import srgb_to_linear
    from .importer import illuminance
    scene = bpy.context.scene
    cam = scene.camera
    w = max(1, int(scene.render.resolution_x * scene.render.resolution_percentage / 100))
    h = max(1, int(scene.render.resolution_y * scene.render.resolution_percentage / 100))
    frame = cam.data.view_frame(scene=scene)          # camera-space corners at z = -d
    half_h = max(abs(v.y) for v in frame)
    fov = 2.0 * math.degrees(math.atan2(half_h, abs(frame[0].z)))
    m = cam.matrix_world
    eye = m.translation
    target = eye + m.to_3x3() @ mathutils.Vector((0.0, 0.0, -1.0))
    up = m.to_3x3() @ mathutils.Vector((0.0, 1.0, 0.0))
    rb = core_loader.load()
    t0 = time.monotonic()
    img = np.asarray(rb.render_preview(job.scene, job.result, tuple(eye), tuple(target), tuple(up), fov, w, h,
                                       irradiance=True))[::-1]          # row 0 = top
    lux = illuminance.lux(img[..., :3].reshape(-1, 3)).reshape(h, w)
    picture = lux_view.colourise(lux, img[..., 3] > 0.0, args.lux_steps, args.lux_scale, args.lux_contours)
    out = lux_view.with_legend(picture, args.lux_steps, args.lux_scale)
    path = os.path.abspath(png)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    # Linear values that the PNG writer's sRGB encoding turns back into the palette's bytes.
    rb.save_png(srgb_to_linear(out[::-1] / 255.0), path, tonemap="exposure", exposure=1.0)
    log(f"{tag}: lux view {png} ({w}x{h}, steps {', '.join(lux_view.label(s) for s in args.lux_steps)} lx, "
        f"{args.lux_scale}) in {time.monotonic() - t0:.1f} s")


def _render(tag, png):
    """Camera view with the preview materials (pure emission = the bake) through Cycles."""
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = os.path.abspath(png)
    os.makedirs(os.path.dirname(scene.render.filepath), exist_ok=True)
    t0 = time.monotonic()
    bpy.ops.render.render(write_still=True)
    log(f"{tag}: rendered {png} in {time.monotonic() - t0:.1f} s")
