"""The lux view inside Blender (issue 15, importer/lux_preview.py): each baked object's lux
image holds the illuminance at its lightmap texels (black surfaces included), the preview's
Color Ramp maps lux to the lux view's bands exactly, Lit / Lux switches what the preview
shows, new steps re-colour without a bake, and Clear Bake removes all of it."""
import math
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

radbake = harness.addon()
from radbake import lux_view  # noqa: E402
from radbake.export.texture_math import srgb_to_linear  # noqa: E402
from radbake.importer import illuminance, lux_preview, names  # noqa: E402

RHO = 0.8


def _scene():
    scene = harness.empty_dark_scene()
    bpy.ops.mesh.primitive_grid_add(x_subdivisions=5, y_subdivisions=5, size=4.0)
    ob = bpy.context.active_object
    ob.name = "plane"
    mat = bpy.data.materials.new("plane")
    mat.use_nodes = True
    _set_rho(mat, RHO)
    ob.data.materials.append(mat)
    lamp = bpy.data.lights.new("lamp", 'POINT')
    lamp.energy, lamp.shadow_soft_size = 1000.0, 0.0
    lob = bpy.data.objects.new("lamp", lamp)
    lob.location = (0.3, -0.2, 2.0)
    scene.collection.objects.link(lob)
    s = scene.radbake
    s.preset, s.tile_size, s.target_convergence = "custom", "16", 0.99
    tmp = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
    os.makedirs(tmp, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tmp, "lux_preview.blend"))
    return scene, mat


def _set_rho(mat, rho):
    mat.node_tree.nodes["Principled BSDF"].inputs["Base Color"].default_value = (rho, rho, rho, 1.0)


def _nodes(mat):
    return {k: mat.node_tree.nodes.get(names.NODE_PREFIX + k) for k in ("Image", "Emission", "LuxRamp", "LuxAdd")}


def _feeds_emission(mat):
    emit = _nodes(mat)["Emission"]
    return [l.from_node.name for l in mat.node_tree.links if l.to_node == emit and l.to_socket.name == "Color"]


def test_lux_images_ramp_and_switch():
    scene, mat = _scene()
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    img = lux_preview.find_image("plane")
    expect(img is not None and img.packed_file is not None, "no packed lux image")
    lux = harness.pixels(img)
    lit = harness.pixels(next(i for i in bpy.data.images if i.get(names.IMAGE_MARKER) == "plane"))
    expect(lit.shape == lux.shape, f"sizes {lit.shape} {lux.shape}")
    cov = lit[..., 3] > 0
    expect(np.array_equal(cov, lux[..., 3] > 0), "coverage differs from the lightmap's")
    # Lux = 683 x luminance of the irradiance, and the irradiance is B / rho.
    want = illuminance.lux(lit[cov][:, :3] / RHO)
    rel = np.abs(lux[cov][:, 0] / want - 1.0)
    print(f"LUXPREVIEW lux image vs 683 Y(B) / rho, largest difference {rel.max():.2e}; "
          f"{want.min():.0f}..{want.max():.0f} lx")
    expect(rel.max() < 1e-3, f"lux image off by {rel.max()}")
    # Black: the same lux (illuminance does not depend on reflectance); the re-bake replaces
    # the lux image, whose users (the preview's node) follow.
    _set_rho(mat, 0.0)
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake black")
    black = lux_preview.find_image("plane")
    d = np.abs(harness.pixels(black)[cov][:, 0] / lux[cov][:, 0] - 1.0)
    print(f"LUXPREVIEW black vs white plane: largest difference {d.max():.2e} over {cov.sum()} texels")
    expect(d.max() < 1e-3, f"black plane's lux differs from white's by {d.max()}")
    expect(sum(i.get(lux_preview.LUX_MARKER) == "plane" for i in bpy.data.images) == 1, "old lux image kept")
    expect(mat.node_tree.nodes[names.NODE_PREFIX + "LuxImage"].image == black, "node shows the old lux image")
    n = _nodes(mat)
    expect(all(n.values()), f"lux nodes missing: {n}")
    expect(_feeds_emission(mat) == [names.NODE_PREFIX + "Image"], f"Lit preview fed by {_feeds_emission(mat)}")
    scene.radbake.preview_view = 'LUX'
    expect(_feeds_emission(mat) == [names.NODE_PREFIX + "LuxRamp"], f"Lux preview fed by {_feeds_emission(mat)}")
    expect(abs(n["Emission"].inputs["Strength"].default_value - 1.0) < 1e-6, "Lux strength")
    _check_ramp(mat, lux_view.DEFAULT_STEPS)
    scene.radbake.lux_steps = "0,2000,5000,10000,12000,15000,20000"      # re-coloured at once
    _check_ramp(mat, lux_view.parse_steps(scene.radbake.lux_steps))
    legend = bpy.data.images.get(lux_preview.LEGEND)
    expect(legend is not None and tuple(legend.size)[::-1] ==
           lux_view.legend(lux_view.parse_steps(scene.radbake.lux_steps)).shape[:2], "legend image")
    scene.radbake.lux_scale = 'LOG'
    cr = n["LuxRamp"].color_ramp
    expect(cr.interpolation == 'LINEAR' and len(cr.elements) == lux_view.RAMP_LOG_STOPS + 1, "log ramp")
    scene.radbake.preview_view = 'LIT'
    expect(_feeds_emission(mat) == [names.NODE_PREFIX + "Image"], "back to Lit")
    expect(abs(n["Emission"].inputs["Strength"].default_value - 1.0 / math.pi) < 1e-6, "Lit strength 1/pi")
    bpy.ops.radbake.clear()
    left = [i.name for i in bpy.data.images if i.get(lux_preview.LUX_MARKER) is not None
            or i.get(lux_preview.LEGEND_MARKER) is not None]
    expect(not left, f"left after Clear: {left}")
    expect(mat.node_tree.nodes.get(names.NODE_PREFIX + "LuxRamp") is None, "lux nodes left after Clear")


def _check_ramp(mat, steps):
    """The ramp at f(E) of a value inside every band is that band's colour (linear)."""
    n = _nodes(mat)
    c = n["LuxAdd"].inputs[1].default_value
    cr = n["LuxRamp"].color_ramp
    expect(cr.interpolation == 'CONSTANT' and len(cr.elements) == len(steps), f"{len(cr.elements)} stops")
    inside = [0.5 * (a + b) for a, b in zip(steps, steps[1:])] + [2.0 * steps[-1]]
    colours = lux_view.palette(steps)
    for band, e in enumerate(inside):
        got = np.array(cr.evaluate(float(lux_view.ramp_factor(e, c)))[:3])
        want = srgb_to_linear(colours[band] / 255.0)
        expect(np.abs(got - want).max() < 2e-3, f"{e} lx: ramp {got}, band {band} colour {want}")


harness.run(globals())
