"""Python face of the photometry parsers (radbake_core.Photometry and the loaders).

Real files are read in place from ../shared/photometry (never copied into the repo);
the analytic fixture is written here so the test runs anywhere.
"""
import math
import os
import pathlib

import numpy as np
import pytest

import radbake_core as rb

SHARED = pathlib.Path(os.environ.get(
    "RADBAKE_PHOTOMETRY_DIR",
    pathlib.Path(__file__).resolve().parents[2].parent / "shared" / "photometry"))
needs_shared = pytest.mark.skipif(not SHARED.is_dir(), reason="shared/photometry not present")


def ies_cosine(i0=1000.0):
    """Absolute IES Type C, rotationally symmetric I = i0 cos(gamma), 1 degree steps."""
    v = list(range(0, 91))
    cd = " ".join(f"{i0 * math.cos(math.radians(g)):.9f}" for g in v)
    return ("IESNA:LM-63-2002\n[TEST] pytest\nTILT=NONE\n"
            f"1 -1 1 {len(v)} 1 1 2 0 0 0\n1 1 10\n"
            + " ".join(map(str, v)) + "\n0\n" + cd + "\n")


def test_parse_ies_text_and_arrays():
    p = rb.parse_ies(ies_cosine(), name="cos.ies")
    assert p.source == "cos.ies"
    assert p.format == "IES LM-63-2002"
    assert p.c_deg.dtype == np.float64 and p.c_deg.ndim == 1
    assert p.gamma_deg.dtype == np.float64 and p.gamma_deg[-1] == 90.0
    assert p.candela.shape == (p.c_deg.size, p.gamma_deg.size)
    assert p.max_candela == pytest.approx(1000.0)
    assert p.declared_lumens < 0  # absolute photometry
    assert p.ldt.dtype == np.float32 and p.ldt.ndim == 2
    assert p.ldt_gamma_max == 90.0
    assert p.integrated_lumens == pytest.approx(math.pi * 1000.0, rel=1e-3)


def test_intensity_is_vectorized_and_broadcasts():
    p = rb.parse_ies(ies_cosine(), name="cos.ies")
    g = np.linspace(0.0, 89.0, 50)
    c = np.array([[0.0], [123.0], [359.0]])
    out = p.intensity(c, g)
    assert out.shape == (3, 50)
    np.testing.assert_allclose(out, 1000.0 * np.cos(np.radians(g))[None, :].repeat(3, 0),
                               rtol=5e-3, atol=0.5)
    assert p.intensity(0.0, 120.0) == 0.0  # above gamma_max: nothing
    assert p.intensity([10, 20], 0.0).shape == (2,)


@needs_shared
def test_load_real_files():
    ldt = rb.load_photometry(str(SHARED / "ldt" / "luxpy_test_lid_isym4_nc144_ng91.ldt"))
    assert ldt.format == "EULUMDAT"
    assert ldt.c_deg.size == 144 and ldt.gamma_deg.size == 91
    assert ldt.integrated_lumens == pytest.approx(6000 * 0.88, rel=0.01)
    ies = rb.load_photometry(str(SHARED / "ies" / "indoor_ovni_latin1_mult0p46_v361.ies"))
    assert all(isinstance(v, str) for _, v in ies.keywords)  # Latin-1 decoded to str


@needs_shared
def test_malformed_file_trailer_is_a_warning_and_truncation_an_error(tmp_path):
    src = SHARED / "ies" / "renderpipeline_erco_prestandard_end_ctrlz_malformed.ies"
    p = rb.load_photometry(str(src))
    assert any("END" in w for w in p.warnings)
    data = src.read_bytes()
    broken = tmp_path / "erco_truncated.ies"
    broken.write_bytes(data[: data.index(b"END") - 10])
    with pytest.raises(rb.PhotometryError, match="erco_truncated.ies"):
        rb.load_photometry(str(broken))


def test_photometry_error_names_file_and_line():
    bad = ies_cosine().replace("0\n1000.000000000", "0\nabc", 1)
    with pytest.raises(rb.PhotometryError, match=r"bad\.ies:8: expected a candela value"):
        rb.parse_ies(bad, name="bad.ies")
    with pytest.raises(rb.PhotometryError, match="nothere.ldt"):
        rb.load_photometry("/nonexistent/nothere.ldt")
    with pytest.raises(rb.PhotometryError):
        rb.parse_eulumdat("just one line\n", name="short.ldt")
