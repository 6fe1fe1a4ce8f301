#!/usr/bin/env bash
# BTF synthesis at the size Zhou et al. 2005 report (a 128² sample on a 512² MCGIM, 10–20
# minutes on a 3 GHz Xeon): a 128² sample made from the captured pebble BTF by plane graphcut
# (41 × 41 directions, 40 terms: the synthesis reads only the 40 principal coordinates, so the
# direction count enters only their one-off projection, included in the time), then surface
# graphcut with 72 rotated copies over the Stanford bunny's generated 512² atlas; wall time and
# peak memory by /usr/bin/time, the ratio to Zhou et al.'s 10 and 20 minutes, and seam visibility on the slice seen and lit along the normal; then painting the
# streak of scenes/btf_surface.toml from the 64² pebble sample (whose feature mask it has).
# Usage: cargo build --release && synth/benches/btf_surface.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
weft=target/release/weft
out=$(mktemp -d)
tm() { /usr/bin/time -f "%e %M" "$@" 2>&1 >/dev/null | tail -1; }
$weft btf synth scenes/btf/pebbles_btf.exr -o "$out/sample128.exr" --size 128x128 --method graphcut -q
$weft atlas scenes/atlas/bunny.obj -o "$out/bunny.obj" --resolution 512 -q
read -r secs kib <<<"$(tm $weft btf synth "$out/sample128.exr" --mesh "$out/bunny.obj" -o "$out/ind.exr" --size 512 --report "$out/report" -q)"
seams=$(python3 -c "import json,sys; s=json.load(open(sys.argv[1]))['seams']; print('%.3f / %.3f' % (s['across'], s['matching']))" "$out/report/report.json")
echo "surface synthesis, 128² sample, 512² atlas, 72 rotations: ${secs} s, $((kib / 1024)) MiB peak, seams ${seams}; Zhou et al. 600–1200 s: $(python3 -c "print('%.1f–%.1f× faster' % (600 / $secs, 1200 / $secs))")"
python3 scenes/tools/make_atlas_target.py "$out/bunny.obj" "$out/target.png" --size 512 >/dev/null
read -r secs kib <<<"$(tm $weft btf paint scenes/btf/pebbles_btf.exr --feature scenes/btf/pebbles_feature.png --target "$out/target.png" --mesh "$out/bunny.obj" -o "$out/paint.exr" --seed 1 -q)"
echo "painting, 64² pebble sample, the streak of scenes/btf_surface.toml, 512² atlas, 72 rotations: ${secs} s, $((kib / 1024)) MiB peak"
rm -rf "$out"
