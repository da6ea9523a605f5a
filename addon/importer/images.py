"""Float images "RadBake_<object>": create or reuse, fill, save as EXR or pack."""
import os

import bpy
import numpy as np

from . import names


def find_image(object_name):
    for img in bpy.data.images:
        if img.get(names.IMAGE_MARKER) == object_name:
            return img
    return None


def write_image(object_name, rgba):
    """Put (H,W,4) float32 radiosity into the object's image (re-bakes reuse the image)."""
    h, w = rgba.shape[:2]
    img = find_image(object_name)
    if img is not None and (img.source != 'GENERATED' or tuple(img.size) != (w, h)):
        # Reuse the datablock (users' nodes keep pointing at it) but start from a blank
        # float buffer of the new size.
        img.source = 'GENERATED'
        img.use_generated_float = True
        img.generated_width, img.generated_height = w, h
        if img.packed_file is not None:
            img.unpack(method='REMOVE')
        img.filepath = ""
    if img is None:
        img = bpy.data.images.new(names.image_name(object_name), w, h, alpha=True,
                                  float_buffer=True)
        img[names.IMAGE_MARKER] = object_name
    img.colorspace_settings.name = _linear_name()
    img.pixels.foreach_set(np.ascontiguousarray(rgba, dtype=np.float32).ravel())
    img.update()
    return img


def store_image(img, object_name):
    """Save the image as EXR in //radbake/ (or pack it when the .blend was never saved).

    Returns the path written, or '' when packed.
    """
    img.file_format = 'OPEN_EXR'
    if not bpy.data.filepath:
        img.pack()
        return ""
    folder = bpy.path.abspath("//" + names.IMAGE_DIR)
    os.makedirs(folder, exist_ok=True)
    path = os.path.join(folder, names.image_file_name(object_name))
    img.filepath_raw = path
    img.save()
    img.filepath = "//" + names.IMAGE_DIR + "/" + names.image_file_name(object_name)
    img.source = 'FILE'
    img[names.IMAGE_FILE_MARKER] = path
    return path


def _linear_name():
    # Blender 4.x renamed the "Linear" colour space to "Linear Rec.709".
    items = bpy.types.ColorManagedInputColorspaceSettings.bl_rna.properties['name'].enum_items
    for candidate in ("Linear Rec.709", "Linear"):
        if candidate in items:
            return candidate
    return "Linear"
