#!/usr/bin/env python3
"""weft's texture filters against OpenImageIO's TextureSystem on the same footprints.

For footprints with random position and orientation, minor semi-axis log-uniform in [1, 8]
texels and eccentricity 1, 4 and 16, and for the footprints of the grazing filter scene, on a 1024^2 float texture of mixed sinusoids, it compares each filter's result with
the exactly integrated ellipse: the EWA kernel exp(-2 r^2) - exp(-2), r < 1 on the footprint ellipse,
integrated over the bilinearly reconstructed level 0 by 64^2 stratified samples per footprint.
It reports the mean absolute error and texels read per lookup. weft counts its texel reads;
OpenImageIO reports anisotropic probes, and each of its bilinear-mipmap probes reads 8 texels
(2 levels x 2x2), so its texel figure is probes x 8.

OpenImageIO gets a tiled, Lanczos-3 mipmapped copy of the texture (maketx-equivalent), bilinear
interpolation, anisotropic mip mode, anisotropy 16, as weft's defaults.

Second part (the filter scenes): `weft footprints` writes the footprint of every pixel-centre
camera ray of scenes/filters/grazing.toml and zoneplate.toml (one-pixel differentials, what
the `center` sampler looks up); weft (`weft lookup`, every filter, plus pbrt-v4's EWA settings:
max anisotropy 8) and OpenImageIO's TextureSystem (anisotropic at 16, 8 and 4, bilinear and
bicubic, and trilinear; 8 with bilinear probes scored best, and 2 and 32 were worse still) filter exactly those footprints on the same texture, and each image is
scored against the scene's stored 4096-spp box-filtered ground truth
(reference/filters/NAME_f0.exr) by PSNR over the image. The mirror scene is left out: its
lookups follow a reflection, which `weft footprints` does not trace.

Usage: python3 renderer/benches/compare_oiio.py [--n 2000] [--json OUT] [--scenes-only]
Needs: pip install openimageio numpy; cargo build --release.
"""
import argparse, atexit, json, math, os, re, shutil, subprocess, sys, tempfile

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
WEFT = os.path.join(ROOT, "target", "release", "weft")
N = 1024


def make_texture():
    y, x = np.mgrid[0:N, 0:N].astype(np.float64) + 0.5
    r = 0.5 + 0.25 * np.sin(2 * np.pi * x / 7.3) + 0.25 * np.sin(2 * np.pi * (x + y) / 11.1)
    g = 0.5 + 0.5 * np.sin(2 * np.pi * (x * x + y * y) / (N * 9.0))
    b = 0.5 + 0.3 * np.sin(2 * np.pi * (x - 2 * y) / 5.7) + 0.2 * np.cos(2 * np.pi * y / 23.0)
    return np.stack([r, g, b], -1).astype(np.float32)


def bilinear(img, x, y):
    """Bilinear lookup with repeat wrap at continuous texel coordinates (arrays)."""
    x, y = x - 0.5, y - 0.5
    x0, y0 = np.floor(x).astype(np.int64), np.floor(y).astype(np.int64)
    fx, fy = (x - x0)[..., None], (y - y0)[..., None]
    xa, xb, ya, yb = x0 % N, (x0 + 1) % N, y0 % N, (y0 + 1) % N
    top = img[ya, xa] * (1 - fx) + img[ya, xb] * fx
    bot = img[yb, xa] * (1 - fx) + img[yb, xb] * fx
    return top * (1 - fy) + bot * fy


def exact(img, c, a, b, k=64):
    """EWA-kernel-weighted integral over the ellipse c + a cos + b sin (texel units)."""
    i, j = np.meshgrid((np.arange(k) + 0.5) / k, (np.arange(k) + 0.5) / k)
    p = np.stack([2 * i.ravel() - 1, 2 * j.ravel() - 1], -1)
    r2 = (p ** 2).sum(-1)
    keep = r2 < 1
    p, w = p[keep], np.exp(-2 * r2[keep]) - np.exp(-2.0)
    pts = c + p[:, :1] * a + p[:, 1:] * b
    v = bilinear(img, pts[:, 0], pts[:, 1])
    return (v * w[:, None]).sum(0) / w.sum()


