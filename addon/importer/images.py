"""Lightmap images "RadBake_<object>": EXR files written from the solver's floats, then loaded.

Why not Image.save(): Blender writes a float image's *display-encoded* values (sRGB, clipped
near 4.9) and reopens the file tagged sRGB.  The core's write_exr stores the linear radiosity
exactly (or as half float), and the image datablock is then a plain file image tagged linear.

A bake's files are staged first (StagedFiles): every object's EXR is written under a temporary
name, and only when all were written are they renamed into place and loaded.  A failure on
the way (full disk, a value half float cannot hold) leaves the previous files and every
datablock as they were.  The optional 8-bit HDR PNGs (hdr_png.py: RGBM, LogLuv) of each EXR
are staged and committed with it, beside it; packed bakes write none.
"""
import os
import shutil
import tempfile
from dataclasses import dataclass

import bpy

from .. import hdr_png, lux_view, png_file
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
    png_encoding: str = "NONE"   # also RGBM / LogLuv PNGs beside the EXR (hdr_png.py)
    uv_map: str = ""             # the user's lightmap UV map to lay images out on ('': RadBake charts)
    layout: str = "CHARTS"       # the "RadBake" UV map's maker: "CHARTS" or "SMART_UV" (smart_uv.py)
    atlas: int = 0               # atlas pages of this edge (atlas.py); 0: each page sized to its charts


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
        self._staged_pngs = []  # (staged, final) of the HDR PNGs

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
        if not self.packing:           # packed: the .blend is to move alone, so no PNGs
            for encoding in hdr_png.encodings(self.options.png_encoding):
                self._write_png(object_name, encoding, rgba, metadata)

    def _write_png(self, object_name, encoding, rgba, metadata):
        name = output_paths.png_file_name(object_name, encoding)
        staged = os.path.join(self.dir, f".{name}.staged-{os.getpid()}")
        self._staged_pngs.append((staged, os.path.join(self.dir, name)))
        png_file.write_png(staged, *hdr_png.encode(encoding, rgba, metadata))

    def commit(self):
        for object_name, staged in self._staged.items():
            os.replace(staged, self._final[object_name])
        for staged, final in self._staged_pngs:
            os.replace(staged, final)
        self._staged_pngs.clear()
        # An object's PNGs are the ones this bake asked for: an encoding no longer chosen (or
        # a bake that now packs) takes its earlier file with it.
        keep = () if self.packing else hdr_png.encodings(self.options.png_encoding)
        for object_name in self._staged:
            remove_pngs(self.blend, object_name, keep)
        self._staged.clear()

    def discard(self):
        for staged in list(self._staged.values()) + [s for s, _ in self._staged_pngs]:
            if os.path.isfile(staged):
                os.remove(staged)
        self._staged.clear()
        self._staged_pngs.clear()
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


def remove_pngs(blend_path, object_name, keep=()):
    """Delete the object's HDR PNGs in this .blend's own folder except the encodings in
    `keep` (only files output_paths.owned_file accepts); returns how many went."""
    removed = 0
    for encoding in hdr_png.ENCODINGS:
        if encoding in keep:
            continue
        path = output_paths.owned_file(blend_path, output_paths.relative_png(blend_path, object_name, encoding))
        if path is not None:
            os.remove(path)
            removed += 1
    return removed


def remove_pngs_beside(blend_path, exr_path):
    """An earlier bake's EXR that is deleted takes its HDR PNGs (same name stem) with it."""
    stem = os.path.basename(exr_path)[:-len(".exr")]
    for encoding in hdr_png.ENCODINGS:
        stored = f"{output_paths.relative_folder(blend_path)}/{stem}{hdr_png.SUFFIX[encoding]}"
        path = output_paths.owned_file(blend_path, stored)
        if path is not None:
            os.remove(path)


def png_lines(options):
    """The report's line on the HDR PNGs: where they went, how to decode them, or why none."""
    chosen = hdr_png.encodings(options.png_encoding)
    if not chosen:
        return []
    what = " and ".join("RGBM" if e == hdr_png.RGBM else "LogLuv" for e in chosen)
    if options.pack or not bpy.data.filepath:
        why = "the .blend is not saved yet" if not bpy.data.filepath else "Pack Lightmaps is on"
        return [f"warning: {what} PNGs not written: the lightmaps are packed ({why}); save the "
                f".blend and turn Pack Lightmaps off to get them in //radbake/<blend name>/"]
    files = ", ".join(f"RadBake_<object>_<hash>{hdr_png.SUFFIX[e]}" for e in chosen)
    return [f"{what} PNGs beside the EXRs in {output_paths.relative_folder(bpy.data.filepath)}/ "
            f"({files}; the encoding, range and decode formula are in each PNG's tEXt chunks)"]


def find_image(object_name, exclude=None, marker=names.IMAGE_MARKER):
    """The object's image marked `marker` (its lightmap by default), other than `exclude`."""
    for img in bpy.data.images:
        if img != exclude and img.get(marker) == object_name:
            return img
    return None


def page_members(img, marker=names.IMAGE_MARKER):
    """The objects whose lightmap this image is: its owner, and on a shared page
    (importer/pages.py) every object on it."""
    listed = img.get(names.PAGE_MARKER) or ""
    return [n for n in listed.split("\n") if n] or [img[marker]]


def images_of(object_names, exclude=None, marker=names.IMAGE_MARKER):
    """Our images (lightmaps, or lux images with marker) that hold any of these objects."""
    wanted = set(object_names)
    return [img for img in bpy.data.images if img != exclude and img.get(marker) is not None
            and wanted.intersection(page_members(img, marker))]


def load_image(object_name, staged, members=None):
    """Load the committed EXR of the page owned by `object_name` (holding `members`, by
    default that object alone) into its image datablock; returns (image, files to delete).

    A re-bake replaces every earlier image holding one of the members by the new one wherever
    it is used (user_remap), so the user's own nodes that show a lightmap keep showing it.
    The files those images owned are returned if the new one does not use them (the caller
    deletes them once all is done)."""
    members = list(members or [object_name])
    path = staged.path(object_name)
    img = bpy.data.images.load(path, check_existing=False)
    img.colorspace_settings.name = _linear_name()
    stored = staged.stored_path(object_name)
    if staged.packing:
        img.pack()
    img.filepath = stored
    img[names.IMAGE_MARKER] = object_name
    if len(members) > 1:
        img[names.PAGE_MARKER] = "\n".join(members)
    img[names.IMAGE_FILE_MARKER] = "" if staged.packing else stored
    img[names.IMAGE_QUANTITY] = staged.options.quantity
    img.use_fake_user = True         # the lightmap outlives a save even without users
    orphans, wanted = [], names.image_name(object_name)
    for old in images_of(members, exclude=img):
        previous = owned_file_of(old, staged.blend)
        if previous is not None and previous != owned_file_of(img, staged.blend):
            orphans.append(previous)
        if old.get(names.IMAGE_MARKER) == object_name:
            wanted = old.name
        old.user_remap(img)
        bpy.data.images.remove(old)
    img.name = wanted
    return img, orphans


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
