#!/usr/bin/env python3
"""Solid texture synthesis (`weft synth solid`, Kopf et al. 2007) against volume size: wall time
of 64³ and 128³ solids from scenes/textures/pebbles_color.png and bricks_color.png (160²), and
of a 64³ solid from the 512² gravel.png (a large, fine-grained exemplar), and the
per-axis slice metrics of `weft synth-eval` (p99 coherence, histogram W1 and finest-band
sharpness of slices orthogonal to x, y and z; alike on all three axes means the solid is
consistent, sharpness near 1 that it keeps the exemplar's detail).

Usage: python3 synth/benches/solid_times.py [--json OUT]   (after cargo build --release)
"""
import argparse, atexit, json, os, shutil, subprocess, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WEFT = os.path.join(ROOT, "target", "release", "weft")
TEX = os.path.join(ROOT, "scenes", "textures")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--json")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="weft-solid-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # however the run ends
    rows = []
    print(f"{'exemplar':<14} {'size':>5} {'seconds':>8} | p99 ⟂x   ⟂y     ⟂z     | W1 (mean of channels) ⟂x ⟂y ⟂z"
          " | sharpness ⟂x ⟂y ⟂z | local")
    for name, sizes in [("pebbles_color", [64, 128]), ("bricks_color", [64, 128]), ("gravel", [64])]:
        ex = os.path.join(TEX, name + ".png")
        for n in sizes:
            out = os.path.join(tmp, f"{name}_{n}.wvol")
            t0 = time.perf_counter()
            subprocess.run([WEFT, "synth", "solid", ex, "-o", out, "--size", f"{n}x{n}x{n}", "--seed", "1", "-q"],
                           check=True)
            secs = time.perf_counter() - t0
            m = json.loads(subprocess.run([WEFT, "synth-eval", ex, out, "--json"], check=True,
                                          capture_output=True, text=True).stdout)
            p99 = [m[a]["coherence"]["p99"] for a in "xyz"]
            w1 = [sum(m[a]["histogram_w1"]) / len(m[a]["histogram_w1"]) for a in "xyz"]
            sharp = [m[a]["sharpness"][0] for a in "xyz"]
            local = [m[a]["local_sharpness"] for a in "xyz"]
            rows.append({"exemplar": name, "size": n, "seconds": secs, "p99": p99, "w1": w1,
                         "sharpness": sharp, "local_sharpness": local})
            print(f"{name:<14} {n:>4}³ {secs:>8.2f} | " + " ".join(f"{v:.4f}" for v in p99) + " | "
                  + " ".join(f"{v:.4f}" for v in w1) + " | " + " ".join(f"{v:.3f}" for v in sharp)
                  + " | local " + " ".join(f"{v:.3f}" for v in local),
                  flush=True)
    if args.json:
        json.dump(rows, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
