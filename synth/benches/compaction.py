#!/usr/bin/env python3
"""Re-synthesis from a compaction against re-synthesis from the original (Wei et al. 2008's
measurement): a 480x160 input of three textures side by side (the colour bricks, the pebbles
and a 160² crop of scikit-image's grey brick), compacted to 96² by `weft synth inverse`, then
`weft synth optimize` to 256² from the original and from the compaction. Wall time of each and
the metrics of `weft synth-eval` of both results against the original input.

Usage: python3 synth/benches/compaction.py [--json OUT]   (after cargo build --release;
needs numpy and openimageio to assemble the input)
"""
import argparse, atexit, json, os, shutil, subprocess, tempfile, time
import numpy as np
import OpenImageIO as oiio

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WEFT = os.path.join(ROOT, "target", "release", "weft")
TEX = os.path.join(ROOT, "scenes", "textures")


def timed(cmd):
    t0 = time.perf_counter()
    subprocess.run(cmd, check=True)
    return time.perf_counter() - t0


def evaluate(ex, res):
    out = subprocess.run([WEFT, "synth-eval", ex, res, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="weft-compaction-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # however the run ends
    a = oiio.ImageBuf(os.path.join(TEX, "bricks_color.png")).get_pixels(oiio.FLOAT)
    b = oiio.ImageBuf(os.path.join(TEX, "pebbles_color.png")).get_pixels(oiio.FLOAT)
    g = np.repeat(oiio.ImageBuf(os.path.join(TEX, "brick.png")).get_pixels(oiio.FLOAT)[:160, :160, :1], 3, axis=2)
    src = os.path.join(tmp, "input.png")
    oiio.ImageBuf(np.ascontiguousarray(np.concatenate([a, b, g], axis=1))).write(src, oiio.UINT8)
    z = os.path.join(tmp, "compaction.png")
    tz = timed([WEFT, "synth", "inverse", src, "-o", z, "--size", "96x96", "-q"])
    rows = {"compaction_s": tz}
    for name, ex in [("original", src), ("compaction", z)]:
        out = os.path.join(tmp, f"from_{name}.png")
        t = timed([WEFT, "synth", "optimize", ex, "-o", out, "--size", "256x256", "-q"])
        m = evaluate(src, out)
        rows[name] = {"s": t, "metrics": m}
        print(f"optimize 256² from the {name:<10} {t:6.2f} s | coherence p99 {m['coherence']['p99']:.4f} | "
              f"completeness p99 {m['completeness']['p99']:.4f} (against the original input)", flush=True)
    print(f"compaction 96² by inverse synthesis: {tz:.2f} s")
    if args.json:
        json.dump(rows, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
