"""The open, sun-lit member of the scaling family (issue 10, goal 1): tests/bench/bench_open.py,
aperture_visibility.py and test_region_check.py build it. Not a test.

A 10 x 8 x 3 m house with 0.2 m walls and a roof slab on a 40 x 40 m ground, lit only by a
low sun (irradiance 800 W/m² normal to it, world black) through three south windows and one
east window. Most of the sun lands outside: on the ground, the facade, the roof top — the
surfaces a naive shooter selection shoots first, into an empty sky. The interior sees two
sun patches and otherwise only light reflected in through the windows, so its brightness
shows whether reflected light reaches it.

Every surface is split into quads of about 1/density metres: density sets the triangle
count (about 4100 density²) with the same geometry. The interior floor and the ceiling are
one mesh ("interior", the first), with a planar UV (floor left half, ceiling right half) for
the Cycles bake.
"""
import math

import numpy as np

SUN_DIR = np.array([0.35, 0.75, -0.56]) / np.linalg.norm([0.35, 0.75, -0.56])  # travel
SUN_IRRADIANCE = 800.0
HOUSE = (10.0, 8.0, 3.0)
WALL = 0.2
GROUND = 20.0
SOUTH_WINDOWS = ((1.0, 2.5), (4.25, 5.75), (7.5, 9.0))   # x ranges, sill 0.9 m, head 2.2 m
EAST_WINDOW = (3.0, 5.0)                                   # y range on the x = 10 wall
SILL, HEAD = 0.9, 2.2
RHO = dict(ground=0.25, floor=0.45, ceiling=0.75, wall=0.6, roof=0.3)


def _quad(o, u, v, density, flip=False):
    """Grid of quads over the parallelogram o + s u + t v, ~1/density m apart."""
    o, u, v = (np.asarray(a, float) for a in (o, u, v))
    nu = max(1, int(math.ceil(np.linalg.norm(u) * density - 1e-9)))
    nv = max(1, int(math.ceil(np.linalg.norm(v) * density - 1e-9)))
    s, t = np.meshgrid(np.linspace(0, 1, nu + 1), np.linspace(0, 1, nv + 1))
    P = o + s.reshape(-1, 1) * u + t.reshape(-1, 1) * v
    a = (np.arange(nv)[:, None] * (nu + 1) + np.arange(nu)[None, :]).ravel()
    b, c, d = a + 1, a + nu + 2, a + nu + 1
    T = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    if flip:
        T = T[:, [0, 2, 1]]
    return P, T, (s.ravel(), t.ravel())


def _merge(parts):
    P, T, n = [], [], 0
    for p, t in parts:
        P.append(p)
        T.append(t + n)
        n += len(p)
    return np.concatenate(P), np.concatenate(T).astype(np.int64)


