"""RadBake's units agree with Cycles: the same lamp over a plane, baked by both.

Cycles' diffuse bake with Direct+Indirect and no Color returns V = E/π (the radiance of a
white Lambertian surface under irradiance E); RadBake's radiosity is B = ρE.  So the test
compares E_radbake = B/ρ with E_cycles = πV texel by texel, on the RadBake UV layer, over
the lit area (texels both baked, E above 20% of the peak).  See addon/export/units.py.
"""
import math
import os
import sys
import time

import bmesh
import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
RHO = 0.5
CYCLES_SAMPLES = 32
TOLERANCE = 0.03


def _plane_scene():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    scene = bpy.context.scene
    scene.render.engine = 'CYCLES'
    scene.cycles.samples = CYCLES_SAMPLES
    scene.cycles.use_denoising = False
    scene.world = harness.black_world()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=5, y_subdivisions=5, size=4.0)
    plane = bpy.context.active_object
    # A Diffuse BSDF (roughness 0 = Lambert): Principled's diffuse is Disney's, whose
    # retro-reflection term is not Lambertian, and this test is about units, not BSDFs.
    mat = bpy.data.materials.new("grey")
    mat.use_nodes = True
    nodes = mat.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (RHO, RHO, RHO, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0
    mat.node_tree.links.new(bsdf.outputs[0], nodes["Material Output"].inputs["Surface"])
    plane.data.materials.append(mat)
    s = scene.radbake
    s.preset, s.tile_size, s.shoot_level, s.target_convergence = "custom", "32", 3, 0.999
    s.preview = False
    return plane


def _lamp(kind, location, **props):
    data = bpy.data.lights.new(kind.lower(), kind)
    for k, v in props.items():
        setattr(data, k, v)
    ob = bpy.data.objects.new(kind.lower(), data)
    ob.location = location
    bpy.context.scene.collection.objects.link(ob)
    return ob


def _cycles_irradiance(plane, shape):
    """Cycles' diffuse bake on the RadBake UV layer, as irradiance πV (NaN where unbaked)."""
    h, w = shape
    img = bpy.data.images.new("cycles_target", w, h, alpha=True, float_buffer=True)
    img.generated_color = (0.0, 0.0, 0.0, 0.0)
    mat = plane.data.materials[0]
    node = mat.node_tree.nodes.new("ShaderNodeTexImage")
    node.image = img
    mat.node_tree.nodes.active = node
    harness.select_only(plane)
    bpy.context.view_layer.objects.active = plane
    t0 = time.monotonic()
    bpy.ops.object.bake(type='DIFFUSE', pass_filter={'DIRECT', 'INDIRECT'}, margin=0,
                        uv_layer="RadBake", use_clear=True)
    print(f"cycles bake {w}x{h}, {CYCLES_SAMPLES} samples: {time.monotonic() - t0:.1f} s")
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    px = px.reshape(h, w, 4)
    return np.where(px[..., 3:4] > 0.5, math.pi * px[..., :3], np.nan)


def _compare(label, plane, per_channel=False, tolerance=TOLERANCE):
    t0 = time.monotonic()
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "radbake")
    print(f"radbake: {time.monotonic() - t0:.1f} s")
    rb = probe.image_array(plane)
    e_rb = rb[..., :3] / RHO
    e_cy = _cycles_irradiance(plane, rb.shape[:2])
    lum_rb, lum_cy = e_rb.mean(axis=2), e_cy.mean(axis=2)
    lit = np.isfinite(lum_cy) & (rb[..., 3] > 0.5) & (lum_cy > 0.2 * np.nanmax(lum_cy))
    ratio = lum_rb[lit].mean() / lum_cy[lit].mean()
    per_texel = np.abs(lum_rb[lit] / lum_cy[lit] - 1.0).mean()
    print(f"UNITS {label}: {lit.sum()} lit texels, mean E radbake {lum_rb[lit].mean():.4f} "
          f"cycles {lum_cy[lit].mean():.4f} W/m², ratio {ratio:.4f}, mean per-texel "
          f"|rel diff| {per_texel:.4f}")
    expect(lit.sum() > 100, "lit area too small")
    expect(abs(ratio - 1.0) < tolerance, f"{label}: radbake/cycles = {ratio:.4f}")
    if per_channel:     # a coloured lamp: each channel on its own
        ratios = [e_rb[..., c][lit].mean() / e_cy[..., c][lit].mean() for c in range(3)]
        print(f"UNITS {label}: R/G/B radbake/cycles " + " ".join(f"{r:.4f}" for r in ratios))
        expect(all(abs(r - 1.0) < tolerance for r in ratios), f"{label}: channels {ratios}")


