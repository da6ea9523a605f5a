"""Seams (issue 13): each triangle's light is its own tile's, so at a shared edge the two
sides' reconstructions differ and a lightmap made from them shows the edge (a point-lit floor
at 16-texel tiles: ~2% mean, ~7% largest jump).  Result.sample(seamless=True) blends across
smooth edges: the same world point read from either side must agree, the light must stay as
accurate as before, and a crease (where the light really changes) must not be blended."""
import numpy as np

import radbake_core as rb
from scenes import grid, locate


def _edges(T):
    found = {}
    for t, tri in enumerate(T):
        for k in range(3):
            a, b = int(tri[k]), int(tri[(k + 1) % 3])
            found.setdefault((min(a, b), max(a, b)), []).append((t, k))
    return [v for v in found.values() if len(v) == 2]


def _on_edge(k, s):
    w = np.zeros(3)
    w[k], w[(k + 1) % 3] = 1.0 - s, s
    return w[1:]


def _jumps(sample, mid, T):
    """Relative difference of the two sides' values at points along every shared edge."""
    out = []
    for (t1, k1), (t2, k2) in _edges(T):
        for s in (0.1, 0.3, 0.5, 0.7, 0.9):
            v1 = sample(mid, np.array([t1]), _on_edge(k1, s)[None])[0, 1]
            v2 = sample(mid, np.array([t2]), _on_edge(k2, 1.0 - s)[None])[0, 1]
            out.append(abs(v1 - v2) / max(0.5 * (v1 + v2), 1e-12))
    return np.array(out)


def test_a_floor_has_no_seams_and_keeps_its_accuracy():
    scene = rb.Scene()
    P, T = grid(2.0, 8)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    scene.add_point_light((0.3, -0.2, 1.0), 10.0)
    r = rb.bake(scene, rb.Settings(tile_size=16, shoot_level=2))
    raw = _jumps(r.sample, mid, T)
    smooth = _jumps(lambda m, t, b: r.sample(m, t, b, seamless=True), mid, T)
    xy = np.random.default_rng(4).uniform(-1.9, 1.9, (3000, 2))
    tri, bary = locate(P, T, xy)
    want = 0.5 * 10.0 / (1.0 + ((xy - [0.3, -0.2]) ** 2).sum(1)) ** 1.5
    rms = [float(np.sqrt(np.mean((r.sample(mid, tri, bary, seamless=s)[:, 0] / want - 1) ** 2))) for s in (False, True)]
    print(f"edge jumps: raw mean {raw.mean():.4f} max {raw.max():.4f}; seamless max {smooth.max():.2e}; "
          f"RMS vs analytic raw {rms[0]:.4f} seamless {rms[1]:.4f}")
    assert raw.mean() > 0.01          # the artifact this is about
    assert smooth.max() < 1e-4
    assert rms[1] <= rms[0]


def test_a_crease_is_not_blended_and_smooth_shading_is():
    # A floor and a wall sharing an edge (a crease: the light there really changes), and a
    # bent strip whose shading normals are shared at its fold (smooth: blended).
    scene = rb.Scene()
    P = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0], [0, 1, 1], [1, 1, 1]], float)
    T = np.array([[0, 1, 2], [0, 2, 3], [3, 2, 5], [3, 5, 4]])
    crease = scene.add_mesh(P, T, reflectance=0.5)
    Q = P + [3.0, 0.0, 0.0]
    n = np.array([[0, 0, 1], [0, 0, 1], [0, -0.7071, 0.7071], [0, -0.7071, 0.7071],
                  [0, -1, 0], [0, -1, 0]], float)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    bent = scene.add_mesh(Q, T, reflectance=0.5, normals=n[T])
    scene.add_point_light((0.5, 0.3, 0.6), 5.0)
    scene.add_point_light((3.5, 0.3, 0.6), 5.0)
    r = rb.bake(scene, rb.Settings(tile_size=16, shoot_level=2))
    for mid, blended in ((crease, False), (bent, True)):
        raw = _jumps(r.sample, mid, T)
        smooth = _jumps(lambda m, t, b: r.sample(m, t, b, seamless=True), mid, T)
        fold = raw.argmax()
        print(f"mesh {mid}: largest raw jump {raw[fold]:.4f}, seamless {smooth[fold]:.2e}")
        assert raw[fold] > 0.05
        if blended:
            assert smooth.max() < 1e-4
        else:
            assert abs(smooth[fold] - raw[fold]) < 1e-6
