#!/usr/bin/env python3
"""Writes weft's generated exemplars into scenes/textures/ (standard library only, deterministic):

- bricks_color.png: 160x160 RGB running-bond brickwork, 40x16-pixel bricks in 3-pixel mortar,
  alternate courses offset by half a brick, each brick its own shade of red-brown with
  per-pixel grain: regular structure that synthesis must not break;
- pebbles_color.png: 160x160 RGB, irregular round pebbles of varied colour on dark sand: a
  stochastic colour texture.

Usage: python3 scenes/tools/make_exemplars.py
"""
import math, os, struct, zlib

OUT = os.path.join(os.path.dirname(__file__), "..", "textures")


class Lcg:
    def __init__(self, seed):
        self.s = seed & 0xFFFFFFFF

    def next(self):
        self.s = (self.s * 1664525 + 1013904223) & 0xFFFFFFFF
        return (self.s >> 8) / 16777216.0


def write_png(path, w, h, px):
    raw = b"".join(b"\0" + bytes(v for x in range(w) for v in px(x, y)) for y in range(h))
    def chunk(kind, data):
        c = kind + data
        return struct.pack(">I", len(data)) + c + struct.pack(">I", zlib.crc32(c) & 0xFFFFFFFF)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    open(path, "wb").write(png)


def clamp8(v):
    return max(0, min(255, int(round(v))))


def bricks():
    n, bw, bh, m = 160, 40, 16, 3
    rng = Lcg(7)
    shade = {}
    grain = [[rng.next() for _ in range(n)] for _ in range(n)]
    def px(x, y):
        row = y // bh
        xo = (x + (bw // 2 if row % 2 else 0)) % n
        col = xo // bw
        if y % bh < m or xo % bw < m:
            g = 170 + 30 * grain[y][x]
            return (clamp8(g), clamp8(g * 0.97), clamp8(g * 0.9))
        key = (row, col)
        if key not in shade:
            shade[key] = (rng.next(), rng.next())
        a, b = shade[key]
        base = (150 + 60 * a, 60 + 30 * a + 20 * b, 40 + 20 * b)
        k = 0.85 + 0.3 * grain[y][x]
        return tuple(clamp8(c * k) for c in base)
    write_png(os.path.join(OUT, "bricks_color.png"), n, n, px)


def pebbles():
    n = 160
    rng = Lcg(11)
    stones = []
    for _ in range(70):
        stones.append((rng.next() * n, rng.next() * n, 6 + 10 * rng.next(),
                       (90 + 120 * rng.next(), 80 + 100 * rng.next(), 60 + 90 * rng.next())))
    sand = [[rng.next() for _ in range(n)] for _ in range(n)]
    def px(x, y):
        best = None
        for cx, cy, r, col in stones:
            dx = min(abs(x - cx), n - abs(x - cx))
            dy = min(abs(y - cy), n - abs(y - cy))
            d = math.hypot(dx, dy) / r
            if d < 1 and (best is None or d < best[0]):
                best = (d, col)
        if best is None:
            g = 40 + 30 * sand[y][x]
            return (clamp8(g * 1.1), clamp8(g), clamp8(g * 0.8))
        d, col = best
        k = (1 - 0.5 * d * d) * (0.9 + 0.2 * sand[y][x])
        return tuple(clamp8(c * k) for c in col)
    write_png(os.path.join(OUT, "pebbles_color.png"), n, n, px)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    bricks()
    pebbles()