def test_point_lamp_over_plane():
    plane = _plane_scene()
    _lamp('POINT', (0.3, -0.2, 1.0), energy=100.0, shadow_soft_size=0.0)
    _compare("point lamp", plane)


def test_area_lamp_over_plane():
    plane = _plane_scene()
    lamp = _lamp('AREA', (0.0, 0.0, 1.0), energy=100.0, shape='RECTANGLE', size=0.6,
                 size_y=0.3)
    lamp.rotation_euler = (0.0, 0.0, 0.5)
    _compare("area lamp", plane)


def test_area_lamp_spread_over_plane():
    # Issue 12: Spread 60 degrees narrows the lobe (Cycles' soft-box profile, power kept): the
    # lit area under it is far brighter than the Lambertian lamp's and ends at the cone.
    plane = _plane_scene()
    lamp = _lamp('AREA', (0.0, 0.0, 1.0), energy=100.0, shape='RECTANGLE', size=0.6,
                 size_y=0.3, spread=math.radians(60.0))
    lamp.rotation_euler = (0.0, 0.0, 0.5)
    _compare("area lamp, spread 60", plane, tolerance=0.01)


def test_spot_lamp_over_plane():
    plane = _plane_scene()
    spot = _lamp('SPOT', (-0.2, 0.1, 1.5), energy=200.0, shadow_soft_size=0.0,
                 spot_size=math.radians(70.0), spot_blend=0.3)
    spot.rotation_euler = (math.radians(15.0), 0.0, 0.0)
    _compare("spot lamp", plane)


def test_sun_over_plane():
    plane = _plane_scene()
    sun = _lamp('SUN', (0.0, 0.0, 3.0), energy=3.0, angle=0.0)
    sun.rotation_euler = (math.radians(30.0), 0.0, 0.0)
    _compare("sun", plane)
    # And the closed form, which no Cycles version can move: 3 W/m² at 30° from the plane's
    # normal is E = 3 cos 30° on every texel.
    px = probe.image_array(plane)
    e = px[..., :3][px[..., 3] > 0.5].mean(axis=1) / RHO
    exact = 3.0 * math.cos(math.radians(30.0))
    worst = float(np.max(np.abs(e / exact - 1.0)))
    print(f"UNITS sun closed form: {e.size} texels, E {e.mean():.4f} vs {exact:.4f} W/m², worst {worst:.2e}")
    expect(e.size > 100 and worst < 5e-3, f"sun: E {e.min():.4f}..{e.max():.4f}, closed form {exact:.4f}")


def _black_box(location):
    """A 0.5 m cube of a Diffuse BSDF of colour 0 (it shadows, it bounces nothing), not baked."""
    box_mesh = bpy.data.meshes.new("box")
    bm = bmesh.new()
    bmesh.ops.create_cube(bm, size=0.5)
    bm.to_mesh(box_mesh)
    bm.free()
    black = bpy.data.materials.new("black")
    black.use_nodes = True
    nodes = black.node_tree.nodes
    nodes.remove(nodes["Principled BSDF"])
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    black.node_tree.links.new(bsdf.outputs[0], nodes["Material Output"].inputs["Surface"])
    box_mesh.materials.append(black)
    box = bpy.data.objects.new("box", box_mesh)
    box.location = location
    bpy.context.scene.collection.objects.link(box)
    box.radbake.bake_target = False
    return box


