#!/usr/bin/env python3
"""Writes the PNG variants of the bad-input tests (docs/bad_input.md) with Python's zlib only.

usage: make_pngs.py KIND OUT ROWS COLS      (tests/data/png/README.md: how the fixtures were made)
  grey8, grey16, grey8_interlaced, grey16_interlaced, rgb_grey, rgb_colour, palette_grey,
  palette_colour, truncated, corrupt_crc, corrupt_data, not_png, huge_header
Pixel (r, c) of every grey variant has the value (7 r + 3 c) mod 256 (× 257 for 16 bit), so
variants can be compared pixel by pixel.
"""
import struct
import sys
import zlib


def chunk(tag, data):
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xFFFFFFFF)


def png(width, height, bit_depth, colour_type, raw, interlace=0, extra=b""):
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, interlace)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + extra + chunk(b"IDAT", zlib.compress(raw))
            + chunk(b"IEND", b""))


def value(r, c):
    return (7 * r + 3 * c) % 256


def sample_bytes(v, bit_depth):
    return struct.pack(">H", v * 257) if bit_depth == 16 else bytes([v])


def scanlines(rows, cols, pixel):
    """Filter type 0 before every row; pixel(r, c) returns the row's bytes for that pixel."""
    return b"".join(b"\x00" + b"".join(pixel(r, c) for c in range(cols)) for r in range(rows))


ADAM7 = [(0, 0, 8, 8), (4, 0, 8, 8), (0, 4, 4, 8), (2, 0, 4, 4), (0, 2, 2, 4), (1, 0, 2, 2), (0, 1, 1, 2)]


def interlaced(rows, cols, pixel):
    out = b""
    for x0, y0, dx, dy in ADAM7:
        xs = list(range(x0, cols, dx))
        for r in range(y0, rows, dy):
            if xs:
                out += b"\x00" + b"".join(pixel(r, c) for c in xs)
    return out


def main():
    kind, out, rows, cols = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
    grey8 = lambda r, c: sample_bytes(value(r, c), 8)
    grey16 = lambda r, c: sample_bytes(value(r, c), 16)
    if kind == "grey8":
        data = png(cols, rows, 8, 0, scanlines(rows, cols, grey8))
    elif kind == "grey16":
        data = png(cols, rows, 16, 0, scanlines(rows, cols, grey16))
    elif kind == "grey8_interlaced":
        data = png(cols, rows, 8, 0, interlaced(rows, cols, grey8), interlace=1)
    elif kind == "grey16_interlaced":
        data = png(cols, rows, 16, 0, interlaced(rows, cols, grey16), interlace=1)
    elif kind == "rgb_grey":
        data = png(cols, rows, 8, 2, scanlines(rows, cols, lambda r, c: bytes([value(r, c)] * 3)))
    elif kind == "rgb_colour":
        data = png(cols, rows, 8, 2, scanlines(rows, cols, lambda r, c: bytes([value(r, c), 0, 255 - value(r, c)])))
    elif kind in ("palette_grey", "palette_colour"):
        grey = kind == "palette_grey"
        plte = b"".join(bytes([i, i, i] if grey else [i, 255 - i, (3 * i) % 256]) for i in range(256))
        data = png(cols, rows, 8, 3, scanlines(rows, cols, lambda r, c: bytes([value(r, c)])), extra=chunk(b"PLTE", plte))
    elif kind == "truncated":
        full = png(cols, rows, 8, 0, scanlines(rows, cols, grey8))
        data = full[: len(full) // 2]
    elif kind == "corrupt_crc":
        data = bytearray(png(cols, rows, 8, 0, scanlines(rows, cols, grey8)))
        data[-14] ^= 0xFF  # the IDAT chunk's stored CRC (the 4 bytes before IEND's 12); data intact
        data = bytes(data)
    elif kind == "corrupt_data":
        data = bytearray(png(cols, rows, 8, 0, scanlines(rows, cols, grey8)))
        data[-40] ^= 0xFF  # inside the IDAT's deflate stream (its CRC is then wrong too)
        data = bytes(data)
    elif kind == "not_png":
        data = b"this is not a PNG image\n" * 4
    elif kind == "huge_header":
        # Claims 60000 x 60000 pixels (3.6 G) with a tiny IDAT: must be refused before allocation.
        data = png(60000, 60000, 8, 0, b"\x00" * 16)
    else:
        sys.exit("unknown kind " + kind)
    with open(out, "wb") as f:
        f.write(data)


if __name__ == "__main__":
    main()