def grazing_ellipses(rng, n):
    """Footprints of scenes/filters/grazing.toml's floor, one random sample position in each of
    n random pixels that see it: the 256x144 camera 0.3 m above the y = 0 plane looking at
    (0, 0, -6) with a 60-degree horizontal fov; the floor's uvs tile every 4 m. The checker of
    that scene has 256^2 texels per tile; this texture has 1024^2, so a tile here spans 16 m to
    keep texels per metre, and so texels per footprint, the scene's. Differentials are scaled
    by 1/4, the renderer's max(1/8, 1/sqrt(spp)) at the scene's 16 spp."""
    w, h, eye = 256, 144, np.array([0.0, 0.3, 0.0])
    fwd = np.array([0.0, -0.3, -6.0]); fwd /= np.linalg.norm(fwd)
    right = np.cross(fwd, [0.0, 1.0, 0.0]); right /= np.linalg.norm(right)
    up = np.cross(right, fwd)
    tx = math.tan(math.radians(30.0)); ty = tx * h / w
    def texel(px, py):
        d = fwd + (2 * px / w - 1) * tx * right - (2 * py / h - 1) * ty * up
        t = -eye[1] / d[1]
        p = eye + t * d
        return np.array([(p[0] + 200) / 16.0 * N, (p[2] + 200) / 16.0 * N])  # y down = +z
    out = []
    while len(out) < n:
        px, py = rng.random() * w, rng.random() * h
        d_y = fwd[1] - (2 * py / h - 1) * ty * up[1]
        if d_y > -1e-3:  # at or above the horizon
            continue
        c, e = texel(px, py), 1e-3
        a = (texel(px + e, py) - c) / e * 0.25
        b = (texel(px, py + e) - c) / e * 0.25
        out.append((c % N, a, b))
    return out


