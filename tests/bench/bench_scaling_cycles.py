"""Scaling against Cycles (issue 10): the scaling family of bench_scaling.py baked by RadBake
and by Cycles in one run, time to 10 / 5 / 3% RMS at the same 400 room points against the
same CPU reference, and peak memory. Not a test.

    PYTHONPATH=build/python /usr/bin/python3 tests/bench/bench_scaling_cycles.py [--splits 1,3,7]

RadBake: bench_scaling.py's run for each size (its own process, clusters on, setup + solve
wall clock). Cycles (Blender's, CPU, cycles_bake.py): the whole scene's lightmap — every
surface of the room and the boxes, one 6x6-texel tile per triangle (21 texels, as many as
RadBake's tile 8 gives it elements) — baked
as Diffuse Direct + Indirect at 1, 2, 4, ... samples, each bake timed alone (bpy.ops.object.bake:
scene sync and BVH build included); radiosity B = rho E at the points, read bilinearly from
the baked texels of each point's own tile. Peak memory: the largest RSS of the Blender process
(ru_maxrss of the children so far: sizes run smallest first).
"""
import argparse
import datetime
import json
import os
import resource
import subprocess
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
RESULTS = os.path.join(HERE, "results")
sys.path.insert(0, HERE)
import bench_scaling as bs  # noqa: E402
import radbake_core as rb  # noqa: E402
import scaling_scene as ss  # noqa: E402

# Cycles' texels per triangle: a 6x6 tile bakes 21 (the centres its right triangle covers),
# as many as RadBake's tile 8 gives it elements (~20 on this family): the same resolution.
TILE = 6
BOUNCES = 24  # a closed room of reflectance <= 0.7: 0.7^24 of the light is left out
THRESHOLDS = (0.10, 0.05, 0.03)


