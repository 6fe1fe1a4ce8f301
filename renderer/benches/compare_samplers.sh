#!/usr/bin/env bash
# RMSE of weft's samplers at equal spp against the stored references (reference/NAME.exr,
# 1024+ spp, independent samples), box pixel filter, seed 3: what `sobol` being the default
# rests on. Prints one row per scene and spp; BENCHMARKS.md records the figures.
# Usage: cargo build --release && bash renderer/benches/compare_samplers.sh
set -euo pipefail
cd "$(dirname "$0")/../.."
weft=target/release/weft
tmp=$(mktemp -d)
printf '%-16s %4s %12s %12s %12s %12s\n' scene spp independent stratified sobol sobol/indep
for scene in quad_direct cornell furnace point_plane mirror_texture roughplastic envmap default; do
    for spp in 4 16 64; do
        row=()
        for s in independent stratified sobol; do
            "$weft" render "scenes/$scene.toml" -o "$tmp/$s.exr" --spp "$spp" --sampler "$s" \
                --pixel-filter box --seed 3 -q
            rmse=$("$weft" compare "$tmp/$s.exr" "reference/$scene.exr" --json \
                | sed -n 's/.*"rmse": *\([0-9.eE+-]*\).*/\1/p' | head -1)
            row+=("$rmse")
        done
        ratio=$(awk -v a="${row[0]}" -v c="${row[2]}" 'BEGIN { printf "%.3f", c / a }')
        printf '%-16s %4s %12.5f %12.5f %12.5f %12s\n' "$scene" "$spp" "${row[@]}" "$ratio"
    done
done
rm -rf "$tmp"
