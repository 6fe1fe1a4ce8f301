#!/usr/bin/env python3
"""Writes scenes/uvgrid.png: a 64x64 8-bit RGB texture whose four 32x32 quadrants are tinted
red (top left), green (top right), blue (bottom left) and grey (bottom right), each with a
checker of 4-texel squares. The tints show a flipped u or v; the checker makes a one-texel
shift or a nearest-instead-of-bilinear lookup visible. Standard library only.

Usage: python3 scenes/tools/make_uvgrid_png.py
"""
import os, struct, zlib

N = 64
TINT = {(0, 0): (230, 60, 50), (1, 0): (60, 200, 70), (0, 1): (60, 80, 230), (1, 1): (200, 200, 200)}


def texel(x, y):
    r, g, b = TINT[(x * 2 // N, y * 2 // N)]
    k = 1.0 if ((x // 4) + (y // 4)) % 2 == 0 else 0.35
    return bytes([int(r * k), int(g * k), int(b * k)])


def chunk(kind, data):
    c = kind + data
    return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)


def main():
    raw = b"".join(b"\0" + b"".join(texel(x, y) for x in range(N)) for y in range(N))
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", N, N, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(os.path.join(os.path.dirname(__file__), "..", "uvgrid.png"), "wb").write(png)


if __name__ == "__main__":
    main()