def test_world_colour_lights_like_cycles_sky():
    # No lamp: a blue-grey world of strength 2 over the plane, a black box floating above it.
    # Open ground gets E = π L per channel; under the box the sky is partly hidden (256
    # directions against Cycles' continuous sky: a few % per texel there).
    plane = _plane_scene()
    _black_box((0.1, 0.0, 0.35))
    world = bpy.context.scene.world
    world.use_nodes = True
    bg = next(n for n in world.node_tree.nodes if n.type == 'BACKGROUND')
    bg.inputs["Color"].default_value = (0.3, 0.4, 0.5, 1.0)
    bg.inputs["Strength"].default_value = 2.0
    bpy.context.scene.cycles.samples = 128
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "radbake")
    report = bpy.context.scene.radbake.last_report
    expect("uniform sky" in report and "sky_light on" in report, report)
    rb = probe.image_array(plane)
    e_rb = rb[..., :3] / RHO
    e_cy = _cycles_irradiance(plane, rb.shape[:2])
    covered = np.isfinite(e_cy[..., 0]) & (rb[..., 3] > 0.5)
    exact = math.pi * 2.0 * np.array([0.3, 0.4, 0.5])
    open_ = covered & (e_cy.mean(axis=2) > 0.97 * exact.mean())
    shade = covered & (e_cy.mean(axis=2) < 0.85 * exact.mean())
    r_open = e_rb[open_].mean(axis=0) / e_cy[open_].mean(axis=0)
    r_shade = e_rb[shade].mean() / e_cy[shade].mean()
    per_texel = np.abs(e_rb[shade].mean(axis=1) / e_cy[shade].mean(axis=1) - 1.0).mean()
    print(f"UNITS world sky: open {open_.sum()} texels, R/G/B radbake/cycles "
          f"{' '.join(f'{r:.4f}' for r in r_open)}, radbake/closed form "
          f"{e_rb[open_].mean() / exact.mean():.4f}; under the box {shade.sum()} texels, "
          f"ratio {r_shade:.4f}, mean per-texel |rel diff| {per_texel:.4f}")
    expect(open_.sum() > 1000 and shade.sum() > 300, f"{open_.sum()} open, {shade.sum()} shaded")
    expect(all(abs(r - 1.0) < 0.01 for r in r_open), f"open ground {r_open}")
    expect(abs(r_shade - 1.0) < 0.03, f"under the box {r_shade:.4f}")


def _radius_shadow(label, kind, location, **props):
    """A lamp of radius 0.3 m above a black box floating over the plane: Cycles casts a
    penumbra ~0.4 m wide.  RadBake bakes the lamp's sphere (the radius is 12 texels); its
    shadow (the share of the unshadowed irradiance a texel keeps) must match Cycles' texel by
    texel much better than a point lamp's does.  Returns the unshadowed radbake/cycles ratio
    and whether Cycles' lamp is a true sphere (4.0+) rather than 3.x's facing disc."""
    plane = _plane_scene()
    box = _black_box((0.1, 0.0, 0.55))
    lamp = _lamp(kind, location, shadow_soft_size=0.3, **props)
    # Blender 4.0+: a true sphere.  Soft Falloff (its default, and 3.x's only model) dims the
    # lamp near surfaces like a disc facing the shading point: 2.3% here, not a shadow effect.
    sphere = hasattr(lamp.data, "use_soft_falloff")
    if sphere:
        lamp.data.use_soft_falloff = False
    bpy.context.scene.cycles.samples = 128

    def radbake(radius, occluder):
        lamp.data.shadow_soft_size = radius
        box.hide_render = not occluder
        expect(bpy.ops.radbake.bake() == {'FINISHED'}, f"radbake r={radius}")
        return probe.image_array(plane)[..., :3].mean(axis=2) / RHO

    def cycles(occluder):
        lamp.data.shadow_soft_size = 0.3
        box.hide_render = not occluder
        return _cycles_irradiance(plane, free_rb.shape).mean(axis=2)

    free_rb = radbake(0.3, False)
    soft = radbake(0.3, True)
    report = bpy.context.scene.radbake.last_report
    expect("baked as a sphere" in report, report)
    hard = radbake(0.0, True)
    free_cy, cy = cycles(False), cycles(True)
    covered = np.isfinite(cy) & (probe.image_array(plane)[..., 3] > 0.5)
    lit = covered & (free_cy > 0.2 * np.nanmax(np.where(covered, free_cy, np.nan)))
    v_soft, v_hard, v_cy = soft / free_rb, hard / free_rb, cy / free_cy
    band = lit & ((v_cy < 0.9) | (v_hard < 0.9))
    err_soft = np.abs(v_soft[band] - v_cy[band]).mean()
    err_hard = np.abs(v_hard[band] - v_cy[band]).mean()
    mean_ratio = v_soft[band].mean() / v_cy[band].mean()
    free_ratio = free_rb[lit].mean() / free_cy[lit].mean()
    print(f"UNITS {label} shadow: {band.sum()} texels, kept share radbake "
          f"{v_soft[band].mean():.4f} cycles {v_cy[band].mean():.4f} (ratio {mean_ratio:.4f}); "
          f"mean |diff| sphere {err_soft:.4f}, point {err_hard:.4f}; unshadowed "
          f"radbake/cycles {free_ratio:.4f} ({'sphere' if sphere else 'Cycles 3.x disc'})")
    expect(band.sum() > 500, f"shadow band of {band.sum()} texels")
    expect(abs(mean_ratio - 1.0) < 0.03, f"shadow share ratio {mean_ratio:.4f}")
    expect(err_soft < 0.5 * err_hard, f"sphere {err_soft:.4f} vs point {err_hard:.4f}")
    return free_ratio, sphere


