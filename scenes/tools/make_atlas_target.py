#!/usr/bin/env python3
"""Writes an atlas-space target mask for `weft btf paint --mesh` (or `weft synth paint --mesh`):
white on the atlas texels whose face lies in a wavy band across a mesh, black elsewhere, rows as
atlas images store them (row 0 at v = 1). A face is in the band when its centroid c has
c.z > 0 (the side facing +z) and |c.y - (Y + A sin(F c.x))| < W / 2.

  make_atlas_target.py MESH.obj OUT.png --size N [--y Y] [--amplitude A] [--frequency F] [--width W]

The mesh must carry its atlas as `vt` (from `weft atlas`). Pure Python (struct, zlib): the
uv triangles are rasterized at texel centres."""
import argparse, math, struct, zlib

ap = argparse.ArgumentParser()
ap.add_argument("mesh")
ap.add_argument("out")
ap.add_argument("--size", type=int, required=True)
ap.add_argument("--y", type=float, default=4.5)
ap.add_argument("--amplitude", type=float, default=0.8)
ap.add_argument("--frequency", type=float, default=0.9)
ap.add_argument("--width", type=float, default=1.1)
a = ap.parse_args()

vs, vts, faces = [], [], []
for line in open(a.mesh):
    t = line.split()
    if not t:
        continue
    if t[0] == "v":
        vs.append(tuple(map(float, t[1:4])))
    elif t[0] == "vt":
        vts.append(tuple(map(float, t[1:3])))
    elif t[0] == "f":
        idx = [tuple(int(x) - 1 for x in c.split("/")[:2]) for c in t[1:]]
        for k in range(1, len(idx) - 1):
            faces.append((idx[0], idx[k], idx[k + 1]))

n = a.size
mask = bytearray(n * n)
chosen = 0
for f in faces:
    c = [sum(vs[i][d] for i, _ in f) / 3 for d in range(3)]
    if c[2] <= 0 or abs(c[1] - (a.y + a.amplitude * math.sin(a.frequency * c[0]))) >= a.width / 2:
        continue
    chosen += 1
    uv = [vts[j] for _, j in f]
    # Texel (x, y) has its centre at u = (x + 0.5) / n, v = 1 - (y + 0.5) / n.
    xs = [u * n - 0.5 for u, _ in uv]
    ys = [(1 - v) * n - 0.5 for _, v in uv]
    area = (xs[1] - xs[0]) * (ys[2] - ys[0]) - (xs[2] - xs[0]) * (ys[1] - ys[0])
    if area == 0:
        continue
    for y in range(max(0, math.floor(min(ys))), min(n - 1, math.ceil(max(ys))) + 1):
        for x in range(max(0, math.floor(min(xs))), min(n - 1, math.ceil(max(xs))) + 1):
            w = []
            for k in range(3):
                i, j = (k + 1) % 3, (k + 2) % 3
                w.append(((xs[j] - xs[i]) * (y - ys[i]) - (ys[j] - ys[i]) * (x - xs[i])) / area)
            if min(w) >= -1e-6:
                mask[y * n + x] = 255

raw = b"".join(b"\x00" + bytes(mask[y * n:(y + 1) * n]) for y in range(n))
def chunk(tag, data):
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 0, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
open(a.out, "wb").write(png)
print(a.out, chosen, "faces,", sum(1 for m in mask if m), "texels")
