"""Two bake output folders hold the same lightmaps: the same EXR names under radbake/, each
image's mean radiosity within 1% (the same code built two ways: the chroot's own module and
the extension's self-contained wheel; or the same samples baked by two Blender versions,
.ci/cross_bake.sh).  Usage: python3 compare_bakes.py DIR_A DIR_B (radbake_core on
PYTHONPATH for its EXR reader).  Exits 1 on a difference."""
import csv
import os
import sys

import radbake_core as rb


def exrs(d):
    found = {}
    for root, _, files in os.walk(os.path.join(d, "radbake")):
        for f in files:
            if f.endswith(".exr"):
                found[f] = os.path.join(root, f)
    return found


a, b = exrs(sys.argv[1]), exrs(sys.argv[2])
if not a or sorted(a) != sorted(b):
    sys.exit(f"compare_bakes: different lightmaps: {sorted(a)} vs {sorted(b)}")
worst = 0.0
for name in sorted(a):
    ma = rb.read_exr(a[name])[0][..., :3].mean()
    mb = rb.read_exr(b[name])[0][..., :3].mean()
    worst = max(worst, abs(mb / ma - 1.0) if ma > 0 else abs(mb))


def lux_tables(d):
    found = {}
    for root, _, files in os.walk(os.path.join(d, "radbake")):
        for f in files:
            if f == "RadBake_illuminance.csv":
                with open(os.path.join(root, f), newline="") as fh:
                    for row in csv.DictReader(fh):
                        found[row["object"]] = float(row["E_avg_lx"])
    return found


la, lb = lux_tables(sys.argv[1]), lux_tables(sys.argv[2])
if sorted(la) != sorted(lb):
    sys.exit(f"compare_bakes: different illuminance tables: {sorted(la)} vs {sorted(lb)}")
lux = max((abs(lb[k] / la[k] - 1.0) if la[k] > 0 else abs(lb[k]) for k in la), default=0.0)
print(f"compare_bakes: {len(a)} lightmaps, worst mean difference {100 * worst:.3f}%"
      + (f"; {len(la)} objects' E_avg, worst {100 * lux:.3f}%" if la else ""))
sys.exit(0 if worst < 0.01 and lux < 0.01 else 1)
