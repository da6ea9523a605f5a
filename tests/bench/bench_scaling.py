"""Scaling: time to a given error against triangle count (issue 10). Not a test.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_scaling.py [--splits 1,3,7,16,32]

Scene family (scaling_scene.py): a closed room (split 10: 0.6 m triangles) with 16 boxes
whose faces are split n x n: 1.4 k ... 198 k triangles of the same geometry, so one CPU
reference serves all. Every size runs in its own process (its own peak RSS), with the
same settings (tile 8: one shoot block per triangle; ambient term on), stepping the solver
and taking a snapshot after 1, 2, 3, 5, ... iterations: RMS relative error of the
luminance at 400 fixed room points against the reference, wall-clock seconds since the
Solver was created (setup included, snapshots excluded), per-phase seconds the engine kept.
Runs with shooter clusters on (the planner's choice from 2000 triangles) and, at the sizes
where it finishes, off.
"""
import argparse
import csv
import datetime
import json
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
sys.path.insert(0, HERE)
import radbake_core as rb  # noqa: E402
import scaling_scene as ss  # noqa: E402

THRESHOLDS = (0.10, 0.05, 0.03, 0.02)
SLOPES = (0.05, 0.03, 0.02)  # the thresholds whose log-log slopes are reported and plotted
STOP_CONVERGENCE = 0.99  # a run ends here, at the last threshold or at its time cap
# cluster_splits=0 (the default): the grid's clusters; bench_open.py compares 3 splits.
SETTINGS = dict(tile_size=8, shoot_level=3, ambient=True, target_convergence=0.999, max_iterations=1000000,
                cluster_splits=int(os.environ.get("RADBAKE_CLUSTER_SPLITS", "0")))


def run_one(split, clusters, cap_s):
    st, truth, lit = ss.lit_truth(rb)
    tri, bary = ss.locate(ss.REFERENCE["split"], st)
    scene = ss.scenes.add_meshes(rb, ss.scenes.box_grid_room(ss.REFERENCE["split"], split))
    t0 = time.perf_counter()
    solver = rb.Solver(scene, rb.Settings(shooter_clusters=clusters, **SETTINGS))
    setup = time.perf_counter() - t0
    paused, curve, step, stats = 0.0, [], 1, {}
    while True:
        more = solver.step(step)
        p0 = time.perf_counter()
        r = solver.snapshot()
        got = r.sample(0, tri, bary) @ ss.LUM
        e = got[lit] / truth[lit] - 1.0
        stats = r.stats
        paused += time.perf_counter() - p0
        wall = time.perf_counter() - t0 - paused
        curve.append(dict(t=wall, it=stats["iterations"], conv=stats["shot_fraction"],
                          rms=float(np.sqrt(np.mean(e ** 2))), bias=float(e.mean())))
        if not more or wall > cap_s or curve[-1]["rms"] < THRESHOLDS[-1] or curve[-1]["conv"] >= STOP_CONVERGENCE:
            break
        step = max(step + 1, int(step * 1.4))
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
    return dict(split=split, clusters=clusters, triangles=stats["triangles"], elements=stats["elements"],
                clusters_n=stats["clusters"], setup_s=setup, curve=curve, peak_rss=rss,
                phases=stats["seconds"]["gpu_phases"], post_s=stats["seconds"]["post"],
                updates=stats["element_updates"], solve_s=stats["seconds"]["solve"],
                readbacks=stats["readbacks"], cluster_shots=stats["cluster_shots"])


def time_to(curve, thr):
    for c in curve:
        if c["rms"] <= thr:
            return c["t"]
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--splits", default="1,3,7,16,32")
    ap.add_argument("--off-splits", default="1,3,7", help="sizes also run with clusters off")
    ap.add_argument("--cap", type=float, default=600.0, help="seconds per run (clusters off: half)")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    ap.add_argument("--replot", action="store_true", help="tables and plot again from results/scaling.json")
    a = ap.parse_args()
    if a.replot:
        with open(os.path.join(RESULTS, "scaling.json")) as f:
            z = json.load(f)
        write_outputs(z["runs"], z["device"], z["load"], z.get("date"))   # the runs' own date
        return
    if a.one:
        split, clusters = a.one.split(":")
        print(json.dumps(run_one(int(split), clusters == "on", a.cap)))
        return
    os.makedirs(RESULTS, exist_ok=True)
    device = rb.gpu_info()
    load = os.getloadavg()
    runs = []
    jobs = [(int(s), "on") for s in a.splits.split(",")] + [(int(s), "off") for s in a.off_splits.split(",") if s]
    for split, mode in jobs:
        out = subprocess.run([sys.executable, __file__, "--one", f"{split}:{mode}", "--cap", str(a.cap if mode == "on" else a.cap / 2)],
                             capture_output=True, text=True, check=True)
        run = json.loads(out.stdout.strip().splitlines()[-1])
        runs.append(run)
        save_json(runs, device, load)  # a run cut short keeps what it measured
        tt = [time_to(run["curve"], t) for t in THRESHOLDS]
        print(f"split {split:2d} clusters {mode:3s}: {run['triangles']:7d} triangles {run['elements']:8d} elements, "
              f"to 10/5/3/2% RMS: {tt}, last {run['curve'][-1]}, peak {run['peak_rss'] / 1e6:.0f} MB", flush=True)
    write_outputs(runs, device, load)


def slope(runs, thr):
    pts = [(r["triangles"], time_to(r["curve"], thr)) for r in runs if r["clusters"] and r["triangles"] >= 10000]
    pts = [(n, t) for n, t in pts if t]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    return float(np.polyfit(x, y, 1)[0])


