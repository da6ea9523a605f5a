"""Small analytic and demo scenes for tests and benchmarks (numpy only)."""
import importlib.util
import math
import os

import numpy as np


def grid(half, n, z=0.0, down=False, center=(0.0, 0.0)):
    """n x n quads over [-half, half]^2 at height z, facing +Z (or -Z when down)."""
    xs = np.linspace(-half, half, n + 1)
    X, Y = np.meshgrid(xs + center[0], xs + center[1])
    P = np.stack([X.ravel(), Y.ravel(), np.full(X.size, z)], 1)
    tris = []
    for j in range(n):
        for i in range(n):
            a = j * (n + 1) + i
            b, c, d = a + 1, a + n + 2, a + n + 1
            tris += [[a, c, b], [a, d, c]] if down else [[a, b, c], [a, c, d]]
    return P, np.array(tris, np.int64)


def box(lo, hi, n=1, inward=True):
    """Axis-aligned box with faces split n x n; normals into the box when inward."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    d = hi - lo
    X, Y, Z = np.array([d[0], 0, 0]), np.array([0, d[1], 0]), np.array([0, 0, d[2]])
    faces = [(lo, X, Y), (lo + Z, Y, X), (lo, Z, X), (lo + Y, X, Z), (lo, Y, Z), (lo + X, Z, Y)]
    P, T = [], []
    for o, u, v in faces:
        base = len(P)
        for j in range(n + 1):
            for i in range(n + 1):
                P.append(o + u * i / n + v * j / n)
        for j in range(n):
            for i in range(n):
                a = base + j * (n + 1) + i
                b, c, e = a + 1, a + n + 2, a + n + 1
                T += [[a, b, c], [a, c, e]] if inward else [[a, c, b], [a, e, c]]
    return np.array(P), np.array(T, np.int64)


def lit_quad_box(rb):
    """A closed 2 m box of 8x8-quad walls (reflectance 0.6) with a point lamp: a watt bounces
    ~2.5 times, so many triangles hold comparable unshot power after the first shots
    (test_batched_selection.py, test_progress.py)."""
    scene = rb.Scene()
    P, T = grid(1.0, 8)
    for axis in range(3):
        across = [i for i in range(3) if i != axis]
        for side in (-1.0, 1.0):
            Q = np.zeros_like(P)
            Q[:, across[0]], Q[:, across[1]], Q[:, axis] = P[:, 0], P[:, 1], side
            a, b, c = Q[T[0, 0]], Q[T[0, 1]], Q[T[0, 2]]
            inward = np.cross(b - a, c - a)[axis] * side < 0  # the face's normal points inside
            scene.add_mesh(Q, T if inward else T[:, ::-1], reflectance=0.6)
    scene.add_point_light((0.2, -0.1, 0.5), 10.0)
    return scene


def lidless_box(rb, rho, lamp="point", seed=3, points=400):
    """A 2 m box without its lid (part of the light leaves), lit by a point lamp or (lamp
    "mesh") a small bright downward quad whose own radiosity outweighs the box's. Returns
    (scene, box mesh id, tri, bary): 400 random points on the box."""
    P, T = box((-1, -1, -1), (1, 1, 1), 3)
    T = np.delete(T, np.s_[len(T) // 6:2 * len(T) // 6], axis=0)  # no lid
    scene = rb.Scene()
    mid = scene.add_mesh(P, T, reflectance=rho)
    if lamp == "point":
        scene.add_point_light((0, 0, 0.5), 10.0)
    else:
        Pl, Tl = grid(0.1, 1, z=0.5, down=True)
        scene.add_mesh(Pl, Tl, reflectance=0.0, emission=100.0)
    rng = np.random.default_rng(seed)
    return scene, mid, rng.integers(0, len(T), points), rng.dirichlet((2, 2, 2), points)[:, 1:]


def locate(P, T, xy):
    """Triangle index and barycentrics (u, v) of 2-D points on a z-plane mesh."""
    tri_ids, bary = [], []
    p0, p1, p2 = P[T[:, 0], :2], P[T[:, 1], :2], P[T[:, 2], :2]
    e1, e2 = p1 - p0, p2 - p0
    det = e1[:, 0] * e2[:, 1] - e1[:, 1] * e2[:, 0]
    for x in xy:
        d = x - p0
        u = (d[:, 0] * e2[:, 1] - d[:, 1] * e2[:, 0]) / det
        v = (e1[:, 0] * d[:, 1] - e1[:, 1] * d[:, 0]) / det
        ok = np.nonzero((u >= -1e-7) & (v >= -1e-7) & (u + v <= 1 + 1e-7))[0]
        t = int(ok[0])
        tri_ids.append(t)
        bary.append((u[t], v[t]))
    return np.array(tri_ids), np.array(bary)


def parallel_rect_ff(x, y, h, x0, x1, y0, y1):
    """Form factor from a point (x, y, 0) facing +Z to the rectangle [x0,x1]x[y0,y1] at
    height h facing down (closed form, superposed over corner rectangles)."""
    def corner(a, b):
        sa, sb = math.hypot(a, h), math.hypot(b, h)
        return (a / sa * math.atan(b / sa) + b / sb * math.atan(a / sb)) / (2 * math.pi)

    def signed(a, b):
        return math.copysign(1, a) * math.copysign(1, b) * corner(abs(a), abs(b))

    return (signed(x1 - x, y1 - y) - signed(x0 - x, y1 - y)
            - signed(x1 - x, y0 - y) + signed(x0 - x, y0 - y))


def emissive_square(points=300, seed=2):
    """A 1 m square at 100 W/m², 1 m over a 6 m plane of reflectance 0.6, with random plane
    points and their closed-form radiosity rho M F(dA -> parallel rectangle): the emitter
    and the plane as arrays (P, T / Pe, Te), tri, bary, truth."""
    rho, m, h = 0.6, 100.0, 1.0
    P, T = grid(3.0, 12)
    Pe, Te = grid(0.5, 1, z=h, down=True)
    xy = np.random.default_rng(seed).uniform(-1.5, 1.5, (points, 2))
    tri, bary = locate(P, T, xy)
    truth = np.array([rho * m * parallel_rect_ff(x, y, h, -.5, .5, -.5, .5) for x, y in xy])
    return dict(P=P, T=T, Pe=Pe, Te=Te, rho=rho, exitance=m, tri=tri, bary=bary, truth=truth)


def demo_room(rb, n=4):
    """A closed 2 m room (white walls, red and green side walls) with a ceiling emitter and
    a box: the built-in demo scene. Returns (scene, mesh ids)."""
    scene = rb.Scene()
    P, T = box((-1, -1, 0), (1, 1, 2), n)
    per_face = len(T) // 6
    rho = np.full((len(T), 3), 0.75)
    rho[4 * per_face:5 * per_face] = (0.63, 0.06, 0.04)   # x = -1 wall: red
    rho[5 * per_face:6 * per_face] = (0.15, 0.48, 0.09)   # x = +1 wall: green
    room = scene.add_mesh(P, T, reflectance=rho, name="room")
    Pe, Te = grid(0.25, 1, z=1.999, down=True)
    lamp = scene.add_mesh(Pe, Te, reflectance=0.0, emission=(40.0, 36.0, 30.0), name="lamp")
    Pb, Tb = box((-0.6, -0.3, 0.0), (0.0, 0.3, 0.9), 2, inward=False)
    block = scene.add_mesh(Pb, Tb, reflectance=0.7, name="block")
    return scene, {"room": room, "lamp": lamp, "block": block}


def box_face_points(lo, hi, n, st, inward=True):
    """Triangle ids and barycentrics in scenes.box(lo, hi, n, inward) of points given as
    (face, s, t) with s, t in [0, 1) along the face's two edges: the same world points for
    every split n, so one reference serves every tessellation."""
    per_face = 2 * n * n
    tri, bary = [], []
    for f, s, t in st:
        i, j = min(int(s * n), n - 1), min(int(t * n), n - 1)
        x, y = s * n - i, t * n - j
        base = int(f) * per_face + 2 * (j * n + i)
        if inward:
            tri.append(base if x >= y else base + 1)
            bary.append((x - y, y) if x >= y else (x, y - x))
        else:
            tri.append(base if x >= y else base + 1)
            bary.append((y, x - y) if x >= y else (y - x, x))
    return np.array(tri), np.array(bary)


BOX_GRID_CELLS = (1, 3, 6, 8)  # box_grid_room: boxes on these of the ten 0.6 m floor cells per axis


def box_grid_room(split=1, box_split=None):
    """The scaling family of tests/bench/bench_scaling.py: a closed 6 x 6 x 3 m room with a
    1 m ceiling lamp and a 4 x 4 grid of 0.6 m boxes on the floor, the room's faces split
    into split x split quads and the boxes' into box_split x box_split (default: split).
    Triangles: 12 split² + 192 box_split² + 2; the geometry, and so the solution, is the same
    for every split. The boxes stand on 0.6 m floor cells, so a room split that is a
    multiple of 10 puts every element edge on a box outline (the CPU reference's collocation
    is then not smeared across a contact edge). Returns mesh dicts (P, T, rho, emission,
    name), the room first."""
    box_split = split if box_split is None else box_split
    P, T = box((-3, -3, 0), (3, 3, 3), split)
    per_face = len(T) // 6
    rho = np.full((len(T), 3), 0.6)
    rho[:per_face] = 0.4                                   # floor
    rho[4 * per_face:5 * per_face] = (0.6, 0.15, 0.1)      # x = -3 wall: red
    meshes = [dict(name="room", P=P, T=T, rho=rho, emission=None)]
    Pe, Te = grid(0.5, 1, z=2.999, down=True)
    meshes.append(dict(name="lamp", P=Pe, T=Te, rho=np.zeros((2, 3)), emission=np.full((2, 3), 60.0)))
    cells = BOX_GRID_CELLS
    for k, (cy, cx) in enumerate((y, x) for y in cells for x in cells):
        x0, y0, h = -3 + 0.6 * cx, -3 + 0.6 * cy, 0.4 + 0.8 * ((k * 7) % 16) / 15
        Pb, Tb = box((x0, y0, 0.0), (x0 + 0.6, y0 + 0.6, h), box_split, inward=False)
        meshes.append(dict(name=f"box{k}", P=Pb, T=Tb, rho=np.full((len(Tb), 3), 0.7), emission=None))
    return meshes


def add_meshes(rb, meshes):
    """A radbake_core.Scene holding the mesh dicts of box_grid_room."""
    scene = rb.Scene()
    for m in meshes:
        scene.add_mesh(m["P"], m["T"], reflectance=m["rho"], emission=m["emission"], name=m["name"])
    return scene


def chart_quads(sides, start=0.0):
    """Lightmap-chart input (addon/importer/charts.py): one square quad (two triangles, its
    own four loops) per side length, side by side from x = start: (tri_polys, tri_corners,
    tri_loops, loop count)."""
    corners, polys, loops = [], [], []
    x = start
    for k, s in enumerate(sides):
        p = np.array([[x, 0, 0], [x + s, 0, 0], [x + s, s, 0], [x, s, 0]], float)
        for tri in ((0, 1, 2), (0, 2, 3)):
            corners.append(p[list(tri)])
            polys.append(k)
            loops.append([4 * k + t for t in tri])
        x += s + 1.0
    return np.array(polys), np.array(corners), np.array(loops), 4 * len(sides)


REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def addon_module(*path):
    """One of the add-on's bpy-free modules, loaded from its file (addon/<path>) without the
    add-on package: addon_module("export", "sphere_lamps.py")."""
    spec = importlib.util.spec_from_file_location(os.path.splitext(path[-1])[0], os.path.join(REPO, "addon", *path))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
