"""The remaining-error estimate against the real shortfall (not a test).

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_estimate.py   # ~4 min on 2 cores, llvmpipe

A bake reports stats["estimated_error"]: the radiosity still to arrive on the surfaces that do
not emit, relative to their mean; the report tells the user to raise the target convergence
above 1%. This steps two solves against their CPU references and writes, at each snapshot,
what the estimate said and what was really missing (1 - baked mean / reference mean at fixed
points on the lit surfaces; the RMS per point beside it):
- the scaling bench's closed room with 16 boxes and a ceiling lamp mesh (scaling_scene.py,
  its cached reference), at 1.4 k and 10 k triangles, ambient term off;
- a box without its lid under a small bright lamp mesh (part of the light leaves, and the
  lamp holds most of the mean radiosity over every surface: tests/python/test_estimated_error.py).
Results: results/estimate.{md,json,png}.
"""
import datetime
import json
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
sys.path.insert(0, HERE)
import radbake_core as rb  # noqa: E402
import scaling_scene as ss  # noqa: E402

STOP = 0.995


def curve(solver, sample, truth):
    out, step = [], 1
    while True:
        more = solver.step(step)
        r = solver.snapshot()
        got, st = sample(r), r.stats
        out.append(dict(it=st["iterations"], shot=st["shot_fraction"], estimated=st["estimated_error"],
                        real=float(1.0 - got.mean() / truth.mean()),
                        rms=float(np.sqrt(np.mean((got / truth - 1.0) ** 2)))))
        if not more or st["shot_fraction"] >= STOP:
            return out
        step = max(step + 1, int(step * 1.3))


def room(split):
    st, truth, lit = ss.lit_truth(rb)
    tri, bary = ss.locate(ss.REFERENCE["split"], st)
    scene = ss.scenes.add_meshes(rb, ss.scenes.box_grid_room(ss.REFERENCE["split"], split))
    solver = rb.Solver(scene, rb.Settings(tile_size=8, shoot_level=3, target_convergence=0.999,
                                          max_iterations=1000000))
    return solver, lambda r: (r.sample(0, tri, bary) @ ss.LUM)[lit], truth[lit], scene


def open_box():
    scene, mid, tri, bary = ss.scenes.lidless_box(rb, 0.3, lamp="mesh", seed=5)
    truth = rb.reference_solve(scene, subdivisions=3, source_samples=4).sample(mid, tri, bary)[:, 0]
    solver = rb.Solver(scene, rb.Settings(tile_size=16, target_convergence=0.999, max_iterations=100000))
    return solver, lambda r: r.sample(mid, tri, bary)[:, 0], truth, scene


def main():
    os.makedirs(RESULTS, exist_ok=True)
    device, load = rb.gpu_info(), os.getloadavg()
    runs = []
    for name, make in (("room 1.4 k triangles", lambda: room(1)), ("room 10 k triangles", lambda: room(3)),
                       ("lidless box under a lamp mesh", open_box)):
        solver, sample, truth, _ = make()
        c = curve(solver, sample, truth)
        runs.append(dict(scene=name, curve=c))
        for p in c:
            print(f"{name}: {p['it']:5d} it, {100 * p['shot']:5.1f}% shot, estimated {100 * p['estimated']:6.2f}%, "
                  f"real {100 * p['real']:6.2f}% (RMS {100 * p['rms']:.2f}%)", flush=True)
    stamp = datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    with open(os.path.join(RESULTS, "estimate.json"), "w") as f:
        json.dump(dict(date=stamp, device=device, load=load, runs=runs), f, indent=1)
    write_md(runs, device, load, stamp)
    plot(runs, device, stamp)


def ratio_at(c, lo, hi):
    pts = [p["estimated"] / p["real"] for p in c if lo <= p["real"] < hi]
    return f"{min(pts):.2f}-{max(pts):.2f}" if pts else "-"


def write_md(runs, device, load, stamp):
    lines = [f"# Remaining-error estimate against the real shortfall ({stamp}, {device['renderer']}, "
             f"load {load[0]:.1f} on {os.cpu_count()} CPUs)", "",
             "estimated / real (the real shortfall of the lit surfaces' mean against the CPU reference) where the "
             "real one lies in each band; 1 is exact, above 1 the report says more is missing than is.", "",
             "| scene | real 10-30% | 3-10% | 1-3% | first snapshot from 90% shot: estimated / real | from 98% |", "|---|---|---|---|---|---|"]
    for r in runs:
        c = r["curve"]

        def at(f):
            p = next((p for p in c if p["shot"] >= f), None)
            return f"{100 * p['estimated']:.1f}% / {100 * p['real']:.1f}% ({100 * p['shot']:.1f}%)" if p else "-"
        lines.append(f"| {r['scene']} | {ratio_at(c, 0.1, 0.3)} | {ratio_at(c, 0.03, 0.1)} | "
                     f"{ratio_at(c, 0.01, 0.03)} | {at(0.9)} | {at(0.98)} |")
    with open(os.path.join(RESULTS, "estimate.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


def plot(runs, device, stamp):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for r, colour in zip(runs, ("C0", "C1", "C2")):
        c = [p for p in r["curve"] if p["real"] > 1e-3]
        ax.loglog([100 * p["real"] for p in c], [100 * p["estimated"] for p in c], "o-", ms=3, color=colour,
                  label=r["scene"])
    ax.loglog([0.1, 100], [0.1, 100], "k--", lw=0.8, label="estimate = real")
    ax.set_xlabel("real shortfall of the lit surfaces' mean (%)")
    ax.set_ylabel("estimated remaining error (%)")
    ax.set_title(f"stats['estimated_error'] along the solve ({stamp}, {device['renderer'].split(' (')[0]})", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, "estimate.png"), dpi=110)


if __name__ == "__main__":
    main()
