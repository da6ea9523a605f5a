"""Blender light units -> RadBake radiometric units (W/sr, W/m²).  bpy-free.

This file is the one place where Blender's numbers become RadBake's numbers, so that a bake
agrees with Cycles for the same scene.  RadBake works in exitance (radiosity B and emission E,
W/m², Lambertian) and intensity (W/sr).  The relations below were derived from Cycles'
light evaluation and then measured with Cycles' diffuse bake (tests/blender/test_units_cycles.py
re-checks them on every run):

Cycles' diffuse bake with only Direct+Indirect (no Color) returns the outgoing radiance of a
white Lambertian surface: V = (1/π) ∫ L_i cos θ dω = E_irr / π, with E_irr the irradiance
(W/m²).  RadBake's radiosity of a receiver with reflectance ρ is B = ρ·E_irr, so
    E_irr = π·V      and      B = ρ·π·V.

Point and spot lamp, power P [W] (Blender's "Power"):
    Cycles models the point as a sphere of radius r with radiance P / (4 π² r²); its intensity
    is radiance × projected area π r² = P / (4π).  Measured: P = 1000 W at 1 m gave
    V = 25.32 against P / (4 π²) = 25.33.  => intensity I = P / (4π) W/sr (a spot has the
    same on-axis intensity; its cone masks, and up to Blender 3.6 Cycles also scales it
    by the cosine to the axis, 4.x no longer: spot_cosine_falloff).
Area lamp, power P [W], area A [m²] (object scale included):
    Cycles evaluates radiance L = P / (4 A) (eval_fac = 0.25 / area), so the Lambertian
    exitance is M = π L = π P / (4 A) — the lamp radiates π/4·P in total, not P.
    Measured: 1000 W, 0.1 m square at 1 m gave V = 79.27 against P / (4π) = 79.58
    (the 0.4 % is the finite lamp size).  => emission = π P / (4 A) W/m².
    Blender 4.0 and later: radiance L = P / (π A), the lamp radiates P (its versioning
    multiplies the Power of older files by π/4 to keep their renders): emission = P / A.
    Measured on Debian's Blender 4.3 (test_units_cycles.py): the 3.x formula read
    0.7853 = π/4 of Cycles 4.3.
Exposure E (Blender 4.5+, every lamp): Cycles multiplies the power by 2^E.
Normalize off (Blender 4.5+): Cycles divides the power by the lamp's area only when Normalize
    is on.  Area lamp: emission = P (as if A = 1 m²) in place of P / A.  Point and spot lamp of
    radius r > 0 (a sphere): the intensity is 4π r² (the sphere's area) times the normalised
    one (r = 0: no area, no change).  Measured on Blender 5.2 (test_units_cycles.py): r = 0.1
    read 0.1249 of the normalised lamp, against 4π r² = 0.1257.
Sun, strength S [W/m²]:
    Cycles' sun strength is the irradiance on a surface facing it.  => irradiance = S W/m².
Emission shader / Principled emission, colour C, strength S:
    the emission closure returns radiance S·C (W/m²/sr) for every direction of the front
    hemisphere.  Measured: S = 100, 0.1 m square at 1 m gave V = 0.3170 against
    S·A / π = 0.3183.  => exitance = π S C W/m².
Radiosity written to images: B (W/m²).  To display it as Cycles would render the surface,
    use radiance B / π (the preview material's emission strength is 1/π for this reason).
"""
import math

WATTS_PER_LUMEN = 1.0 / 683.0   # paper eq. 12; only used for stating photometric values


def point_intensity(power_w, color=(1.0, 1.0, 1.0)):
    """Point/spot lamp power P (W) -> radiant intensity (W/sr) per channel: I = P / (4π)."""
    k = power_w / (4.0 * math.pi)
    return tuple(k * c for c in color)


def exposure_gain(exposure):
    """Blender 4.5+ lamp Exposure (stops) -> power factor 2^exposure."""
    return 2.0 ** float(exposure)


def unnormalized_sphere_factor(normalize, radius):
    """Point/spot power factor for Normalize off: 4π r² (the sphere's area is not divided out)."""
    return 1.0 if normalize or radius <= 0.0 else 4.0 * math.pi * radius * radius


def area_exitance(power_w, area_m2, color=(1.0, 1.0, 1.0), blender=(3, 4, 0)):
    """Area lamp power P (W) over its world area A (m²) -> Lambertian exitance: π P / (4 A)
    before Blender 4.0, P / A from 4.0 on (blender: bpy.app.version)."""
    if area_m2 <= 0.0:
        return (0.0, 0.0, 0.0)
    k = (power_w if tuple(blender) >= (4, 0, 0) else math.pi * power_w / 4.0) / area_m2
    return tuple(k * c for c in color)


def spot_cosine_falloff(blender):
    """Whether Cycles scales a spot by the cosine to its axis (Blender before 4.0)."""
    return tuple(blender) < (4, 0, 0)


def sun_irradiance(strength, color=(1.0, 1.0, 1.0)):
    """Sun strength (W/m², Cycles) -> irradiance on a surface facing the sun (W/m²)."""
    return tuple(strength * c for c in color)


def emission_exitance(strength, color=(1.0, 1.0, 1.0)):
    """Emission strength S and colour C (radiance S·C) -> Lambertian exitance π S C (W/m²)."""
    k = math.pi * strength
    return tuple(k * c for c in color)


def cycles_diffuse_to_irradiance(value):
    """Cycles diffuse bake value (Direct+Indirect, no Color) -> irradiance E = π V (W/m²)."""
    return math.pi * value


def radiosity_to_radiance(b):
    """Lambertian exitance B (W/m²) -> radiance B / π (W/m²/sr), what a renderer shows."""
    return b / math.pi
