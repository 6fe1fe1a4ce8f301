#!/usr/bin/env python3
"""Writes scenes/btf/pebbles.toml: a BTF tile of pebbles half sunk in soil, the irregular
sample BTF synthesis is tested and demonstrated on (the ridged tile has one feature per period,
which no synthesis can rearrange). Deterministic: a fixed linear congruential stream places
non-overlapping spheres in the unit period (the capture repeats it periodically, so pebbles
may cross the border).
Also writes scenes/btf/pebbles_feature.png, the 64² feature mask `weft btf paint` takes: white on
the texels the largest quartz pebble covers seen from above (its circle where it meets the
soil), rows as the captured tile's (row j spans y in [j/64, (j+1)/64]). One compact feature, as
painting expects: it places that pebble where a target mask says."""
import math, os, struct, zlib

state = 12345
def rnd():
    global state
    state = (state * 1103515245 + 12345) % (1 << 31)
    return state / float(1 << 31)

pebbles = []
tries = 0
while len(pebbles) < 22 and tries < 20000:
    tries += 1
    r = 0.035 + 0.075 * rnd() ** 1.5
    x, y = rnd(), rnd()
    ok = True
    for (px, py, pr, _, _) in pebbles:
        dx = min(abs(x - px), 1 - abs(x - px))
        dy = min(abs(y - py), 1 - abs(y - py))
        if math.hypot(dx, dy) < (r + pr) * 1.05:
            ok = False
            break
    if ok:
        sink = 0.25 + 0.35 * rnd()
        kind = int(rnd() * 3)
        pebbles.append((x, y, r, sink, kind))

out = ["# A BTF tile: pebbles half sunk in dark soil, 22 spheres of three stones placed at random",
       "# (non-overlapping, wrapping across the period's border). The irregular sample of BTF",
       "# synthesis. Written by scenes/tools/make_pebbles_tile.py; capture it with",
       "#   weft btf capture scenes/btf/pebbles.toml -o pebbles_btf.exr",
       "",
       "[btf]",
       "texels = 64",
       'dome = "coarse"',
       "spp = 32",
       "max_depth = 3",
       "terms = 40",
       "",
       "[materials.soil]",
       'type = "diffuse"',
       "albedo = [0.16, 0.11, 0.07]",
       "",
       "[materials.granite]",
       'type = "roughplastic"',
       "diffuse_reflectance = [0.55, 0.55, 0.52]",
       "alpha = 0.3",
       "",
       "[materials.ochre]",
       'type = "diffuse"',
       "albedo = [0.7, 0.45, 0.2]",
       "",
       "[materials.quartz]",
       'type = "roughplastic"',
       "diffuse_reflectance = [0.85, 0.82, 0.78]",
       "alpha = 0.12",
       "",
       "[[shapes]]",
       'type = "obj"',
       'path = "floor.obj"',
       'material = "soil"',
       ""]
names = ["granite", "ochre", "quartz"]
for (x, y, r, sink, kind) in pebbles:
    out += ["[[shapes]]", 'type = "sphere"',
            "center = [%.5f, %.5f, %.5f]" % (x, y, -sink * r),
            "radius = %.5f" % r, 'material = "%s"' % names[kind], ""]
path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "btf", "pebbles.toml")
open(path, "w").write("\n".join(out))
print(path, len(pebbles), "pebbles")

n = 64
quartz = [p for p in pebbles if names[p[4]] == "quartz"]
feature = max(quartz, key=lambda p: p[2] * math.sqrt(1 - p[3] * p[3]))
rows = []
for j in range(n):
    row = bytearray()
    for i in range(n):
        cx, cy = (i + 0.5) / n, (j + 0.5) / n
        on = False
        for (x, y, r, sink, kind) in [feature]:
            dx = min(abs(cx - x), 1 - abs(cx - x))
            dy = min(abs(cy - y), 1 - abs(cy - y))
            if math.hypot(dx, dy) < r * math.sqrt(1 - sink * sink):
                on = True
        row.append(255 if on else 0)
    rows.append(bytes(row))
raw = b"".join(b"\x00" + r for r in rows)
def chunk(tag, data):
    return struct.pack(">I", len(data)) + tag + data + struct.pack(">I", zlib.crc32(tag + data) & 0xffffffff)
png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", n, n, 8, 0, 0, 0, 0)) \
    + chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
mask = os.path.join(os.path.dirname(path), "pebbles_feature.png")
open(mask, "wb").write(png)
print(mask)
