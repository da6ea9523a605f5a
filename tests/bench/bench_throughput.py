"""Throughput benchmark of the GPU solver on the built-in demo room (issue 2, "Benchmark").

Not a test (never collected by pytest).  For each case it bakes scenes.demo_room(rb, n) to
target_convergence = 0.99 and reports, from result.stats:
  element updates / s  = stats['element_updates'] / seconds['solve']
  time to 99 %         = seconds['solve'] when stop_reason == 'converged' (shot_fraction >= 0.99)
  time / iteration     = seconds['solve'] / iterations
  setup                = seconds['setup'] (atlas layout + preprocess raster)
and ratios of every case to the first one, measured in this one run.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_throughput.py [--repeat 1] [--full]
"""
import argparse
import csv
import datetime
import os
import platform
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import radbake_core as rb  # noqa: E402
import scenes  # noqa: E402  (tests/python/scenes.py)

# (label, room subdivision n, tile_size).  n = faces split n x n; the block is fixed.
CASES = [("room n=2, tile 16", 2, 16),
         ("room n=4, tile 16", 4, 16)]
EXTRA = [("room n=2, tile 32", 2, 32)]     # --full: 4.4x the elements per triangle (~2 min)
RESULTS = os.path.join(HERE, "results")


def run_case(n, tile, repeat):
    best = None
    for _ in range(repeat):
        scene, _ids = scenes.demo_room(rb, n)
        settings = rb.Settings(tile_size=tile, target_convergence=0.99, max_iterations=100000)
        t0 = time.perf_counter()
        result = rb.bake(scene, settings)
        wall = time.perf_counter() - t0
        st = result.stats
        sec = st["seconds"]
        row = {
            "triangles": st["triangles"], "elements": st["elements"],
            "shooter_elements": st.get("shooter_elements", ""),
            "iterations": st["iterations"], "shot_fraction": st["shot_fraction"],
            "stop_reason": st["stop_reason"], "setup_s": sec["setup"], "solve_s": sec["solve"],
            "post_s": sec["post"], "wall_s": wall,
            "element_updates": st["element_updates"],
            "updates_per_s": st["element_updates"] / sec["solve"],
            "ms_per_iteration": 1e3 * sec["solve"] / max(st["iterations"], 1),
            "time_to_99_s": sec["solve"] if st["stop_reason"] == "converged" else float("nan"),
        }
        if best is None or row["solve_s"] < best["solve_s"]:
            best = row
    return best


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=1, help="runs per case, the fastest is kept")
    ap.add_argument("--full", action="store_true", help="also the tile-32 case")
    args = ap.parse_args()
    gpu = rb.gpu_info()
    print("device:", gpu)
    print(f"host: {platform.node()} {platform.machine()}, {os.cpu_count()} CPUs")
    rows = []
    for label, n, tile in CASES + (EXTRA if args.full else []):
        r = run_case(n, tile, args.repeat)
        r.update(case=label, n=n, tile_size=tile)
        rows.append(r)
        print(f"  {label}: {r['solve_s']:.2f} s, {r['iterations']} it", flush=True)
    base = rows[0]
    for r in rows:
        r["updates_per_s_vs_first"] = r["updates_per_s"] / base["updates_per_s"]
        r["time_to_99_vs_first"] = r["time_to_99_s"] / base["time_to_99_s"]
        r["elements_vs_first"] = r["elements"] / base["elements"]

    head = ("| case | triangles | elements | iterations | setup s | solve s (= time to 99%) "
            "| ms / iteration | Mupdates/s | throughput vs first | time-to-99% vs first |")
    lines = [head, "|" + "---|" * 10]
    for r in rows:
        lines.append(
            f"| {r['case']} | {r['triangles']} | {r['elements']} | {r['iterations']} "
            f"| {r['setup_s']:.3f} | {r['time_to_99_s']:.2f} | {r['ms_per_iteration']:.2f} "
            f"| {r['updates_per_s'] / 1e6:.1f} | {r['updates_per_s_vs_first']:.2f}x "
            f"| {r['time_to_99_vs_first']:.2f}x |")
    table = "\n".join(lines)
    print(table)

    os.makedirs(RESULTS, exist_ok=True)
    cols = ["case", "n", "tile_size", "triangles", "elements", "shooter_elements", "iterations",
            "shot_fraction", "stop_reason", "setup_s", "solve_s", "post_s", "wall_s",
            "element_updates", "updates_per_s", "ms_per_iteration", "time_to_99_s",
            "updates_per_s_vs_first", "time_to_99_vs_first", "elements_vs_first"]
    with open(os.path.join(RESULTS, "throughput.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, cols)
        w.writeheader()
        for r in rows:
            w.writerow({k: r[k] for k in cols})
    device = f"{gpu.get('renderer')} ({gpu.get('vendor')}, GL {gpu.get('version')})"
    with open(os.path.join(RESULTS, "throughput.md"), "w") as f:
        f.write("# Throughput: demo room, target_convergence 0.99\n\n")
        f.write(f"Run {datetime.datetime.now().isoformat(timespec='seconds')} on "
                f"{platform.node()} ({os.cpu_count()} CPUs), device: {device}, "
                f"fastest of {args.repeat} run(s) per case.\n\n")
        f.write(table + "\n\n")
        f.write("Element updates = receiver texels updated summed over shooter elements that "
                "rendered a map and gathered (stats['element_updates']; shots replayed from the "
                "shot cache update every element from a stored row and are not counted: "
                "stats['replayed_shots']); throughput = updates / solve seconds. Ratios are "
                "against the first row, measured in the same run.\n")


if __name__ == "__main__":
    main()
