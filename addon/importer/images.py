"""Lightmap images "RadBake_<object>": EXR files written from the solver's floats, then loaded.

Why not Image.save(): Blender writes a float image's *display-encoded* values (sRGB, clipped
near 4.9) and reopens the file tagged sRGB.  The core's write_exr stores the linear radiosity
exactly (or as half float), and the image datablock is then a plain file image tagged linear.

A bake's files are staged first (StagedFiles): every object's EXR is written under a temporary
name, and only when all were written are they renamed into place and loaded.  A failure on
the way (full disk, a value half float cannot hold) leaves the previous files and every
datablock as they were.
"""
import os
import shutil
import tempfile
from dataclasses import dataclass

import bpy

from .. import lux_view
from . import names, output_paths


@dataclass
class OutputOptions:
    preview: bool = True         # add preview nodes to the materials
    pack: bool = False           # store the EXRs inside the .blend (always when unsaved)
    half: bool = False           # 16-bit float EXR
    codec: str = "zip"           # "zip" or "piz" (both lossless)
    lux: bool = True             # keep each object's lux image for the preview's lux view
    lux_steps: str = lux_view.DEFAULT_STEPS_TEXT            # its colours (lux_preview.py)
    lux_scale: str = "STEPPED"
    preview_view: str = "LIT"    # what the preview shows first: "LIT" or "LUX"
    quantity: str = "RADIOSITY"  # what the image holds (lightmap_quantity.py)


class StagedFiles:
    """EXRs written under temporary names until commit() renames them into place."""

    def __init__(self, rb, blend_path, options):
        self.rb, self.options, self.blend = rb, options, blend_path
        self.packing = options.pack or not blend_path
        if self.packing:       # loaded from a temporary folder, then packed into the .blend
            self.dir = tempfile.mkdtemp(prefix="radbake_lightmaps_")
        else:
            self.dir = output_paths.folder(blend_path)
            os.makedirs(self.dir, exist_ok=True)
        self._staged = {}      # object name -> staged path
        self._final = {}       # object name -> path the image loads from

    def write(self, object_name, rgba, metadata):
        name = output_paths.file_name(object_name)
        staged = os.path.join(self.dir, f".{name}.staged-{os.getpid()}")
        final = os.path.join(self.dir, name)
        try:
            self.rb.write_exr(staged, rgba, half=self.options.half,
                              compression=self.options.codec.lower(), metadata=metadata)
        except ValueError as e:      # name the file the user will look for, not the staged one
            raise ValueError(f"lightmap of {object_name}: {str(e).replace(staged, final)}") \
                from None
        self._staged[object_name] = staged
        self._final[object_name] = final

    def commit(self):
        for object_name, staged in self._staged.items():
            os.replace(staged, self._final[object_name])
        self._staged.clear()

    def discard(self):
        for staged in self._staged.values():
            if os.path.isfile(staged):
                os.remove(staged)
        self._staged.clear()
        self.cleanup()

    def cleanup(self):
        """Remove the temporary folder of packed bakes (the .blend holds the data now)."""
        if self.packing:
            shutil.rmtree(self.dir, ignore_errors=True)

    def path(self, object_name):
        return self._final[object_name]

    def stored_path(self, object_name):
        """What the image records: its file relative to the .blend ('//radbake/...')."""
        return output_paths.relative_file(self.blend, object_name)


def find_image(object_name, exclude=None, marker=names.IMAGE_MARKER):
    """The object's image marked `marker` (its lightmap by default), other than `exclude`."""
    for img in bpy.data.images:
        if img != exclude and img.get(marker) == object_name:
            return img
    return None


def load_image(object_name, staged):
    """Load the object's committed EXR into its image datablock; returns the image.

    A re-bake replaces the old datablock by the new one everywhere it is used (user_remap),
    so the user's own nodes that show the lightmap keep showing it.  Returns the file the old
    image owned if the new one no longer uses it (the caller deletes it once all is done).
    """
    path = staged.path(object_name)
    img = bpy.data.images.load(path, check_existing=False)
    img.colorspace_settings.name = _linear_name()
    stored = staged.stored_path(object_name)
    if staged.packing:
        img.pack()
    img.filepath = stored
    img[names.IMAGE_MARKER] = object_name
    img[names.IMAGE_FILE_MARKER] = "" if staged.packing else stored
    img[names.IMAGE_QUANTITY] = staged.options.quantity
    img.use_fake_user = True         # the lightmap outlives a save even without users
    old = find_image(object_name, exclude=img)
    orphan = None
    if old is not None:
        previous = owned_file_of(old, staged.blend)
        if previous is not None and previous != owned_file_of(img, staged.blend):
            orphan = previous
        wanted = old.name
        old.user_remap(img)
        bpy.data.images.remove(old)
        img.name = wanted
    else:
        img.name = names.image_name(object_name)
    return img, orphan


def owned_file_of(img, blend_path):
    """The lightmap file this image's bake wrote, if it passes output_paths.owned_file.

    0.1.0 recorded an absolute path beside the relative filepath: only the relative one is
    ever trusted.  A packed image owns no file."""
    if img.packed_file is not None:
        return None
    for stored in (img.get(names.IMAGE_FILE_MARKER) or "", img.filepath):
        path = output_paths.owned_file(blend_path, stored)
        if path is not None:
            return path
    return None


def missing_files():
    """[(image name, path)] of lightmaps whose EXR file is not where the image says."""
    out = []
    for img in bpy.data.images:
        if img.get(names.IMAGE_MARKER) is None or img.packed_file is not None \
                or img.source != 'FILE':
            continue
        path = bpy.path.abspath(img.filepath)
        if not os.path.isfile(path):
            out.append((img.name, path))
    return out


def _linear_name():
    # Blender 4.x renamed the "Linear" colour space to "Linear Rec.709".
    items = bpy.types.ColorManagedInputColorspaceSettings.bl_rna.properties['name'].enum_items
    for candidate in ("Linear Rec.709", "Linear"):
        if candidate in items:
            return candidate
    return "Linear"
