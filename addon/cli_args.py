"""Command line of the batch bake (the arguments after Blender's "--") and the checks that
can run before anything is opened or baked.  bpy-free."""
import argparse
import math
import os
import tempfile

from . import lux_view, presets

_OPTIONS = ('[--output DIR | --in-place] [--pack] [--preset P] [--time-limit S] [--memory-limit MIB] [--texel-density T] [--lightmap-uvs charts|smart] [--atlas-size auto|512|...|8192] [--uv-map NAME] [--lightmap radiosity|radiance|light] '
            '[--png-encoding none|rgbm|logluv|both] [--gltf GLB|GLTF] '
            '[--no-preview] [--render PNG] [--lux-render PNG [--lux-steps LIST] [--lux-scale stepped|log] '
            '[--lux-contours]] [--progress-seconds S]')
USAGE = (f'blender -b -c radbake {_OPTIONS} scene.blend [more.blend ...]   (Blender 4.2+), or '
         f'blender -b [scene.blend] --python-exit-code 1 --python-expr '
         f'"import radbake.cli; radbake.cli.main()" -- {_OPTIONS} [more.blend ...]')

EPILOG = ("Each input a/x.blend is saved as a/x_baked.blend (the input is never touched), as "
          "DIR/x.blend with --output DIR, or over a/x.blend with --in-place (Blender keeps the "
          "original as a/x.blend1).  Lightmaps go to radbake/<saved name>/ next to the saved "
          "file, or into it with --pack.  A file that fails is reported as 'FAILED: reason' and the batch "
          "goes on; the exit code is 1 if any failed.  Blender itself quits when the file "
          "before --python-expr cannot be read: list every file after -- to have a corrupt "
          "one reported and skipped.")


class CliError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):            # never sys.exit(2) from inside Blender: raise
        raise CliError(message)


