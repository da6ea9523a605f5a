"""The add-on's illuminance statistics (addon/importer/illuminance.py, bpy-free): stratified
calculation points that weigh every square metre alike, E_min/E_avg/E_max/U0 over them,
and the CSV a bake keeps next to its lightmaps (merged with earlier bakes, cleared with
them). A bake's lux against the closed form: tests/blender/test_illuminance.py."""
import importlib.util
import math
import os

import numpy as np
import pytest

import radbake_core as rb
import scenes

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
_spec = importlib.util.spec_from_file_location(
    "illuminance", os.path.join(REPO, "addon", "importer", "illuminance.py"))
il = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(il)


def test_points_weigh_area_evenly_and_integrate_a_point_lamp():
    """Weights sum to the area, per triangle too, whatever the triangle sizes; the weighted
    mean of I h / d³ over a 4 x 4 m plane 2 m under the lamp is the closed form I Ω / A
    (Ω = 4 asin(a² / (a² + h²))) within 0.1%."""
    P, T = scenes.grid(2.0, 3)
    P[5] += (0.31, -0.17, 0.0)             # uneven triangles
    tri, bary, w = il.surface_points(P, T)
    areas = il.triangle_areas(P, T)
    assert abs(w.sum() - 16.0) < 1e-9
    assert np.allclose(np.bincount(tri, weights=w, minlength=len(T)), areas)
    assert ((bary >= 0) & (bary.sum(axis=1, keepdims=True) <= 1)).all()
    x = P[T[tri, 0]] + bary[:, :1] * (P[T[tri, 1]] - P[T[tri, 0]]) + bary[:, 1:] * (P[T[tri, 2]] - P[T[tri, 0]])
    h = 2.0
    e = h / (((x - (0, 0, h)) ** 2).sum(axis=1)) ** 1.5
    omega = 4 * math.asin(4.0 / (4.0 + h * h))
    assert abs((e @ w) / w.sum() / (omega / 16.0) - 1.0) < 1e-3
    # Spacing: ~10 cm, and coarser past MAX_POINTS (a 2000 m² ground).
    assert 1500 < len(tri) < 4000
    P2, T2 = scenes.grid(22.0, 2)
    tri2, _, _ = il.surface_points(P2, T2)
    assert len(tri2) <= il.MAX_POINTS


def test_statistics_and_lux_units():
    s = il.statistics("floor", [100.0, 300.0, 500.0], [1.0, 2.0, 1.0])
    assert (s.e_min, s.e_avg, s.e_max, s.area_m2, s.points) == (100.0, 300.0, 500.0, 4.0, 3)
    assert s.u0 == pytest.approx(1 / 3)
    assert il.lux([[1.0, 1.0, 1.0]])[0] == pytest.approx(683.0)  # white W/m² -> lx at 683 lm/W
    assert il.statistics("none", [], []).area_m2 == 0.0


def test_csv_keeps_other_objects_rows_and_clear_drops_them(tmp_path):
    path = str(tmp_path / il.CSV_NAME)
    a = il.statistics("a", [10.0], [1.0])
    b = il.statistics("b", [20.0], [2.0])
    il.update_csv(path, [a, b])
    a2 = il.statistics("a", [30.0], [1.0])
    il.update_csv(path, [a2], keep=lambda name: name != "gone")
    rows = {r["object"]: r for r in il.read_csv(path)}
    assert sorted(rows) == ["a", "b"] and float(rows["a"]["E_avg_lx"]) == 30.0
    assert float(rows["b"]["area_m2"]) == 2.0
    il.update_csv(path, [a2], keep=lambda name: name != "b")     # b's object was deleted
    assert [r["object"] for r in il.read_csv(path)] == ["a"]
    il.drop_rows(path, ["a"])
    assert not os.path.exists(path)
    with open(path, "w") as f:                                   # not our table: rewritten
        f.write("garbage\x00\n")
    il.update_csv(path, [b])
    assert [r["object"] for r in il.read_csv(path)] == ["b"]


def test_calculation_surfaces_lead_the_report_and_are_marked_in_the_csv(tmp_path):
    """A work plane (calculation surface) is listed first and marked, in the report and in
    the CSV's "surface" column; a table written before that column keeps its rows, read as
    objects."""
    path = str(tmp_path / il.CSV_NAME)
    with open(path, "w", newline="") as f:                       # the earlier format
        f.write("object,area_m2,E_min_lx,E_avg_lx,E_max_lx,U0,points\nold,1.0,1,2,3,0.5,10\n")
    floor = il.statistics("floor", [100.0, 300.0], [10.0, 10.0])
    plane = il.statistics("desk plane", [400.0, 600.0], [0.5, 0.5], calculation=True)
    il.update_csv(path, [floor, plane])
    rows = {r["object"]: r for r in il.read_csv(path)}
    assert {k: r["surface"] for k, r in rows.items()} == {"floor": "object", "desk plane": "calculation",
                                                         "old": "object"}
    assert float(rows["desk plane"]["E_avg_lx"]) == 500.0 and float(rows["desk plane"]["U0"]) == 0.8
    line = il.report_lines([floor, plane])[0]
    assert line.startswith("illuminance: desk plane (calculation surface) E_avg 500 lx (min 400, max 600, "
                           "U0 0.80, 1.0 m²); floor E_avg 200 lx"), line


def test_illuminance_of_a_core_bake_at_the_points():
    """radbake_core's irradiance sampled at the calculation points is the point lamp's
    I cos θ / d² (the numbers the add-on writes)."""
    P, T = scenes.grid(2.0, 4)
    scene = rb.Scene()
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0.0, 0.0, 2.0), 10.0)
    r = rb.bake(scene, rb.Settings(tile_size=32, target_convergence=0.999))
    tri, bary, w = il.surface_points(P, T)
    got = il.lux(r.sample_irradiance(mid, tri, bary))
    x = P[T[tri, 0]] + bary[:, :1] * (P[T[tri, 1]] - P[T[tri, 0]]) + bary[:, 1:] * (P[T[tri, 2]] - P[T[tri, 0]])
    want = 683.0 * 10.0 * 2.0 / (((x - (0, 0, 2.0)) ** 2).sum(axis=1)) ** 1.5
    s, t = il.statistics("p", got, w), il.statistics("p", want, w)
    for k in ("e_min", "e_avg", "e_max"):
        assert getattr(s, k) == pytest.approx(getattr(t, k), rel=0.01), k
