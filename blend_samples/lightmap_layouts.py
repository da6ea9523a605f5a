"""The README's picture of the two "RadBake" UV layouts: the museum sample baked through the
batch CLI at one texel density with RadBake's charts and with Blender's Smart UV Project,
every lightmap image of each bake drawn at the same texel scale (tone-mapped, unfiltered).

    PYTHONPATH=build/python /usr/bin/python3 blend_samples/lightmap_layouts.py OUT.png [DENSITY]

Needs Blender with the add-on built (build/radbake-addon.zip) and matplotlib.
"""
import glob
import os
import subprocess
import sys
import tempfile
import textwrap

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


def bake(folder, density, layout, blend=os.path.join(HERE, "museum.blend"), extra=()):
    """The museum (or `blend`) baked into folder by the CLI (add-on installed into a
    temporary profile), extra: more CLI arguments; returns its lightmap EXRs and the
    report's texel line, or with extra given also the report's images line."""
    env = dict(os.environ, BLENDER_USER_SCRIPTS=os.path.join(folder, "scripts"),
               BLENDER_USER_CONFIG=os.path.join(folder, "config"))
    subprocess.run(["blender", "-b", "--factory-startup", "--python",
                    os.path.join(REPO, "tests", "blender", "install_addon.py"), "--",
                    os.path.join(REPO, "build", "radbake-addon.zip")], env=env, check=True,
                   capture_output=True)
    out = subprocess.run(["blender", "-b", blend, "--python-exit-code", "1",
                          "--python-expr", "import radbake.cli; radbake.cli.main()", "--",
                          "--preset", "fast", "--texel-density", str(density), "--lightmap-uvs", layout,
                          "--no-preview", "--output", os.path.join(folder, "out"), *extra],
                         env=env, check=True, capture_output=True, text=True).stdout
    texels = next((l[l.index("lightmap texels"):].strip() for l in out.splitlines() if "lightmap texels" in l), "")
    files = sorted(glob.glob(os.path.join(folder, "out", "radbake", "**", "*.exr"), recursive=True))
    if not extra:
        return files, texels
    images = next((l[l.index("lightmap images"):].strip() for l in out.splitlines() if "lightmap images" in l), "")
    return files, texels, images


def shelf(images, width):
    """Top-left corners placing images (H, W) row by row in a canvas `width` texels wide."""
    x = y = row = 0
    spots = []
    for h, w in images:
        if x > 0 and x + w > width:
            x, y, row = 0, y + row + 4, 0
        spots.append((y, x))
        x, row = x + w + 4, max(row, h)
    return spots, y + row


def canvas(paths, rb, width, white):
    pix = [rb.read_exr(p)[0] for p in paths]
    spots, height = shelf([p.shape[:2] for p in pix], width)
    out = np.ones((height, width, 3)) * 0.15
    for (y, x), p in zip(spots, pix):
        rgb = p[::-1, :, :3] / white                    # row 0 = bottom in the EXR
        mapped = rgb / (1.0 + rgb) * 2.0                # Reinhard, `white` at mid-grey x 2
        mapped = np.where(p[::-1, :, 3:4] > 0.0, mapped, 0.0)   # empty texels black
        out[y:y + p.shape[0], x:x + p.shape[1]] = np.clip(mapped, 0.0, 1.0) ** (1 / 2.2)
    return out, sum(p.shape[0] * p.shape[1] for p in pix)


def main():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import radbake_core as rb
    target = sys.argv[1]
    density = float(sys.argv[2]) if len(sys.argv) > 2 else 24.0
    with tempfile.TemporaryDirectory() as tmp:
        baked = {layout: bake(os.path.join(tmp, layout), density, layout) for layout in ("charts", "smart")}
        width = max([512] + [rb.read_exr(p)[0].shape[1] for paths, _ in baked.values() for p in paths])
        lit = np.concatenate([rb.read_exr(p)[0][..., :3].ravel() for p in baked["charts"][0]])
        white = float(np.percentile(lit[lit > 0.0], 90))     # one exposure for both
        made = {layout: (*canvas(paths, rb, width, white), len(paths), texels)
                for layout, (paths, texels) in baked.items()}
    fig, axes = plt.subplots(1, 2, figsize=(14, 8))
    titles = {"charts": "RadBake charts (one per polygon)", "smart": "Smart UV Project + Pack Islands"}
    for ax, (layout, (img, texel_count, files, texels)) in zip(axes, made.items()):
        ax.imshow(img, interpolation="nearest")
        ax.set_title(f"{titles[layout]}: {files} images, {texel_count / 1e3:.0f} k texels\n"
                     + "\n".join(textwrap.wrap(texels, 70)), fontsize=9)
        ax.axis("off")
    fig.suptitle(f"Museum sample at {density:g} texels/m: every lightmap image at the same texel scale")
    fig.tight_layout()
    fig.savefig(target, dpi=100)
    print(target)


if __name__ == "__main__":
    main()