def save_json(runs, device, load, stamp=None):
    with open(os.path.join(RESULTS, "scaling.json"), "w") as f:
        json.dump(dict(date=stamp or datetime.date.today().isoformat(), device=device, load=load,
                       host=platform.node(), runs=runs), f, indent=1)


def write_outputs(runs, device, load, stamp=None):
    stamp = stamp or datetime.date.today().isoformat()
    save_json(runs, device, load, stamp)
    with open(os.path.join(RESULTS, "scaling.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["triangles", "elements", "clusters"] + [f"t_{t * 100:.0f}pct" for t in THRESHOLDS] + ["final_rms", "final_s",
                    "iterations", "peak_rss_bytes_per_element", "map_s", "gather_s", "normalise_s", "select_s", "post_s"])
        for r in runs:
            c = r["curve"][-1]
            ph = r["phases"]
            w.writerow([r["triangles"], r["elements"], r["clusters"]] + [time_to(r["curve"], t) for t in THRESHOLDS] +
                       [c["rms"], c["t"], c["it"], r["peak_rss"] / r["elements"], ph["map"], ph["gather"],
                        ph["normalise"], ph["select"], r["post_s"]])
    lines = [f"# Scaling bench ({stamp})", "",
             f"Device: {device['renderer']} ({device['version']}), load average {load[0]:.2f} at start, "
             f"{os.cpu_count()} cores.", "",
             "| triangles | elements | clusters | " + " | ".join(f"to {t * 100:.0f}% RMS" for t in THRESHOLDS) +
             " | last RMS, bias (s, iterations) | peak RSS B/element | map / gather / normalise / select s |"
             " waits on the GPU per iteration |",
             "|---|---|---|" + "---|" * len(THRESHOLDS) + "---|---|---|---|"]
    for r in runs:
        c = r["curve"][-1]
        ph = r["phases"]
        tt = ["%.1f s" % t if t else "—" for t in (time_to(r["curve"], t) for t in THRESHOLDS)]
        lines.append(f"| {r['triangles']} | {r['elements']} | {'on (%d)' % r['clusters_n'] if r['clusters'] else 'off'} | "
                     f"{' | '.join(tt)} | {c['rms'] * 100:.1f}%, {c['bias'] * 100:+.1f}% ({c['t']:.0f} s, {c['it']}) | {r['peak_rss'] / r['elements']:.0f} | "
                     f"{ph['map']:.1f} / {ph['gather']:.1f} / {ph['normalise']:.1f} / {ph['select']:.1f} | "
                     + ("%.2f |" % (r["readbacks"] / max(c["it"], 1)) if "readbacks" in r else "— |"))
    for thr in SLOPES:
        s = slope(runs, thr)
        lines.append("")
        lines.append(f"Log-log slope of time to {thr * 100:.0f}% RMS against triangles (clusters on, >= 10 k): "
                     + ("%.2f" % s if s is not None else "not measured (a size did not reach it)"))
    with open(os.path.join(RESULTS, "scaling.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))
    plot(runs, device)


def _decorate(ax, xlabel, ylabel, title, legend_size):
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.legend(fontsize=legend_size)
    ax.grid(True, which="both", alpha=0.3)


def _plot_cycles(ax):
    """Cycles on the same family (bench_scaling_cycles.py, its own run): time to 5% RMS,
    with RadBake's from that run, where its results are there."""
    path = os.path.join(RESULTS, "scaling_cycles.json")
    if not os.path.exists(path):
        return
    import bench_scaling_cycles as bsc
    with open(path) as f:
        rows = sorted(json.load(f)["rows"], key=lambda r: r["triangles"])
    cyc = [(r["triangles"], bsc.cycles_time_to(r["cycles"]["curve"], 0.05)[0]) for r in rows]
    rad = [(r["triangles"], time_to(r["radbake"]["curve"], 0.05)) for r in rows]
    cyc, rad = [p for p in cyc if p[1]], [p for p in rad if p[1]]
    if cyc:
        ax.loglog(*zip(*cyc), ":^", color="tab:red", label="Cycles to 5% RMS (same-run pairs)")
    if rad:
        ax.loglog(*zip(*rad), ":v", color="tab:purple", label="RadBake to 5% RMS (same-run pairs)")


def plot(runs, device):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2))
    for mode, style in ((True, "-o"), (False, "--s")):
        sel = sorted((r for r in runs if r["clusters"] == mode), key=lambda r: r["triangles"])
        for thr, colour in zip(SLOPES, ("tab:blue", "tab:orange", "tab:green")):
            pts = [(r["triangles"], time_to(r["curve"], thr)) for r in sel]
            pts = [p for p in pts if p[1]]
            if pts:
                ax[0].loglog(*zip(*pts), style, color=colour,
                             label=f"to {thr * 100:.0f}% RMS, clusters {'on' if mode else 'off'}")
    _plot_cycles(ax[0])
    _decorate(ax[0], "triangles", "seconds (setup + solve)", "Time to error against scene size", 8)
    for r in sorted(runs, key=lambda r: (not r["clusters"], r["triangles"])):
        ts = [c["t"] for c in r["curve"]]
        es = [c["rms"] * 100 for c in r["curve"]]
        ax[1].loglog(ts, es, "-" if r["clusters"] else "--",
                     label=f"{r['triangles'] // 1000 or r['triangles'] / 1000:.3g} k, clusters {'on' if r['clusters'] else 'off'}")
    _decorate(ax[1], "seconds", "RMS error (%)", "Error against time", 7)
    fig.suptitle(f"RadBake scaling on {device['renderer'].split(' (')[0]}", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(RESULTS, "scaling.png"), dpi=90)


if __name__ == "__main__":
    main()
