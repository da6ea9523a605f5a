"""8-bit PNG files written byte for byte (issue 13: engine-ready output).  bpy-free.

Why not Blender's Image.save() or radbake_core.save_png: both apply a colour transform (view
transform, sRGB encoding, tone map); an encoded lightmap (RGBM, LogLuv) or an sRGB texture
whose bytes we computed ourselves must reach the file exactly.  PNG is zlib plus a few
CRC'd chunks (ISO/IEC 15948), simple enough to write here.  No gAMA/sRGB/iCCP chunk is
written: the bytes are data, and what they mean is stated in the tEXt chunks.
"""
import struct
import zlib

import numpy as np

_SIGNATURE = b"\x89PNG\r\n\x1a\n"
_COLOUR_TYPE = {1: 0, 2: 4, 3: 2, 4: 6}        # channels -> grey, grey+alpha, RGB, RGBA


def _chunk(kind, data):
    return (struct.pack(">I", len(data)) + kind + data
            + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))


def _text_chunk(key, value):
    """tEXt (Latin-1) where the text allows it, else iTXt (UTF-8): object names may be any."""
    k = key.encode("latin-1")
    if not 0 < len(k) < 80 or b"\0" in k:
        raise ValueError(f"PNG text keyword {key!r} must be 1-79 Latin-1 characters")
    try:
        return _chunk(b"tEXt", k + b"\0" + value.encode("latin-1"))
    except UnicodeEncodeError:
        return _chunk(b"iTXt", k + b"\0\0\0\0\0" + value.encode("utf-8"))


def encode_png(pixels, text=None, level=6):
    """PNG bytes of (H, W, C) uint8 pixels, C = 1-4, row 0 = the image's bottom (Blender's and
    the EXR's order; PNG stores the top row first); `text`: {keyword: value} chunks."""
    px = np.asarray(pixels)
    if px.ndim == 2:
        px = px[..., None]
    if px.dtype != np.uint8 or px.ndim != 3 or px.shape[2] not in _COLOUR_TYPE:
        raise ValueError(f"pixels must be (H, W, 1-4) uint8, not {px.shape} {px.dtype}")
    h, w, c = px.shape
    if h == 0 or w == 0:
        raise ValueError("an empty image cannot be a PNG")
    rows = np.ascontiguousarray(px[::-1]).reshape(h, w * c)
    raw = np.hstack([np.zeros((h, 1), np.uint8), rows])      # filter type 0 on every row
    out = [_SIGNATURE, _chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, _COLOUR_TYPE[c], 0, 0, 0))]
    out += [_text_chunk(k, str(v)) for k, v in (text or {}).items()]
    out += [_chunk(b"IDAT", zlib.compress(raw.tobytes(), level)), _chunk(b"IEND", b"")]
    return b"".join(out)


def write_png(path, pixels, text=None):
    """Write encode_png(pixels, text) to path (the caller stages it: images.StagedFiles)."""
    data = encode_png(pixels, text)
    with open(path, "wb") as f:
        f.write(data)
