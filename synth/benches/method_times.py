#!/usr/bin/env python3
"""Time of every weft-synth exemplar method against output size: 128², 256² and 512² from
scenes/textures/pebbles_color.png (160²), each method at its defaults, wall time of the command
(load, synthesis, save) on both cores, best of `--runs` (default 1), and the p99 coherence of
the result. Embark's texture-synthesis at the same sizes when it is on PATH (or --embark).

Usage: python3 synth/benches/method_times.py [--runs N] [--embark PATH] [--json OUT]
"""
import argparse, json, os, shutil, subprocess, tempfile, time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
WEFT = os.path.join(ROOT, "target", "release", "weft")
EX = os.path.join(ROOT, "scenes", "textures", "pebbles_color.png")
METHODS = [["quilt", "--patch", "40"], ["graphcut"], ["graphcut", "--placement", "entire"], ["tile-blend"],
           ["optimize"], ["pixel"], ["transfer", "--target", os.path.join(ROOT, "scenes", "checker.png")]]


def timed(cmd, runs):
    best = float("inf")
    for _ in range(runs):
        t0 = time.perf_counter()
        subprocess.run(cmd, check=True)
        best = min(best, time.perf_counter() - t0)
    return best


def p99(res):
    out = subprocess.run([WEFT, "synth-eval", EX, res, "--json"], check=True, capture_output=True, text=True)
    return json.loads(out.stdout)["coherence"]["p99"]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--embark", default=shutil.which("texture-synthesis"))
    ap.add_argument("--json")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="weft-times-")
    rows = []
    sizes = [128, 256, 512]
    print(f"{'method':<28}" + "".join(f"{f'{n}² s':>10}{'p99':>8}" for n in sizes))
    runs = [(" ".join(os.path.basename(a) for a in m), [WEFT, "synth", m[0], EX] + m[1:]) for m in METHODS]
    if args.embark:
        runs.append(("Embark generate", None))
    for k, (name, cmd) in enumerate(runs):
        row = {"method": name}
        line = f"{name[:27]:<28}"
        for n in sizes:
            out = os.path.join(tmp, f"method{k}_{n}.png")
            if cmd is None:
                c = [args.embark, "--out", out, "--out-size", str(n), "--seed", "1", "--no-progress", "generate", EX]
            else:
                c = cmd + ["-o", out, "--size", f"{n}x{n}", "--seed", "1", "-q"]
            t = timed(c, args.runs)
            q = p99(out)
            row[str(n)] = {"s": t, "coherence_p99": q}
            line += f"{t:>10.3f}{q:>8.4f}"
        rows.append(row)
        print(line, flush=True)
    if args.json:
        json.dump(rows, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
