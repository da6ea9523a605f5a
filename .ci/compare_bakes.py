"""Two bake output folders hold the same lightmaps: the same EXR names under radbake/, each
image's mean radiosity within 1% (the same code built two ways: the chroot's own module and
the extension's self-contained wheel).  Usage: python3 compare_bakes.py DIR_A DIR_B
(radbake_core on PYTHONPATH for its EXR reader).  Exits 1 on a difference."""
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
print(f"compare_bakes: {len(a)} lightmaps, worst mean difference {100 * worst:.3f}%")
sys.exit(0 if worst < 0.01 else 1)
