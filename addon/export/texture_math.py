"""Colour helpers for textures.  bpy-free."""
import numpy as np


def srgb_to_linear(c):
    """IEC 61966-2-1 decoding, the transform Blender's 'sRGB' colour space applies."""
    c = np.asarray(c, dtype=np.float32)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4).astype(np.float32)
