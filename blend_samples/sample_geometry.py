"""Geometry and data of the sample scenes.  bpy-free (numpy only).

Cornell box: the data published at https://www.graphics.cornell.edu/online/box/data.html
(millimetres, y up, camera looking +z).  Reflectances and the lamp's radiance are the RGB
values Mitsuba's and pbrt's Cornell box scenes derive from the published spectra.
"""
import math

import numpy as np

CORNELL_WHITE = (0.725, 0.71, 0.68)
CORNELL_RED = (0.63, 0.065, 0.05)
CORNELL_GREEN = (0.14, 0.45, 0.091)
CORNELL_LIGHT_COLOUR = (1.0, 12.0 / 17.0, 4.0 / 17.0)   # radiance (17, 12, 4) W/m²/sr
CORNELL_LIGHT_STRENGTH = 17.0

CORNELL_LIGHT = [(343.0, 548.7, 227.0), (343.0, 548.7, 332.0), (213.0, 548.7, 332.0),
                 (213.0, 548.7, 227.0)]      # 0.1 mm below the ceiling (548.8)


def cornell(p):
    """Cornell (x, y up, z into the box) in mm -> Blender metres, z up: rotate +90° about X."""
    x, y, z = p
    return (x / 1000.0, -z / 1000.0, y / 1000.0)


def cornell_walls():
    return [
        ("floor", [(552.8, 0, 0), (0, 0, 0), (0, 0, 559.2), (549.6, 0, 559.2)], "white"),
        ("ceiling", [(556.0, 548.8, 0), (556.0, 548.8, 559.2), (0, 548.8, 559.2),
                     (0, 548.8, 0)], "white"),
        ("back wall", [(549.6, 0, 559.2), (0, 0, 559.2), (0, 548.8, 559.2),
                       (556.0, 548.8, 559.2)], "white"),
        ("right wall", [(0, 0, 559.2), (0, 0, 0), (0, 548.8, 0), (0, 548.8, 559.2)], "green"),
        ("left wall", [(552.8, 0, 0), (549.6, 0, 559.2), (556.0, 548.8, 559.2),
                       (556.0, 548.8, 0)], "red"),
    ]


def cornell_blocks():
    short = [(130, 65), (82, 225), (240, 272), (290, 114)]
    tall = [(423, 247), (265, 296), (314, 456), (472, 406)]
    return [("short block", _prism(short, 165.0)), ("tall block", _prism(tall, 330.0))]


def _prism(base, height):
    top = [(x, height, z) for x, z in base]
    sides = []
    for i in range(4):
        (x0, z0), (x1, z1) = base[i], base[(i + 1) % 4]
        sides.append([(x0, 0.0, z0), (x0, height, z0), (x1, height, z1), (x1, 0.0, z1)])
    return [top] + sides


def orient(verts, faces, inside=None, outside=None):
    """Reverse faces whose right-hand normal does not face `inside` / away from `outside`."""
    v = np.asarray(verts, dtype=np.float64)
    out = []
    for f in faces:
        p = v[list(f)]
        n = np.zeros(3)
        for i in range(len(f)):                    # Newell's normal: fine for any polygon
            n += np.cross(p[i], p[(i + 1) % len(f)])
        c = p.mean(axis=0)
        to = (np.asarray(inside) - c) if inside is not None else (c - np.asarray(outside))
        out.append(list(f) if np.dot(n, to) > 0 else list(f)[::-1])
    return out


def box_faces(centre, size, bottom=True):
    """An axis-aligned box's corners and quads (orientation fixed later by orient())."""
    cx, cy, cz = centre
    sx, sy, sz = (s / 2.0 for s in size)
    verts = [(cx + dx * sx, cy + dy * sy, cz + dz * sz)
             for dz in (-1, 1) for dy in (-1, 1) for dx in (-1, 1)]
    faces = [[4, 5, 7, 6], [0, 1, 5, 4], [2, 3, 7, 6], [0, 2, 6, 4], [1, 3, 7, 5]]
    if bottom:
        faces.append([0, 1, 3, 2])
    return verts, faces


def grid(centre, size, counts):
    """A horizontal grid of quads (finer faces give the solver more triangles to shoot)."""
    cx, cy, cz = centre
    nx, ny = counts
    xs = np.linspace(cx - size[0] / 2, cx + size[0] / 2, nx + 1)
    ys = np.linspace(cy - size[1] / 2, cy + size[1] / 2, ny + 1)
    verts = [(x, y, cz) for y in ys for x in xs]
    faces = [[j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i + 1,
              (j + 1) * (nx + 1) + i] for j in range(ny) for i in range(nx)]
    return verts, faces


def grid_vertical(centre, width, height, counts):
    """A vertical grid in the XZ plane at y = centre.y, centred on centre."""
    verts, faces = grid((0, 0, 0), (width, height), counts)
    cx, cy, cz = centre
    return [(cx + x, cy, cz + y) for x, y, _ in verts], faces


def matrix(location, scale):
    from mathutils import Matrix          # only called from inside Blender
    m = Matrix.Diagonal((*scale, 1.0))
    m.translation = location
    return m


SIMPLE_BOXES = [((-0.9, 0.6, 0.5), (1.0, 1.0, 1.0)), ((1.0, 0.9, 0.75), (0.8, 0.8, 1.5)),
                ((0.4, -0.8, 0.25), (0.6, 0.6, 0.5))]

BUS_SPOTS = [  # x, y, rotation (Euler about Y turns the lamp's -Z axis to ±X, 5° down), colour
    (2.05, 0.8, (0, math.radians(-85), 0), (1.0, 1.0, 0.9), "headlight left"),
    (2.05, -0.8, (0, math.radians(-85), 0), (1.0, 1.0, 0.9), "headlight right"),
    (-8.05, 0.8, (0, math.radians(85), 0), (1.0, 0.05, 0.02), "taillight left"),
    (-8.05, -0.8, (0, math.radians(85), 0), (1.0, 0.05, 0.02), "taillight right"),
]


def facet_normal_map(width, height, facets=8, slope_deg=30.0):
    """(H,W,4) tangent-space normal map of vertical ridges: each facet half tilts ±slope in u."""
    u = (np.arange(width) + 0.5) / width
    phase = (u * facets) % 1.0
    s = math.sin(math.radians(slope_deg)) * np.where(phase < 0.5, -1.0, 1.0)
    n = np.stack([s, np.zeros(width), np.full(width, math.cos(math.radians(slope_deg)))], 1)
    rgba = np.ones((height, width, 4), dtype=np.float32)
    rgba[:, :, :3] = (0.5 * (n + 1.0))[None, :, :]
    return rgba


def facet_normal(u, facets=8, slope_deg=30.0):
    """Tangent-space normal the map above encodes at texture coordinate u (for tests)."""
    s = math.sin(math.radians(slope_deg)) * (-1.0 if (u * facets) % 1.0 < 0.5 else 1.0)
    return np.array([s, 0.0, math.cos(math.radians(slope_deg))])
