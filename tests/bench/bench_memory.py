"""Memory: peak resident memory per element, phase by phase, against scene size (issue 10,
goal 3). Not a test.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_memory.py [--splits 3,7,16,32]

The scaling bench's scene family (scaling_scene.py, 14 k ... 198 k triangles at tile 8),
each size in its own process. Phases: setup (Solver()), solve (10 iterations), result
(result(): the read-back, then the engine is freed), pages (every page image, one at a
time, as an add-on or EXR writer reads them), sample (400 points), save_exr. Peak RSS
(VmHWM) is reset before every phase (/proc/self/clear_refs), so each phase's peak is its
own. "base" is the process before the Solver: Python, numpy, the scene and the mapped
libraries (Mesa's llvmpipe among them); with llvmpipe the GPU buffers are host memory, so
they count here, as they would not on a hardware GPU.
"""
import argparse
import datetime
import json
import os
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
sys.path.insert(0, HERE)
import radbake_core as rb  # noqa: E402
import scaling_scene as ss  # noqa: E402

PHASES = ("setup", "solve", "result", "pages", "sample", "save_exr")
SETTINGS = dict(tile_size=8, shoot_level=3, ambient=True, max_iterations=10)


def _status():
    out = {}
    with open("/proc/self/status") as f:
        for line in f:
            k, v = line.split(":", 1)
            if k in ("VmRSS", "VmHWM"):
                out[k] = int(v.split()[0]) * 1024
    return out


def _reset_peak():
    with open("/proc/self/clear_refs", "w") as f:
        f.write("5")


def run_one(split):
    scene = ss.scenes.add_meshes(rb, ss.scenes.box_grid_room(ss.REFERENCE["split"], split))
    st = ss.sample_points()
    tri, bary = ss.locate(ss.REFERENCE["split"], st)
    est = rb.estimate_memory(scene, rb.Settings(**SETTINGS))  # before anything is allocated
    base = _status()["VmRSS"]
    peaks, held = {}, {}
    state = {}

    def phase(name, fn):
        _reset_peak()
        fn()
        s = _status()
        peaks[name], held[name] = s["VmHWM"], s["VmRSS"]

    phase("setup", lambda: state.update(solver=rb.Solver(scene, rb.Settings(**SETTINGS))))
    phase("solve", lambda: state["solver"].step(10))
    phase("result", lambda: state.update(result=state["solver"].result()))
    r = state["result"]

    texels = []

    def pages():
        for k in range(len(r.pages)):
            texels.append(r.pages[k].shape[0] ** 2)  # made, converted, dropped
    phase("pages", pages)
    phase("sample", lambda: r.sample(0, tri, bary))
    with tempfile.TemporaryDirectory() as d:
        phase("save_exr", lambda: r.save_exr(os.path.join(d, "bake")))
    stats = r.stats
    return dict(split=split, triangles=stats["triangles"], elements=stats["elements"], texels=sum(texels),
                base=base, peak=peaks, held=held, overall_peak=max(peaks.values()),
                estimate=est["peak_bytes_software"], estimate_stats=stats["memory_estimate_bytes"])


def write_outputs(runs, device, load):
    os.makedirs(RESULTS, exist_ok=True)
    with open(os.path.join(RESULTS, "memory.json"), "w") as f:
        json.dump(dict(date=datetime.date.today().isoformat(), device=device, load=load, runs=runs), f, indent=1)
    lines = [f"# Peak RSS per element ({datetime.date.today().isoformat()}, {device['renderer']}, "
             f"load {load[0]:.1f} on {os.cpu_count()} CPUs)", "",
             "Bytes per element; each phase's own peak (VmHWM reset before it). `base`: the process before "
             "the Solver (Python, numpy, scene, libraries). `peak − base`: what the bake itself adds at its "
             "highest. `estimated`: `rb.estimate_memory` before the bake (the growth it predicts), and its ratio to "
             "peak − base.", "",
             "| triangles | elements | page texels / element | base | " + " | ".join(PHASES) +
             " | peak | peak − base | estimated (rb.estimate_memory) | held after the bake |",
             "|---:|---:|---:|---:|" + "---:|" * len(PHASES) + "---:|---:|---:|---:|"]
    for r in runs:
        n = r["elements"]
        cells = [f"{r['peak'][p] / n:.0f}" for p in PHASES]
        lines.append(f"| {r['triangles']} | {n} | {r['texels'] / n:.2f} | {r['base'] / n:.0f} | " + " | ".join(cells) +
                     f" | **{r['overall_peak'] / n:.0f}** | {(r['overall_peak'] - r['base']) / n:.0f} | "
                     f"{r['estimate'] / n:.0f} ({r['estimate'] / (r['overall_peak'] - r['base']):.2f}x) | "
                     f"{(r['held']['save_exr'] - r['base']) / n:.0f} |")
    with open(os.path.join(RESULTS, "memory.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--splits", default="3,7,16,32")
    ap.add_argument("--one", type=int, help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.one is not None:
        print(json.dumps(run_one(a.one)))
        return
    device, load = rb.gpu_info(), os.getloadavg()
    runs = []
    for split in (int(s) for s in a.splits.split(",")):
        out = subprocess.run([sys.executable, __file__, "--one", str(split)], capture_output=True, text=True, check=True)
        runs.append(json.loads(out.stdout.strip().splitlines()[-1]))
        print(f"split {split}: {runs[-1]['triangles']} triangles, peak {runs[-1]['overall_peak'] / 1e6:.0f} MB", flush=True)
    write_outputs(runs, device, load)


if __name__ == "__main__":
    main()
