"""Illuminance readouts of a bake (issue 15): lux on each baked object's surface, and its
E_min / E_avg / E_max / uniformity U0 = E_min / E_avg the way lighting design reports them
(EN 12464-1 asks for a maintained average and U0 per task area).  bpy-free.

Illuminance is the bake's irradiance (what a surface receives, whatever its reflectance: a
black floor reads the same lux as a white one), sampled at stratified points over every
triangle in world space, so every square metre weighs the same whatever the lightmap's
texel density.  RadBake solves in radiometric units: luminaires from photometric files
enter as candela / 683 W/sr (paper eq. 12), so 683 lm/W gives their lux back exactly;
Blender lamps in watts are read at the same 683 lm/W (light of 555 nm), which the report
states.  Luminance of the RGB irradiance with Rec. 709 weights (linear sRGB primaries).
"""
import contextlib
import csv
import math
import os
from dataclasses import dataclass

import numpy as np

LUMENS_PER_WATT = 683.0
REC709 = np.array([0.2126, 0.7152, 0.0722])
SPACING_M = 0.1            # calculation points about every 10 cm
MAX_POINTS = 200_000       # per object: coarser spacing beyond (a 2000 m² ground: 45 cm)
MAX_SPLIT = 64             # a triangle's points: at most 64² sub-triangles
CSV_NAME = "RadBake_illuminance.csv"
CSV_FIELDS = ("object", "area_m2", "E_min_lx", "E_avg_lx", "E_max_lx", "U0", "points", "surface")
# "surface": "object", or "calculation" for a calculation surface (a work plane that only
# measures light); rows of tables written before the column read as "object".
UNITS_NOTE = "lux = 683 lm/W x luminance of the irradiance (exact for photometric files; " \
             "Blender lamps in watts taken as 555 nm light)"


@dataclass
class SurfaceStats:
    object: str
    area_m2: float
    e_min: float
    e_avg: float
    e_max: float
    points: int
    calculation: bool = False

    @property
    def u0(self):
        return self.e_min / self.e_avg if self.e_avg > 0.0 else 0.0

    def row(self):
        return {"object": self.object, "area_m2": f"{self.area_m2:.4f}", "E_min_lx": f"{self.e_min:.4g}",
                "E_avg_lx": f"{self.e_avg:.4g}", "E_max_lx": f"{self.e_max:.4g}", "U0": f"{self.u0:.3f}",
                "points": str(self.points), "surface": "calculation" if self.calculation else "object"}


def lux(irradiance_rgb):
    """(N,3) radiometric irradiance W/m² -> (N,) illuminance in lux."""
    return LUMENS_PER_WATT * (np.asarray(irradiance_rgb, dtype=np.float64) @ REC709)


def triangle_areas(P, T):
    P, T = np.asarray(P, dtype=np.float64), np.asarray(T)
    return 0.5 * np.linalg.norm(np.cross(P[T[:, 1]] - P[T[:, 0]], P[T[:, 2]] - P[T[:, 0]]), axis=1)


def _lattice(k):
    """Barycentric (b1, b2) of the centroids of the k² equal sub-triangles of a triangle."""
    i, j = np.meshgrid(np.arange(k), np.arange(k), indexing="ij")
    up = (i + j) < k
    down = (i + j) < k - 1
    b_up = np.stack([(i[up] + 1 / 3) / k, (j[up] + 1 / 3) / k], 1)
    b_dn = np.stack([(i[down] + 2 / 3) / k, (j[down] + 2 / 3) / k], 1)
    return np.concatenate([b_up, b_dn])


def surface_points(P, T, spacing=SPACING_M, max_points=MAX_POINTS):
    """Calculation points over the triangles (P, T): per triangle the centroids of k² equal
    sub-triangles, k ~ its edge length over `spacing` (coarser when the object would need
    more than max_points).  Returns (triangle ids, barycentrics (N,2) as radbake_core's
    sample() takes them: weights of corners 1 and 2, weights (N,) in m²)."""
    areas = triangle_areas(P, T)
    total = float(areas.sum())
    if total <= 0.0:
        return np.zeros(0, np.int64), np.zeros((0, 2)), np.zeros(0)
    spacing = max(spacing, math.sqrt(total / max_points))
    # (less a hair: a 0.2 m grid at 0.1 m spacing must not split 2 or 3 ways on rounding)
    k = np.clip(np.ceil(np.sqrt(2.0 * areas) / spacing - 1e-6), 1, MAX_SPLIT).astype(int)
    k[areas <= 0.0] = 0
    tris, barys, weights = [], [], []
    for kk in np.unique(k[k > 0]):
        ids = np.nonzero(k == kk)[0]
        lat = _lattice(int(kk))
        tris.append(np.repeat(ids, len(lat)))
        barys.append(np.tile(lat, (len(ids), 1)))
        weights.append(np.repeat(areas[ids] / len(lat), len(lat)))
    return np.concatenate(tris), np.concatenate(barys), np.concatenate(weights)


