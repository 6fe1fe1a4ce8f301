#!/usr/bin/env python3
"""Cross-checks weft's references against Mitsuba 3 rendering the same scenes.

For every scene of reference/references.toml (except those with crosscheck = false) it
exports the scene with `weft export mitsuba` (box pixel filter, the reference's texture-filter
override), renders it with Mitsuba's scalar_rgb variant at mitsuba_spp with its integrator
wrapped in Mitsuba's `moment` integrator, turns the first and second moments into the mean
and the variance of the mean per pixel, and compares them with weft's reference by `weft
compare`. Mitsuba's moment integrator records the moments of a colour output in CIE XYZ, so
the test runs there: weft's NAME.exr converts exactly (a linear map) and weft writes the
variance of its XYZ mean as NAME.xyzvar.exr. (Around the `aov` integrator, which weft's
`albedo` exports as, the moments are of the raw RGB albedo, and the test runs in RGB.) It is a per-pixel two-sided Welch t-test, Sidak-corrected over the pixels, passing
when at least 99.75% of pixels pass (Mitsuba's own render-test rule).

Mitsuba 3.9.1's mitsuba/python/testing.py reads the moments from channels 0:3 and 3:6; the
moment integrator's output actually holds the nested integrator's channels first, then the
first moments, then the second (3:6 and 6:9 for an RGB integrator). This script finds them by
name instead of by position: "<root>", then "<id>" (first moments) and "m2_<id>" (second).

A full run writes reference/CROSSCHECK.md and reference/crosscheck.json; a subset (--ci or
--only) prints its table and writes them only where --md / --json say. Exits 1 when a row fails.

Usage:
  python3 -m venv /tmp/mts && /tmp/mts/bin/pip install mitsuba==3.9.1 numpy
  cargo build --release
  /tmp/mts/bin/python reference/crosscheck.py [--ci] [--only cornell,furnace] [--spp N]
"""
import argparse, atexit, datetime, json, os, platform, re, shutil, subprocess, sys, tempfile, time, tomllib

import numpy as np
import mitsuba as mi

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
REF = os.path.join(ROOT, "reference")
SCENES = os.path.join(ROOT, "scenes")


def weft_version(weft):
    return subprocess.run([weft, "--version"], capture_output=True, text=True).stdout.strip()


def wrap_in_moment(xml):
    """Wraps the scene's single top-level <integrator> in Mitsuba's moment integrator."""
    m = re.search(r"<integrator\b.*?</integrator>", xml, re.S)
    if not m:
        sys.exit("exported scene has no <integrator>")
    return xml[: m.start()] + '<integrator type="moment">' + m.group(0) + "</integrator>" + xml[m.end():]


def moments(film, spp):
    """(mean, variance of the mean, colour space) as HxWx3 arrays from the moment integrator's
    film. The moments of a nested integrator's colour output are CIE XYZ; those of the `aov`
    integrator's albedo are its raw RGB."""
    chans = {}
    for name, bmp in film.bitmap(raw=False).split():
        chans[name] = np.array(bmp, dtype=np.float64)
    # The moment integrator names its groups after the nested integrator (here "_arg_0"):
    # "<id>" holds the first moments and "m2_<id>" the second, after the "<root>" image.
    # Around the `aov` integrator (weft's `albedo`) the moments of its albedo output are
    # "<id>.albedo" and "m2_<id>.albedo"; "<id>" is then its empty colour output.
    m2_keys = [k for k in chans if k.startswith("m2_")]
    albedo = [k for k in m2_keys if k.endswith(".albedo")]
    key = albedo[0] if albedo else (m2_keys[0] if len(m2_keys) == 1 else None)
    if key is None or key[3:] not in chans:
        sys.exit(f"unexpected moment integrator output: {sorted(chans)}")
    m1, m2 = chans[key[3:]], chans[key]
    if m1.ndim != 3 or m1.shape[2] < 3 or m2.shape != m1.shape:
        sys.exit(f"unexpected moment channel shapes: {m1.shape}, {m2.shape}")
    m1, m2 = m1[:, :, :3], m2[:, :, :3]
    var = np.maximum(m2 - m1 * m1, 0.0) / max(spp - 1, 1)
    return m1.astype(np.float32), var.astype(np.float32), "rgb" if albedo else "xyz"


