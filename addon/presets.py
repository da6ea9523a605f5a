"""Quality presets -> solver settings.  bpy-free.

Tile size and shoot level follow the paper (32×32 tiles, shooting from mip level 3 for its
box, bus and museum scenes); "fast" halves the tile and shoots from 4×4 elements per
triangle too, for previews and tests on software OpenGL.
"""

PRESETS = {
    # Every preset's target is checked region by region (Settings.region_check): a sun-lit
    # house's interior, under 1% of the power, was 12% / 21% dark at Balanced's 98% (floor /
    # ceiling); the check raised the target to 99.97% and it read within 2%, 3.8 s instead
    # of 1.7 s at 11 k triangles.
    # "fast" is for previews: no refinement at shadow boundaries, and at a texel density
    # (automatic above its budget, or typed) small triangles may go down to 4-texel tiles
    # (3 elements, not 8-texel tiles' 21): the 52 k-triangle room, at the 8-texel floor
    # 1.09 M elements and 121 s to 90%, bakes 211 k elements in 99 s, its images as far from
    # Balanced's as before (boxes ~7% darker at 90%, the room 1%). "balanced" and "high" refine
    # one level where direct light casts a shadow edge across a triangle (paper 4; the core's
    # default, Settings.subdivision_levels).
    # The iteration caps are a backstop, not the stop: the 52 k-triangle room needs ~900
    # iterations to Fast's 90% and 2 850 to Balanced's 98% (its 490 shooter clusters shoot
    # several times each); Fast's former 400 stopped it at 52% shot, 65% estimated error.
    # "fast" also shoots area lamps from their 64-block budget where their usual blocks are
    # more (Settings.emitter_blocks_cap: the street at 32 texels/m, its disc lamp 240 -> 72
    # shots, the bus's four sphere lamps 1 280 -> 320; soft shadows of thin occluders streakier).
    "fast":     dict(tile_size=16, shoot_level=2, target_convergence=0.90, max_iterations=5000,
                     subdivision_levels=0, min_tile_size=4, emitter_blocks_cap=True),
    # "balanced" refines a triangle only while its tile stays within 64 texels (Settings.
    # refine_max_tile): every fixed 32-texel tile as before; at a texel density the big
    # triangles' tiles, already finer than that, stay (the street at 32 texels/m: 12.1 M -> 4.33 M
    # elements, 499 -> 175 s to 98%).
    "balanced": dict(tile_size=32, shoot_level=3, target_convergence=0.98, max_iterations=20000,
                     refine_max_tile=64),
    # "high" also splits shooter clusters near what they light (Settings.cluster_splits: ~10x
    # the shots on large scenes, light near big clusters right instead of up to ~10% off).
    "high":     dict(tile_size=64, shoot_level=4, target_convergence=0.995,
                     max_iterations=50000, subdivision_levels=1, cluster_splits=3),
}
DEFAULT = "balanced"

# Elements a preset's bake may have (issue 10). The paper's one tile per triangle gives a
# 50 k-triangle scene 24 M elements at Balanced's 32-texel tiles (3.7 GB, hours on llvmpipe);
# above the budget the bake takes the highest uniform texel density that fits it instead
# (auto_density.py). Scenes within it keep the paper's tiles. Custom: the panel's value.
MAX_ELEMENTS = {"fast": 250_000, "balanced": 1_000_000, "high": 4_000_000}


def max_elements(preset, custom=0):
    """The preset's element budget; custom's own (0 = none)."""
    if preset == "custom":
        return max(int(custom or 0), 0)
    return MAX_ELEMENTS.get(preset, 0)


def solver_settings(preset, tile_size=32, shoot_level=3, target_convergence=0.98,
                    time_limit_s=0.0, max_iterations=0):
    """Keyword arguments for radbake_core.Settings.

    preset 'custom' takes the given values; any other preset fixes tile size, shoot level,
    convergence and iteration cap, and the time limit (0 = none) always applies.
    """
    if preset == "custom":
        s = dict(tile_size=int(tile_size), shoot_level=int(shoot_level),
                 target_convergence=float(target_convergence))
        if max_iterations:
            s["max_iterations"] = int(max_iterations)
    elif preset in PRESETS:
        s = dict(PRESETS[preset])
    else:
        raise ValueError(f"unknown preset {preset!r}; choose one of "
                         f"{', '.join(sorted(PRESETS))} or custom")
    if s["tile_size"] < 2 or s["tile_size"] & (s["tile_size"] - 1):
        raise ValueError(f"tile size must be a power of two ≥ 2, got {s['tile_size']}")
    if not 0 <= s["shoot_level"] <= s["tile_size"].bit_length() - 1:
        raise ValueError(f"shoot level {s['shoot_level']} is beyond the tile's mip levels")
    s["time_limit_s"] = float(time_limit_s) if time_limit_s and time_limit_s > 0 else None
    return s


# Atlas Size (importer/atlas.py): the square lightmap pages' edges, powers of two (any set of
# power-of-two charts whose area fits one packs into it).
ATLAS_EDGES = (512, 1024, 2048, 4096, 8192)
