"""Open, sun-lit scene (issue 10, goal 1): shot fraction and interior brightness against
Cycles, over time, at several sizes. Not a test.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_open.py [--densities 1.6,3.5,7]

Scene: tests/python/open_house.py (a house on a 40 m ground under a low sun, ~4100 density² triangles,
the same geometry at every density). Reference: Cycles (Blender's, CPU) baking the DIFFUSE
pass (direct + indirect, 64 diffuse bounces, world black) on the interior floor and ceiling,
once (the geometry, so the truth, is the same for every density). RadBake runs with the
scaling bench's settings (tile 8, shoot level 3, ambient off: the ambient term assumes a
closed scene), with clusters split near what they light (cluster_splits 3, the High preset)
and not (0, the default), stepping the solver and sampling the same points after 1, 2, 3, 5, ...
iterations. Writes results/open.{md,json}. Then bakes each size to the end at the presets'
targets with the region check and without (results/open_presets.{md,json}; --presets-only
for that part alone).
"""
import argparse
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import open_house as osc  # noqa: E402  (tests/python/open_house.py)
import radbake_core as rb  # noqa: E402

LUM = np.array([0.3, 0.59, 0.11])
SETTINGS = dict(tile_size=8, shoot_level=3, ambient=False, target_convergence=0.999, max_iterations=1000000)


def cycles_truth(samples=64):
    ms = osc.meshes(1.6)
    tri, bary, _ = osc.sample_points(ms[0])
    uvs = osc.interior_uvs(ms[0])
    meshes = [dict(name=m["name"], positions=m["P"].tolist(), triangles=m["T"].tolist(), rho=m["rho"].tolist(),
                   emission=np.zeros((len(m["T"]), 3)).tolist(), uvs=uvs.tolist() if i == 0 else None)
              for i, m in enumerate(ms)]
    spec = {"scenes": [dict(name="open", bounces=64, samples=[samples], tile=256, page=[256, 512],
                            uvs_receiver=uvs.tolist(), sample_tri=tri.tolist(), sample_bary=bary.tolist(),
                            meshes=meshes, point_lights=[],
                            sun_lights=[dict(direction=osc.SUN_DIR.tolist(), irradiance=osc.SUN_IRRADIANCE)])]}
    spec_path, out_path = "/tmp/radbake_open_spec.json", "/tmp/radbake_open_cycles.json"
    with open(spec_path, "w") as f:
        json.dump(spec, f)
    subprocess.run(["blender", "-b", "--factory-startup", "--python", os.path.join(HERE, "cycles_bake.py"), "--",
                    spec_path, out_path], check=True, capture_output=True)
    with open(out_path) as f:
        out = json.load(f)["open"][0]
    return np.asarray(out["irradiance"]) @ LUM, out["seconds"]


def run(density, splits, truth, cap_s):
    ms = osc.meshes(density)
    tri, bary, ceiling = osc.sample_points(ms[0])
    t0 = time.perf_counter()
    solver = rb.Solver(osc.add_to(rb, ms), rb.Settings(cluster_splits=splits, **SETTINGS))
    curve, step, paused = [], 1, 0.0
    while True:
        more = solver.step(step)
        p0 = time.perf_counter()
        r = solver.snapshot()
        e = r.sample_irradiance(0, tri, bary) @ LUM
        paused += time.perf_counter() - p0
        wall = time.perf_counter() - t0 - paused
        curve.append(dict(t=wall, it=r.stats["iterations"], conv=r.stats["shot_fraction"],
                          floor=float(e[~ceiling].mean() / truth[~ceiling].mean() - 1.0),
                          ceiling=float(e[ceiling].mean() / truth[ceiling].mean() - 1.0)))
        if not more or wall > cap_s:
            break
        step = max(step + 1, int(step * 1.4))
    return dict(density=density, splits=splits, triangles=r.stats["triangles"], elements=r.stats["elements"],
                clusters=r.stats["clusters"], sun_map=r.stats["sun_map_resolution"], curve=curve)


def at(curve, conv):
    return next((c for c in curve if c["conv"] >= conv), None)


def within(curve, conv, bound=0.05):
    """The first snapshot at >= conv shot with floor and ceiling means within bound."""
    return next((c for c in curve if c["conv"] >= conv and abs(c["floor"]) <= bound and abs(c["ceiling"]) <= bound),
                None)


def save_table(name, lines):
    """results/<name>: the table's lines, printed too."""
    text = "\n".join(lines) + "\n"
    print(text)
    os.makedirs(RESULTS, exist_ok=True)
    with open(os.path.join(RESULTS, name), "w") as f:
        f.write(text)


