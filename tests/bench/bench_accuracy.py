"""Accuracy versus time: RadBake settings sweep and Cycles sample sweep (issue 6).

Not a test (never collected by pytest).  Run from the repository root:
    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_accuracy.py [--no-cycles]

Scenes and their ground truth:
  point_plane      point light I=10 W/sr at h=1 m over a 8 m plane, rho=0.5:
                   B = rho I h / (h^2 + r^2)^1.5 (closed form)
  emissive_square  1 m square, exitance 100 W/m², 1 m over a 6 m plane, rho=0.6:
                   B = rho M F(dA -> parallel rectangle) (closed form)
  cornell          scenes.demo_room(rb, 2): white room, red/green walls, ceiling lamp, box;
                   CPU reference solver (subdivisions=10, source_samples=4), room surface
                   (6x6 differs from 10x10 by 0.50% RMS, 8x8 by 0.33%)
  furnace          closed 2 m cube, every face E=1, rho=0.5: B = E/(1-rho) (RadBake only:
                   Cycles' answer would be the bounce-limited path sum, not a comparison of
                   lighting)
Error per bake: relative error of the luminance 0.3R+0.59G+0.11B at fixed random sample
points where the truth is above 5 % of its maximum ("lit"): RMS and 95th percentile.
Time: wall-clock seconds of rb.bake (setup + solve + post) and of bpy.ops.object.bake
(BVH build included), both on this machine in this run.
"""
import argparse
import csv
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
RESULTS = os.path.join(HERE, "results")
sys.path.insert(0, os.path.join(os.path.dirname(HERE), "python"))
import radbake_core as rb  # noqa: E402
import scenes  # noqa: E402  (tests/python/scenes.py)

TIME_CAP_S = 30.0       # time_limit_s of every RadBake bake: keeps the sweep bounded
LUM = np.array([0.3, 0.59, 0.11])


# ---------------------------------------------------------------- scenes and truth
def _mesh(name, P, T, rho, emission=0.0, receiver=False):
    rho = np.broadcast_to(np.asarray(rho, float), (len(T), 3)).copy() if np.ndim(rho) < 2 \
        else np.asarray(rho, float)
    em = np.broadcast_to(np.asarray(emission, float), (len(T), 3)).copy() \
        if np.ndim(emission) < 2 else np.asarray(emission, float)
    return {"name": name, "P": P, "T": T, "rho": rho, "emission": em, "receiver": receiver}


def point_plane():
    rho, h, inten = 0.5, 1.0, 10.0
    P, T = scenes.grid(4.0, 16)
    xy = np.random.default_rng(1).uniform(-2.5, 2.5, (300, 2))
    tri, bary = scenes.locate(P, T, xy)
    truth = rho * inten * h / (h * h + (xy ** 2).sum(1)) ** 1.5
    return {"meshes": [_mesh("plane", P, T, rho, receiver=True)],
            "lights": [((0.0, 0.0, h), inten)], "tri": tri, "bary": bary,
            "truth": lambda: truth, "bounces": 1}


def emissive_square():
    c = scenes.emissive_square()
    return {"meshes": [_mesh("plane", c["P"], c["T"], c["rho"], receiver=True),
                       _mesh("emitter", c["Pe"], c["Te"], 0.0, c["exitance"])],
            "lights": [], "tri": c["tri"], "bary": c["bary"], "truth": lambda: c["truth"], "bounces": 1}


def cornell():
    # Same geometry and materials as scenes.demo_room(rb, 2), kept as arrays for Cycles.
    n = 2
    P, T = scenes.box((-1, -1, 0), (1, 1, 2), n)
    per = len(T) // 6
    rho = np.full((len(T), 3), 0.75)
    rho[4 * per:5 * per] = (0.63, 0.06, 0.04)
    rho[5 * per:6 * per] = (0.15, 0.48, 0.09)
    Pe, Te = scenes.grid(0.25, 1, z=1.999, down=True)
    Pb, Tb = scenes.box((-0.6, -0.3, 0.0), (0.0, 0.3, 0.9), 2, inward=False)
    meshes = [_mesh("room", P, T, rho, receiver=True),
              _mesh("lamp", Pe, Te, 0.0, (40.0, 36.0, 30.0)),
              _mesh("block", Pb, Tb, 0.7)]
    return _reference_scene(meshes, len(T), 3, 64, subdivisions=10, source_samples=4)


