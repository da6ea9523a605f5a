"""Every sample scene bakes at the fast preset; lit parts come out brighter than shadowed ones."""
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()


def _bake(name):
    harness.open_sample(name)
    bpy.context.scene.radbake.preset = "fast"
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, f"{name}: bake did not finish")
    print(bpy.context.scene.radbake.last_report)
    for ob in bpy.context.view_layer.objects:
        if ob.type != 'MESH':
            continue
        expect("RadBake" in ob.data.uv_layers, f"{ob.name}: no RadBake UV layer")
        px = probe.image_array(ob)
        expect(np.all(np.isfinite(px)) and px[..., :3].min() >= 0.0, f"{ob.name}: bad values")
    return {ob.name: ob for ob in bpy.context.view_layer.objects}


def _mean(ob):
    return float(probe.luminance(probe.polygon_values(ob)).mean())


def test_cornell_box():
    obs = _bake("cornell_box.blend")
    expect(_mean(obs["floor"]) > _mean(obs["ceiling"]) > 0.0, "floor lit more than ceiling")
    red, green = probe.polygon_values(obs["left wall"])[0], probe.polygon_values(
        obs["right wall"])[0]
    expect(red[0] > red[1] and green[1] > green[0], "colour of the side walls")
    top = probe.polygon_values(obs["short block"])[0]       # first face: the block's top
    expect(probe.luminance(top) > _mean(obs["ceiling"]), "block top lit directly")


def test_simple_box():
    obs = _bake("simple_box.blend")
    room = obs["room"]
    vals = probe.luminance(probe.polygon_values(room))
    z = probe.polygon_centres(room)[:, 2]
    expect(vals[np.argmin(z)] > vals[np.argmax(z)], "floor brighter than ceiling")
    floor_open = probe.value_at(room, (-1.6, -1.6, 0.0))       # open floor near a corner
    floor_shadow = probe.value_at(room, (-0.9, 1.15, 0.0))     # tucked behind box1
    expect(probe.luminance(floor_open) > probe.luminance(floor_shadow), "box1 shadow")


def test_museum():
    obs = _bake("museum.blend")
    gallery = obs["gallery"]
    vals = probe.luminance(probe.polygon_values(gallery))
    x = probe.polygon_centres(gallery)[:, 0]
    expect(vals[np.argmin(x)] > 3.0 * vals[np.argmax(x)], "washed wall brighter than opposite")
    statue = probe.luminance(probe.polygon_values(obs["statue"]))
    expect(statue.max() > 0.0, "statue receives light")


def test_street():
    obs = _bake("street.blend")
    street = obs["street"]
    vals = probe.luminance(probe.polygon_values(street))
    c = probe.polygon_centres(street)
    near = np.argmin(np.linalg.norm(c[:, :2] - (4.0, 3.8), axis=1))
    far = np.argmin(np.linalg.norm(c[:, :2] - (-12.5, -4.0), axis=1))
    expect(vals[near] > 5.0 * vals[far], "street under the lamp brighter than far away")
    # Two points 4.63 m from the street lamp's foot: one in the headlights, one beside the bus.
    ahead = probe.luminance(probe.value_at(street, (4.5, -0.8, 0.0)))
    beside = probe.luminance(probe.value_at(street, (-0.63, 3.8, 0.0)))
    expect(ahead > beside, "headlights light the road ahead")


def test_normalmap_box():
    obs = _bake("normalmap_box.blend")
    wall = obs["back wall"]
    # Right of the lamp (x > -1.2) the -u facet halves face it: brighter than the +u halves.
    facing, away = [], []
    for k in range(2, 8):
        x0 = -1.5 + 3.0 * k / 8
        facing.append(probe.luminance(probe.value_at(wall, (x0 + 0.09, 1.5, 1.4))))
        away.append(probe.luminance(probe.value_at(wall, (x0 + 0.28, 1.5, 1.4))))
    expect(np.mean(facing) > 1.1 * np.mean(away), f"facets: {facing} vs {away}")


harness.run(globals())
