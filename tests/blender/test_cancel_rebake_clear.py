"""Cancel changes nothing; re-bake replaces; Clear Bake removes all of it and only it."""
import os
import sys
import time

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import harness  # noqa: E402
from harness import expect  # noqa: E402

harness.addon()
from radbake.bake_job import BakeJob  # noqa: E402


def _user_data():
    """A user's own UV layer, image and node that RadBake must never touch."""
    ob = bpy.data.objects["gallery"]
    ob.data.uv_layers.new(name="MyUV")
    bpy.data.images.new("MyImage", 8, 8)
    mat = bpy.data.materials["plaster"]
    node = mat.node_tree.nodes.new("ShaderNodeTexImage")
    node.name = "MyNode"
    node.image = bpy.data.images["MyImage"]


def test_cancel_mid_bake_changes_nothing():
    harness.open_sample("museum.blend")
    _user_data()
    before = harness.snapshot()
    s = bpy.context.scene.radbake
    s.preset, s.tile_size, s.target_convergence = "custom", "32", 0.999
    job = BakeJob(bpy.context, s)
    job.start()
    t0 = time.monotonic()
    while job.progress().get("iteration", 0) < 1 and time.monotonic() - t0 < 60:
        time.sleep(0.05)
    job.cancel()
    expect(job.done(), "solver stopped after cancel")
    p = job.progress()
    print("cancelled at", p)
    expect(p.get("stop_reason") in ("cancelled", "canceled", "cancel"), f"stop reason {p}")
    expect(harness.snapshot() == before, "cancel changed the scene")


def test_cancel_during_the_background_setup():
    # Esc while the solver still sets up on its thread (the modal operator's path): the
    # solver is kept until its setup ends, a new bake waits meanwhile, the scene is as it was.
    from radbake import retired_solvers
    from radbake.operators import RADBAKE_OT_bake
    harness.open_sample("museum.blend")
    before = harness.snapshot()
    s = bpy.context.scene.radbake
    s.preset, s.tile_size, s.max_elements = "custom", "128", 0     # a setup of ~1 s
    job = BakeJob(bpy.context, s, prepare_solver=False)
    job.prepare(background=True)
    expect(not job.ready(), "the setup ended before it could be cancelled")
    solver, job.solver = job.solver, None
    retired_solvers.retire(solver)
    expect(retired_solvers.busy() and not RADBAKE_OT_bake.poll(bpy.context),
           "a new bake may start beside a setting-up solver")
    del solver
    t0 = time.monotonic()
    while retired_solvers.busy() and time.monotonic() - t0 < 60:
        time.sleep(0.05)
    print(f"the cancelled setup ended {time.monotonic() - t0:.2f} s after Esc")
    expect(not retired_solvers.busy() and RADBAKE_OT_bake.poll(bpy.context), "the retired solver is still held")
    expect(harness.snapshot() == before, "cancel changed the scene")


def test_rebake_replaces_and_clear_removes():
    harness.open_sample("museum.blend")
    _user_data()
    before = harness.snapshot()
    bpy.context.scene.radbake.preset = "fast"
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "first bake")
    first = harness.snapshot()
    ours = [i for i in bpy.data.images if i.get("radbake_object")]
    expect(sorted(i["radbake_object"] for i in ours) == ["gallery", "plinth", "statue", "wall task area"],
           f"one image per object, got {[i.name for i in ours]}")
    floor_uv = [l.name for l in bpy.data.objects["gallery"].data.uv_layers]
    expect(floor_uv.count("RadBake") == 1 and "MyUV" in floor_uv, str(floor_uv))
    expect(bpy.data.objects["gallery"].data.uv_layers.active.name != "RadBake", "active UV kept")
    nodes = bpy.data.materials["plaster"].node_tree.nodes
    expect("RadBake Image" in nodes and nodes["RadBake Output"].is_active_output, "preview")
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "second bake")
    expect(harness.snapshot() == first, "re-bake added or renamed something")
    expect(bpy.ops.radbake.clear() == {'FINISHED'}, "clear")
    after = harness.snapshot()
    expect(after == before, f"clear left differences: {_diff(before, after)}")
    expect("MyNode" in nodes and nodes["MyNode"].image.name == "MyImage", "user node kept")


def test_saved_file_writes_exr():
    harness.open_sample("simple_box.blend")
    tmp = os.path.join(os.environ.get("RADBAKE_TEST_TMP", "/tmp"), "saved")
    os.makedirs(tmp, exist_ok=True)
    bpy.ops.wm.save_as_mainfile(filepath=os.path.join(tmp, "box.blend"))
    bpy.context.scene.radbake.preset = "fast"
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    img = next(i for i in bpy.data.images if i.get("radbake_object") == "room")
    expect(img.filepath.startswith("//radbake/box/RadBake_room_") and img.packed_file is None,
           img.filepath)
    exr = bpy.path.abspath(img.filepath)
    expect(os.path.isfile(exr), "EXR written in //radbake/<blend name>/")
    bpy.ops.radbake.clear()
    expect(not os.path.exists(exr), "Clear Bake removed the EXR it wrote")
    expect(not os.path.exists(os.path.join(tmp, "radbake")), "and its emptied folders")


def test_unsaved_file_packs_images():
    bpy.ops.wm.read_factory_settings(use_empty=True)
    harness.addon()
    bpy.ops.mesh.primitive_plane_add(size=2.0)
    lamp = bpy.data.objects.new("lamp", bpy.data.lights.new("lamp", 'POINT'))
    lamp.location = (0, 0, 1)
    bpy.context.scene.collection.objects.link(lamp)
    bpy.context.scene.radbake.preset = "fast"
    expect(not bpy.data.filepath, "never saved")
    expect(bpy.ops.radbake.bake() == {'FINISHED'}, "bake")
    img = next(i for i in bpy.data.images if i.get("radbake_object") == "Plane")
    expect(img.packed_file is not None, "image packed into the unsaved .blend")


def _diff(a, b):
    return {k: (a[k], b.get(k)) for k in a if a[k] != b.get(k)}


harness.run(globals())
