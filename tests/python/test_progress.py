"""Progress within an iteration (issue 10): one iteration of a large scene shoots many
visibility maps and takes seconds, so Solver.progress counts the maps of the running
iteration (shot / shots) and elapsed_s includes it. Checked against the engine's own count
of maps, and through the add-on's status line (addon/report.py, bpy-free)."""
import importlib.util
import os

import numpy as np

import radbake_core as rb
import scenes

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _report():
    spec = importlib.util.spec_from_file_location("radbake_report", os.path.join(REPO, "addon", "report.py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_map_counts_of_every_iteration_add_up_to_the_engines_count():
    scene, _ = scenes.demo_room(rb, 2)
    scene.add_point_light((0.5, 0.5, 1.5), 5.0)
    solver = rb.Solver(scene, rb.Settings(tile_size=16, shoot_level=2, max_iterations=25, emitter_blocks=16))
    p = solver.progress
    assert (p["shot"], p["shots"]) == (0, 0)  # nothing shot yet
    total, per_iteration, elapsed = 0, [], 0.0
    while solver.step(1):
        p = solver.progress
        assert p["shots"] >= 1
        assert p["shot"] == p["shots"], "between iterations the last one is complete"
        assert p["elapsed_s"] >= elapsed
        elapsed = p["elapsed_s"]
        per_iteration.append(p["shots"])
        total += p["shots"]
    p = solver.progress
    if p["iteration"] > len(per_iteration):  # the last step() shot and then reported done
        per_iteration.append(p["shots"])
        total += p["shots"]
    stats = solver.result().stats
    # Every map the engine rendered for a shot (the emitter probes are not shots), and every
    # shot replayed from the shot cache.
    assert stats["replayed_shots"] > 0
    assert total == stats["shooter_elements"] - stats["emitter_probes"] + stats["replayed_shots"]
    # The point light shoots a hemicube-like set of views, the lamp's triangles several
    # blocks each (tile 16, shoot level 2: 4 x 4 texel blocks): iterations differ.
    assert max(per_iteration) >= 4 and len(set(per_iteration)) > 1, per_iteration


def test_status_line_says_how_far_into_a_long_iteration():
    report = _report()
    running = dict(iteration=12, convergence=0.4, elapsed_s=33.0, running=True, shot=5, shots=16)
    assert report.progress_line(running) == "iteration 12, 40.0% shot, 33.0 s (iteration 13: map 6 of 16)"
    between = dict(running, shot=16)
    assert report.progress_line(between) == "iteration 12, 40.0% shot, 33.0 s"
    one_map = dict(running, shot=0, shots=1)
    assert "map" not in report.progress_line(one_map)
    assert "map" not in report.progress_line(dict(running, running=False))
    # The solver's moving estimate is what the line shows where it has one.
    assert report.progress_line(dict(between, convergence_shown=0.43)) == "iteration 12, 43.0% shot, 33.0 s"


def test_elapsed_time_moves_while_a_background_iteration_runs():
    # A room big enough that one iteration takes a while on llvmpipe (about 1 M elements
    # would take seconds; this one ~0.1 s): polled fast, elapsed_s must grow at least once
    # while the iteration number stands still.
    scene, _ = scenes.demo_room(rb, 24)
    solver = rb.Solver(scene, rb.Settings(tile_size=16, shoot_level=1, max_iterations=6))
    solver.start()
    seen = []
    while not solver.wait(0.002):
        p = solver.progress
        seen.append((p["iteration"], p["elapsed_s"], p["shot"], p["shots"]))
    moved = [b[1] > a[1] for a, b in zip(seen, seen[1:]) if a[0] == b[0]]
    assert any(moved), seen[:20]
    within = [s for s in seen if 0 < s[2] < s[3]]
    assert within, "no poll landed inside an iteration with maps still to shoot"
    assert np.all([s[2] <= s[3] for s in seen])


def test_the_shown_share_moves_within_a_batch_and_never_runs_ahead_far():
    """Batched selection (scenes.lit_quad_box, test_batched_selection.py's room): up to 16
    shots per reduction, and the exact shot share (convergence) changes only at reductions. The shown
    share must move with every shot, never go back, stay at or above the exact one, and land
    near the next reduction's exact figure; when done it is the exact one."""
    solver = rb.Solver(scenes.lit_quad_box(rb), rb.Settings(tile_size=8, shoot_level=3, batched_selection=True, shooter_clusters=False,
                                            target_convergence=0.9))
    exact, shown = [solver.progress["convergence"]], [solver.progress["convergence_shown"]]
    while solver.step(1):
        exact.append(solver.progress["convergence"])
        shown.append(solver.progress["convergence_shown"])
    exact, shown = np.array(exact), np.array(shown)
    steps = len(exact) - 1
    exact_moves = int((np.diff(exact) != 0).sum())
    shown_moves = int((np.diff(shown) > 0).sum())
    # Where the exact share moves at a reduction, how far the shown one had run ahead of it
    # (the first move is the lamp's own shot, exact at once).
    at_reduction = (np.nonzero(np.diff(exact) != 0)[0] + 1)[1:]
    ahead = shown[at_reduction - 1] - exact[at_reduction]
    print(f"{steps} shots: exact share moved {exact_moves} times, shown {shown_moves}; shown ahead of the "
          f"next reduction's exact share by at most {100 * ahead.max():+.2f} points, behind by at most "
          f"{100 * -ahead.min():.2f} (mean {100 * ahead.mean():+.2f}; the exact share held still for up to "
          f"{int(np.diff(np.concatenate([[0], at_reduction])).max())} shots)")
    assert np.all(np.diff(shown) >= 0) and np.all(shown >= exact - 1e-12)
    assert exact_moves < 0.25 * steps and shown_moves > 0.9 * steps
    assert ahead.max() < 0.02 and -ahead.min() < 0.02
    solver.step(1)
    p = solver.progress
    assert p["done"] and p["convergence_shown"] == p["convergence"]
