#!/usr/bin/env bash
# BTF capture: one set of camera paths per view shared by every light (weft's method) against
# the naive method (one path set per view-and-light pair, `--naive`), same tile, same run,
# wall time by /usr/bin/time; then the full UBO2014 capture of scenes/btf/ridges.toml
# (32² texels, 16 spp, max_depth 4) with the shared method, and its compression.
# Usage: cargo build --release && renderer/benches/btf_capture.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
weft=target/release/weft
out=$(mktemp -d)
t() { /usr/bin/time -f "%e" "$@" 2>&1 >/dev/null | tail -1; }
for cfg in "8 coarse 4" "8 ubo2014 1"; do
    set -- $cfg
    shared=$(t $weft btf capture scenes/btf/ridges.toml -o $out/s.exr --texels $1 --dome $2 --spp $3 -q)
    naive=$(t $weft btf capture scenes/btf/ridges.toml -o $out/n.exr --texels $1 --dome $2 --spp $3 -q --naive)
    echo "texels $1, dome $2, spp $3: shared ${shared} s, naive ${naive} s, naive/shared $(python3 -c "print(round($naive/$shared, 1))")"
done
full=$(t $weft btf capture scenes/btf/ridges.toml -o $out/full.exr -q)
echo "full capture (32², ubo2014, 16 spp, max_depth 4, shared): ${full} s"
for k in 24 40; do
    c=$(t $weft btf compress $out/full.exr -o $out/c$k.exr --terms $k)
    echo "compress to $k terms: ${c} s; $($weft btf info $out/c$k.exr | grep -E 'ratio|recorded' | tr '\n' ' ')"
done
rm -rf "$out"