def _reference_scene(meshes, tri_count, seed, bounces, **solve):
    """A room whose truth is the CPU reference on mesh 0, at 300 fixed random points."""
    rng = np.random.default_rng(seed)
    tri = rng.integers(0, tri_count, 300)
    bary = rng.dirichlet((2, 2, 2), 300)[:, 1:]

    def truth():
        t0 = time.perf_counter()
        ref = rb.reference_solve(build(meshes, []), **solve)
        print(f"  reference solve ({solve['subdivisions']}x{solve['subdivisions']} per triangle): "
              f"{time.perf_counter() - t0:.1f} s, {ref.stats['elements']} elements", flush=True)
        return ref.sample(0, tri, bary) @ LUM
    return {"meshes": meshes, "lights": [], "tri": tri, "bary": bary, "truth": truth,
            "bounces": bounces}


def office():
    # The hard case of the stability suite at a bright office's reflectance: white room
    # rho = 0.9 (mean 0.887 with the panel: the planner turns shot normalisation on), a 0.6 m
    # panel hanging 1 cm under the ceiling with its black back across the gap. Truth: the CPU
    # reference, 16x16 elements per triangle (8x8 differs from it by 1.6% in the mean).
    P, T = scenes.box((-1, -1, 0), (1, 1, 2), 1)
    Pe, Te = scenes.grid(0.3, 1, z=1.99, down=True)
    meshes = [_mesh("room", P, T, np.full((len(T), 3), 0.9), receiver=True),
              _mesh("panel", Pe, Te, 0.0, 10.0)]
    return _reference_scene(meshes, len(T), 5, 128, subdivisions=16, source_samples=8)


def furnace():
    e, rho = 1.0, 0.5
    P, T = scenes.box((-1, -1, -1), (1, 1, 1), 2)
    rng = np.random.default_rng(4)
    tri = rng.integers(0, len(T), 200)
    bary = rng.dirichlet((2, 2, 2), 200)[:, 1:]
    return {"meshes": [_mesh("cube", P, T, rho, e, receiver=True)], "lights": [], "tri": tri,
            "bary": bary, "truth": lambda: np.full(len(tri), e / (1 - rho)), "bounces": 0}


def build(meshes, lights):
    scene = rb.Scene()
    for m in meshes:
        em = m["emission"] if m["emission"].max() > 0 else None
        scene.add_mesh(m["P"], m["T"], reflectance=m["rho"], emission=em, name=m["name"])
    for pos, inten in lights:
        scene.add_point_light(pos, inten)
    return scene