def parser():
    p = _Parser(prog="radbake.cli", usage=USAGE, epilog=EPILOG,
                description="Bake every given .blend with RadBake and save the results.")
    p.add_argument("blends", nargs="*", help="more .blend files to bake after the open one")
    where = p.add_mutually_exclusive_group()
    where.add_argument("--output", metavar="DIR",
                       help="save the baked files here under their own names "
                            "(default: <name>_baked.blend next to each input)")
    where.add_argument("--in-place", action="store_true",
                       help="save over each input; Blender keeps the original as .blend1")
    p.add_argument("--pack", action="store_true",
                   help="pack the lightmap EXRs into the saved .blend instead of radbake/")
    p.add_argument("--preset", choices=sorted(presets.PRESETS) + ["scene"], default="scene",
                   help="quality preset (default: the scene's own RadBake settings)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="stop each bake after S seconds (finite, >= 0; 0 = no limit)")
    p.add_argument("--no-preview", action="store_true",
                   help="do not add preview nodes to the materials")
    p.add_argument("--render", metavar="PNG",
                   help="render the camera view lit by the bake to this PNG "
                        "(Cycles, preview materials; the scene needs a camera); with several "
                        "files, the file's name is appended")
    p.add_argument("--lux-render", metavar="PNG",
                   help="render the camera view's illuminance in false colour with its legend to "
                        "this PNG (RadBake's own renderer; the scene needs a perspective camera); "
                        "with several files, the file's name is appended")
    p.add_argument("--lux-steps", default=",".join(str(s) for s in lux_view.DEFAULT_STEPS), metavar="LIST",
                   help="the lux view's band edges in lux, increasing (default %(default)s)")
    p.add_argument("--lux-scale", choices=("stepped", "log"), default="stepped",
                   help="one colour per band (default) or a logarithmic ramp")
    p.add_argument("--lux-contours", action="store_true", help="draw iso-lux lines at the band edges")
    p.add_argument("--memory-limit", type=int, default=None, metavar="MIB",
                   help="refuse a bake whose estimated memory is above MIB mebibytes, before it "
                        "allocates anything (default: the scene's setting; 0 = what the machine has)")
    p.add_argument("--texel-density", type=float, default=None, metavar="T",
                   help="lightmap texels per metre on every surface (default: the scene's setting; "
                        "0 = one tile per triangle and chart per polygon)")
    p.add_argument("--lightmap-uvs", choices=("charts", "smart"), default=None,
                   help="who lays out the \"RadBake\" UV map: RadBake's charts (one per polygon) or "
                        "Blender's Smart UV Project and Pack Islands; default: the scene's setting")
    p.add_argument("--atlas-size", choices=("auto",) + tuple(str(e) for e in presets.ATLAS_EDGES), default=None,
                   help="pack the \"RadBake\" UV maps of many objects into square lightmap pages of this "
                        "edge (auto: one image per group of objects sharing materials, sized to its "
                        "charts); default: the scene's setting")
    p.add_argument("--uv-map", default=None, metavar="NAME",
                   help="lay the lightmaps out on this UV map of each object (your lightmap UVs; "
                        "objects without it get RadBake's charts); default: the scene's setting")
    p.add_argument("--lightmap", choices=("radiosity", "radiance", "light"), default=None,
                   help="what the lightmaps store: radiosity B (W/m²), radiance B/π (shown directly), "
                        "or light E/π (times the base colour: engines' lightmap × albedo); default: the "
                        "scene's setting")
    p.add_argument("--png-encoding", choices=("none", "rgbm", "logluv", "both"), default=None,
                   help="also write each lightmap as an 8-bit RGBM and/or LogLuv PNG beside its EXR "
                        "(for engines without float textures; not with --pack); default: the scene's setting")
    p.add_argument("--gltf", metavar="PATH",
                   help="after the bake, export the scene to this .glb or .gltf with Blender's glTF exporter, "
                        "each lightmap as its objects' emissive texture; with several files, the file's name "
                        "is appended")
    p.add_argument("--progress-seconds", type=float, default=2.0, metavar="S",
                   help="seconds between progress lines (finite, > 0; default 2)")
    return p


def parse(argv):
    """Parse the arguments after '--' (argv is Blender's whole sys.argv or just those)."""
    if "--" in argv:
        argv = argv[argv.index("--") + 1:]
    args = parser().parse_args(argv)
    # argparse's float() takes "nan" and "inf": a NaN limit would be ignored by every
    # comparison and job.wait(inf) never returns, so refuse them here.
    if args.time_limit is not None and not (math.isfinite(args.time_limit)
                                            and args.time_limit >= 0):
        raise CliError(f"--time-limit must be a finite number of seconds >= 0, "
                       f"not {args.time_limit}")
    if args.memory_limit is not None and args.memory_limit < 0:
        raise CliError(f"--memory-limit must be a number of MiB >= 0, not {args.memory_limit}")
    if args.texel_density is not None and not (math.isfinite(args.texel_density)
                                               and 0 <= args.texel_density <= 4096):
        raise CliError(f"--texel-density must be texels per metre in [0, 4096], not {args.texel_density}")
    if not (math.isfinite(args.progress_seconds) and args.progress_seconds > 0):
        raise CliError(f"--progress-seconds must be a finite number of seconds > 0, "
                       f"not {args.progress_seconds}")
    for path in args.blends:             # plan() checks them again with the open file
        _check_input(os.path.abspath(path))
    try:
        args.lux_steps = lux_view.parse_steps(args.lux_steps)
    except ValueError as e:
        raise CliError(f"--lux-steps: {e}") from None
    if args.gltf and os.path.splitext(args.gltf)[1].lower() not in (".glb", ".gltf"):
        raise CliError(f"--gltf must name a .glb or .gltf file, not {args.gltf}")
    if args.lightmap_uvs is not None and args.uv_map:
        raise CliError("--lightmap-uvs chooses who makes the \"RadBake\" UV map and --uv-map names "
                       "your own instead: give one of them")
    if args.render and args.no_preview:
        raise CliError("--render shows the preview materials; do not combine it with "
                       "--no-preview")
    return args


def target_path(path, args):
    """Where the baked copy of the input `path` is saved."""
    if args.in_place:
        return path
    if args.output:
        return os.path.join(os.path.abspath(args.output), os.path.basename(path))
    root = os.path.splitext(path)[0]
    return root + "_baked.blend"


def plan(files, args):
    """Check every input and output before the first bake; returns the target of each input.

    Raises CliError naming the first problem found.
    """
    files = [os.path.abspath(f) for f in files]
    for path in files:
        _check_input(path)
    targets = [target_path(p, args) for p in files]
    _check_unique(files, targets, "saved as")
    pngs = {}                            # option -> the PNGs it writes
    for option, template in (("--render", args.render), ("--lux-render", args.lux_render),
                             ("--gltf", getattr(args, "gltf", None))):
        if template:
            paths = [os.path.abspath(render_path(template, p, len(files) > 1)) for p in files]
            _check_unique(files, paths, "rendered to")
            pngs[option] = paths
    both = ({os.path.realpath(p) for p in pngs.get("--render", [])}
            & {os.path.realpath(p) for p in pngs.get("--lux-render", [])})
    if both:
        raise CliError(f"--render and --lux-render would both write {sorted(both)[0]}")
    inputs = {os.path.realpath(p): p for p in files}
    if not args.in_place:
        for path, target in zip(files, targets):
            clash = inputs.get(os.path.realpath(target))
            if clash:
                raise CliError(f"{path} would be saved over the input {clash} "
                               f"(use --in-place to save over inputs)")
    folders = {os.path.dirname(t) for t in targets}
    folders |= {os.path.dirname(p) for paths in pngs.values() for p in paths}
    for folder in sorted(folders):
        _check_writable(folder)
    return targets


def _check_input(path):
    if not path.endswith(".blend"):
        raise CliError(f"{path} is not a .blend file")
    if not os.path.exists(path):
        raise CliError(f"{path} does not exist")
    if not os.path.isfile(path):
        raise CliError(f"{path} is not a regular file")
    try:
        with open(path, "rb") as f:
            f.read(1)
    except OSError as e:
        raise CliError(f"{path} cannot be read: {e.strerror or e}") from None


def _check_unique(files, outputs, verb):
    seen = {}
    for path, out in zip(files, outputs):
        key = os.path.realpath(out)
        if key in seen:
            raise CliError(f"{seen[key]} and {path} would both be {verb} {out}")
        seen[key] = path


def _check_writable(folder):
    """Create the folder if needed and prove a file can be made (and removed) in it."""
    try:
        os.makedirs(folder, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".radbake_probe_", dir=folder)
        os.close(fd)
        os.remove(probe)
    except OSError as e:
        raise CliError(f"cannot write to {folder}: {e.strerror or e}") from None


def render_path(template, blend_path, many):
    if not template:
        return None
    if not many:
        return template
    root, ext = os.path.splitext(template)
    name = os.path.splitext(os.path.basename(blend_path))[0]
    return f"{root}_{name}{ext or '.png'}"
