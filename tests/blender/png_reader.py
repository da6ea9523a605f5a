"""A small PNG decoder in pure Python (zlib + struct), written apart from the add-on's writer
(addon/png_file.py) so the tests read its files as any PNG reader would: 8-bit grey, RGB,
grey+alpha and RGBA, not interlaced, all five row filters; tEXt, iTXt (uncompressed) chunks.
Returns (pixels (H, W, C) uint8 with row 0 = the image's bottom, as Blender and the EXRs
store it, {keyword: text})."""
import struct
import zlib

import numpy as np

_CHANNELS = {0: 1, 2: 3, 4: 2, 6: 4}


def _unfilter(raw, h, stride, bpp):
    out = bytearray(h * stride)
    prev = bytearray(stride)
    pos = 0
    for y in range(h):
        kind = raw[pos]
        line = bytearray(raw[pos + 1:pos + 1 + stride])
        pos += 1 + stride
        for i in range(stride if kind else 0):        # filter 0: the bytes as they are
            a = line[i - bpp] if i >= bpp else 0
            b = prev[i]
            c = prev[i - bpp] if i >= bpp else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
            else:
                raise ValueError(f"unknown PNG filter {kind}")
        out[y * stride:(y + 1) * stride] = line
        prev = line
    return bytes(out)


def decode(data):
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise ValueError("not a PNG")
    pos, idat, text, header = 8, [], {}, None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        crc = struct.unpack(">I", data[pos + 8 + n:pos + 12 + n])[0]
        if zlib.crc32(kind + body) & 0xFFFFFFFF != crc:
            raise ValueError(f"bad CRC in {kind!r}")
        pos += 12 + n
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"tEXt":
            k, v = body.split(b"\0", 1)
            text[k.decode("latin-1")] = v.decode("latin-1")
        elif kind == b"iTXt":
            k, rest = body.split(b"\0", 1)
            if rest[0] != 0:
                raise ValueError("compressed iTXt is not read here")
            rest = rest[2:]
            _lang, rest = rest.split(b"\0", 1)
            _translated, v = rest.split(b"\0", 1)
            text[k.decode("latin-1")] = v.decode("utf-8")
        elif kind == b"IEND":
            break
    w, h, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in _CHANNELS or interlace:
        raise ValueError(f"only 8-bit non-interlaced grey/RGB(A) PNGs are read here, not {header}")
    c = _CHANNELS[colour]
    raw = zlib.decompress(b"".join(idat))
    rows = _unfilter(raw, h, w * c, c)
    return np.frombuffer(rows, np.uint8).reshape(h, w, c)[::-1].copy(), text


def read(path):
    with open(path, "rb") as f:
        return decode(f.read())