# One-at-a-time sweeps around a base point per scene (dicts of Settings keywords).  The
# analytic planes need only the emitters to shoot (nothing else is seen by the receiver), so
# their base stops after the emitters; their target_convergence points show what the
# stopping rule costs there.  Cycles sample counts are chosen to fit the time budget.
SCENES = {
    "point_plane": (point_plane, dict(tile_size=16, max_iterations=1),
                    [dict(tile_size=8), dict(tile_size=32), dict(visibility_resolution=128),
                     dict(visibility_resolution=256), dict(visibility_resolution=1024),
                     dict(target_convergence=0.9, max_iterations=100000)],
                    [1, 4, 16]),
    "emissive_square": (emissive_square, dict(tile_size=16, max_iterations=2),
                        [dict(tile_size=8), dict(tile_size=32), dict(shoot_level=0),
                         dict(shoot_level=1), dict(shoot_level=2),
                         dict(visibility_resolution=128), dict(visibility_resolution=1024),
                         dict(target_convergence=0.9, max_iterations=100000)],
                        [1, 4, 16, 64]),
    "cornell": (cornell, dict(tile_size=16, target_convergence=0.99),
                [dict(tile_size=8), dict(shoot_level=2), dict(visibility_resolution=128),
                 dict(visibility_resolution=1024), dict(target_convergence=0.9),
                 # Refinement at shadow boundaries is on by default (one level): what it costs
                 # and buys here, and a second level.
                 dict(target_convergence=0.999), dict(subdivision_levels=0),
                 dict(subdivision_levels=2), dict(form_factor="disc"),
                 # The ambient term (eqs. 4-6) stands in for the unshot light of a closed
                 # room, so an early stop keeps its mean: the cheap end of the curve.
                 dict(ambient=True, target_convergence=0.9), dict(ambient=True, tile_size=8),
                 dict(ambient=True, tile_size=8, target_convergence=0.9),
                 # A 128-texel map is as accurate here as 512 at a third of the map's cost.
                 dict(ambient=True, visibility_resolution=128, target_convergence=0.97),
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.97),
                 # Without the shot cache, merged blocks and the half-resolution reflected-light
                 # map: the path of scenes too large for the cache (re-shots one level coarser).
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.97, shot_cache_mb=0,
                      merge_tolerance=0.0, reflected_resolution=256),
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.98),
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.98, merge_tolerance=0.2),
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.98, merge_tolerance=0.2,
                      subdivision_levels=0),
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.97, subdivision_levels=0),
                 dict(ambient=True, visibility_resolution=256, target_convergence=0.99),
                 dict(ambient=True, visibility_resolution=64, tile_size=8, target_convergence=0.8),
                 # Tile 8 converges to ~4.5% (its discretisation): the 5% end of the curve.
                 dict(ambient=True, visibility_resolution=64, tile_size=8, target_convergence=0.95),
                 dict(ambient=True, visibility_resolution=64, tile_size=8, target_convergence=0.97),
                 dict(ambient=True, visibility_resolution=64, shoot_level=4, target_convergence=0.8)],
                [4, 16, 64, 256, 1024]),
    "office": (office, dict(tile_size=16, target_convergence=0.99),
               [dict(tile_size=8), dict(tile_size=32), dict(shoot_level=2),
                dict(target_convergence=0.9), dict(target_convergence=0.999),
                dict(normalize_shots=False), dict(form_factor="disc"),
                dict(subdivision_levels=0), dict(ambient=True, target_convergence=0.9),
                dict(ambient=True, tile_size=8), dict(ambient=True, tile_size=8, target_convergence=0.9),
                dict(visibility_resolution=128), dict(ambient=True, visibility_resolution=128, target_convergence=0.97),
                dict(ambient=True, visibility_resolution=128, target_convergence=0.97, shot_cache_mb=0,
                     merge_tolerance=0.0, reflected_resolution=128),
                dict(ambient=True, visibility_resolution=64, tile_size=8, target_convergence=0.9)],
               [4, 16, 64, 256, 1024]),
    "furnace": (furnace, dict(tile_size=16, target_convergence=0.99),
                [dict(tile_size=8), dict(target_convergence=0.9),
                 dict(target_convergence=0.999)],
                []),
}
DEFAULTS = dict(tile_size=32, shoot_level=3, visibility_resolution=512,
                target_convergence=0.99, max_iterations=1000)


def errors(got, truth):
    lit = truth > 0.05 * truth.max()
    signed = np.nan_to_num(got[lit] / truth[lit] - 1.0, nan=1.0)
    rel = np.abs(signed)
    errors.bias = float(np.mean(signed))     # mean signed error, reported beside RMS
    return float(np.sqrt(np.mean(rel ** 2))), float(np.percentile(rel, 95)), int(lit.sum())


def radbake_point(sc, kw):
    cfg = dict(DEFAULTS, **kw)
    settings = rb.Settings(time_limit_s=TIME_CAP_S, **cfg)
    scene = build(sc["meshes"], sc["lights"])
    t0 = time.perf_counter()
    result = rb.bake(scene, settings)
    wall = time.perf_counter() - t0
    rid = next(i for i, m in enumerate(sc["meshes"]) if m["receiver"])
    got = result.sample(rid, sc["tri"], sc["bary"]) @ LUM
    return cfg, result, wall, got