def write_table(runs, cycles_s, gpu, truth_means, load):
    lines = ["# Open sun-lit scene: interior against Cycles (bench_open.py)", "",
             f"Device: {gpu.get('renderer', '?')} ({gpu.get('version', '?')}), {platform.node()}, "
             f"load {load:.2f} at the end. Cycles (CPU, 64 samples, 64 bounces): {cycles_s:.1f} s; "
             f"interior means floor {truth_means[0]:.2f}, ceiling {truth_means[1]:.2f} W/m².", "",
             "| triangles | cluster_splits | clusters | sun map | first snapshot at >= 95% shot | "
             "floor / ceiling there | first >= 95% with both within 5% | at the end (shot, time) | "
             "floor / ceiling at the end |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        c95, ok, end = at(r["curve"], 0.95), within(r["curve"], 0.95), r["curve"][-1]
        t95 = f"{c95['t']:.1f} s ({100 * c95['conv']:.1f}%)" if c95 else "not reached"
        f95 = f"{100 * c95['floor']:+.1f}% / {100 * c95['ceiling']:+.1f}%" if c95 else "-"
        tok = (f"{ok['t']:.1f} s ({100 * ok['conv']:.2f}%: {100 * ok['floor']:+.1f}% / {100 * ok['ceiling']:+.1f}%)"
               if ok else "not reached")
        lines.append(f"| {r['triangles']} | {r['splits']} | {r['clusters']} | {r['sun_map']} | {t95} | {f95} | {tok} | "
                     f"{100 * end['conv']:.2f}%, {end['t']:.1f} s | "
                     f"{100 * end['floor']:+.1f}% / {100 * end['ceiling']:+.1f}% |")
    save_table("open.md", lines)


# The presets' targets (addon/presets.py), baked to the end as a user's bake is, with the
# region check (Settings.region_check) and without.
PRESET_TARGETS = (("fast", 0.90), ("balanced", 0.98), ("high", 0.995))


def presets(densities, truth):
    """One bake per density, preset target and region check: seconds, shot fraction, the
    raised target, floor / ceiling against Cycles, the region and global estimates."""
    rows = []
    for d in densities:
        ms = osc.meshes(d)
        tri, bary, ceiling = osc.sample_points(ms[0])
        scene = osc.add_to(rb, ms)
        for name, target in PRESET_TARGETS:
            for check in (True, False):
                t0 = time.perf_counter()
                r = rb.bake(scene, rb.Settings(**dict(SETTINGS, target_convergence=target, region_check=check)))
                t = time.perf_counter() - t0
                e = r.sample_irradiance(0, tri, bary) @ LUM
                st = r.stats
                rows.append(dict(density=d, triangles=st["triangles"], preset=name, target=target, check=check, t=t,
                                 it=st["iterations"], conv=st["shot_fraction"], shot_target=st["shot_target"],
                                 floor=float(e[~ceiling].mean() / truth[~ceiling].mean() - 1.0),
                                 ceiling=float(e[ceiling].mean() / truth[ceiling].mean() - 1.0),
                                 region=st["region_error"], estimate=st["estimated_error"],
                                 checks=len(st["region_checks"])))
                print(rows[-1], flush=True)
    return rows


def write_presets(rows, gpu, load):
    lines = ["# Open sun-lit scene at the presets' targets, with and without the region check (bench_open.py)", "",
             f"Device: {gpu.get('renderer', '?')} ({gpu.get('version', '?')}), {platform.node()}, "
             f"load {load:.2f} at the end. Each bake runs to its stop (the target, raised by the check where "
             f"a region reads further off than 4 x (1 - target)); floor / ceiling: interior means against Cycles.", "",
             "| triangles | preset (target) | region check | seconds | iterations | shot (raised target) | "
             "floor / ceiling | region estimate | global estimate |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        raised = f" ({100 * r['shot_target']:.3f}%, {r['checks']} checks)" if r["check"] else ""
        lines.append(f"| {r['triangles']} | {r['preset']} ({100 * r['target']:.1f}%) | {'on' if r['check'] else 'off'} | "
                     f"{r['t']:.1f} | {r['it']} | {100 * r['conv']:.3f}%{raised} | "
                     f"{100 * r['floor']:+.1f}% / {100 * r['ceiling']:+.1f}% | {100 * r['region']:.1f}% | "
                     f"{100 * r['estimate']:.2f}% |")
    save_table("open_presets.md", lines)
    with open(os.path.join(RESULTS, "open_presets.json"), "w") as f:
        json.dump(dict(rows=rows, gpu=gpu, load=load), f, indent=1)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--densities", default="1.6,3.5,7")
    ap.add_argument("--cap", type=float, default=300.0)
    ap.add_argument("--splits", default="3,0", help="cluster_splits values to compare")
    ap.add_argument("--replot", action="store_true", help="open.md again from results/open.json")
    ap.add_argument("--presets-only", action="store_true", help="only the presets' bakes (open_presets.md)")
    args = ap.parse_args()
    if args.replot:
        with open(os.path.join(RESULTS, "open.json")) as f:
            z = json.load(f)
        write_table(z["runs"], z["cycles_s"], z["gpu"], z["truth_means"], z["load"])
        return
    truth, cycles_s = cycles_truth()
    densities = [float(d) for d in args.densities.split(",")]
    if args.presets_only:
        write_presets(presets(densities, truth), rb.gpu_info(), os.getloadavg()[0])
        return
    runs = [run(float(d), int(s), truth, args.cap) for s in args.splits.split(",")
            for d in args.densities.split(",")]
    gpu, load = rb.gpu_info(), os.getloadavg()[0]
    means = [float(truth[:: 2].mean()), float(truth[1:: 2].mean())]
    write_table(runs, cycles_s, gpu, means, load)
    with open(os.path.join(RESULTS, "open.json"), "w") as f:
        json.dump(dict(runs=runs, cycles_s=cycles_s, gpu=gpu, truth_means=means, load=load), f, indent=1)
    write_presets(presets(densities, truth), rb.gpu_info(), os.getloadavg()[0])


if __name__ == "__main__":
    main()
