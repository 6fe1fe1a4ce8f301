#!/usr/bin/env python3
"""How weft's cost grows with the work: render time against triangle count (10k to 4M) on
one and two threads, and ray-query time and BVH build time against Embree 4 (pip `embreex`)
on the same meshes and rays, in the same run. Writes a plot (PNG) and the figures (JSON).

The meshes are benches/common.rs's displaced sphere at 71, 224, 708 and 1416 cells a side
(10,082 to 4,010,112 triangles). Renders: `weft render` of the sphere under a white sky and a
sun, path tracing at max depth 4, 256 x 256 at 4 spp, wall time of the render loop as weft
reports it (scene loading and BVH build excluded). Queries: 256 x 256 primary rays, one
thread each, best of 3 (as compare_embree.py).

    python3 -m venv /tmp/emb && /tmp/emb/bin/pip install embreex numpy matplotlib
    /tmp/emb/bin/python renderer/benches/scaling.py --png /tmp/scaling.png --json /tmp/scaling.json
"""

import argparse
import json
import os
import re
import subprocess
import tempfile
import time

import numpy as np
from embreex import rtcore_scene as rtcs
from embreex.mesh_construction import TriangleMesh

import compare_embree as ce

ROOT = ce.ROOT
SIZES = [71, 224, 708, 1416]

SCENE = """
[film]
width = 256
height = 256
spp = 4

[camera]
eye = [0.0, 0.0, 2.6]
target = [0.0, 0.0, 0.0]
fov = 45.0

[integrator]
type = "path"
max_depth = 4

[materials.grey]
type = "diffuse"
albedo = [0.6, 0.6, 0.6]

[[shapes]]
type = "obj"
path = "sphere.obj"
material = "grey"

[[lights]]
type = "constant"
radiance = [0.5, 0.6, 0.8]

[[lights]]
type = "directional"
direction = [-1.0, -1.0, -1.0]
irradiance = [3.0, 3.0, 3.0]
"""


def write_obj(path, pos, tris):
    with open(path, "w") as f:
        np.savetxt(f, pos, fmt="v %.7g %.7g %.7g")
        np.savetxt(f, tris + 1, fmt="f %d %d %d")


def render_seconds(exe, scene, threads):
    err = subprocess.run([exe, "render", scene, "-o", os.path.join(os.path.dirname(scene), "out.exr"),
                          "--threads", str(threads)], check=True, capture_output=True, text=True).stderr
    m = re.search(r"spp in ([0-9.]+) s", err)
    return float(m.group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--png", help="write the plot here")
    ap.add_argument("--json", help="write the figures here")
    a = ap.parse_args()
    subprocess.run(["cargo", "build", "--release", "-q", "--bin", "weft"], cwd=ROOT, check=True)
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "weft-render", "--example", "trace_rays"],
                   cwd=ROOT, check=True)
    weft = os.path.join(ROOT, "target", "release", "weft")
    trace = os.path.join(ROOT, "target", "release", "examples", "trace_rays")
    rows = []
    for n in SIZES:
        pos, tris = ce.displaced_sphere(n)
        with tempfile.TemporaryDirectory() as tmp:
            write_obj(os.path.join(tmp, "sphere.obj"), pos, tris)
            scene = os.path.join(tmp, "scene.toml")
            with open(scene, "w") as f:
                f.write(SCENE)
            r1 = render_seconds(weft, scene, 1)
            r2 = render_seconds(weft, scene, 2)
            o, d, _, _ = ce.camera_rays(pos, 256)
            tmax = np.full(len(o), np.inf, np.float32)
            ce.write_mesh(os.path.join(tmp, "mesh.bin"), pos, tris)
            ce.write_rays(os.path.join(tmp, "rays.bin"), o, d, tmax)
            w = json.loads(subprocess.run([trace, os.path.join(tmp, "mesh.bin"), os.path.join(tmp, "rays.bin"),
                                           "--repeats", "3"], check=True, capture_output=True, text=True).stdout)
        t0 = time.perf_counter()
        es = rtcs.EmbreeScene()
        TriangleMesh(es, pos, tris)
        es.run(o[:1], d[:1])
        e_build = time.perf_counter() - t0
        _, e_query = ce.best(lambda: es.run(o, d, dists=tmax), 3)
        row = {"triangles": len(tris), "render_1_thread_s": r1, "render_2_threads_s": r2,
               "weft_query_s": w["closest"]["s"], "embree_query_s": e_query,
               "weft_build_s": w["build_s"], "embree_build_s": e_build,
               "weft_bytes_per_triangle": w["bytes_per_triangle"]}
        rows.append(row)
        print(f"{len(tris):>9,} triangles: render {r1:.2f} s (1 thread) {r2:.2f} s (2), "
              f"primary rays weft {row['weft_query_s']:.3f} s embree {e_query:.3f} s, "
              f"build weft {row['weft_build_s']:.2f} s embree {e_build:.2f} s", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=2)
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        x = [r["triangles"] for r in rows]
        fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))
        ax[0].plot(x, [r["render_1_thread_s"] for r in rows], "o-", label="weft, 1 thread")
        ax[0].plot(x, [r["render_2_threads_s"] for r in rows], "o-", label="weft, 2 threads")
        ax[0].set_title("path tracing, 256² at 4 spp, depth 4")
        ax[1].plot(x, [r["weft_query_s"] for r in rows], "o-", label="weft")
        ax[1].plot(x, [r["embree_query_s"] for r in rows], "o-", label="Embree 4")
        ax[1].set_title("65,536 primary rays, 1 thread")
        ax[2].plot(x, [r["weft_build_s"] for r in rows], "o-", label="weft (2 cores)")
        ax[2].plot(x, [r["embree_build_s"] for r in rows], "o-", label="Embree 4 (via embreex)")
        ax[2].set_title("BVH build")
        for axis in ax:
            axis.set_xscale("log")
            axis.set_yscale("log")
            axis.set_xlabel("triangles")
            axis.set_ylabel("seconds")
            axis.grid(True, which="both", alpha=0.3)
            axis.legend()
        fig.tight_layout()
        fig.savefig(a.png, dpi=110)


if __name__ == "__main__":
    main()