# ---------------------------------------------------------------- run
def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--no-cycles", action="store_true")
    ap.add_argument("--scenes", default=",".join(SCENES))
    ap.add_argument("--keep", help="folder to keep the Cycles spec/output JSON in")
    ap.add_argument("--replot", action="store_true", help="the plots again from results/accuracy.csv")
    args = ap.parse_args()
    if args.replot:
        replot()
        return
    gpu = rb.gpu_info()
    device = f"{gpu.get('renderer')} ({gpu.get('vendor')}, GL {gpu.get('version')})"
    print("device:", gpu, flush=True)
    host = f"{platform.node()} ({os.cpu_count()} CPUs, load {os.getloadavg()[0]:.1f})"
    rows, cyc_spec, ctx = [], [], {}
    # Warm-up: the first bake of a process at a given tile size pays EGL context and shader
    # compilation (~0.25 s on llvmpipe), which would otherwise land on one sweep point.
    P, T = scenes.grid(1.0, 1)
    warm = rb.Scene()
    warm.add_mesh(P, T, reflectance=0.5)
    warm.add_point_light((0, 0, 1), 1.0)
    for tile in (8, 16, 32):
        rb.bake(warm, rb.Settings(tile_size=tile, max_iterations=1))
    t_start = time.perf_counter()
    for name in args.scenes.split(","):
        make, base, variants, cyc_samples = SCENES[name]
        sc = make()
        truth = sc["truth"]()
        ctx[name] = (sc, truth)
        print(f"{name}:", flush=True)
        base_uvs = None
        for var in [{}] + variants:
            kw = dict(base, **var)
            cfg, result, wall, got = radbake_point(sc, kw)
            rms, p95, nlit = errors(got, truth)
            st = result.stats
            label = "base" if not var else ",".join(f"{k}={v}" for k, v in var.items())
            rows.append({"scene": name, "engine": "radbake", "setting": label,
                         "tile_size": cfg["tile_size"], "shoot_level": cfg["shoot_level"],
                         "visibility_resolution": cfg["visibility_resolution"],
                         "target_convergence": cfg["target_convergence"],
                         "max_iterations": cfg["max_iterations"], "samples": "",
                         "iterations": st["iterations"], "shot_fraction": st["shot_fraction"],
                         "stop_reason": st["stop_reason"], "seconds": wall,
                         "solve_s": st["seconds"]["solve"], "rms_rel": rms, "p95_rel": p95,
                         "bias_rel": errors.bias, "lit_points": nlit})
            print(f"  radbake {label:42s} {wall:7.2f} s  RMS {100 * rms:6.2f}%  "
                  f"p95 {100 * p95:6.2f}%  bias {100 * errors.bias:+6.2f}%  it {st['iterations']} ({st['stop_reason']})",
                  flush=True)
            if not var:
                rid = next(i for i, m in enumerate(sc["meshes"]) if m["receiver"])
                page = result.pages[int(result.page_of(rid)[0])]
                base_uvs = (result.uvs(rid), page.shape[:2])
        if cyc_samples:
            uvs, page = base_uvs
            cyc_spec.append({
                "name": name, "bounces": sc["bounces"], "samples": cyc_samples,
                "tile": base["tile_size"],
                "page": list(page), "uvs_receiver": uvs.tolist(),
                "sample_tri": sc["tri"].tolist(), "sample_bary": sc["bary"].tolist(),
                "point_lights": [{"position": list(p), "intensity": i}
                                 for p, i in sc["lights"]],
                "meshes": [{"name": m["name"], "positions": m["P"].tolist(),
                            "triangles": m["T"].tolist(), "rho": m["rho"].tolist(),
                            "emission": m["emission"].tolist(),
                            "uvs": uvs.tolist() if m["receiver"] else None}
                           for m in sc["meshes"]]})
    blender = "not run"
    if cyc_spec and not args.no_cycles:
        with tempfile.TemporaryDirectory() as tmp:
            tmp = args.keep or tmp
            spec_path, out_path = os.path.join(tmp, "spec.json"), os.path.join(tmp, "out.json")
            with open(spec_path, "w") as f:
                json.dump({"scenes": cyc_spec}, f)
            cmd = ["blender", "-b", "--factory-startup", "--python-exit-code", "1",
                   "--python", os.path.join(HERE, "cycles_bake.py"), "--", spec_path, out_path]
            proc = subprocess.run(cmd, capture_output=True, text=True)
            for line in proc.stdout.splitlines():
                if line.startswith("CYCLES"):
                    print(" ", line)
            if proc.returncode != 0:
                print(proc.stdout[-3000:], proc.stderr[-3000:])
                raise SystemExit("cycles_bake.py failed")
            with open(out_path) as f:
                cyc = json.load(f)
        blender = f"Blender {cyc['blender']} Cycles CPU"
        for spec in cyc_spec:
            name = spec["name"]
            sc, truth = ctx[name]
            rid = next(i for i, m in enumerate(sc["meshes"]) if m["receiver"])
            rho = sc["meshes"][rid]["rho"][sc["tri"]]
            for entry in cyc[name]:
                got = (rho * np.asarray(entry["irradiance"])) @ LUM    # B = rho E
                rms, p95, nlit = errors(got, truth)
                rows.append({"scene": name, "engine": "cycles",
                             "setting": f"samples={entry['samples']}",
                             "samples": entry["samples"], "seconds": entry["seconds"],
                             "rms_rel": rms, "p95_rel": p95, "bias_rel": errors.bias,
                             "lit_points": nlit})
                print(f"  {name} cycles {entry['samples']:4d} spp {entry['seconds']:7.2f} s  "
                      f"RMS {100 * rms:6.2f}%  p95 {100 * p95:6.2f}%  "
                      f"bias {100 * errors.bias:+6.2f}%", flush=True)
    total = time.perf_counter() - t_start
    write_outputs(rows, device, host, blender, total)


