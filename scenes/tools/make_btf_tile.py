#!/usr/bin/env python3
"""Writes the meshes of scenes/btf/ridges.toml: one period (x, y in [0, 1), z up) of a ridged
surface — a floor plane and a half-cylinder ridge of radius 0.3 running along y — as OBJ with
uvs (u = x, v = y on the floor; u around the ridge, v along it) and smooth normals."""
import math, os

here = os.path.join(os.path.dirname(__file__), "..", "btf")

def write(name, verts, uvs, normals, faces, comment):
    with open(os.path.join(here, name), "w") as f:
        f.write(f"# {comment}\n# written by scenes/tools/make_btf_tile.py\n")
        for v in verts:
            f.write("v %.6f %.6f %.6f\n" % v)
        for t in uvs:
            f.write("vt %.6f %.6f\n" % t)
        for n in normals:
            f.write("vn %.6f %.6f %.6f\n" % n)
        for a, b, c in faces:
            f.write("f %d/%d/%d %d/%d/%d %d/%d/%d\n" % (a, a, a, b, b, b, c, c, c))

# Floor: the unit square at z = 0, counter-clockwise seen from +z.
write("floor.obj",
      [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0)],
      [(0, 0), (1, 0), (1, 1), (0, 1)],
      [(0, 0, 1)] * 4,
      [(1, 2, 3), (1, 3, 4)],
      "BTF tile floor: the unit square at z = 0")

# Ridge: half cylinder along y, axis at x = 0.5, z = 0, radius 0.3, 48 segments.
R, SEG = 0.3, 48
verts, uvs, normals = [], [], []
for i in range(SEG + 1):
    a = math.pi * i / SEG  # 0 at +x, pi at -x
    nx, nz = math.cos(a), math.sin(a)
    for y in (0.0, 1.0):
        verts.append((0.5 + R * nx, y, R * nz))
        uvs.append((i / SEG, y))
        normals.append((nx, 0.0, nz))
faces = []
for i in range(SEG):
    a0, a1 = 2 * i + 1, 2 * i + 2      # y = 0, y = 1 at angle i
    b0, b1 = 2 * i + 3, 2 * i + 4      # at angle i + 1
    # Outward (away from the axis): order so the normal points out.
    faces.append((a0, b0, b1))
    faces.append((a0, b1, a1))
write("ridge.obj", verts, uvs, normals, faces,
      "BTF tile ridge: half cylinder of radius 0.3 along y at x = 0.5")

# The same surface tiled N × N (x, y in [0, N)): what scenes/btf/ridges_geometry.toml renders
# as geometry, against the captured BTF on a plane.
N = 64
write("tiled_floor.obj",
      [(0, 0, 0), (N, 0, 0), (N, N, 0), (0, N, 0)],
      [(0, 0), (N, 0), (N, N), (0, N)],
      [(0, 0, 1)] * 4,
      [(1, 2, 3), (1, 3, 4)],
      f"the BTF tile floor repeated {N} x {N} times")
verts, uvs, normals, faces = [], [], [], []
for r in range(N):
    base = len(verts)
    for i in range(SEG + 1):
        a = math.pi * i / SEG
        nx, nz = math.cos(a), math.sin(a)
        for y in (0.0, float(N)):
            verts.append((r + 0.5 + R * nx, y, R * nz))
            uvs.append((i / SEG, y))
            normals.append((nx, 0.0, nz))
    for i in range(SEG):
        a0, a1 = base + 2 * i + 1, base + 2 * i + 2
        b0, b1 = base + 2 * i + 3, base + 2 * i + 4
        faces.append((a0, b0, b1))
        faces.append((a0, b1, a1))
write("tiled_ridges.obj", verts, uvs, normals, faces,
      f"the BTF tile ridge repeated {N} times across x, {N} periods long")
