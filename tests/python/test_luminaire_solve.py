"""Luminaires in the solve (issue 3): a photometric file over a large plane gives the
illuminance I(C, γ) cos θ / d² (eq. 15 with the LDT of paper 3.2), and rotating the
luminaire rotates the pattern. Run with the repository's own asymmetric sample (the
museum's wall washer, Isym 2) in every clone, and with a fully asymmetric real file (Isym 0)
read in place from ../shared/photometry when that folder is beside the clone."""
import os

import numpy as np
import pytest

import radbake_core as rb
from scenes import grid, locate

HERE = os.path.dirname(os.path.abspath(__file__))
REPO_SAMPLE = os.path.join(HERE, "..", "..", "blend_samples", "museum_wallwasher.ldt")
SHARED_FILE = os.path.join(HERE, "..", "..", "..", "shared", "photometry", "ldt", "vincentb_sample_isym0_nc24_ng37.ldt")
ASYMMETRIC = [pytest.param(REPO_SAMPLE, id="repo_wallwasher_isym2"),
              pytest.param(SHARED_FILE, id="shared_isym0", marks=pytest.mark.skipif(
                  not os.path.exists(SHARED_FILE), reason="corpus extra: ../shared/photometry is not beside this clone"))]


def expected_irradiance(phot, pos, frame, xy, photometric):
    d = np.column_stack([xy, np.zeros(len(xy))]) - pos
    r = np.linalg.norm(d, axis=1)
    w = d / r[:, None]
    n0, r0, u0 = frame[:, 0], frame[:, 1], frame[:, 2]
    gamma = np.degrees(np.arccos(np.clip(w @ n0, -1, 1)))
    c = np.degrees(np.arctan2(w @ u0, w @ r0)) % 360.0
    cd = phot.intensity(c, gamma)
    cos_i = -w[:, 2]  # the plane faces +Z
    return cd * (1.0 if photometric else 1.0 / 683.0) * cos_i / r ** 2


def bake_luminaire(phot, frame, photometric=False):
    scene = rb.Scene()
    P, T = grid(4.0, 16)
    mid = scene.add_mesh(P, T, reflectance=0.5)
    pos = np.array([0.0, 0.0, 2.0])
    scene.add_luminaire(pos, phot, orientation=frame)
    units = "photometric" if photometric else "radiometric"
    result = rb.bake(scene, rb.Settings(max_iterations=1, units=units))
    return result, mid, P, T, pos


@pytest.mark.parametrize("path", ASYMMETRIC)
@pytest.mark.parametrize("photometric", [False, True])
def test_asymmetric_luminaire_over_plane(photometric, path):
    phot = rb.load_photometry(path)
    frame = np.array([[0, 1, 0], [0, 0, 1], [-1, 0, 0]], float)  # columns n0=-Z, r0=+X, u0=+Y
    result, mid, P, T, pos = bake_luminaire(phot, frame, photometric)
    xy = np.random.default_rng(5).uniform(-2.5, 2.5, (300, 2))
    want = expected_irradiance(phot, pos, frame, xy, photometric)
    lit = want > 0.05 * want.max()
    tri, bary = locate(P, T, xy[lit])
    got = result.sample_irradiance(mid, tri, bary)[:, 0]
    err = float(np.sqrt(np.mean((got / want[lit] - 1) ** 2)))
    print(f"luminaire ({'lux' if photometric else 'W/m2'}): RMS relative error {100 * err:.3f}%")
    assert err < 0.01  # issue 3: within 1% away from the borders
    assert result.stats["effects"]["light_distribution_textures"]["on"]


@pytest.mark.parametrize("path", ASYMMETRIC)
def test_rotating_the_luminaire_rotates_the_pattern(path):
    phot = rb.load_photometry(path)
    base = np.array([[0, 1, 0], [0, 0, 1], [-1, 0, 0]], float)
    rot = np.array([[0, -1, 0], [1, 0, 0], [0, 0, 1]], float)  # 90° about +Z
    r0, mid, P, T, _ = bake_luminaire(phot, base)
    r1, _, _, _, _ = bake_luminaire(phot, rot @ base)
    xy = np.random.default_rng(6).uniform(-2.0, 2.0, (200, 2))
    xy_rot = xy @ rot[:2, :2].T
    t0, b0 = locate(P, T, xy)
    t1, b1 = locate(P, T, xy_rot)
    e0 = r0.sample_irradiance(mid, t0, b0)[:, 0]
    e1 = r1.sample_irradiance(mid, t1, b1)[:, 0]
    lit = e0 > 0.05 * e0.max()
    assert np.sqrt(np.mean((e1[lit] / e0[lit] - 1) ** 2)) < 0.01
    # and the pattern is really asymmetric, so the check can fail
    t2, b2 = locate(P, T, xy_rot)
    e_unrot = r0.sample_irradiance(mid, t2, b2)[:, 0]
    assert np.sqrt(np.mean((e_unrot[lit] / e0[lit] - 1) ** 2)) > 0.05


def test_mirrored_frame_mirrors_the_distribution_and_skew_is_refused():
    # A mirrored luminaire (C0 flipped: the frame's handedness reversed) lights the plane as the mirrored
    # distribution; a frame skewed by 5 degrees (which |det| >= 0.99 used to let through) is
    # refused, naming the angle.
    phot = rb.load_photometry(REPO_SAMPLE)
    frame = np.array([[0, -1, 0], [0, 0, 1], [-1, 0, 0]], float)  # n0=-Z, r0=-X, u0=+Y
    usual = np.array([[0, 1, 0], [0, 0, 1], [-1, 0, 0]], float)
    assert np.linalg.det(frame) == -np.linalg.det(usual)
    result, mid, P, T, pos = bake_luminaire(phot, frame)
    xy = np.random.default_rng(6).uniform(-2.5, 2.5, (300, 2))
    want = expected_irradiance(phot, pos, frame, xy, False)
    lit = want > 0.05 * want.max()
    got = result.sample_irradiance(mid, *locate(P, T, xy[lit]))[:, 0]
    err = float(np.sqrt(np.mean((got / want[lit] - 1) ** 2)))
    unmirrored = expected_irradiance(phot, pos, usual, xy, False)[lit]
    print(f"mirrored luminaire: RMS {100 * err:.3f}% (against the unmirrored distribution "
          f"{100 * float(np.sqrt(np.mean((got / unmirrored - 1) ** 2))):.1f}%)")
    assert err < 0.01 and np.sqrt(np.mean((got / unmirrored - 1) ** 2)) > 0.1
    a = np.radians(5.0)
    skew = np.array([[0, 1, 0], [np.sin(a), 0, 1], [-np.cos(a), 0, 0]], float)
    skew[:, 0] /= np.linalg.norm(skew[:, 0])
    with pytest.raises(ValueError, match="perpendicular.*85"):
        rb.Scene().add_luminaire((0, 0, 2), phot, orientation=skew)
