#!/usr/bin/env python3
"""Writes scenes/atlas/bunny.obj from the npm package `bunny` 1.0.1 (the Stanford bunny,
public domain): `npm pack bunny@1.0.1 && tar xzf bunny-1.0.1.tgz`, then
`python3 scenes/tools/bunny_obj.py package/index.js scenes/atlas/bunny.obj`.
The package's positions and cells are kept as they are (no uvs: weft makes the atlas)."""
import json
import re
import sys

src, out = sys.argv[1], sys.argv[2]
text = open(src).read()
pos = json.loads(re.search(r"exports\.positions=(\[.*?\]\])", text, re.S).group(1))
cells = json.loads(re.search(r"exports\.cells=(\[.*?\]\])", text, re.S).group(1))
with open(out, "w") as f:
    f.write("# The Stanford bunny (Stanford 3D Scanning Repository), from npm `bunny` 1.0.1\n")
    for p in pos:
        f.write("v %s %s %s\n" % tuple(repr(float(c)) for c in p))
    for c in cells:
        f.write("f %d %d %d\n" % tuple(i + 1 for i in c))
print(f"{out}: {len(pos)} vertices, {len(cells)} faces")