def atlas(n_tris):
    """UVs (T,3,2) putting triangle t in its own TILE x TILE square (a right triangle half a
    texel inside it: Cycles bakes the texels whose centre it covers), and the page (h, w)."""
    cols = int(np.ceil(np.sqrt(n_tris)))
    rows = int(np.ceil(n_tris / cols))
    t = np.arange(n_tris)
    o = np.stack([t % cols, t // cols], axis=1)[:, None, :] * TILE
    corners = np.array([[0.5, 0.5], [TILE - 0.5, 0.5], [0.5, TILE - 0.5]])
    size = np.array([cols * TILE, rows * TILE], dtype=float)
    return (o + corners[None]) / size, (rows * TILE, cols * TILE)


def cycles_spec(split, samples, st):
    meshes = ss.scenes.box_grid_room(ss.REFERENCE["split"], split)
    receivers = [m for m in meshes if m["emission"] is None]       # room first, then the boxes
    P, T, rho, base = [], [], [], 0
    for m in receivers:
        P.append(m["P"])
        T.append(m["T"] + base)
        rho.append(m["rho"])
        base += len(m["P"])
    P, T, rho = np.concatenate(P), np.concatenate(T), np.concatenate(rho)
    uvs, page = atlas(len(T))
    tri, bary = ss.locate(ss.REFERENCE["split"], st)                # room triangles come first
    lamp = next(m for m in meshes if m["emission"] is not None)
    spec = {"name": f"split{split}", "bounces": BOUNCES, "samples": samples, "tile": TILE,
            "page": list(page), "uvs_receiver": uvs.tolist(), "sample_tri": tri.tolist(),
            "sample_bary": bary.tolist(), "point_lights": [],
            "meshes": [{"name": "scene", "positions": P.tolist(), "triangles": T.tolist(),
                        "rho": rho.tolist(), "emission": np.zeros_like(rho).tolist(),
                        "uvs": uvs.tolist()},
                       {"name": "lamp", "positions": lamp["P"].tolist(), "triangles": lamp["T"].tolist(),
                        "rho": lamp["rho"].tolist(), "emission": lamp["emission"].tolist(), "uvs": None}]}
    ij = np.mgrid[0:TILE, 0:TILE].reshape(2, -1) + 0.5          # texel centres the triangle covers
    per_tri = int(np.count_nonzero(ij.sum(axis=0) <= TILE))
    return spec, rho[tri], len(T), per_tri * len(T)


def run_cycles(spec):
    with tempfile.TemporaryDirectory() as tmp:
        sp, op = os.path.join(tmp, "spec.json"), os.path.join(tmp, "out.json")
        with open(sp, "w") as f:
            json.dump({"scenes": [spec]}, f)
        proc = subprocess.run(["blender", "-b", "--factory-startup", "--python-exit-code", "1", "--python",
                               os.path.join(HERE, "cycles_bake.py"), "--", sp, op], capture_output=True, text=True)
        if proc.returncode != 0:
            print(proc.stdout[-3000:], proc.stderr[-3000:])
            raise SystemExit("cycles_bake.py failed")
        with open(op) as f:
            out = json.load(f)
    return out, resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--splits", default="1,3,7")
    ap.add_argument("--samples", default="1,2,4,8,16,32")
    ap.add_argument("--cap", type=float, default=240.0, help="seconds per RadBake run")
    ap.add_argument("--rewrite", action="store_true", help="the table again from results/scaling_cycles.json")
    ap.add_argument("--append", action="store_true", help="add these sizes to results/scaling_cycles.json")
    a = ap.parse_args()
    if a.rewrite:
        with open(os.path.join(RESULTS, "scaling_cycles.json")) as f:
            z = json.load(f)
        write(z["rows"], z["device"], z["load"], z["date"])
        return
    samples = [int(s) for s in a.samples.split(",")]
    st, truth, lit = ss.lit_truth(rb)
    device, load = rb.gpu_info(), os.getloadavg()
    rows = []
    if a.append:
        with open(os.path.join(RESULTS, "scaling_cycles.json")) as f:
            rows = json.load(f)["rows"]
    for split in (int(s) for s in a.splits.split(",")):
        out = subprocess.run([sys.executable, bs.__file__, "--one", f"{split}:on", "--cap", str(a.cap)],
                             capture_output=True, text=True, check=True)
        radbake = json.loads(out.stdout.strip().splitlines()[-1])
        spec, rho, n_tris, texels = cycles_spec(split, samples, st)
        cyc, rss = run_cycles(spec)
        curve = []
        for entry in cyc[spec["name"]]:
            got = (rho * np.asarray(entry["irradiance"])) @ ss.LUM
            e = got[lit] / truth[lit] - 1.0
            curve.append(dict(samples=entry["samples"], t=entry["seconds"], rms=float(np.sqrt(np.nanmean(e ** 2))),
                              bias=float(np.nanmean(e))))
        row = dict(split=split, triangles=radbake["triangles"], elements=radbake["elements"], texels=texels,
                   radbake=dict(curve=radbake["curve"], peak_rss=radbake["peak_rss"]),
                   cycles=dict(curve=curve, peak_rss=rss, blender=cyc["blender"], threads=cyc["threads"]))
        rows.append(row)
        print(f"split {split}: {row['triangles']} triangles; RadBake to 10/5/3%: "
              f"{[bs.time_to(radbake['curve'], t) for t in THRESHOLDS]}; Cycles "
              + ", ".join(f"{c['samples']} spp {c['t']:.1f} s {c['rms'] * 100:.1f}%" for c in curve), flush=True)
        write(rows, device, load)


def cycles_time_to(curve, thr):
    """Seconds a bake reaching thr would take, and the sample counts around it: between the
    last count above thr and the first at or below it, log seconds is interpolated linearly in
    log RMS (Monte Carlo noise: RMS ~ 1/sqrt(samples), time ~ samples), so the sample
    counts' x4 steps do not charge Cycles for up to 4x the samples it needs."""
    for k, c in enumerate(curve):
        if c["rms"] <= thr:
            if k == 0:
                return c["t"], f"{c['samples']}"
            p = curve[k - 1]
            f = np.log(p["rms"] / thr) / np.log(p["rms"] / c["rms"])
            return float(np.exp(np.log(p["t"]) + f * np.log(c["t"] / p["t"]))), f"{p['samples']}-{c['samples']}"
    return None, None


def write(rows, device, load, stamp=None):
    stamp = stamp or datetime.datetime.now().strftime("%Y-%m-%d %H:%M")
    with open(os.path.join(RESULTS, "scaling_cycles.json"), "w") as f:
        json.dump(dict(date=stamp, device=device, load=load, rows=rows), f, indent=1)
    blender = rows[0]["cycles"]["blender"] if rows else "?"
    lines = [f"# Scaling, RadBake against Cycles ({stamp})", "",
             f"RadBake on {device['renderer']} ({device['version']}); Cycles {blender} CPU, "
             f"{rows[0]['cycles']['threads'] if rows else '?'} threads; load {load[0]:.2f} at start, "
             f"{os.cpu_count()} cores. Time to RMS (RadBake: setup + solve, the first snapshot at or "
             f"below it; Cycles: interpolated between the two sample counts around it, see "
             f"cycles_time_to), ratio Cycles / RadBake.", "",
             "| triangles | RadBake elements | Cycles texels baked | " + " | ".join(
                 f"to {t * 100:.0f}%: RadBake / Cycles (spp) / ratio" for t in THRESHOLDS)
             + " | last RMS RadBake / Cycles | peak RSS RadBake / Cycles |",
             "|---|---|---|" + "---|" * len(THRESHOLDS) + "---|---|"]
    for r in rows:
        cells = []
        for t in THRESHOLDS:
            tr = bs.time_to(r["radbake"]["curve"], t)
            tc, n = cycles_time_to(r["cycles"]["curve"], t)
            cells.append(f"{'%.1f s' % tr if tr else '—'} / {'%.1f s (%s spp)' % (tc, n) if tc else '—'} / "
                         f"{'%.1fx' % (tc / tr) if tr and tc else '—'}")
        lc, lr = r["cycles"]["curve"][-1], r["radbake"]["curve"][-1]
        lines.append(f"| {r['triangles']} | {r['elements']} | {r['texels']} | " + " | ".join(cells)
                     + f" | {lr['rms'] * 100:.1f}% / {lc['rms'] * 100:.1f}% ({lc['samples']} spp) | "
                     f"{r['radbake']['peak_rss'] / 1e6:.0f} / {r['cycles']['peak_rss'] / 1e6:.0f} MB |")
    with open(os.path.join(RESULTS, "scaling_cycles.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
