"""A minimal test runner for scripts run inside `blender -b` (no pytest in Blender's Python).

Each test file defines test_* functions and ends with harness.run(globals()).  Results are
printed one per line and appended to $RADBAKE_TEST_RESULTS for run_all.sh's summary; the
script exits 1 if any test failed (with --python-exit-code 1 Blender passes it on).
"""
import os
import sys
import time
import traceback

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
SAMPLES = os.path.join(REPO, "blend_samples")


def run(namespace):
    tests = [(k, v) for k, v in namespace.items() if k.startswith("test_") and callable(v)]
    script = os.path.basename(namespace.get("__file__", "?"))
    # The longest bakes, whose Blender side faster tests cover too, run on the host's
    # Blender only (.ci/chroot_blender.sh names them): CI inside 20 minutes.
    host_only = set(os.environ.get("RADBAKE_HOST_ONLY_TESTS", "").split())
    failed = 0
    for name, fn in tests:
        if name in host_only:
            print(f"HOSTONLY {script}::{name} (runs on the host's Blender)", flush=True)
            continue
        t0 = time.monotonic()
        try:
            fn()
            status = "PASS"
        except Exception:
            status = "FAIL"
            failed += 1
            traceback.print_exc()
        line = f"{status} {script}::{name} ({time.monotonic() - t0:.1f} s)"
        print(line, flush=True)
        out = os.environ.get("RADBAKE_TEST_RESULTS")
        if out:
            with open(out, "a") as f:
                f.write(line + "\n")
    if failed:
        sys.exit(1)


def open_sample(name):
    """Open a copy of a sample in the test's temporary folder (bakes write //radbake/)."""
    import shutil
    tmp = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
    os.makedirs(tmp, exist_ok=True)
    for extra in os.listdir(SAMPLES):          # photometric files the samples refer to
        if extra.endswith((".ldt", ".ies")):
            shutil.copy(os.path.join(SAMPLES, extra), tmp)
    path = os.path.join(tmp, name)
    shutil.copy(os.path.join(SAMPLES, name), path)
    shutil.rmtree(os.path.join(tmp, "radbake"), ignore_errors=True)
    bpy.ops.wm.open_mainfile(filepath=path)


def addon():
    """The installed add-on package (installed by run_all.sh, enabled from preferences)."""
    import addon_utils
    if not hasattr(bpy.types.Scene, "radbake"):
        addon_utils.enable("radbake", default_set=False)
    import radbake
    assert os.path.realpath(radbake.__file__).startswith(
        os.path.realpath(bpy.utils.user_resource('SCRIPTS'))), \
        f"radbake imported from {radbake.__file__}, not from the installed add-on"
    return radbake


def snapshot():
    """Everything the add-on could change: datablocks, UV layers, nodes, custom properties."""
    snap = {}
    for attr in ("objects", "meshes", "materials", "images", "lights", "texts"):
        snap[attr] = sorted(getattr(bpy.data, attr).keys())
    snap["uv"] = {m.name: [(l.name, l.active, l.active_render) for l in m.uv_layers]
                  for m in bpy.data.meshes}
    snap["nodes"] = {m.name: sorted((n.name, getattr(n, "is_active_output", None))
                                    for n in m.node_tree.nodes)
                     for m in bpy.data.materials if m.node_tree}
    snap["material_props"] = {m.name: sorted(m.keys()) for m in bpy.data.materials}
    snap["image_props"] = {i.name: (sorted(i.keys()), i.source) for i in bpy.data.images}
    return snap


def select_only(*obs):
    """Select exactly obs in the view layer.  From Blender 5.0 the view layer's object list
    is synchronised lazily: right after objects are linked through bpy.data it can miss them
    (and a select_set inside the loop resynchronises it), so update it first."""
    bpy.context.view_layer.update()
    for ob in list(bpy.context.view_layer.objects):
        ob.select_set(ob in obs)


def black_world():
    """A world that lights nothing.  A new world is 0.05 grey: up to 4.x Cycles reads
    World.color while use_nodes is off, but from 5.0 on every world has a node tree (its
    Background node is the grey), which added π·0.05 W/m² of sky to every Cycles texel."""
    world = bpy.data.worlds.new("black")
    world.color = (0.0, 0.0, 0.0)
    if world.node_tree is not None:
        for node in world.node_tree.nodes:
            if node.type == 'BACKGROUND':
                node.inputs["Strength"].default_value = 0.0
    return world


def empty_dark_scene():
    """Factory settings with nothing in them, the add-on enabled, a black world: the scene
    holds only what a test adds.  Returns the scene."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    addon()
    scene = bpy.context.scene
    scene.world = black_world()
    return scene


def hard_lamp_and_save(energy, location, blend_name):
    """A point lamp of no radius at location, the fast preset, and the scene saved as
    blend_name in the test's folder (bakes then write //radbake/); returns the settings."""
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.data.energy = energy
    lamp.data.shadow_soft_size = 0.0
    lamp.location = location
    bpy.context.scene.collection.objects.link(lamp)
    s = bpy.context.scene.radbake
    s.preset = "fast"
    tmp = os.environ.get("RADBAKE_TEST_TMP") or "/tmp/radbake_test"
    os.makedirs(tmp, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tmp, blend_name))
    return s


def pixels(img):
    """(H, W, 4) float32 of a Blender image, row 0 = bottom."""
    import numpy as np
    w, h = img.size
    px = np.empty(w * h * 4, dtype=np.float32)
    img.pixels.foreach_get(px)
    return px.reshape(h, w, 4)


def floor_box_ball(ball_segments=24):
    """Factory settings, the add-on, a black world and a scene of mixed sizes: a 4 m floor
    "floor", a 0.6 m box "box" on it and a 0.5 m sphere "ball" (many small faces)."""
    empty_dark_scene()
    bpy.ops.mesh.primitive_plane_add(size=4.0)
    bpy.context.object.name = "floor"
    bpy.ops.mesh.primitive_cube_add(size=0.6, location=(0.8, 0.0, 0.3))
    bpy.context.object.name = "box"
    bpy.ops.mesh.primitive_uv_sphere_add(radius=0.25, segments=ball_segments, ring_count=ball_segments // 2,
                                         location=(-0.8, 0.3, 0.25))
    bpy.context.object.name = "ball"


def subdivided_floor(size=4.0, cuts=7, name="floor"):
    """A plane `size` across at the origin split into (cuts + 1)² quads; returns it."""
    bpy.ops.mesh.primitive_plane_add(size=size)
    floor = bpy.context.object
    floor.name = name
    bpy.ops.object.mode_set(mode='EDIT')
    bpy.ops.mesh.subdivide(number_cuts=cuts)
    bpy.ops.object.mode_set(mode='OBJECT')
    return floor


def operator_error(op):
    """The message of an operator that reports an error (bpy.ops raises it as RuntimeError)."""
    try:
        op()
    except RuntimeError as e:
        return str(e)
    raise AssertionError("the operator reported no error")


def expect(cond, message):
    if not cond:
        raise AssertionError(message)
