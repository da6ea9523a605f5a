"""Normal mapping in the solve (paper 3.3, issue 5): a flat wall with an analytic facet
bump under a point light.  The normal map is a pattern of stripes whose tangent-space
normals tilt by ±THETA (Blender/Cycles svm_node_normal_map convention, OpenGL green up);
texcoords and MikkTSpace-style tangents are written down analytically for the flat grid.
Direct light only (max_iterations=1: the lamp shoots once; a flat wall cannot see itself),
so each element's radiosity is rho * I * max(0, n'·l) / d² with its perturbed normal n'.

Tolerances: 0.5% RMS / 2% max relative error away from the stripe boundaries (the same
budget as half the flat point-light test of issue 2: texel quantisation of position and the
bilinear read-back); 1e-5 relative for "same answer" checks (float noise)."""
import math

import numpy as np
import pytest

import radbake_core as rb
from scenes import grid, locate

RHO, INTENSITY = 0.6, 5.0
LIGHT = np.array([-0.3, 0.1, 1.0])
HALF, QUADS = 1.0, 8                  # 2 m x 2 m wall at z = 0 facing +Z, 8 x 8 quads
FACETS, THETA = 8, math.radians(30.0)  # 8 facets across the wall, each half tilted ±30°
IMG = 128                             # normal map pixels per side (16 per facet: aligned)
MARGIN = 0.03                         # metres kept clear of stripe boundaries (≈ 4 texels)


def wall_uv(P, T, mirrored=False):
    """(T,3,2) texcoords u = x, v = y over the wall (v = -y when mirrored) and (T,3,4)
    tangents: +X with bitangent sign +1, or -1 for the mirrored chart (MikkTSpace's sign
    for a chart whose v runs against the geometric bitangent cross(N, T) = +Y)."""
    c = P[T]                                          # (T,3,3) corner positions
    u = (c[..., 0] + HALF) / (2 * HALF)
    v = (c[..., 1] + HALF) / (2 * HALF)
    if mirrored:
        v = 1.0 - v
    tex = np.stack([u, v], -1).astype(np.float32)
    tan = np.zeros(T.shape + (4,), np.float32)
    tan[..., 0] = 1.0
    tan[..., 3] = -1.0 if mirrored else 1.0
    return tex, tan


def stripe_sign(s):
    """-1 on the first half of each facet, +1 on the second; s in [0,1) texture space."""
    return np.where((s * FACETS) % 1.0 < 0.5, -1.0, 1.0)


def facet_map(axis):
    """(H,W,3) map, row 0 = v 0: stripes across u (axis 0: normals tilt ±THETA about the
    bitangent) or across v (axis 1: tilt about the tangent)."""
    s = (np.arange(IMG) + 0.5) / IMG
    t = np.zeros((IMG, IMG, 3))
    sign = stripe_sign(s)
    if axis == 0:
        t[..., 0] = math.sin(THETA) * sign[None, :]
    else:
        t[..., 1] = math.sin(THETA) * sign[:, None]
    t[..., 2] = math.cos(THETA)
    return (0.5 * (t + 1.0)).astype(np.float32)


def sample_points(axis, mirrored, n=400):
    """Points on the wall away from its border and from every stripe boundary, with their
    tangent-space normal as the map encodes it."""
    rng = np.random.default_rng(7)
    xy = rng.uniform(-0.8, 0.8, (4 * n, 2))
    s = (xy[:, axis] + HALF) / (2 * HALF)
    if axis == 1 and mirrored:
        s = 1.0 - s
    edge = np.abs(s * FACETS * 2 - np.round(s * FACETS * 2)) / (FACETS * 2) * 2 * HALF
    xy, s = xy[edge > MARGIN][:n], s[edge > MARGIN][:n]
    t = np.zeros((len(xy), 3))
    t[:, axis] = math.sin(THETA) * stripe_sign(s)
    t[:, 2] = math.cos(THETA)
    return xy, t


def tangent_to_world(t, mirrored, strength=1.0):
    """World normal for tangent-space t on the +Z wall: T = +X, B = sign·cross(N, T), and
    the Normal Map node's strength blend from N."""
    b = np.array([0.0, -1.0 if mirrored else 1.0, 0.0])
    n = np.array([0.0, 0.0, 1.0])
    p = t[:, :1] * np.array([1.0, 0.0, 0.0]) + t[:, 1:2] * b + t[:, 2:3] * n
    p /= np.linalg.norm(p, axis=1, keepdims=True)
    r = n + (p - n) * strength
    return r / np.linalg.norm(r, axis=1, keepdims=True)


