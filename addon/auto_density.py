"""The texel density a preset's element budget gives a large scene (issue 10), bpy-free.

At Texel Density 0 every triangle gets the preset's tile (the paper's layout): as many
elements for a 5 cm triangle as for a 4 m wall, so a 50 k-triangle scene at Balanced's
32-texel tiles is 24 M elements. Above the preset's budget the bake is the one a user would
get by typing the highest uniform density that fits (the core's fit_texel_density), rounded
down to three digits so that the number the report gives bakes the same images.
"""
import math
from dataclasses import dataclass

from . import presets


@dataclass
class AutoDensity:
    density: float          # texels per metre the bake uses
    tile_elements: int      # what the preset's tiles would have made
    budget: int
    at_floor: bool          # every triangle at the smallest tile, still above the budget

    def report_line(self, preset, tile_size):
        name = "Custom" if preset == "custom" else preset.capitalize()
        floor = ("; every triangle at the smallest tile, still above the budget: fewer triangles "
                 "would bake faster" if self.at_floor else "")
        return (f"texel density {self.density:g} texels/m chosen automatically: {tile_size}-texel "
                f"tiles would make {_count(self.tile_elements)} elements, over the {name} preset's "
                f"budget of {_count(self.budget)}{floor} (set Texel Density to choose it yourself)")


def fit(rb, scene, core_kwargs, preset, custom_budget, texel_density):
    """AutoDensity where the scene's tiles exceed the budget, else None (also when a density
    is set, or for a budget of 0)."""
    budget = presets.max_elements(preset, custom_budget)
    if budget <= 0 or (texel_density or 0.0) > 0.0:
        return None
    kwargs = dict(core_kwargs, max_tile_size=1024)   # as core_settings sets it at a density
    f = rb.fit_texel_density(scene, rb.Settings(**kwargs), budget)
    if f["texels_per_metre"] <= 0.0:
        return None
    return AutoDensity(round_down(f["texels_per_metre"]), int(f["unfitted_elements"]), budget,
                       bool(f["at_floor"]))


def round_down(x, digits=3):
    """x to `digits` significant digits, never above it (the fit's density is the highest
    within the budget)."""
    scale = 10.0 ** (digits - 1 - math.floor(math.log10(x)))
    return math.floor(x * scale) / scale


def _count(n):
    if n >= 1e9:
        return f"{n / 1e9:.3g} G"
    return f"{n / 1e6:.3g} M" if n >= 1e6 else f"{n / 1e3:.3g} k" if n >= 1e4 else str(n)
