"""Triangulated area-lamp shapes in the lamp's local frame.  bpy-free.

Blender's area lamps lie in their local XY plane and emit towards local -Z, so the
triangles are wound clockwise seen from +Z (their right-hand normal is -Z): the core's
emitters are one-sided, front = the side the winding's normal points to.
"""
import math

import numpy as np

DISK_SEGMENTS = 24


def shape_triangles(shape, size_x, size_y):
    """(positions (V,3), triangles (T,3), true area m²) for an area lamp's shape."""
    if shape in {'SQUARE', 'RECTANGLE'}:
        sx = size_x
        sy = size_x if shape == 'SQUARE' else size_y
        p = np.array([[-sx / 2, -sy / 2, 0], [sx / 2, -sy / 2, 0],
                      [sx / 2, sy / 2, 0], [-sx / 2, sy / 2, 0]], dtype=np.float64)
        tris = np.array([[0, 2, 1], [0, 3, 2]], dtype=np.int32)
        return p, tris, sx * sy
    if shape in {'DISK', 'ELLIPSE'}:
        rx = size_x / 2
        ry = size_x / 2 if shape == 'DISK' else size_y / 2
        n = DISK_SEGMENTS
        # Scale the polygon so its area equals the true ellipse area π·rx·ry (a polygon
        # inscribed in the ellipse would lose a few percent of the lamp's area).
        k = math.sqrt(math.pi / (0.5 * n * math.sin(2 * math.pi / n)))
        a = np.arange(n) * 2 * math.pi / n
        rim = np.stack([k * rx * np.cos(a), k * ry * np.sin(a), np.zeros(n)], axis=1)
        p = np.vstack([[0.0, 0.0, 0.0], rim])
        tris = np.array([[0, (i + 1) % n + 1, i + 1] for i in range(n)], dtype=np.int32)
        return p, tris, math.pi * rx * ry
    raise ValueError(f"unknown area lamp shape {shape!r}")


def world_area(positions_world, triangles):
    """Total area of triangles in world space (m²): the lamp's power spreads over this."""
    a = positions_world[triangles[:, 1]] - positions_world[triangles[:, 0]]
    b = positions_world[triangles[:, 2]] - positions_world[triangles[:, 0]]
    return float(0.5 * np.linalg.norm(np.cross(a, b), axis=1).sum())
