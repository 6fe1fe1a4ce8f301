#!/usr/bin/env python3
"""Pyramid files between weft and OpenImageIO (run by .ci/run in a venv with openimageio).

1. `weft maketx` writes a tiled mipmap EXR that OpenImageIO reads: every level present with
   the right size, level 0 the input exactly, every level's mean the input's (a reduction
   filter keeps the mean).
2. OpenImageIO's `maketx` output read by `weft lookup --levels file` gives the same trilinear
   lookups as OpenImageIO's TextureSystem on the same footprints (isotropic, 2^k texels wide,
   so both read level k bilinearly) within float tolerance.

Exits 1 with a message when a check fails. Usage: python3 tests/oiio_roundtrip.py
"""
import os, shutil, subprocess, sys, tempfile

import numpy as np
import OpenImageIO as oiio

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
WEFT = os.path.join(ROOT, "target", "release", "weft")
N = 256


def fail(msg):
    sys.exit(f"oiio round trip: {msg}")


def texture():
    y, x = np.mgrid[0:N, 0:N].astype(np.float64) + 0.5
    r = 0.5 + 0.25 * np.sin(2 * np.pi * x / 7.3) + 0.25 * np.sin(2 * np.pi * (x + y) / 11.1)
    g = 0.5 + 0.5 * np.sin(2 * np.pi * (x * x + y * y) / (N * 9.0))
    b = 0.5 + 0.3 * np.sin(2 * np.pi * (x - 2 * y) / 5.7)
    return np.stack([r, g, b], -1).astype(np.float32)


def main():
    tmp = tempfile.mkdtemp()
    try:
        img = texture()
        src = os.path.join(tmp, "src.exr")
        out = oiio.ImageOutput.create(src)
        out.open(src, oiio.ImageSpec(N, N, 3, "float"))
        out.write_image(img)
        out.close()
        # 1. weft's pyramid read by OpenImageIO.
        wtx = os.path.join(tmp, "weft_tx.exr")
        r = subprocess.run([WEFT, "maketx", src, "-o", wtx], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"weft maketx failed: {r.stderr.strip()}")
        inp = oiio.ImageInput.open(wtx)
        if inp is None:
            fail(f"OpenImageIO cannot open weft's file: {oiio.geterror()}")
        levels = 0
        while inp.seek_subimage(0, levels):
            spec = inp.spec()
            want = max(1, -(-N // (1 << levels)))
            if (spec.width, spec.height) != (want, want):
                fail(f"level {levels} is {spec.width}x{spec.height}, expected {want}x{want}")
            px = inp.read_image(oiio.FLOAT)
            if levels == 0 and not np.array_equal(px, img):
                fail("level 0 differs from the input")
            if abs(px.mean() - img.mean()) > 2e-3:
                fail(f"level {levels} has mean {px.mean():.5f}, the input {img.mean():.5f}")
            levels += 1
        inp.close()
        if levels != 9:
            fail(f"OpenImageIO sees {levels} levels in weft's file, expected 9")
        # 2. OpenImageIO's pyramid read by weft.
        maketx = shutil.which("maketx", path=os.path.dirname(sys.executable)) or shutil.which("maketx")
        otx = os.path.join(tmp, "oiio_tx.exr")
        if maketx:
            r = subprocess.run([maketx, src, "-o", otx, "--filter", "box", "--wrap", "periodic"],
                               capture_output=True, text=True)
            if r.returncode != 0:
                fail(f"maketx failed: {r.stderr.strip()}")
        else:
            ok = oiio.ImageBufAlgo.make_texture(oiio.MakeTxTexture, oiio.ImageBuf(src), otx,
                                                oiio.ImageSpec())
            if not ok:
                fail(f"make_texture failed: {oiio.geterror()}")
        rng = np.random.default_rng(1)
        rows, want = [], []
        ts = oiio.TextureSystem()
        opt = oiio.TextureOpt()
        opt.mipmode = oiio.MipMode.Trilinear
        opt.interpmode = oiio.InterpMode.Bilinear
        opt.swrap = opt.twrap = oiio.Wrap.Periodic
        for k in range(6):
            w = (1 << k) / N
            for _ in range(40):
                u, v = rng.random(2)
                rows.append(f"{u},{v},{w},0,0,{w}")
                # OpenImageIO's t runs down the image; weft's v up.
                c = ts.texture(otx, opt, float(u), float(1 - v), w, 0.0, 0.0, -w, 3)
                want.append(c)
        fp = os.path.join(tmp, "fp.csv")
        with open(fp, "w") as f:
            f.write("u,v,dudx,dvdx,dudy,dvdy\n" + "\n".join(rows) + "\n")
        res = os.path.join(tmp, "res.csv")
        r = subprocess.run([WEFT, "lookup", otx, "--footprints", fp, "--filter", "trilinear",
                            "--levels", "file", "-o", res], capture_output=True, text=True)
        if r.returncode != 0:
            fail(f"weft lookup --levels file failed: {r.stderr.strip()}")
        got = np.loadtxt(res, delimiter=",", skiprows=1)[:, :3]
        err = np.abs(got - np.array(want)).max()
        if err > 1e-4:
            fail(f"weft's lookups on OpenImageIO's levels differ from OpenImageIO's by {err:.2e}")
        print(f"oiio round trip: {levels} levels read by OpenImageIO {oiio.__version__}; "
              f"{len(rows)} lookups on its maketx levels agree within {err:.1e}")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