# ---------------------------------------------------------------- outputs
def time_to(rows, scene, engine, thr):
    ts = [r["seconds"] for r in rows
          if r["scene"] == scene and r["engine"] == engine and r["rms_rel"] <= thr]
    return min(ts) if ts else None


def speed_lines(rows):
    out = []
    for scene in dict.fromkeys(r["scene"] for r in rows):
        if not any(r["engine"] == "cycles" and r["scene"] == scene for r in rows):
            continue
        parts = []
        for thr in (0.02, 0.05):
            tr, tc = time_to(rows, scene, "radbake", thr), time_to(rows, scene, "cycles", thr)
            if tr and tc:
                s = f"{100 * thr:.0f}% RMS: RadBake {tr:.2f} s, Cycles {tc:.2f} s -> {tc / tr:.1f}x"
            else:
                s = (f"{100 * thr:.0f}% RMS: RadBake {'%.2f s' % tr if tr else 'not reached'}, "
                     f"Cycles {'%.2f s' % tc if tc else 'not reached'}")
            parts.append(s)
        out.append(f"{scene}: " + "; ".join(parts))
    return out


def write_outputs(rows, device, host, blender, total):
    os.makedirs(RESULTS, exist_ok=True)
    cols = ["scene", "engine", "setting", "tile_size", "shoot_level", "visibility_resolution",
            "target_convergence", "max_iterations", "samples", "iterations", "shot_fraction",
            "stop_reason", "seconds", "solve_s", "rms_rel", "p95_rel", "bias_rel", "lit_points"]
    with open(os.path.join(RESULTS, "accuracy.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, cols, restval="")
        w.writeheader()
        w.writerows(rows)
    speed = speed_lines(rows)
    print("\nTime to reach an RMS error (fastest point at or under it; ratio Cycles / RadBake):")
    for s in speed:
        print(" ", s)
    stamp = datetime.datetime.now().isoformat(timespec="seconds")
    with open(os.path.join(RESULTS, "accuracy.md"), "w") as f:
        f.write(f"# Accuracy versus time\n\nRun {stamp} on {host}; RadBake device: {device}; "
                f"{blender}. Whole bench {total:.0f} s. The machine was shared with other "
                "jobs, so the timings are noisy (ratios are from one run).\n\n")
        f.write("Error: relative error of luminance at fixed sample points where the truth is "
                "above 5 % of its maximum. Time: wall seconds of the bake call.\n\n")
        f.write("## Time to reach 2 % and 5 % RMS\n\n")
        for s in speed:
            f.write(f"- {s}\n")
        f.write("\n## All points\n\n| scene | engine | setting | iterations | stop | seconds "
                "| RMS % | p95 % | bias % |\n|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            f.write(f"| {r['scene']} | {r['engine']} | {r['setting']} | "
                    f"{r.get('iterations', '')} | {r.get('stop_reason', '')} | "
                    f"{r['seconds']:.2f} | {100 * r['rms_rel']:.2f} | {100 * r['p95_rel']:.2f} | {100 * r['bias_rel']:+.2f} |\n")
    plot(rows, device)


def _point_label(setting):
    """The knob's value; for a point that sets several knobs, the others too (short names)."""
    parts = setting.split(",")
    if len(parts) == 1:
        return setting.split("=")[1]
    short = {"tile_size": "tile", "target_convergence": "conv", "visibility_resolution": "map",
             "merge_tolerance": "merge", "reflected_resolution": "refl", "shot_cache_mb": "cache"}
    return " ".join(f"{short.get(k, k)} {v}" for k, v in (q.split("=") for q in parts[1:]))


def replot():
    import re
    with open(os.path.join(RESULTS, "accuracy.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["seconds"], r["rms_rel"] = float(r["seconds"]), float(r["rms_rel"])
        r["samples"] = int(r["samples"]) if r["samples"] else None
    with open(os.path.join(RESULTS, "accuracy.md")) as f:
        m = re.search(r"RadBake device: (.*?);", f.read())
    plot(rows, m.group(1) if m else "unknown device")


def plot(rows, device):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for scene in dict.fromkeys(r["scene"] for r in rows):
        fig, ax = plt.subplots(figsize=(6.6, 3.6), dpi=80)
        rr = [r for r in rows if r["scene"] == scene and r["engine"] == "radbake"]
        groups = {}
        for r in rr:
            key = r["setting"].split("=")[0] if r["setting"] != "base" else "base"
            groups.setdefault(key, []).append(r)
        markers = {k: "o^sDvP*Xhp<>"[i % 12] for i, k in enumerate(groups)}
        for key, g in groups.items():
            ax.scatter([r["seconds"] for r in g], [100 * r["rms_rel"] for r in g],
                       marker=markers[key], label=f"RadBake {key}", zorder=3)
            for r in g:
                if key != "base":
                    ax.annotate(_point_label(r["setting"]),
                                (r["seconds"], 100 * r["rms_rel"]), fontsize=7,
                                xytext=(3, 3), textcoords="offset points")
        cr = sorted((r for r in rows if r["scene"] == scene and r["engine"] == "cycles"),
                    key=lambda r: r["samples"])
        if cr:
            ax.plot([r["seconds"] for r in cr], [100 * r["rms_rel"] for r in cr], "k.-",
                    label="Cycles (spp)")
            for r in cr:
                ax.annotate(str(r["samples"]), (r["seconds"], 100 * r["rms_rel"]), fontsize=7,
                            xytext=(3, -9), textcoords="offset points")
        for thr in (2, 5):
            ax.axhline(thr, color="grey", lw=0.6, ls="--")
            ax.text(0.01, thr, f"{thr}%", transform=ax.get_yaxis_transform(), fontsize=7,
                    va="bottom", color="grey")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("bake time (s, wall)")
        ax.set_ylabel("RMS relative error (%)")
        ax.set_title(f"{scene} — {device.split(' (')[0]}", fontsize=9)
        ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        ax.grid(True, which="both", lw=0.3)
        fig.tight_layout()
        fig.savefig(os.path.join(RESULTS, f"accuracy_{scene}.png"))
        plt.close(fig)


if __name__ == "__main__":
    main()
