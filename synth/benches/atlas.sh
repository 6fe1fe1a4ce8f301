#!/usr/bin/env bash
# Surface synthesis at 1024²: the Stanford bunny subdivided twice (58,784 faces, every face
# split in four at its edge midpoints), given a generated atlas, then graphcut surface quilting
# of the pebbles and bricks exemplars into it, and the per-texel pixel method (pebbles); wall time and peak memory by /usr/bin/time, and
# seam visibility. Same run: a flat graphcut quilt of 1024² (weft synth graphcut), the
# rectangle a naive pipeline would map through the uvs.
# Usage: cargo build --release && synth/benches/atlas.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
weft=target/release/weft
out=$(mktemp -d)
python3 - scenes/atlas/bunny.obj "$out/bunny4.obj" <<'PY'
import sys
vs, fs = [], []
for line in open(sys.argv[1]):
    w = line.split()
    if w and w[0] == "v":
        vs.append(tuple(map(float, w[1:4])))
    elif w and w[0] == "f":
        fs.append(tuple(int(x.split("/")[0]) - 1 for x in w[1:4]))
for _ in range(2):
    mid, nf = {}, []
    def m(a, b):
        k = (min(a, b), max(a, b))
        if k not in mid:
            mid[k] = len(vs)
            vs.append(tuple((p + q) / 2 for p, q in zip(vs[a], vs[b])))
        return mid[k]
    for a, b, c in fs:
        ab, bc, ca = m(a, b), m(b, c), m(c, a)
        nf += [(a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca)]
    fs = nf
with open(sys.argv[2], "w") as f:
    f.writelines("v %r %r %r\n" % v for v in vs)
    f.writelines("f %d %d %d\n" % tuple(i + 1 for i in t) for t in fs)
PY
tm() { /usr/bin/time -f "%e s, %M KiB peak" "$@" 2>&1 >/dev/null | tail -1; }
echo "atlas (58,784 faces, 1024²): $(tm $weft atlas $out/bunny4.obj -o $out/uv.obj --resolution 1024 -q)"
for ex in pebbles_color bricks_color; do
    e=scenes/textures/$ex.png
    echo "synth atlas graphcut, $ex: $(tm $weft synth atlas $out/uv.obj $e -o $out/$ex.png --size 1024 -q)"
    echo "  seams: $($weft synth-eval $e $out/$ex.png --mesh $out/uv.obj | head -1)"
done
e=scenes/textures/pebbles_color.png
echo "synth atlas pixel, pebbles_color: $(tm $weft synth atlas $out/uv.obj $e -o $out/pixel.png --size 1024 --method pixel -q)"
echo "  seams: $($weft synth-eval $e $out/pixel.png --mesh $out/uv.obj | head -1)"
echo "flat graphcut 1024x1024, pebbles_color: $(tm $weft synth graphcut scenes/textures/pebbles_color.png -o $out/flat.png --size 1024x1024 -q)"
echo "  seams mapped through the uvs: $($weft synth-eval scenes/textures/pebbles_color.png $out/flat.png --mesh $out/uv.obj | head -1)"
rm -rf "$out"
