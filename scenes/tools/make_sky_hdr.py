#!/usr/bin/env python3
"""Writes scenes/sky.hdr, the environment map of scenes/envmap.toml: a 128x64 equirectangular
Radiance RGBE image (Mitsuba's mapping: top row straight up, centre column looking down -z)
with a blue zenith fading to a pale horizon, a brown ground, and a small warm sun 35 degrees
above the horizon. Standard library only; the output is deterministic.

Usage: python3 scenes/tools/make_sky_hdr.py
"""
import math, os

W, H = 128, 64
SUN = (math.radians(35.0), math.radians(-60.0))  # elevation, azimuth from -z towards +x


def radiance(theta, phi):
    elev = math.pi / 2 - theta
    if elev < 0:
        return (0.25, 0.18, 0.12)
    t = elev / (math.pi / 2)
    sky = (0.9 - 0.6 * t, 0.95 - 0.45 * t, 1.1 - 0.2 * t)
    d = (math.cos(elev) * math.sin(phi), math.sin(elev), -math.cos(elev) * math.cos(phi))
    s = (math.cos(SUN[0]) * math.sin(SUN[1]), math.sin(SUN[0]), -math.cos(SUN[0]) * math.cos(SUN[1]))
    cos_a = sum(a * b for a, b in zip(d, s))
    if cos_a > math.cos(math.radians(6.0)):
        return (40.0, 34.0, 26.0)
    return sky


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes(4)
    e = math.frexp(m)[1]
    f = 256.0 / 2.0 ** e
    return bytes([int(r * f), int(g * f), int(b * f), e + 128])


def main():
    out = os.path.join(os.path.dirname(__file__), "..", "sky.hdr")
    rows = []
    for y in range(H):
        theta = (y + 0.5) / H * math.pi
        row = b"".join(rgbe(*radiance(theta, ((x + 0.5) / W) * 2 * math.pi - math.pi)) for x in range(W))
        rows.append(row)
    with open(out, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (H, W))
        f.write(b"".join(rows))


if __name__ == "__main__":
    main()