def _box(lo, hi, density, bottom=True):
    """Outward-facing box faces (a wall piece, the roof slab: no bottom, the ceiling is)."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = hi - lo
    X, Y, Z = np.array([d[0], 0, 0]), np.array([0, d[1], 0]), np.array([0, 0, d[2]])
    faces = [(lo, Y, X), (lo + Z, X, Y), (lo, X, Z), (lo + Y, Z, X), (lo, Z, Y), (lo + X, Y, Z)]
    return _merge([_quad(o, u, v, density)[:2] for o, u, v in faces[0 if bottom else 1:]])


def _wall_pieces():
    """Boxes of the four walls, with the window openings left out."""
    W, D, H = HOUSE
    pieces = []
    xs = [(-WALL, SOUTH_WINDOWS[0][0])] + [(SOUTH_WINDOWS[i][1], SOUTH_WINDOWS[i + 1][0])
                                           for i in range(2)] + [(SOUTH_WINDOWS[2][1], W + WALL)]
    for x0, x1 in xs:                                    # south wall piers, full height
        pieces.append(((x0, -WALL, 0), (x1, 0, H)))
    for x0, x1 in SOUTH_WINDOWS:                         # below the sill, above the head
        pieces.append(((x0, -WALL, 0), (x1, 0, SILL)))
        pieces.append(((x0, -WALL, HEAD), (x1, 0, H)))
    pieces.append(((-WALL, D, 0), (W + WALL, D + WALL, H)))           # north
    pieces.append(((-WALL, 0, 0), (0, D, H)))                          # west
    y0, y1 = EAST_WINDOW                                               # east, one window
    pieces += [((W, 0, 0), (W + WALL, y0, H)), ((W, y1, 0), (W + WALL, D, H)),
               ((W, y0, 0), (W + WALL, y1, SILL)), ((W, y0, HEAD), (W + WALL, y1, H))]
    return pieces


def meshes(density):
    """Mesh dicts (P, T, rho, emission, name) like scenes.box_grid_room; interior first."""
    W, D, H = HOUSE
    floor = _quad((0, 0, 0), (W, 0, 0), (0, D, 0), density)
    ceiling = _quad((0, 0, H), (0, D, 0), (W, 0, 0), density)       # facing down
    P, T = _merge([floor[:2], ceiling[:2]])
    rho = np.concatenate([np.full((len(floor[1]), 3), RHO["floor"]),
                          np.full((len(ceiling[1]), 3), RHO["ceiling"])])
    out = [dict(name="interior", P=P, T=T, rho=rho, emission=None,
                floor_triangles=len(floor[1]))]
    # Ground: the 40 x 40 m square without the house's footprint (incl. walls), in 4 strips.
    g, x0, x1, y0, y1 = GROUND, -WALL, W + WALL, -WALL, D + WALL
    strips = [((-g, -g, 0), (2 * g, 0, 0), (0, y0 + g, 0)),
              ((-g, y1, 0), (2 * g, 0, 0), (0, g - y1, 0)),
              ((-g, y0, 0), (x0 + g, 0, 0), (0, y1 - y0, 0)),
              ((x1, y0, 0), (g - x1, 0, 0), (0, y1 - y0, 0))]
    Pg, Tg = _merge([_quad(o, u, v, density)[:2] for o, u, v in strips])
    out.append(dict(name="ground", P=Pg, T=Tg, rho=np.full((len(Tg), 3), RHO["ground"]),
                    emission=None))
    Pw, Tw = _merge([_box(lo, hi, density) for lo, hi in _wall_pieces()])
    out.append(dict(name="walls", P=Pw, T=Tw, rho=np.full((len(Tw), 3), RHO["wall"]),
                    emission=None))
    # No bottom face: the interior's ceiling is the roof's underside (a coincident second
    # face would hide it), and the walls' tops cover the rest.
    Pr, Tr = _box((-WALL, -WALL, H), (W + WALL, D + WALL, H + 0.2), density, bottom=False)
    out.append(dict(name="roof", P=Pr, T=Tr, rho=np.full((len(Tr), 3), RHO["roof"]),
                    emission=None))
    return out


def add_to(rb, ms):
    scene = rb.Scene()
    for m in ms:
        scene.add_mesh(m["P"], m["T"], reflectance=m["rho"], emission=m["emission"],
                       name=m["name"])
    scene.add_directional_light(tuple(SUN_DIR), (SUN_IRRADIANCE,) * 3, name="sun")
    return scene


def interior_uvs(m):
    """(T,3,2) planar UVs of the interior mesh: floor in u < 0.5, ceiling in u > 0.5."""
    W, D, H = HOUSE
    P, T, nf = m["P"], m["T"], m["floor_triangles"]
    u = P[:, 0] / W * 0.5
    v = P[:, 1] / D
    ceiling = P[:, 2] > H / 2
    u = np.where(ceiling, 0.5 + u, u)
    return np.stack([u, v], axis=1)[T]


def sample_points(m, count=300, seed=5, edge=0.15):
    """(tri, bary) on the interior mesh, half floor half ceiling, `edge` m from its rim."""
    W, D, H = HOUSE
    rng = np.random.default_rng(seed)
    P, T, nf = m["P"], m["T"], m["floor_triangles"]
    tri, bary = [], []
    for k in range(count):
        on_ceiling = k % 2 == 1
        x, y = rng.uniform(edge, W - edge), rng.uniform(edge, D - edge)
        z = H if on_ceiling else 0.0
        cand = np.arange(nf, len(T)) if on_ceiling else np.arange(nf)
        p0, p1, p2 = (P[T[cand, i]] for i in range(3))
        e1, e2 = p1 - p0, p2 - p0
        det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
        d = np.array([x, y]) - p0[:, :2]
        uu = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        vv = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        ok = np.nonzero((uu >= -1e-9) & (vv >= -1e-9) & (uu + vv <= 1 + 1e-9)
                        & (np.abs(p0[:, 2] - z) < 1e-6))[0]
        t = int(cand[ok[0]])
        tri.append(t)
        bary.append((uu[ok[0]], vv[ok[0]]))
    return np.array(tri), np.array(bary), np.arange(count) % 2 == 1
