"""write_exr / read_exr: the lightmap files hold the solver's linear values exactly (float),
to half precision (half), under every lossless codec, and refuse what they cannot store."""
import numpy as np
import pytest

import radbake_core as rb


def _image(h=37, w=53, seed=3):
    rng = np.random.default_rng(seed)
    img = rng.uniform(0.0, 70.0, (h, w, 4)).astype(np.float32)   # above 1: HDR radiosity
    img[..., 3] = 1.0
    img[0, 0, :3] = (1e-6, 0.5, 63.7)
    return img


@pytest.mark.parametrize("compression", ["zip", "piz", "none"])
def test_float_round_trip_is_exact(tmp_path, compression):
    img = _image()
    path = str(tmp_path / f"a_{compression}.exr")
    rb.write_exr(path, img, compression=compression, metadata={"radbake:object": "floor"})
    back, md = rb.read_exr(path)
    assert back.shape == img.shape
    np.testing.assert_array_equal(back, img)          # bit for bit: linear, unclipped
    assert md["exr:compression"] == compression and md["exr:pixel_type"] == "float"
    assert md["radbake:object"] == "floor"


def test_half_keeps_three_digits_and_halves_the_size(tmp_path):
    img = _image()
    full, half = str(tmp_path / "f.exr"), str(tmp_path / "h.exr")
    rb.write_exr(full, img, compression="none")
    rb.write_exr(half, img, half=True, compression="none")
    back, md = rb.read_exr(half)
    assert md["exr:pixel_type"] == "half"
    rel = np.abs(back[..., :3] - img[..., :3]) / np.maximum(img[..., :3], 6.1e-5)
    assert rel.max() < 1.0e-3                          # half's 11-bit mantissa: 2^-11
    size_ratio = (tmp_path / "h.exr").stat().st_size / (tmp_path / "f.exr").stat().st_size
    assert 0.45 < size_ratio < 0.6


def test_rows_keep_their_order(tmp_path):
    img = np.zeros((4, 2, 3), dtype=np.float32)
    img[:, :, 0] = np.arange(4)[:, None]               # row 0 = bottom = value 0
    path = str(tmp_path / "rows.exr")
    rb.write_exr(path, img)
    back, _ = rb.read_exr(path)
    np.testing.assert_array_equal(back[:, 0, 0], [0, 1, 2, 3])
    assert np.all(back[..., 3] == 1.0)                 # three channels: alpha 1


def test_refuses_what_it_cannot_store_and_leaves_the_old_file(tmp_path):
    path = tmp_path / "keep.exr"
    good = _image(4, 4)
    rb.write_exr(str(path), good)
    before = path.read_bytes()
    bright = good.copy()
    bright[1, 1, 0] = 1.0e5                            # beyond half's 65504
    with pytest.raises(ValueError, match="half"):
        rb.write_exr(str(path), bright, half=True)
    nan = good.copy()
    nan[0, 0, 1] = np.nan
    with pytest.raises(ValueError, match="image"):
        rb.write_exr(str(path), nan)
    with pytest.raises(ValueError, match="compression"):
        rb.write_exr(str(path), good, compression="dwaa")
    with pytest.raises(ValueError, match="channels"):
        rb.write_exr(str(path), good[..., :2])
    with pytest.raises(ValueError):
        rb.write_exr(str(tmp_path / "no_such_dir" / "x.exr"), good)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.exr"]   # no temporaries left
