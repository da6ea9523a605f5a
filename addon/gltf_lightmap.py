"""The lightmap as a glTF emissive texture (issue 13), bpy-free: what gltf_export.py writes.

glTF allows only PNG and JPEG textures, and an emissive texture is sRGB-encoded 8-bit colour
times emissiveFactor (at most 1) times KHR_materials_emissive_strength.  So the texture holds
the radiance L (B/π, W/m²/sr: what the surface looks like, lightmap_quantity.py) *scaled*,
not tone-mapped: L / S with S the object's peak radiance channel, sRGB-encoded, and S goes
into the material's emissive factor × strength.  A viewer then emits S · sRGB⁻¹(byte/255) =
L to within half an 8-bit sRGB step (radiance_bound), the same units Blender's Emission
uses (the preview's), whatever exposure the viewer adds on top.
"""
import numpy as np


def srgb_encode(x):
    """IEC 61966-2-1 encoding of linear [0, 1] values (texture_math.srgb_to_linear's inverse)."""
    x = np.clip(np.asarray(x, dtype=np.float64), 0.0, 1.0)
    return np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1.0 / 2.4) - 0.055)


def srgb_decode(s):
    s = np.asarray(s, dtype=np.float64)
    return np.where(s <= 0.04045, s / 12.92, np.power((s + 0.055) / 1.055, 2.4))


def emissive_texture(rgb, factor):
    """((H, W, 3) uint8 sRGB, S): the radiance (lightmap (H, W, 3+) × `factor`, i.e.
    lightmap_quantity.emission_strength) scaled by 1/S, with S its peak channel (1 for a black
    map), so that radiance = S · sRGB⁻¹(byte / 255)."""
    radiance = np.maximum(np.nan_to_num(np.asarray(rgb, dtype=np.float64)[..., :3]), 0.0) * factor
    peak = float(radiance.max(initial=0.0))
    scale = peak if peak > 0.0 else 1.0
    return np.rint(srgb_encode(radiance / scale) * 255.0).astype(np.uint8), scale


def radiance_bound(px, scale):
    """Largest |decoded - true| radiance per channel for 8-bit sRGB bytes `px` at scale S: the
    true value's byte is px, so it lies within half a step of px in the sRGB domain."""
    q = np.asarray(px, dtype=np.float64)
    centre = srgb_decode(q / 255.0)
    up = srgb_decode(np.minimum(q + 0.5, 255.0) / 255.0) - centre
    down = centre - srgb_decode(np.maximum(q - 0.5, 0.0) / 255.0)
    return scale * np.maximum(up, down)
