"""Batch bakes: see cli_args.USAGE.  One log line per step, exit code 1 on any failure."""
import os
import sys
import time

import bpy

from . import cli_args, report
from .bake_job import BakeError, BakeJob

PREFIX = "radbake:"


def log(msg):
    print(f"{PREFIX} {msg}", flush=True)


def main(argv=None):
    """Entry point; exits Blender with status 1 when any file fails (0 otherwise)."""
    try:
        args = cli_args.parse(sys.argv if argv is None else argv)
    except cli_args.CliError as e:
        log(f"error: {e}\nusage: {cli_args.USAGE}")
        sys.exit(1)
    _ensure_registered()
    bpy.context.preferences.filepaths.save_version = 0   # no .blend1 backups in batch output
    files = ([bpy.data.filepath] if bpy.data.filepath else []) + [os.path.abspath(p)
                                                                  for p in args.blends]
    if not files:
        log("error: no .blend file given (open one before --python-expr or list them after --)")
        sys.exit(1)
    failed = []
    for n, path in enumerate(files, 1):
        tag = f"[{n}/{len(files)}] {os.path.basename(path)}"
        try:
            if os.path.abspath(bpy.data.filepath) != os.path.abspath(path):
                bpy.ops.wm.open_mainfile(filepath=path)
            _bake_file(tag, path, args, many=len(files) > 1)
        except BakeError as e:
            log(f"{tag}: FAILED: {e}")
            failed.append(path)
    log(f"done: {len(files) - len(failed)} baked, {len(failed)} failed")
    if failed:
        sys.exit(1)


def _ensure_registered():
    if hasattr(bpy.types.Scene, "radbake"):
        return
    import addon_utils
    addon_utils.enable(__package__, default_set=False)
    if not hasattr(bpy.types.Scene, "radbake"):
        raise RuntimeError(f"could not enable the add-on {__package__!r}")


def _bake_file(tag, path, args, many):
    settings = bpy.context.scene.radbake
    if args.preset != "scene":
        settings.preset = args.preset
    if args.time_limit is not None:
        settings.time_limit_s = args.time_limit
    if args.no_preview:
        settings.preview = False
    log(f"{tag}: exporting")
    job = BakeJob(bpy.context, settings)
    log(f"{tag}: baking {job.desc.triangle_count()} triangles, {job.desc.lamp_count} lamps")
    job.start()
    while not job.wait(args.progress_seconds):
        log(f"{tag}: {report.progress_line(job.progress())}")
    log(f"{tag}: {report.progress_line(job.progress())}")
    if args.output:
        os.makedirs(args.output, exist_ok=True)
        target = os.path.join(os.path.abspath(args.output), os.path.basename(path))
        # Save first so //radbake/ (the images' folder) is next to the output file.
        bpy.ops.wm.save_as_mainfile(filepath=target, relative_remap=True)
    else:
        target = path
    for line in job.finish():
        log(f"{tag}: {line}")
    bpy.ops.wm.save_mainfile(filepath=target)
    log(f"{tag}: saved {target}")
    png = cli_args.render_path(args.render, path, many)
    if png:
        _render(tag, png)


def _render(tag, png):
    """Camera view with the preview materials (pure emission = the bake) through Cycles."""
    scene = bpy.context.scene
    if scene.camera is None:
        raise BakeError("--render needs a camera in the scene")
    if not scene.radbake.preview:
        raise BakeError("--render shows the preview materials; do not combine with "
                        "--no-preview")
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = 16
    scene.cycles.use_denoising = False
    scene.render.image_settings.file_format = 'PNG'
    scene.render.filepath = os.path.abspath(png)
    os.makedirs(os.path.dirname(scene.render.filepath), exist_ok=True)
    t0 = time.monotonic()
    bpy.ops.render.render(write_still=True)
    log(f"{tag}: rendered {png} in {time.monotonic() - t0:.1f} s")
