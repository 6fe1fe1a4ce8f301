#!/usr/bin/env python3
"""weft's texture filters against OpenImageIO's TextureSystem on the same footprints.

For footprints with random position and orientation, minor semi-axis log-uniform in [1, 8]
texels and eccentricity 1, 4 and 16, and for the footprints of the grazing filter scene, on a 1024^2 float texture of mixed sinusoids, it compares each filter's result with
the exactly integrated ellipse: the EWA Gaussian exp(-2 r^2), r < 1 on the footprint ellipse,
integrated over the bilinearly reconstructed level 0 by 64^2 stratified samples per footprint.
It reports the mean absolute error and texels read per lookup. weft counts its texel reads;
OpenImageIO reports anisotropic probes, and each of its bilinear-mipmap probes reads 8 texels
(2 levels x 2x2), so its texel figure is probes x 8.

OpenImageIO gets a tiled, Lanczos-3 mipmapped copy of the texture (maketx-equivalent), bilinear
interpolation, anisotropic mip mode, anisotropy 16, as weft's defaults.

Usage: python3 renderer/benches/compare_oiio.py [--n 2000] [--json OUT]
Needs: pip install openimageio numpy; cargo build --release.
"""
import argparse, json, math, os, re, subprocess, sys, tempfile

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
    """Gaussian-weighted integral over the ellipse c + a cos + b sin (texel units)."""
    i, j = np.meshgrid((np.arange(k) + 0.5) / k, (np.arange(k) + 0.5) / k)
    p = np.stack([2 * i.ravel() - 1, 2 * j.ravel() - 1], -1)
    r2 = (p ** 2).sum(-1)
    keep = r2 < 1
    p, w = p[keep], np.exp(-2 * r2[keep])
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
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="weft-vs-oiio-")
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
            res = np.loadtxt(out, delimiter=",", ndmin=2)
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
    if args.json:
        json.dump({"openimageio": oiio.__version__, "rows": rows}, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
