"""The one owner of where lightmap files go and which files a bake may delete.  bpy-free.

Layout: `<blend folder>/radbake/<blend name>/RadBake_<object>_<hash>.exr`, and beside it
the optional HDR PNGs `RadBake_<object>_<hash>.rgbm.png` / `.logluv.png` (hdr_png.py).
- One folder per .blend: two .blend files in one folder never overwrite each other's files.
- The hash is of the object's exact name, so names that differ only in characters a file
  name cannot hold (`a/b`, `a?b`, `a_b`) never share a file.
- Images store the path *relative* to the .blend (`//radbake/...`): a copied project points at
  its own copies, never back at the original's files.

Deleting (Clear Bake, a re-bake that packs instead) goes through `owned_file`, which accepts a
path read from the .blend only if it resolves, without symlinks and without leaving it, to a
file of RadBake's naming pattern directly inside this .blend's own output folder.  A crafted
or copied .blend can therefore never make RadBake delete anything else.
"""
import hashlib
import os
import re

ROOT = "radbake"                       # //radbake/ next to the .blend
UNSAVED_STEM = "untitled"              # never used on disk: unsaved bakes are packed
_FILE_RE = re.compile(r"^RadBake_[A-Za-z0-9._-]*_[0-9a-f]{8}\.exr$")
_PNG_RE = re.compile(r"^RadBake_[A-Za-z0-9._-]*_[0-9a-f]{8}\.(rgbm|logluv)\.png$")
_LEGACY_RE = re.compile(r"^RadBake_[A-Za-z0-9._-]*\.exr$")   # 0.1.0: //radbake/RadBake_<x>.exr


def _safe(text):
    return "".join(c if c.isalnum() or c in "-_." else "_" for c in text)


def blend_stem(blend_path):
    """The per-.blend folder name: the file's name without .blend, made file-name safe."""
    if not blend_path:
        return UNSAVED_STEM
    stem = os.path.splitext(os.path.basename(blend_path))[0]
    return _safe(stem).lstrip(".") or "blend"


def _owned_name(prefix, object_name, ext):
    digest = hashlib.sha1(object_name.encode("utf-8")).hexdigest()[:8]
    return f"{prefix}{_safe(object_name)[:80]}_{digest}{ext}"


def file_name(object_name):
    return _owned_name("RadBake_", object_name, ".exr")


def png_file_name(object_name, encoding):
    """The object's HDR PNG of one encoding ("RGBM" or "LOGLUV")."""
    return _owned_name("RadBake_", object_name, f".{encoding.lower()}.png")


def points_file_name(object_name):
    """A calculation surface's point readout (importer/illuminance.py write_points)."""
    return _owned_name("RadBake_points_", object_name, ".csv")


POINTS_RE = re.compile(r"^RadBake_points_[A-Za-z0-9._-]*_[0-9a-f]{8}\.csv$")


def relative_folder(blend_path):
    """'//radbake/<stem>' — Blender's notation for 'relative to the .blend'."""
    return f"//{ROOT}/{blend_stem(blend_path)}"


def relative_file(blend_path, object_name):
    return f"{relative_folder(blend_path)}/{file_name(object_name)}"


def relative_png(blend_path, object_name, encoding):
    return f"{relative_folder(blend_path)}/{png_file_name(object_name, encoding)}"


def folder(blend_path):
    """Absolute output folder of a saved .blend."""
    return os.path.join(os.path.dirname(os.path.abspath(blend_path)), ROOT, blend_stem(blend_path))


def absolute(blend_path, stored):
    """Absolute form of a stored '//' path (relative to the .blend); absolute paths as given."""
    if stored.startswith("//"):
        return os.path.join(os.path.dirname(os.path.abspath(blend_path)), stored[2:])
    return stored


def owned_file(blend_path, stored):
    """The absolute path of a lightmap file this .blend's bakes own, or None.

    `stored` is what an image recorded; it must be relative ('//...'), contain no '..',
    resolve (realpath) to a regular, non-symlink file whose name is RadBake's, directly inside
    this .blend's output folder (or, for files of version 0.1.0, directly inside //radbake/).
    """
    if not blend_path or not stored or not stored.startswith("//") or "\0" in stored:
        return None
    parts = stored[2:].replace("\\", "/").split("/")
    if any(p in ("", ".", "..") for p in parts):
        return None
    path = absolute(blend_path, stored)
    if os.path.islink(path) or not os.path.isfile(path):
        return None
    name = os.path.basename(path)
    real_parent = os.path.realpath(os.path.dirname(path))
    base = os.path.dirname(os.path.abspath(blend_path))
    if not real_parent.startswith(os.path.join(os.path.realpath(base), "")):
        return None                    # the output folder is a symlink out of the project
    if real_parent == os.path.realpath(folder(blend_path)) and (_FILE_RE.match(name) or _PNG_RE.match(name)):
        return path
    if real_parent == os.path.realpath(os.path.join(base, ROOT)) and _LEGACY_RE.match(name):
        return path
    return None
