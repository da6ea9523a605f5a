"""Command line of the batch bake (the arguments after Blender's "--").  bpy-free."""
import argparse
import os

from . import presets

USAGE = ('blender -b scene.blend --python-exit-code 1 --python-expr '
         '"import radbake.cli; radbake.cli.main()" -- [options] [more.blend ...]')


class CliError(Exception):
    pass


class _Parser(argparse.ArgumentParser):
    def error(self, message):            # never sys.exit(2) from inside Blender: raise
        raise CliError(message)


def parser():
    p = _Parser(prog="radbake.cli", usage=USAGE,
                description="Bake every given .blend with RadBake and save the results.")
    p.add_argument("blends", nargs="*", help="more .blend files to bake after the open one")
    p.add_argument("--output", metavar="DIR",
                   help="save baked .blend files and images here (default: in place)")
    p.add_argument("--preset", choices=sorted(presets.PRESETS) + ["scene"], default="scene",
                   help="quality preset (default: the scene's own RadBake settings)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="stop each bake after S seconds")
    p.add_argument("--no-preview", action="store_true",
                   help="do not add preview nodes to the materials")
    p.add_argument("--render", metavar="PNG",
                   help="render the camera view lit by the bake to this PNG "
                        "(Cycles, preview materials); with several files, the file's name "
                        "is appended")
    p.add_argument("--progress-seconds", type=float, default=2.0,
                   help="seconds between progress lines")
    return p


def parse(argv):
    """Parse the arguments after '--' (argv is Blender's whole sys.argv or just those)."""
    if "--" in argv:
        argv = argv[argv.index("--") + 1:]
    args = parser().parse_args(argv)
    for path in args.blends:
        if not path.endswith(".blend"):
            raise CliError(f"{path!r} is not a .blend file")
        if not os.path.isfile(path):
            raise CliError(f"{path!r} does not exist")
    return args


def render_path(template, blend_path, many):
    if not template:
        return None
    if not many:
        return template
    root, ext = os.path.splitext(template)
    name = os.path.splitext(os.path.basename(blend_path))[0]
    return f"{root}_{name}{ext or '.png'}"
