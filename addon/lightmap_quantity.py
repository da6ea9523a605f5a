"""What a lightmap stores (issue 13: engine-ready output), bpy-free.

- RADIOSITY: B, W/m² (lm/m² photometric): the solver's own quantity. Shown directly, as
  Workbench, glTF viewers and engines do, it is π times too bright (radiance is B/π).
- RADIANCE: B/π, W/m²/sr: what the surface looks like, its colour baked in; right when shown
  directly (an unlit material, an emissive texture).
- LIGHT: E/π, the irradiance over π: the radiance a white Lambertian surface would have there.
  Multiplied by the material's base colour it gives the surface's radiance (B = ρE), at the
  base colour's own resolution: the "lightmap × albedo" of engines (Unity, Godot, Unreal).

Calculation surfaces always store their irradiance E (what they measure), whatever is chosen.
"""
import math

RADIOSITY, RADIANCE, LIGHT = "RADIOSITY", "RADIANCE", "LIGHT"
ITEMS = (
    (RADIOSITY, "Radiosity (W/m²)", "B, the light leaving the surface, as the solver computes it; "
                                    "shown directly it is π× too bright"),
    (RADIANCE, "Radiance (B/π)", "What the surface looks like, its colour baked in: right when the "
                                 "texture is shown directly (unlit or emissive materials)"),
    (LIGHT, "Light for × Base Color (E/π)", "The light arriving, E/π: multiplied by the material's "
                                            "base colour it gives the surface's radiance (engines' "
                                            "lightmap × albedo)"),
)
CLI_NAMES = {"radiosity": RADIOSITY, "radiance": RADIANCE, "light": LIGHT}


def check(quantity):
    if quantity not in (RADIOSITY, RADIANCE, LIGHT):
        raise ValueError(f"unknown lightmap quantity {quantity!r}; choose one of "
                         f"{', '.join(q for q, _, _ in ITEMS)}")
    return quantity


def uses_irradiance(quantity):
    """Whether the image is made from the solver's irradiance (else its radiosity)."""
    return quantity == LIGHT


def scale(quantity):
    """Factor from the sampled quantity (radiosity or irradiance) to the stored one."""
    return 1.0 if quantity == RADIOSITY else 1.0 / math.pi


def emission_strength(quantity):
    """The factor from a texel of this quantity to the radiance it shows (radiance B/π of B):
    the preview's Emission strength and the glTF emissive texture's scale (gltf_lightmap.py).
    LIGHT (E/π) holds no base colour, and glTF cannot multiply an emissive texture by the base
    colour texture: it is exported as is, the radiance a white surface would have."""
    return 1.0 / math.pi if quantity == RADIOSITY else 1.0


def metadata(quantity, photometric):
    """(radbake:quantity, radbake:units) header attributes of the EXR."""
    flux = "lm" if photometric else "W"
    if quantity == RADIOSITY:
        return "radiosity (exitance)", f"{flux}/m2"
    if quantity == RADIANCE:
        return "radiance (radiosity / pi)", f"{flux}/m2/sr"
    return "irradiance / pi (times base colour: radiance)", f"{flux}/m2/sr"