def footprint_sets(rng, n):
    """(name, [(centre, axis a, axis b)]) in texel units (y down): eccentricity 1, 4 and 16
    with random position and angle and a minor semi-axis log-uniform in [1, 8] texels (so the
    mipmap level's fraction is uniform, not pinned to a level boundary), then the grazing
    scene's footprints."""
    for ecc in [1, 4, 16]:
        ell = []
        for _ in range(n):
            u, v = rng.random(2)
            ang = rng.random() * 2 * math.pi
            minor = 2.0 ** (rng.random() * 3)
            a = np.array([math.cos(ang), math.sin(ang)]) * minor * ecc
            b = np.array([-math.sin(ang), math.cos(ang)]) * minor
            ell.append((np.array([u * N, (1 - v) * N]), a, b))
        yield f"ecc {ecc}", ell
    yield "grazing", grazing_ellipses(rng, n)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=2000, help="footprints per eccentricity")
    ap.add_argument("--json")
    ap.add_argument("--scenes-only", action="store_true", help="only the filter-scene comparison")
    ap.add_argument("--levels-only", action="store_true", help="only weft's pyramid against maketx's")
    args = ap.parse_args()
    if args.levels_only:
        rows = level_comparison()
        if args.json:
            json.dump({"openimageio": oiio.__version__, "levels": rows}, open(args.json, "w"), indent=1)
        return
    if args.scenes_only:
        rows = scene_comparison()
        if args.json:
            json.dump({"openimageio": oiio.__version__, "scenes": rows}, open(args.json, "w"), indent=1)
        return
    tmp = tempfile.mkdtemp(prefix="weft-vs-oiio-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # however the run ends
    img = make_texture()
    flat = os.path.join(tmp, "tex.exr")
    buf = oiio.ImageBuf(oiio.ImageSpec(N, N, 3, oiio.FLOAT))
    buf.set_pixels(oiio.ROI(), img)
    buf.write(flat)
    tx = os.path.join(tmp, "tex.tx")
    cfg = oiio.ImageSpec()
    cfg.attribute("maketx:filtername", "lanczos3")
    if not oiio.ImageBufAlgo.make_texture(oiio.MakeTxTexture, buf, tx, cfg):
        sys.exit("make_texture failed: " + oiio.geterror())
    ts = oiio.TextureSystem()
    opt = oiio.TextureOpt()
    opt.interpmode = oiio.InterpMode.Bilinear
    opt.mipmode = oiio.MipMode.Aniso
    opt.anisotropic = 16
    opt.swrap = opt.twrap = oiio.Wrap.Periodic
    rng = np.random.default_rng(1)
    rows = []
    print(f"OpenImageIO {oiio.__version__}; {args.n} footprints per set")
    print(f"{'set':>8} {'filter':<14} {'mean |err|':>11} {'texels/lookup':>14}")
    for name, ellipses in footprint_sets(rng, args.n):
        ecc = name
        fps, ref = [], []
        for c, a, b in ellipses:
            ref.append(exact(img, c, a, b))
            u, v = c[0] / N, 1 - c[1] / N
            # uv derivatives (v up): du = dx / N, dv = -dy / N.
            fps.append((u, v, a[0] / N, -a[1] / N, b[0] / N, -b[1] / N))
        ref = np.array(ref)
        csv = os.path.join(tmp, f"fp_{ecc.replace(' ', '')}.csv")
        with open(csv, "w") as f:
            f.write("".join(",".join("%.9g" % x for x in fp) + "\n" for fp in fps))
        for filt in ["trilinear", "aniso", "ewa"]:
            out = os.path.join(tmp, f"out_{filt}_{ecc.replace(' ', '')}.csv")
            r = subprocess.run([WEFT, "lookup", flat, "--footprints", csv, "--filter", filt, "-o", out], capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(r.stderr)
            res = np.loadtxt(out, delimiter=",", ndmin=2, skiprows=1)
            err = np.abs(res[:, :3] - ref).mean()
            rows.append({"set": ecc, "renderer": "weft", "filter": filt, "mean_abs_error": float(err), "texels_per_lookup": float(res[:, 3].mean())})
            print(f"{ecc:>8} {'weft ' + filt:<14} {err:>11.5f} {res[:, 3].mean():>14.2f}")
        ts.reset_stats()
        vals = []
        for (u, v, dudx, dvdx, dudy, dvdy) in fps:
            # OpenImageIO's t runs down the image: t = 1 - v, dt = -dv.
            vals.append(ts.texture(tx, opt, u, 1 - v, dudx, -dvdx, dudy, -dvdy, 3))
        vals = np.array(vals)
        stats = ts.getstats(5)
        m = re.search(r"Average anisotropic probes\s*:\s*([0-9.]+)", stats)
        probes = float(m.group(1)) if m else float("nan")
        err = np.abs(vals - ref).mean()
        rows.append({"set": ecc, "renderer": "openimageio", "filter": "aniso", "mean_abs_error": float(err), "texels_per_lookup": probes * 8, "probes_per_lookup": probes})
        print(f"{ecc:>8} {'OIIO aniso':<14} {err:>11.5f} {probes * 8:>14.2f}  ({probes:.2f} probes)")
    scenes = scene_comparison()
    levels = level_comparison()
    if args.json:
        json.dump({"openimageio": oiio.__version__, "rows": rows, "scenes": scenes, "levels": levels},
                  open(args.json, "w"), indent=1)


def level_comparison():
    """weft's mip levels against maketx's (Lanczos-3, the same linear float input), level by level.
    weft's level k is read through `weft lookup --filter trilinear` at each texel centre with a
    footprint 2^k texels long, which selects level k exactly (power-of-two textures)."""
    tmp = tempfile.mkdtemp(prefix="weft-vs-maketx-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # however the run ends
    rows = []
    print("\nMip levels, weft (direct Lanczos-3 from level 0) against maketx (lanczos3)")
    print(f"{'texture':<12} {'level':>5} {'size':>9} {'weft min..max':>18} {'maketx min..max':>18} {'max |diff|':>11}")
    for name, texture, space, wrap in SCENES:
        tex_path = os.path.join(ROOT, texture)
        tx = os.path.join(tmp, name + ".tx")
        w0 = float_texture(tex_path, space, wrap, tx)
        k = 1
        while True:
            lvl = oiio.ImageBuf(tx, 0, k)
            if lvl.has_error or lvl.spec().width < 1:
                break
            ref = lvl.get_pixels(oiio.FLOAT)[..., :3].astype(np.float64)
            h, w = ref.shape[:2]
            y, x = np.mgrid[0:h, 0:w] + 0.5
            fps = np.stack([x.ravel() / w, 1 - y.ravel() / h, np.full(w * h, 2.0 ** k / w0),
                            np.zeros(w * h), np.zeros(w * h), np.zeros(w * h)], -1)
            csv = os.path.join(tmp, f"{name}_{k}.csv")
            np.savetxt(csv, fps, delimiter=",", fmt="%.9e")
            out = os.path.join(tmp, f"{name}_{k}_out.csv")
            r = subprocess.run([WEFT, "lookup", tex_path, "--footprints", csv, "--filter", "trilinear",
                                "--color-space", space, "--wrap", wrap, "-o", out], capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(r.stderr)
            got = np.loadtxt(out, delimiter=",", ndmin=2, skiprows=1)[:, :3].reshape(h, w, 3)
            d = float(np.abs(got - ref).max())
            rows.append({"texture": name, "level": k, "width": w, "height": h,
                         "weft_min": float(got.min()), "weft_max": float(got.max()),
                         "maketx_min": float(ref.min()), "maketx_max": float(ref.max()), "max_abs_diff": d})
            print(f"{name:<12} {k:>5} {f'{w}x{h}':>9} {got.min():>8.4f}..{got.max():<8.4f} {ref.min():>8.4f}..{ref.max():<8.4f} {d:>11.5f}")
            if w == 1 and h == 1:
                break
            k += 1
    return rows


def read_rgb(path):
    return oiio.ImageBuf(path).get_pixels(oiio.FLOAT)[..., :3].astype(np.float64)


def psnr(img, ref, mask=None):
    d = (img - ref) ** 2
    mse = np.mean(d if mask is None else d[mask])
    return float(10 * np.log10(1.0 / mse))


# (scene, its texture, colour space, wrap), as the scene files declare them.
SCENES = [("grazing", "scenes/checker.png", "srgb", "repeat"),
          ("zoneplate", "scenes/filters/zoneplate.png", "linear", "clamp")]
WEFT_CONFIGS = [("trilinear", []), ("aniso", []), ("ewa", []), ("area", []),
                ("ewa", ["--max-anisotropy", "8"])]
OIIO_CONFIGS = [("aniso 16 bilinear", oiio.MipMode.Aniso, oiio.InterpMode.Bilinear, 16),
                ("aniso 16 bicubic", oiio.MipMode.Aniso, oiio.InterpMode.SmartBicubic, 16),
                ("aniso 8 bilinear", oiio.MipMode.Aniso, oiio.InterpMode.Bilinear, 8),
                ("aniso 4 bilinear", oiio.MipMode.Aniso, oiio.InterpMode.Bilinear, 4),
                ("trilinear", oiio.MipMode.Trilinear, oiio.InterpMode.Bilinear, 1)]


def float_texture(tex_path, space, wrap, tx):
    """Writes `tex_path` as OpenImageIO's tiled float texture `tx` with Lanczos-3 levels
    (maketx's filter): the same 8-bit texels, linearised as weft does when the scene says sRGB,
    grey expanded to RGB as weft does, with the scene's wrap. Returns its width."""
    src = oiio.ImageBuf(tex_path)
    lin = oiio.ImageBufAlgo.colorconvert(src, "sRGB", "linear") if space == "srgb" else src
    flt = oiio.ImageBuf(oiio.ImageSpec(lin.spec().width, lin.spec().height, 3, oiio.FLOAT))
    oiio.ImageBufAlgo.channels(flt, lin, (0, 1, 2) if lin.spec().nchannels >= 3 else (0, 0, 0))
    cfg = oiio.ImageSpec()
    cfg.set_format(oiio.FLOAT)  # float levels, as weft's (else maketx keeps the PNG's 8 bits)
    cfg.attribute("maketx:filtername", "lanczos3")
    cfg.attribute("wrapmodes", "periodic,periodic" if wrap == "repeat" else "clamp,clamp")
    if not oiio.ImageBufAlgo.make_texture(oiio.MakeTxTexture, flt, tx, cfg):
        sys.exit("make_texture failed: " + oiio.geterror())
    return flt.spec().width


def scene_comparison():
    """weft and OpenImageIO on weft's own pixel-centre footprints of the filter scenes."""
    tmp = tempfile.mkdtemp(prefix="weft-vs-oiio-scenes-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # however the run ends
    rows = []
    print(f"\nFilter scenes at pixel centres (PSNR against the 4096-spp ground truth)")
    print("(PSNR covered: over the pixels the surface covers entirely, where the error is the filter's")
    print(" alone; the edge pixels' coverage error is the same for every filter and texture system)")
    print(f"{'scene':<10} {'renderer':<12} {'configuration':<22} {'PSNR dB':>8} {'covered':>8} {'texels/lookup':>14}")
    for name, texture, space, wrap in SCENES:
        scene = os.path.join(ROOT, "scenes", "filters", name + ".toml")
        fp_csv = os.path.join(tmp, name + ".csv")
        r = subprocess.run([WEFT, "footprints", scene, "-o", fp_csv], capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(r.stderr)
        fp = np.loadtxt(fp_csv, delimiter=",", ndmin=2)
        ref = read_rgb(os.path.join(ROOT, "reference", "filters", name + "_f0.exr"))
        h, w, _ = ref.shape
        xs, ys = fp[:, 0].astype(int), fp[:, 1].astype(int)
        covered = np.zeros((h, w), bool)
        covered[ys[fp[:, 9] > 0], xs[fp[:, 9] > 0]] = True
        lookup_csv = os.path.join(tmp, name + "_lookup.csv")
        np.savetxt(lookup_csv, fp[:, 3:9], delimiter=",", fmt="%.9e")
        tex_path = os.path.join(ROOT, texture)

        def image_of(values):
            img = np.zeros((h, w, 3))
            img[ys, xs] = values[:, :3]
            return img

        for filt, extra in WEFT_CONFIGS:
            out = os.path.join(tmp, f"{name}_{filt}.csv")
            r = subprocess.run([WEFT, "lookup", tex_path, "--footprints", lookup_csv, "--filter", filt, "--color-space", space, "--wrap", wrap, "-o", out] + extra,
                               capture_output=True, text=True)
            if r.returncode != 0:
                sys.exit(r.stderr)
            res = np.loadtxt(out, delimiter=",", ndmin=2, skiprows=1)
            label = filt + ("" if not extra else " (pbrt-v4: aniso 8)")
            img = image_of(res)
            p, pc, t = psnr(img, ref), psnr(img, ref, covered), float(res[:, 3].mean())
            rows.append({"scene": name, "renderer": "weft", "config": label, "psnr": p, "psnr_covered": pc, "texels_per_lookup": t})
            print(f"{name:<10} {'weft':<12} {label:<22} {p:>8.2f} {pc:>8.2f} {t:>14.2f}")
        tx = os.path.join(tmp, name + ".tx")
        float_texture(tex_path, space, wrap, tx)
        for label, mip, interp, aniso in OIIO_CONFIGS:
            ts = oiio.TextureSystem(shared=False)
            opt = oiio.TextureOpt()
            opt.interpmode, opt.mipmode, opt.anisotropic = interp, mip, aniso
            opt.swrap = opt.twrap = oiio.Wrap.Periodic if wrap == "repeat" else oiio.Wrap.Clamp
            vals = np.array([ts.texture(tx, opt, u, 1 - v, dudx, -dvdx, dudy, -dvdy, 3)
                             for (u, v, dudx, dvdx, dudy, dvdy) in fp[:, 3:9]])
            stats = ts.getstats(5)
            m = re.search(r"Average anisotropic probes\s*:\s*([0-9.]+)", stats)
            probes = float(m.group(1)) if m else 1.0
            texels = probes * (8 if interp == oiio.InterpMode.Bilinear else 32)
            img = image_of(vals)
            p, pc = psnr(img, ref), psnr(img, ref, covered)
            rows.append({"scene": name, "renderer": "openimageio", "config": label, "psnr": p, "psnr_covered": pc,
                         "texels_per_lookup": texels, "probes_per_lookup": probes})
            print(f"{name:<10} {'OpenImageIO':<12} {label:<22} {p:>8.2f} {pc:>8.2f} {texels:>14.2f}")
    return rows


if __name__ == "__main__":
    main()