# Linear sRGB to CIE XYZ, as Mitsuba's scalar_rgb converts (renderer/src/film.rs has the same).
SRGB_TO_XYZ = np.array([[0.412453, 0.357580, 0.180423],
                        [0.212671, 0.715160, 0.072169],
                        [0.019334, 0.119193, 0.950227]])


def read_exr(path):
    return np.array(mi.Bitmap(path), dtype=np.float64)[:, :, :3]


def write_exr(path, img):
    mi.Bitmap(np.ascontiguousarray(img, dtype=np.float32), mi.Bitmap.PixelFormat.RGB).write(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--ci", action="store_true", help="only the scenes marked ci = true")
    ap.add_argument("--only", help="comma-separated reference names")
    ap.add_argument("--spp", type=int, help="Mitsuba spp for every scene (default: each scene's mitsuba_spp)")
    ap.add_argument("--weft", default=os.path.join(ROOT, "target", "release", "weft"))
    ap.add_argument("--md", help="Markdown table to write (default: reference/CROSSCHECK.md on a full run)")
    ap.add_argument("--json", help="JSON to write (default: reference/crosscheck.json on a full run)")
    ap.add_argument("--keep", help="folder to keep exports and Mitsuba renders in")
    args = ap.parse_args()

    manifest = tomllib.load(open(os.path.join(REF, "references.toml"), "rb"))
    d = manifest.get("defaults", {})
    entries = [e for e in manifest.get("scene", []) if e.get("crosscheck", True)]
    full = not (args.ci or args.only)
    if args.ci:
        entries = [e for e in entries if e.get("ci", False)]
    if args.only:
        names = args.only.split(",")
        known = {os.path.splitext(e["path"])[0] for e in entries}
        for n in names:
            if n not in known:
                sys.exit(f"--only: {n} is not a cross-checked scene of reference/references.toml")
        entries = [e for e in entries if os.path.splitext(e["path"])[0] in names]
    md = args.md or (os.path.join(REF, "CROSSCHECK.md") if full else None)
    js = args.json or (os.path.join(REF, "crosscheck.json") if full else None)

    mi.set_variant("scalar_rgb")
    tmp = args.keep
    if not tmp:
        # Exports and Mitsuba renders are scratch unless --keep names a folder for them:
        # removed however the run ends, so that repeated CI runs do not fill the disk.
        tmp = tempfile.mkdtemp(prefix="weft-crosscheck-")
        atexit.register(shutil.rmtree, tmp, ignore_errors=True)
    rows = []
    print(f"{'scene':<24} {'result':<6} {'pixels pass':>11} {'mean z':>7} {'mean rel err':>12} {'weft spp':>8} {'weft s':>7} {'mts spp':>7} {'mts s':>7}")
    for e in entries:
        name = os.path.splitext(e["path"])[0]
        info = json.load(open(os.path.join(REF, name + ".json")))
        spp = args.spp or e.get("mitsuba_spp", d.get("mitsuba_spp", 1024))
        out = os.path.join(tmp, name.replace("/", "__"))
        os.makedirs(out, exist_ok=True)
        cmd = [args.weft, "export", "mitsuba", os.path.join(SCENES, e["path"]), out, "--pixel-filter", "box"]
        if e.get("filter"):
            cmd += ["--filter", e["filter"]]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{name}: export failed: {r.stderr.strip()}")
        xml_path = os.path.join(out, "scene.xml")
        xml = open(xml_path).read()
        open(xml_path, "w").write(wrap_in_moment(xml))
        scene = mi.load_file(xml_path)
        t0 = time.perf_counter()
        mi.render(scene, spp=spp, seed=int(e.get("seed", d.get("seed", 1))) + 1000)
        secs = time.perf_counter() - t0
        mean, var, space = moments(scene.sensors()[0].film(), spp)
        # The test runs in Mitsuba's space: for colour, CIE XYZ, where weft's mean converts
        # exactly (a linear map) and weft records its XYZ variance beside the RGB one.
        weft_mean = read_exr(os.path.join(REF, name + ".exr"))
        weft_var = os.path.join(REF, name + (".xyzvar.exr" if space == "xyz" else ".var.exr"))
        if space == "xyz":
            weft_mean = weft_mean @ SRGB_TO_XYZ.T
        files = {k: os.path.join(out, k + ".exr") for k in ["weft", "mitsuba", "mitsuba_var"]}
        write_exr(files["weft"], weft_mean)
        write_exr(files["mitsuba"], mean)
        write_exr(files["mitsuba_var"], var)
        r = subprocess.run([args.weft, "compare", files["weft"], files["mitsuba"],
                            "--var-a", weft_var, "--var-b", files["mitsuba_var"],
                            "--spp-a", str(info["spp"]), "--spp-b", str(spp), "--json"],
                           capture_output=True, text=True)
        if r.returncode not in (0, 1):
            sys.exit(f"{name}: weft compare failed: {r.stderr.strip()}")
        c = json.loads(r.stdout)
        w = c["welch"]
        row = {"scene": name, "space": space, "passed": bool(w["passed"]), "pass_rate": w["pass_rate"],
               "mean_rel_error": w["mean_rel_error"], "mean_z": w["mean_z"], "rmse": c["rmse"],
               "weft_spp": info["spp"], "weft_seconds": info["seconds"], "weft_threads": info.get("threads"),
               "mitsuba_spp": spp, "mitsuba_seconds": secs, "size": [info["width"], info["height"]]}
        rows.append(row)
        print(f"{name:<24} {'pass' if row['passed'] else 'FAIL':<6} {100 * row['pass_rate']:>10.3f}% {row['mean_z']:>+7.2f} "
              f"{row['mean_rel_error']:>12.5f} {row['weft_spp']:>8} {row['weft_seconds']:>7.1f} {spp:>7} {secs:>7.1f}",
              flush=True)

    versions = {"weft": weft_version(args.weft), "mitsuba": mi.__version__, "variant": "scalar_rgb",
                "python": platform.python_version(), "date": datetime.date.today().isoformat(),
                "cpus": os.cpu_count()}
    if js:
        json.dump({"versions": versions, "rows": rows}, open(js, "w"), indent=1)
    if md:
        with open(md, "w") as f:
            f.write("# Cross-check of weft's references against Mitsuba 3\n\n")
            f.write("Written by `reference/crosscheck.py`; do not edit by hand. Each row: weft's reference\n"
                    "(`reference/NAME.exr`, in CIE XYZ with `NAME.xyzvar.exr`, or RGB for albedo scenes) against Mitsuba rendering the exported scene\n"
                    "(`weft export mitsuba`, box pixel filter) with its integrator inside `moment`; per-pixel\n"
                    "two-sided Welch t-test on the means, Sidak-corrected over all pixel channels (family-wise\n"
                    "alpha 0.01), passing when at least 99.75% of pixels pass. Mean relative error is\n"
                    "|weft - Mitsuba| / max(Mitsuba, 0.001) averaged over pixel channels; the image-mean z score,\n"
                    "sum(weft - Mitsuba) / sqrt(sum of both variances) over all pixel channels, is shown for\n"
                    "information (the pass rule is Mitsuba's). Times are render loops\n"
                    f"only, on this machine ({os.cpu_count()} cores); weft's from its NAME.json.\n\n")
            f.write(f"Versions: {versions['weft']}; Mitsuba {versions['mitsuba']} ({versions['variant']}); "
                    f"Python {versions['python']}; run {versions['date']}.\n\n")
            f.write("| scene | space | result | pixels passing | image-mean z | mean rel. error | weft spp | weft s | Mitsuba spp | Mitsuba s |\n")
            f.write("|---|---|---|---|---|---|---|---|---|---|\n")
            for r in rows:
                f.write(f"| {r['scene']} | {r['space'].upper()} | {'pass' if r['passed'] else '**FAIL**'} | {100 * r['pass_rate']:.3f}% | {r['mean_z']:+.2f} | "
                        f"{r['mean_rel_error']:.5f} | {r['weft_spp']} | {r['weft_seconds']:.1f} | "
                        f"{r['mitsuba_spp']} | {r['mitsuba_seconds']:.1f} |\n")
    failed = [r["scene"] for r in rows if not r["passed"]]
    print(f"{len(rows) - len(failed)} of {len(rows)} scenes pass" + (f"; failing: {', '.join(failed)}" if failed else ""))
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
