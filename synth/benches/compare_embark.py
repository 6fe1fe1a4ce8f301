#!/usr/bin/env python3
"""weft's image quilting against Embark's texture-synthesis, same exemplars, same output size,
in one run: wall time of each command (load, synthesis, save) and their ratio, and the metrics
of `weft synth-eval` on both results (coherence mean and p99, completeness p99, exact copies,
histogram and spectrum distances).

Exemplars: scenes/textures/bricks_color.png and pebbles_color.png (160²), and 160² centre crops
of scikit-image's brick, grass and gravel (512²). Output 512². weft: `weft synth quilt --patch
40` (overlap 40/6); Embark: `texture-synthesis generate` with its defaults. Both use both cores.
`weft synth tile-blend` (default tile), `weft synth graphcut` (sub-patch and entire-patch
placement, default patch and refinement), `weft synth optimize` and `weft synth pixel` (their
defaults) run on the same exemplars, timed once.
Also the timing goal of a 328² quilt from a 239² exemplar (brick) with block 48 and overlap 8.

Usage: python3 synth/benches/compare_embark.py [--embark PATH] [--json OUT]
Needs: cargo install --locked texture-synthesis-cli; cargo build --release; numpy and
openimageio (pip) for the crops.
"""
import argparse, json, os, shutil, subprocess, sys, tempfile, time

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
WEFT = os.path.join(ROOT, "target", "release", "weft")
TEX = os.path.join(ROOT, "scenes", "textures")


def crop(src, dst, n):
    b = oiio.ImageBuf(src)
    s = b.spec()
    x0, y0 = (s.width - n) // 2, (s.height - n) // 2
    out = oiio.ImageBufAlgo.cut(b, oiio.ROI(x0, x0 + n, y0, y0 + n))
    out.write(dst)


def timed(cmd, runs=3):
    best = None
    for _ in range(runs):
        t0 = time.perf_counter()
        r = subprocess.run(cmd, capture_output=True, text=True)
        dt = time.perf_counter() - t0
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed: {r.stderr}")
        best = dt if best is None else min(best, dt)
    return best


def evaluate(ex, res):
    r = subprocess.run([WEFT, "synth-eval", ex, res, "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(r.stderr)
    return json.loads(r.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--embark", default=shutil.which("texture-synthesis") or "texture-synthesis")
    ap.add_argument("--json")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="weft-vs-embark-")
    exemplars = {"bricks_color": os.path.join(TEX, "bricks_color.png"),
                 "pebbles_color": os.path.join(TEX, "pebbles_color.png")}
    for name in ["brick", "grass", "gravel"]:
        exemplars[name] = os.path.join(tmp, name + "_160.png")
        crop(os.path.join(TEX, name + ".png"), exemplars[name], 160)
    rows = []
    print(f"{'exemplar':<14} {'weft s':>7} {'Embark s':>9} {'ratio':>6} | {'coh p99 weft':>12} {'Embark':>7} | {'compl p99 weft':>14} {'Embark':>7} | {'copies weft':>11} {'Embark':>7}")
    for name, ex in exemplars.items():
        ow, oe = os.path.join(tmp, name + "_weft.png"), os.path.join(tmp, name + "_embark.png")
        tw = timed([WEFT, "synth", "quilt", ex, "-o", ow, "--size", "512x512", "--patch", "40", "--seed", "1", "-q"])
        te = timed([args.embark, "--out", oe, "--out-size", "512", "--seed", "1", "--no-progress", "generate", ex], runs=1)
        ot = os.path.join(tmp, name + "_tileblend.png")
        tt = timed([WEFT, "synth", "tile-blend", ex, "-o", ot, "--size", "512x512", "--seed", "1", "-q"])
        mw, me, mt = evaluate(ex, ow), evaluate(ex, oe), evaluate(ex, ot)
        graphcut = {}
        for placement in ["sub-patch", "entire"]:
            og = os.path.join(tmp, f"{name}_graphcut_{placement}.png")
            tg = timed([WEFT, "synth", "graphcut", ex, "-o", og, "--size", "512x512", "--placement", placement,
                        "--seed", "1", "-q"], runs=1)
            graphcut[placement] = {"s": tg, "metrics": evaluate(ex, og)}
        others = {}
        for method in ["optimize", "pixel"]:
            om = os.path.join(tmp, f"{name}_{method}.png")
            tm = timed([WEFT, "synth", method, ex, "-o", om, "--size", "512x512", "--seed", "1", "-q"], runs=1)
            others[method] = {"s": tm, "metrics": evaluate(ex, om)}
        row = {"exemplar": name, "weft_s": tw, "embark_s": te, "speedup": te / tw, "weft": mw, "embark": me,
               "tile_blend_s": tt, "tile_blend": mt, "graphcut": graphcut, "others": others}
        rows.append(row)
        print(f"{name:<14} {tw:>7.3f} {te:>9.2f} {te / tw:>6.1f} | {mw['coherence']['p99']:>12.4f} {me['coherence']['p99']:>7.4f} | "
              f"{mw['completeness']['p99']:>14.4f} {me['completeness']['p99']:>7.4f} | {100 * mw['exact_copy_fraction']:>10.1f}% {100 * me['exact_copy_fraction']:>6.1f}% | "
              f"tile-blend {tt:.3f} s, coh p99 {mt['coherence']['p99']:.4f}, compl p99 {mt['completeness']['p99']:.4f}",
              flush=True)
        for placement, g in list(graphcut.items()) + list(others.items()):
            m = g["metrics"]
            label = placement if placement in others else "graphcut " + placement
            print(f"{'':<14} {label:<18} {g['s']:>6.2f} s ({te / g['s']:.1f}x Embark's speed) | coh p99 "
                  f"{m['coherence']['p99']:.4f} | compl p99 {m['completeness']['p99']:.4f} | copies "
                  f"{100 * m['exact_copy_fraction']:.1f}%", flush=True)
    ex239 = os.path.join(tmp, "brick_239.png")
    crop(os.path.join(TEX, "brick.png"), ex239, 239)
    out = os.path.join(tmp, "brick_328.png")
    t328 = timed([WEFT, "synth", "quilt", ex239, "-o", out, "--size", "328x328", "--patch", "48", "--overlap", "8", "-q"], runs=5)
    r = subprocess.run([WEFT, "synth", "quilt", ex239, "-o", out, "--size", "328x328", "--patch", "48", "--overlap", "8"],
                       capture_output=True, text=True)
    inner = float(r.stderr.strip().split(" in ")[-1].split(" s")[0])
    print(f"328² quilt from a 239² exemplar, block 48, overlap 8: {t328:.3f} s wall (best of 5), {inner:.3f} s synthesis")
    if args.json:
        json.dump({"rows": rows, "quilt_328_wall_s": t328, "quilt_328_synthesis_s": inner}, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