def statistics(name, values, weights, calculation=False):
    """SurfaceStats of lux values at points of the given areas (m²)."""
    values, weights = np.asarray(values, dtype=np.float64), np.asarray(weights, dtype=np.float64)
    area = float(weights.sum())
    if len(values) == 0 or area <= 0.0:
        return SurfaceStats(name, 0.0, 0.0, 0.0, 0.0, 0, calculation)
    return SurfaceStats(name, area, float(values.min()), float(values @ weights / area), float(values.max()),
                        len(values), calculation)


def merge(name, parts, calculation=False):
    """One object's statistics from its parts' (lux values, weights)."""
    if not parts:
        return statistics(name, [], [], calculation)
    return statistics(name, np.concatenate([v for v, _ in parts]), np.concatenate([w for _, w in parts]),
                      calculation)


def point_positions(P, T, tri, bary):
    """(N,3) world positions of calculation points (tri, barycentrics u, v)."""
    P, T = np.asarray(P, dtype=np.float64), np.asarray(T)
    a, b, c = P[T[tri, 0]], P[T[tri, 1]], P[T[tri, 2]]
    return a + bary[:, :1] * (b - a) + bary[:, 1:2] * (c - a)


POINT_FIELDS = ("x_m", "y_m", "z_m", "E_lx", "area_m2")


def write_points(path, xyz, values, weights):
    """A calculation surface's readout: every calculation point (world metres), its lux and
    the area it stands for, so a designer can check a spec at any point of a work plane.
    Atomic, like the table."""
    with _atomic(path) as f:
        w = csv.writer(f)
        w.writerow(POINT_FIELDS)
        for (x, y, z), e, a in zip(np.asarray(xyz), np.asarray(values), np.asarray(weights)):
            w.writerow((f"{x:.4f}", f"{y:.4f}", f"{z:.4f}", f"{e:.5g}", f"{a:.5g}"))


def report_lines(stats, csv_path=None, limit=8):
    """The report's lines: the largest surfaces first, the CSV named for the rest."""
    if not stats:
        return []
    # Calculation surfaces first: they are what a design is checked against.
    shown = sorted(stats, key=lambda s: (not s.calculation, -s.area_m2))[:limit]
    parts = [f"{s.object}{' (calculation surface)' if s.calculation else ''} E_avg {s.e_avg:.0f} lx (min {s.e_min:.0f}, max {s.e_max:.0f}, U0 {s.u0:.2f}, "
             f"{s.area_m2:.1f} m²)" for s in shown]
    more = len(stats) - len(shown)
    line = "illuminance: " + "; ".join(parts) + (f"; {more} more" if more > 0 else "")
    where = f" (all in {csv_path})" if csv_path else ""
    out = [line + where]
    if csv_path and any(s.calculation for s in stats):
        out.append("calculation points (x, y, z in m, lux, area): RadBake_points_<object>_*.csv "
                   f"in {os.path.dirname(csv_path)}")
    return out + ["illuminance units: " + UNITS_NOTE]


@contextlib.contextmanager
def _atomic(path):
    """A text file written beside `path` and renamed onto it when complete: a failed write
    leaves the previous file."""
    tmp = f"{path}.tmp-{os.getpid()}"
    try:
        with open(tmp, "w", newline="", encoding="utf-8") as f:
            yield f
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _write_rows(path, rows):
    with _atomic(path) as f:
        w = csv.DictWriter(f, fieldnames=CSV_FIELDS)
        w.writeheader()
        w.writerows(rows)


def read_csv(path):
    with open(path, newline="", encoding="utf-8") as f:
        return list(csv.DictReader(f))


def _old_rows(path):
    try:
        rows = read_csv(path)
    except (OSError, csv.Error, UnicodeDecodeError):
        return []           # unreadable or not ours: rewritten from this bake
    rows = [r for r in rows if set(CSV_FIELDS[:-1]) <= set(r)]
    for r in rows:
        r["surface"] = r.get("surface") or "object"
    return rows


def update_csv(path, stats, keep=lambda name: True):
    """This bake's rows, then the earlier rows of other objects for which keep(name)."""
    mine = {s.object for s in stats}
    rows = [s.row() for s in stats]
    rows += [r for r in _old_rows(path) if r["object"] not in mine and keep(r["object"])]
    _write_rows(path, rows)


def drop_rows(path, object_names):
    """A Clear of some objects: their rows go, the file goes with the last one."""
    names = set(object_names)
    rows = [r for r in _old_rows(path) if r["object"] not in names]
    if rows:
        _write_rows(path, rows)
    else:
        os.remove(path)
