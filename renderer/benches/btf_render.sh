#!/usr/bin/env bash
# Render time of scenes/btf.toml (the ridges BTF on a floor and a sphere, EWA-filtered maps)
# against the same scene with both materials replaced by a diffuse image texture (checker.png,
# EWA), same run, best of two, wall time by /usr/bin/time; then the BTF scene's --stats.
# Usage: cargo build --release && renderer/benches/btf_render.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
weft=target/release/weft
out=$(mktemp -d)
python3 - "$out/diffuse.toml" <<'PY'
import re, sys
s = open("scenes/btf.toml").read()
s = re.sub(r'\[materials\.(\w+)\]\ntype = "btf"\n(?:[a-z_]+ = .*\n)+',
           lambda m: f'[materials.{m.group(1)}]\ntype = "diffuse"\nalbedo = "checker"\n', s)
s = s.replace("[materials.", '[textures.checker]\ntype = "image"\npath = "SCENES/checker.png"\nwrap = "repeat"\nfilter = "ewa"\n\n[materials.', 1)
open(sys.argv[1], "w").write(s.replace("SCENES", __import__("os").path.abspath("scenes")))
PY
best() { local b=1e9; for i in 1 2; do t=$(/usr/bin/time -f "%e" "$@" 2>&1 >/dev/null | tail -1); b=$(python3 -c "print(min($b, $t))"); done; echo $b; }
btf=$(best $weft render scenes/btf.toml -o $out/b.exr -q)
dif=$(best $weft render $out/diffuse.toml -o $out/d.exr -q)
echo "scenes/btf.toml: ${btf} s; same scene, diffuse image texture: ${dif} s; ratio $(python3 -c "print(round($btf/$dif, 2))")"
$weft render scenes/btf.toml -o $out/b.exr --stats 2>&1 | grep -E "^btf:"
rm -rf "$out"
