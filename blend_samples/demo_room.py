"""Bakes the built-in demo room with radbake_core alone (no Blender): EXR atlases plus a
tone-mapped picture of the room lit by the bake.

    PYTHONPATH=build/python /usr/bin/python3 blend_samples/demo_room.py OUT_DIR
"""
import os
import sys
import time

import radbake_core as rb

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "python"))
from scenes import demo_room  # noqa: E402


def main(out_dir):
    os.makedirs(out_dir, exist_ok=True)
    print("device:", rb.gpu_info()["renderer"], flush=True)
    scene, ids = demo_room(rb, n=3)
    solver = rb.Solver(scene, rb.Settings(target_convergence=0.97, max_iterations=5000))
    solver.start()
    while not solver.wait(1.0):
        p = solver.progress
        print(f"iteration {p['iteration']}  convergence {100 * p['convergence']:.1f}%  "
              f"elapsed {p['elapsed_s']:.1f}s", flush=True)
    result = solver.result()
    s = result.stats
    print(f"done: {s['iterations']} iterations, {s['elements']} elements, "
          f"convergence {100 * s['shot_fraction']:.2f}% ({s['stop_reason']}), "
          f"solve {s['seconds']['solve']:.1f}s", flush=True)
    for path in result.save_exr(os.path.join(out_dir, "demo_room")):
        print("wrote", path)
    image = rb.render_preview(scene, result, eye=(0.0, -3.6, 1.0), target=(0.0, 0.0, 0.95),
                              fov_deg=45.0, width=640, height=640)
    png = os.path.join(out_dir, "demo_room.png")
    rb.save_png(image, png, tonemap="reinhard")
    print("wrote", png)


if __name__ == "__main__":
    t0 = time.time()
    main(sys.argv[1] if len(sys.argv) > 1 else "out")