def cosine_law(xy, normals):
    x = np.column_stack([xy, np.zeros(len(xy))])
    d = LIGHT - x
    d2 = (d * d).sum(1)
    cos = np.maximum((normals * d).sum(1) / np.sqrt(d2), 0.0)
    return RHO * INTENSITY * cos / d2


def bake_wall(normal_map=None, strength=1.0, mirrored=False):
    scene = rb.Scene()
    P, T = grid(HALF, QUADS)
    kwargs = {}
    if normal_map is not None:
        tex, tan = wall_uv(P, T, mirrored)
        kwargs = dict(texcoords=tex, tangents=tan, normal_map=normal_map,
                      normal_map_strength=strength)
    mid = scene.add_mesh(P, T, reflectance=RHO, **kwargs)
    scene.add_point_light(LIGHT, INTENSITY)
    result = rb.bake(scene, rb.Settings(max_iterations=1))
    return result, mid, P, T


def sampled(result, mid, P, T, xy):
    tri, bary = locate(P, T, xy)
    return result.sample(mid, tri, bary)[:, 0]


def rel_errors(got, want):
    rel = (got - want) / want
    return float(np.sqrt(np.mean(rel ** 2))), float(np.abs(rel).max())


@pytest.mark.parametrize("axis, mirrored, strength", [
    (0, False, 1.0),    # tilt in u: about the bitangent (the facets of the brief)
    (1, False, 1.0),    # tilt in v: about the tangent; checks B = +cross(N, T) and row order
    (1, True, 1.0),     # mirrored chart (bitangent sign -1): the map's green runs along -Y
    (0, False, 0.5),    # Normal Map node strength blends from the unperturbed normal
])
def test_facets_follow_the_cosine_law_with_perturbed_normals(axis, mirrored, strength):
    result, mid, P, T = bake_wall(facet_map(axis), strength, mirrored)
    xy, t = sample_points(axis, mirrored)
    got = sampled(result, mid, P, T, xy)
    want = cosine_law(xy, tangent_to_world(t, mirrored, strength))
    flat = cosine_law(xy, np.tile([0.0, 0.0, 1.0], (len(xy), 1)))
    rms, worst = rel_errors(got, want)
    print(f"facets axis={axis} mirrored={mirrored} strength={strength}: "
          f"RMS {100 * rms:.3f}%, max {100 * worst:.3f}% relative to the perturbed cosine law "
          f"(the flat answer differs by {100 * rel_errors(flat, want)[0]:.1f}% RMS)")
    assert rms < 0.005 and worst < 0.02
    # The bump is visible: where the tilt turns the element towards the lamp it is brighter
    # than the flat wall, where it turns it away, darker.
    brighter, darker = want > 1.05 * flat, want < 0.95 * flat
    assert brighter.sum() > 50 and darker.sum() > 50
    assert np.all(got[brighter] > flat[brighter]) and np.all(got[darker] < flat[darker])


def test_strength_zero_is_the_unperturbed_answer():
    result, mid, P, T = bake_wall(facet_map(0), strength=0.0)
    plain, *_ = bake_wall()
    xy, _ = sample_points(0, False)
    got = sampled(result, mid, P, T, xy)
    ref = sampled(plain, mid, P, T, xy)
    want = cosine_law(xy, np.tile([0.0, 0.0, 1.0], (len(xy), 1)))
    rms, worst = rel_errors(got, want)
    print(f"strength 0: RMS {100 * rms:.3f}% vs the flat cosine law, "
          f"max {np.abs(got / ref - 1).max():.2e} vs no map")
    assert rms < 0.005 and worst < 0.02
    np.testing.assert_allclose(got, ref, rtol=1e-5)


def test_flat_map_is_the_same_as_no_map():
    flat_map = np.tile(np.float32([0.5, 0.5, 1.0]), (16, 16, 1))
    result, mid, P, T = bake_wall(flat_map)
    plain, *_ = bake_wall()
    for a, b in zip(result.pages, plain.pages):
        np.testing.assert_allclose(a, b, rtol=1e-5, atol=1e-7)
