// Solver settings. Defaults are the paper's (tile 2^5 = 32, shooting from mip level 3).
#pragma once

#include <string>

namespace rb {

enum class Units { Radiometric, Photometric };
enum class FormFactor { Polygon, Disc };
enum class Switch { Auto, Off, On };  // Auto: the effect planner decides (core/planner.cpp)

struct Settings {
    int tile_size = 32;             // texels per triangle tile edge, power of two (paper: 2^n)
    int shoot_level = 3;            // mip level shot from (substructuring), 2^k x 2^k texels
    int max_page_size = 4096;       // atlas page edge limit (2^m)
    int max_iterations = 1000;      // shooter triangles (an iteration shoots all its elements)
    double target_convergence = 0.99;  // fraction of emitted power no longer unshot
    // At the target, each shooter cluster's own estimate of the error still to come
    // (core/region_error.h) must be within k_region_allowance x (1 - target) too, or the
    // target is raised: where a region holds little of the power (a sun-lit house's
    // interior, under 1% of it), the shot fraction says nothing about it. Under 2 000
    // triangles the clusters are built for this check alone.
    bool region_check = true;
    double time_limit_s = 0.0;         // <= 0: none
    int visibility_resolution = 512;   // hemisphere depth map edge (texels)
    double depth_tolerance = 1e-3;     // visibility depth tolerance, fraction of depth range
    bool neighbour_check = true;       // paper Fig. 3: compare the 8 neighbouring texels too
    bool ambient = false;              // add the ambient term (eqs. 4-6) to displayed output (assumes a closed scene)
    Units units = Units::Radiometric;  // photometric: lm/m², no 1/683 (eq. 12)
    // Texel density (the paper's stated future work: one tile size for every triangle over-
    // and under-samples): > 0 sizes each triangle's tile from its longest edge, in texels per
    // metre, as a power of two within [min_tile_size, max_tile_size]; 0 = uniform tile_size.
    double texels_per_metre = 0.0;
    int min_tile_size = 8;
    int max_tile_size = 128;  // also the memory budget per triangle for the two options here
    // Paper 3.3: with normal maps the radiosity texture should match the normal map's
    // resolution, or the lighting will not overlay the texture. When set, triangles of
    // normal-mapped meshes get tiles with as many texels as the map spends on them.
    bool match_normal_maps = false;
    // Adaptive subdivision at shadow boundaries (paper 4): up to this many refinement levels
    // (0 = off); a triangle is refined when b_l <= n_v/n_r <= b_u from a shooter's view.
    // On by default: found only where direct light casts a shadow edge across a triangle,
    // it costs 1.03-1.2x the solve (demo room, box-grid room at 10 k and 50 k triangles)
    // and takes the box-grid room from 2.6% to 1.6% RMS (README, Accuracy).
    int subdivision_levels = 1;
    double subdivision_lower = 0.05;  // b_l: below, the triangle is (nearly) all in shadow
    double subdivision_upper = 0.95;  // b_u: above, the shadow boundary on it is short
    // Which shooters look for shadow boundaries: those of direct light (lamps, the sun, area
    // lights: before the atlas is made), or also every reflecting triangle before its first
    // shot, as in the paper. Reflected light casts soft shadows the element grid already resolves, yet
    // from a reflector's view most triangles near any object are partly hidden: in the demo
    // room 199 of 242 triangles were refined that way (20 from the direct light alone) and
    // the solve took 3.6x as long (gpu/subdivision.h).
    bool subdivision_reflected = false;
    // Refinement doubles a triangle's whole tile per level, so at a texel density a 10 m facade
    // crossed by one shadow edge gained 4x its texels: the street at 32 texels/m, Balanced,
    // 4.3 M -> 12.1 M elements, mostly for the edges where the bus body cuts into its sphere
    // lamps. With a cap, a triangle is refined only while its refined tile stays within it
    // (0: no cap). Fixed tiles never reach the Balanced preset's 64 (32, refined once).
    int refine_max_tile = 0;
    int dilation_passes = 2;           // paper 3.1: two ping-pong passes, display texels only
    // Element-to-receiver form factors. Polygon (default): the exact point-to-polygon form
    // factor (Lambert's contour integral) from each receiver to the shooter block's own
    // surface, its texel square clipped to the triangle: one shot in a closed cube delivers
    // 100.000% of its power at tile 8-16 (99.999% at 32), so high reflectances have no per-
    // shot loss to multiply by 1/(1-rho). Disc: the paper's eq. 2 beyond 8 block areas
    // (polygon inside), 99.65-99.84% per shot; measured no faster on llvmpipe.
    FormFactor form_factor = FormFactor::Polygon;
    // Weight w of the disc term in eq. 2's denominator, A cosθi cosθj / (πd² + w·A), where
    // eq. 2 is used (Disc: beyond 8 block areas; Polygon: beyond 100 block sizes). w = 1 is the paper's (never gains energy); w = 0 the point
    // kernel, which gains 0.2% per shot in a closed cube.
    double disc_weight = 1.0;
    // Scale every element shot so the receivers take exactly the cosine-weighted, front-
    // facing covered part of the shooter's hemisphere in its visibility map: energy
    // conservation per shot. Without it a shot gains or loses a few tenths of a per cent
    // (receivers straddling the shooter's plane, the neighbour check at silhouettes, the
    // block centre's view), and reflectance multiplies that by up to 1/(1-rho): rho 0.99 room
    // with a hanging panel, tile 16: +18% mean without, +1.5% with. In scenes of ordinary
    // reflectance its own error (one view for a whole block) is the larger one: demo room
    // energy balance 0.9963 with it, 0.9999 without. Auto: on when the area-weighted mean
    // reflectance is at least 0.85 (the planner's "shot_normalisation", planner.cpp).
    Switch normalize_shots = Switch::Auto;
    // Shooter clusters (issue 10, atlas/clusters.h): nearly coplanar triangles in one cell of
    // a grid with `cluster_cells` cells along the scene's longest extent shoot as one
    // (normalised) element once their power is spread over many triangles, so the shots to
    // a given error follow the cluster count, not the triangle count. Auto: on from
    // k_cluster_triangles triangles (planner.cpp); small scenes keep per-triangle shots.
    Switch shooter_clusters = Switch::Auto;
    int cluster_cells = 8;
    // Clusters near what they light are split into half-size cells up to this many times
    // (atlas/cluster_probe.h): a cluster shot is one disc from one point, right only a few
    // radii away. 0 (default) keeps the grid's clusters: receivers near a large cluster get
    // its light as if from its centre (a house's ceiling lit through windows by the ground:
    // +10.5% at 51 k triangles against Cycles; 3 splits: +2.6%), but 3 splits cost ~10x the
    // shots (bench_open.py: 18 s -> 404 s to 99.9% there), so only the "high" preset asks.
    int cluster_splits = 0;
    // Emissive triangles shoot direct light, whose penumbrae are only as soft as the shooter
    // is finely split: each area light (an emissive mesh whose emitting area is at most a
    // tenth of the scene's) shoots from about this many blocks over its emitting area (never
    // coarser than shoot_level unless emitter_blocks_cap; 0 = like every triangle). A 1 m² quad
    // lamp of two triangles otherwise shoots from two points: the box-grid room's floor was
    // 19% RMS from the reference with 2 blocks, 7% with 64 (tests/bench/bench_scaling.py).
    int emitter_blocks = 64;
    // emitter_blocks also caps an area light's blocks where its usual ones are more: a lamp
    // of many triangles on the usual tiles (the add-on's 24-triangle disc lamp at 16-texel
    // tiles, shoot level 2: 10 blocks each) shoots ~emitter_blocks instead of ~4x as many.
    // A uniform emitter's block is exact near it at any size (its polygon form factor); what
    // fewer blocks lose is penumbra smoothness: the street's lamp post casts a streakier
    // soft shadow from 72 blocks than from 240. The "fast" preset's (its street bake at 32
    // texels/m: 240 + 1 280 lamp shots -> 72 + 320).
    bool emitter_blocks_cap = false;
    // Re-shots one mip level coarser (issue 10): a triangle's first shot carries the light it
    // received straight from the emitters, with its sharp structure (the patch under a lamp,
    // shadow edges), from the usual blocks; what it gathers after that is reflected light,
    // smooth across the triangle, and shoots from blocks of twice the edge (a quarter of the
    // maps and gathers) as long as it holds no more than its first shot did. Cornell room
    // (bench_accuracy.py), 256-texel maps, ambient, 97%: 994 -> 566 block shots, 2.46 s ->
    // 1.38 s, RMS 1.65% -> 1.77% against the 10x10 CPU reference. Emissive triangles and
    // tiles already shot as one block are unchanged.
    bool coarse_reshots = true;
    // Shot cache (issue 10, gpu/shot_cache.h): a shooter block's form factors to every
    // element (visibility included) are fixed by the geometry, so its first shot stores them
    // and its later shots replay them: one pass over the elements instead of a map and a
    // gather, and re-shots keep the first shot's blocks (coarse_reshots is not needed for
    // them). On when the rows of every block fit this many MiB (planner: "shot_cache");
    // 0 = off. Small scenes only: the rows grow with blocks x elements.
    int shot_cache_mb = 256;
    // Adaptive substructuring (issue 10, gpu/shooters.h): the 2x2 sibling blocks of a
    // reflecting triangle's shot whose unshot radiosities all lie within this fraction of
    // their mean shoot as their parent block (a quarter of the maps and gathers); 0 = off.
    // Emissive triangles keep their blocks (those are for penumbrae). Cornell room
    // (bench_accuracy.py, 256-texel maps, 98%): 0.1: 426 -> 353 block shots, RMS 1.66% -> 1.71%;
    // 0.2: 311, 1.94%; 0.5: 201, 2.51%.
    double merge_tolerance = 0.1;
    // Visibility map edge for shots of reflected light (0: half of visibility_resolution, at
    // least 64) from triangles. Direct light - lamps, suns, emissive triangles - has the sharp
    // shadows the map resolution is for; reflected light comes from large, dim, many shooters
    // whose shadows are soft. Cluster shots keep the full map (engine.h, ElementShot). Cornell room, 256-texel maps: reflected shots at 128 texels cost
    // 0.49 -> 0.39 s of map time for RMS 1.70% -> 1.71%.
    int reflected_resolution = 0;
    int reflected_map_resolution() const;  // the edge in use
    // Receiver hierarchy (issue 10, atlas/coarse_receivers.h): reflected-light shots gather
    // once per 2^receiver_level x 2^receiver_level texel block of each tile and the block's
    // texels share that value, except near the shooter; direct light stays per texel.
    // Auto: on where shooter clusters are (planner.cpp).
    Switch receiver_hierarchy = Switch::Auto;
    // Batched selection (gpu/selection_batch.h): one reduction picks up to 16 shooters (within
    // 1/4 of the best's unshot power), which shoot before the next. Auto: with shooter clusters
    // (whole-cluster shots), and for triangles from 2^20 elements, where each reduction is a
    // pass over millions of elements (the street at 32 texels/m: 0.1 s of each ~0.6 s shot).
    Switch batched_selection = Switch::Auto;
    int receiver_level = 1;
    // The blocks' world size follows the texel density, not the tile's texel count
    // (atlas/receiver_levels.h): where a triangle's texels are at least twice as fine as its
    // mesh's nominal texel (small triangles at the smallest tile, tiles rounded up to a power
    // of two) its blocks are one level coarser.
    bool receiver_world_size = true;
    // Memory the bake may use, MiB (core/memory_estimate.h): a bake whose estimated peak is
    // above it is refused before anything is allocated, and refinement at shadow boundaries
    // stops short of it. 0: what the machine has available when the bake starts (Linux
    // MemAvailable; the driver's free device memory for the GPU's buffers where it says).
    int memory_limit_mb = 0;

    void validate() const;  // throws InputError naming the field
};

}  // namespace rb