def test_point_radius_casts_the_soft_shadow_cycles_casts():
    free_ratio, sphere = _radius_shadow("sphere lamp", 'POINT', (0.3, -0.2, 1.6), energy=300.0)
    if sphere:
        expect(abs(free_ratio - 1.0) < 0.01, f"unshadowed sphere {free_ratio:.4f}")


def test_spot_radius_casts_the_soft_shadow_cycles_casts():
    # Issue 12: a spot's radius is its sphere too, its light masked by the cone as Cycles
    # masks it (by the direction from the sampled light point).  The cone (100 degrees,
    # blend 0.2) covers the box's shadow and its edge falls on the plane.
    free_ratio, sphere = _radius_shadow("spot sphere", 'SPOT', (0.3, -0.2, 1.6), energy=600.0,
                                        spot_size=math.radians(100.0), spot_blend=0.2)
    # 3.x's facing disc reads (1 + r²/d²)⁻¹ of the sphere (2.3% here), as for point lamps.
    expect(abs(free_ratio - 1.0) < (0.01 if sphere else 0.03), f"unshadowed spot sphere {free_ratio:.4f}")


def _has_45_light_controls():
    """Exposure, Temperature and Normalize came with Blender 4.5 (4.3 lacks them); before,
    the add-on has nothing to read and Cycles nothing to apply (checked, so a version that
    gains them is tested, not skipped)."""
    probe_lamp = bpy.data.lights.new("probe", 'POINT')
    have = all(hasattr(probe_lamp, n) for n in ("exposure", "use_temperature", "normalize"))
    bpy.data.lights.remove(probe_lamp)
    if not have:
        print(f"UNITS Blender {bpy.app.version_string}: no exposure/temperature/normalize")
    return have


def test_exposure_and_temperature_of_a_spot():
    # Exposure -1.5 stops (power × 2^-1.5) and a 3200 K tint: a warm, dimmer spot.
    plane = _plane_scene()
    if not _has_45_light_controls():
        return
    spot = _lamp('SPOT', (-0.2, 0.1, 1.5), energy=400.0, shadow_soft_size=0.0,
                 spot_size=math.radians(70.0), spot_blend=0.3, exposure=-1.5,
                 use_temperature=True, temperature=3200.0)
    tint = tuple(spot.data.temperature_color)
    expect(tint[0] > 1.5 * tint[2], f"3200 K is not warm: {tint}")
    _compare("spot, exposure -1.5, 3200 K", plane, per_channel=True, tolerance=0.01)


def test_area_lamp_not_normalized():
    # Normalize off: the 0.18 m² lamp shines its power as if it were 1 m² (5.5x dimmer).
    plane = _plane_scene()
    if not _has_45_light_controls():
        return
    lamp = _lamp('AREA', (0.0, 0.0, 1.0), energy=300.0, shape='RECTANGLE', size=0.6,
                 size_y=0.3, normalize=False, exposure=0.5)
    lamp.rotation_euler = (0.0, 0.0, 0.5)
    _compare("area lamp, normalize off, exposure 0.5", plane, tolerance=0.01)


def test_point_sphere_not_normalized():
    # A sphere lamp of radius 0.1 m with Normalize off shines 4π r² of its normalised power.
    # Above the plane a uniform sphere lights it exactly as a point at its centre does.
    plane = _plane_scene()
    if not _has_45_light_controls():
        return
    _lamp('POINT', (0.3, -0.2, 1.0), energy=3000.0, shadow_soft_size=0.1, normalize=False)
    _compare("point sphere r 0.1, normalize off", plane, tolerance=0.01)


if __name__ == "__main__":
    harness.run(globals())
