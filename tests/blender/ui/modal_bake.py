"""The Bake operator as a user starts it: Blender's window (under Xvfb), the modal operator
(invoke, its timer, its progress) rather than the blocking execute() the `blender -b` tests
reach. With `-- make FILE`: builds the scene (background) and saves it as FILE. In the window:
one object in Edit Mode, Lightmap UVs = Smart UV Project; the bake runs while the event loop
goes on (the timer below keeps firing), and finishes with every object written, the object
back in Edit Mode and no temporary scene left. Prints PASS/FAIL and quits with 0/1.
"""
import os
import sys
import time

import bpy

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.dirname(HERE))
import harness  # noqa: E402
import lightmap_probe as probe  # noqa: E402

OBJECTS = ("floor", "box", "ball")


def make(path):
    harness.floor_box_ball(ball_segments=12)
    s = harness.hard_lamp_and_save(300.0, (0.0, 0.0, 2.0), os.path.basename(path))
    s.lightmap_layout = 'SMART_UV'
    # Long enough (seconds) for the event loop's ticks to show it is not blocked. Under CI's
    # load Xvfb's ticks come ~0.4 s apart: 3 iterations (3.9 s there since the gather's
    # programs were split) gave 9 ticks, one short of the check's 10; 12 iterations, short of
    # convergence, take about three times as long.
    s.preset, s.tile_size, s.target_convergence, s.max_iterations = "custom", "64", 0.9999, 12
    bpy.ops.wm.save_as_mainfile(filepath=path)


state = {"ticks": 0, "ticks_at_start": None, "failures": [], "setup": None, "setup_ticks": 0}


def check(cond, message):
    if not cond:
        state["failures"].append(message)


def finish():
    ok = not state["failures"]
    line = ("PASS" if ok else "FAIL") + " ui/modal_bake.py::test_modal_bake_in_the_window"
    print(line + ("" if ok else ": " + "; ".join(state["failures"])), flush=True)
    results = os.environ.get("RADBAKE_TEST_RESULTS")
    if results:
        with open(results, "a") as f:
            f.write(line + "\n")
    os._exit(0 if ok else 1)


def step():
    state["ticks"] += 1
    win = bpy.context.window_manager.windows[0]
    s = win.scene.radbake
    if state["ticks_at_start"] is None:
        area = next(a for a in win.screen.areas if a.type == 'VIEW_3D')
        region = next(r for r in area.regions if r.type == 'WINDOW')
        with bpy.context.temp_override(window=win, area=area, region=region):
            ball = bpy.data.objects["ball"]
            bpy.context.view_layer.objects.active = ball
            ball.select_set(True)
            bpy.ops.object.mode_set(mode='EDIT')
            t_inv = time.monotonic()
            started = bpy.ops.radbake.bake('INVOKE_DEFAULT')
            state["invoke_s"] = time.monotonic() - t_inv
        check(started == {'RUNNING_MODAL'}, f"the bake runs modal: {started}")
        state["ticks_at_start"] = state["ticks"]
        state["t_start"] = time.monotonic()
        from radbake.operators import RADBAKE_OT_bake
        state["setup"] = RADBAKE_OT_bake._current
        check(state["setup"] is not None, "the modal bake's job")
        # invoke returns before the solver's setup ends: it runs on the solver's thread.
        state["setting_up_after_invoke"] = (state["setup"] is not None
                                            and state["setup"].solver.progress["setting_up"])
        return 0.05
    if state["setup"] is not None and state["setup"].solver.progress["setting_up"]:
        state["setup_ticks"] += 1
    if not s.last_report and state["ticks"] < 2400:
        return 0.05
    during = state["ticks"] - state["ticks_at_start"]
    ran_s = time.monotonic() - state["t_start"]
    print(f"UI modal bake: {during} timer ticks in the {ran_s:.1f} s it ran; "
          f"{s.last_report.splitlines()[0] if s.last_report else 'no report'}")
    check(bool(s.last_report), "the bake finished with a report")
    # A blocked loop ticks once or twice in all; one that goes on ticks every 0.05-0.5 s
    # (Xvfb's software drawing under CI's load): at least one per second, and 5 in all.
    check(during >= max(5.0, ran_s), f"the event loop went on during the bake ({during} ticks in {ran_s:.1f} s)")
    # The solver's setup (seconds on a large scene) runs on the solver's thread while the
    # window goes on: invoke returned while it still ran (a blocking setup cannot). The ticks
    # before it ended are printed, not checked: under Xvfb's software drawing the first ticks
    # after invoke come 0.2-0.5 s apart, longer than this scene's setup.
    job = state["setup"]
    setup_s = job.result.stats["seconds"]["setup"] if job is not None else 0.0
    print(f"UI setup: {setup_s:.2f} s on the solver's thread; invoke returned in {state['invoke_s']:.2f} s "
          f"with the setup running: {state['setting_up_after_invoke']}; {state['setup_ticks']} timer ticks "
          f"before it ended")
    check(state["setting_up_after_invoke"], "invoke waited for the solver's setup")
    check(bpy.data.objects["ball"].mode == 'EDIT', "the ball is back in Edit Mode")
    check(list(bpy.data.scenes.keys()) == [win.scene.name], f"no temporary scene left: {list(bpy.data.scenes.keys())}")
    for name in OBJECTS:
        ob = bpy.data.objects[name]
        check("RadBake" in ob.data.uv_layers, f"{name} has its lightmap UV layer")
        try:
            img = probe.lightmap_image(ob)
            check(img.size[0] > 0 and img.get("radbake_object") is not None, f"{name}: its lightmap image")
        except StopIteration:
            check(False, f"{name}: no lightmap image")
    finish()
    return None


if __name__ == "__main__":
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    if argv[:1] == ["make"]:
        make(argv[1])
    else:
        harness.addon()
        bpy.app.timers.register(step, first_interval=1.0)
