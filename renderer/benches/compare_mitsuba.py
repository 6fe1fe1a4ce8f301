#!/usr/bin/env python3
"""Times weft against Mitsuba 3 on the same scenes, at the same resolution and spp, in one run.

Scenes (each written for both renderers by this script, into a temporary folder):
  * cornell   — scenes/cornell.toml: path tracing, max_depth 8 (samples/s);
  * mesh-primary — the ~1M-triangle displaced sphere of benches/common.rs, first-hit albedo
    only: one camera ray per sample (rays/s = samples/s);
  * mesh-direct  — the same mesh lit by a point light with the `direct` integrator: per sample
    one camera ray, one shadow ray and one BSDF-sampled bounce ray;
  * default, and the texture-heavy filters/grazing, filters/zoneplate, filters/mirror — the
    scene files themselves, written for Mitsuba by `weft export mitsuba` (box pixel filter on
    both sides); weft filters their textures with EWA (`--filter ewa`), Mitsuba's bitmaps
    bilinearly (Mitsuba 3 has no mipmapped filtering), at the scene's own size.

Mitsuba variants: scalar_rgb and llvm_ad_rgb (the latter needs LLVM >= 15; set
DRJIT_LIBLLVM_PATH, e.g. /usr/lib/x86_64-linux-gnu/libLLVM-19.so). For llvm_ad_rgb a warm-up
render compiles the kernel first; only the second render is timed. weft's time is the render
loop as its summary line reports it (scene loading excluded on both sides).

Samplers: Mitsuba renders with its `independent` sampler. weft is timed twice per scene, with
the scene's own sampler (Owen-scrambled Sobol unless the scene says otherwise: lower error at
equal spp, and more work per sample) and with `--sampler independent`, the peer's, for a
like-for-like ratio; `--weft-sampler` picks one of the two instead.

Usage: python3 renderer/benches/compare_mitsuba.py [--spp-cornell N] [--json OUT]
Needs: pip install mitsuba numpy; cargo build --release.
"""
import argparse, atexit, json, math, os, re, shutil, subprocess, sys, tempfile, time

import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
WEFT = os.path.join(ROOT, "target", "release", "weft")


def displaced_sphere(n=708):
    """The mesh of benches/common.rs::displaced_sphere, as (positions, faces)."""
    v = np.arange(n + 1) / n
    theta = v * math.pi
    phi = (np.arange(n + 1) / n) * 2 * math.pi
    T, P = np.meshgrid(theta, phi, indexing="ij")
    d = np.stack([np.sin(T) * np.cos(P), np.cos(T), np.sin(T) * np.sin(P)], -1)
    r = 1 + 0.05 * np.sin(12 * P) * np.sin(9 * T) + 0.02 * np.sin(40 * P) * np.cos(31 * T)
    pos = (d * r[..., None]).reshape(-1, 3).astype(np.float32)
    row = n + 1
    j, i = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    a = (j * row + i).ravel()
    b, c, dd = a + 1, a + row, a + row + 1
    faces = np.concatenate([np.stack([a, c, b], -1), np.stack([b, c, dd], -1)]).astype(np.int32)
    return pos, faces


def write_ply(path, pos, faces):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\nelement vertex %d\nproperty float x\nproperty float y\n"
                 "property float z\nelement face %d\nproperty list uchar int vertex_indices\nend_header\n"
                 % (len(pos), len(faces))).encode())
        f.write(pos.astype("<f4").tobytes())
        rec = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
        rec["n"] = 3
        rec["i"] = faces
        f.write(rec.tobytes())


def write_obj(path, pos, faces):
    with open(path, "w") as f:
        f.write("".join("v %.7g %.7g %.7g\n" % tuple(p) for p in pos))
        f.write("".join("f %d %d %d\n" % tuple(t + 1) for t in faces))


MESH_TOML = """
[film]
width = {w}
height = {h}
spp = {spp}
pixel_filter = "box"
[camera]
eye = [0.0, 0.0, 2.6]
target = [0.0, 0.0, 0.0]
fov = 45.0
[integrator]
type = "{integrator}"
max_depth = 2
[materials.m]
type = "diffuse"
albedo = [0.6, 0.6, 0.6]
[[shapes]]
type = "obj"
path = "mesh.obj"
material = "m"
[[lights]]
type = "point"
position = [3.0, 4.0, 5.0]
intensity = [40.0, 40.0, 40.0]
"""

MESH_XML = """<scene version="3.0.0">
  <integrator type="{integrator}">{integrator_params}</integrator>
  <sensor type="perspective">
    <float name="fov" value="45"/><string name="fov_axis" value="x"/>
    <transform name="to_world"><lookat origin="0,0,2.6" target="0,0,0" up="0,1,0"/></transform>
    <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler>
    <film type="hdrfilm"><integer name="width" value="{w}"/><integer name="height" value="{h}"/>
      <rfilter type="box"/></film>
  </sensor>
  <shape type="ply"><string name="filename" value="mesh.ply"/>
    <bsdf type="twosided"><bsdf type="diffuse"><rgb name="reflectance" value="0.6"/></bsdf></bsdf></shape>
  <emitter type="point"><point name="position" x="3" y="4" z="5"/><rgb name="intensity" value="40"/></emitter>
</scene>"""

CORNELL_XML = """<scene version="3.0.0">
  <integrator type="path"><integer name="max_depth" value="8"/></integrator>
  <sensor type="perspective">
    <float name="fov" value="39.3"/><string name="fov_axis" value="x"/>
    <transform name="to_world"><lookat origin="0,1,3.9" target="0,1,0" up="0,1,0"/></transform>
    <sampler type="independent"><integer name="sample_count" value="{spp}"/></sampler>
    <film type="hdrfilm"><integer name="width" value="256"/><integer name="height" value="256"/>
      <rfilter type="box"/></film>
  </sensor>
  <bsdf type="twosided" id="white"><bsdf type="diffuse"><rgb name="reflectance" value="0.725, 0.71, 0.68"/></bsdf></bsdf>
  <bsdf type="twosided" id="red"><bsdf type="diffuse"><rgb name="reflectance" value="0.63, 0.065, 0.05"/></bsdf></bsdf>
  <bsdf type="twosided" id="green"><bsdf type="diffuse"><rgb name="reflectance" value="0.14, 0.45, 0.091"/></bsdf></bsdf>
  <bsdf type="twosided" id="lamp"><bsdf type="diffuse"><rgb name="reflectance" value="0"/></bsdf></bsdf>
  <shape type="rectangle"><ref id="white"/><transform name="to_world"><rotate x="1" angle="-90"/></transform></shape>
  <shape type="rectangle"><ref id="white"/><transform name="to_world"><rotate x="1" angle="90"/><translate y="2"/></transform></shape>
  <shape type="rectangle"><ref id="white"/><transform name="to_world"><translate z="-1" y="1"/></transform></shape>
  <shape type="rectangle"><ref id="red"/><transform name="to_world"><rotate y="1" angle="90"/><translate x="-1" y="1"/></transform></shape>
  <shape type="rectangle"><ref id="green"/><transform name="to_world"><rotate y="1" angle="-90"/><translate x="1" y="1"/></transform></shape>
  <shape type="sphere"><point name="center" x="-0.35" y="0.35" z="-0.3"/><float name="radius" value="0.35"/><ref id="white"/></shape>
  <shape type="sphere"><point name="center" x="0.4" y="0.3" z="0.3"/><float name="radius" value="0.3"/><ref id="white"/></shape>
  <shape type="rectangle"><ref id="lamp"/>
    <transform name="to_world"><scale value="0.25"/><rotate x="1" angle="90"/><translate y="1.98"/></transform>
    <emitter type="area"><rgb name="radiance" value="17, 12, 4"/></emitter></shape>
</scene>"""


# Scene files timed as they are, exported for Mitsuba: (name, path under scenes/, weft's
# texture filter or None for the scene's own).
EXPORTED = [
    ("default", "default.toml", None),
    ("grazing-ewa", "filters/grazing.toml", "ewa"),
    ("zoneplate-ewa", "filters/zoneplate.toml", "ewa"),
    ("mirror-ewa", "filters/mirror.toml", "ewa"),
]


def export(scene, folder):
    """`weft export mitsuba` of `scene` into `folder`, box pixel filter; returns scene.xml's path."""
    r = subprocess.run([WEFT, "export", "mitsuba", scene, folder, "--pixel-filter", "box"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"export of {scene} failed: {r.stderr.strip()}")
    return os.path.join(folder, "scene.xml")


def film_pixels(scene):
    """The [film] width × height of a weft scene file."""
    import tomllib
    film = tomllib.load(open(scene, "rb")).get("film", {})
    return film.get("width", 640) * film.get("height", 360)


def time_weft(scene, spp, out, extra=()):
    r = subprocess.run([WEFT, "render", scene, "-o", out, "--spp", str(spp), "--pixel-filter", "box", *extra],
                       capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("weft failed: " + r.stderr)
    m = re.search(r"in ([0-9.]+) s", r.stderr.strip().splitlines()[-1])
    return float(m.group(1))


def time_mitsuba(variant, xml, spp):
    import mitsuba as mi
    mi.set_variant(variant)
    scene = mi.load_file(xml)
    if variant.startswith("llvm"):
        mi.render(scene, spp=spp, seed=1).numpy()  # compile the kernel once
    t = time.perf_counter()
    img = mi.render(scene, spp=spp, seed=0)
    np.asarray(img)
    return time.perf_counter() - t


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--spp-cornell", type=int, default=64)
    ap.add_argument("--spp-mesh", type=int, default=16)
    ap.add_argument("--size", type=int, default=256, help="mesh image side in pixels")
    ap.add_argument("--spp-scenes", type=int, default=64, help="spp of the exported scene files")
    ap.add_argument("--only", help="comma-separated scene names to run (default: all)")
    ap.add_argument("--json", help="also write the results as JSON here")
    ap.add_argument("--weft-sampler", choices=["both", "scene", "independent"], default="both",
                    help="weft's sampler: the scene's own, Mitsuba's independent one, or both (default)")
    args = ap.parse_args()
    samplers = {"both": ["scene", "independent"]}.get(args.weft_sampler, [args.weft_sampler])
    import mitsuba
    variants = ["scalar_rgb"]
    if os.environ.get("DRJIT_LIBLLVM_PATH"):
        variants.append("llvm_ad_rgb")
    else:
        print("note: DRJIT_LIBLLVM_PATH is not set; skipping llvm_ad_rgb", file=sys.stderr)
    tmp = tempfile.mkdtemp(prefix="weft-vs-mitsuba-")
    atexit.register(shutil.rmtree, tmp, ignore_errors=True)  # however the run ends
    pos, faces = displaced_sphere()
    write_ply(os.path.join(tmp, "mesh.ply"), pos, faces)
    write_obj(os.path.join(tmp, "mesh.obj"), pos, faces)
    w = h = args.size
    jobs = []
    for name, integ, params in [("mesh-primary", "albedo", '<string name="aovs" value="a:albedo"/>'),
                                ("mesh-direct", "direct", "")]:
        toml = os.path.join(tmp, name + ".toml")
        open(toml, "w").write(MESH_TOML.format(w=w, h=h, spp=args.spp_mesh, integrator=integ))
        xml = os.path.join(tmp, name + ".xml")
        mi_integ = "aov" if integ == "albedo" else "direct"
        open(xml, "w").write(MESH_XML.format(w=w, h=h, spp=args.spp_mesh, integrator=mi_integ, integrator_params=params))
        jobs.append((name, toml, xml, args.spp_mesh, w * h))
    cornell_xml = os.path.join(tmp, "cornell.xml")
    open(cornell_xml, "w").write(CORNELL_XML.format(spp=args.spp_cornell))
    jobs.append(("cornell", os.path.join(ROOT, "scenes", "cornell.toml"), cornell_xml, args.spp_cornell, 256 * 256))
    for name, path, flt in EXPORTED:
        toml = os.path.join(ROOT, "scenes", path)
        xml = export(toml, os.path.join(tmp, name))
        jobs.append((name, toml, xml, args.spp_scenes, film_pixels(toml), ("--filter", flt) if flt else ()))
    jobs = [j if len(j) == 6 else (*j, ()) for j in jobs]
    if args.only:
        keep = args.only.split(",")
        jobs = [j for j in jobs if j[0] in keep]
    rows = []
    print(f"mitsuba {mitsuba.__version__}; weft {WEFT}; {os.cpu_count()} cores")
    # JSON keys per weft sampler: weft_s / <variant>_ratio for the scene's own sampler,
    # weft_independent_s / <variant>_ratio_independent for Mitsuba's.
    key = {"scene": "", "independent": "_independent"}
    print(f"{'scene':14} {'spp':>5} " + " ".join(f"{'weft' + key[m] + ' s':>18}" for m in samplers) + " "
          + " ".join(f"{v + ' s':>14} " + " ".join(f"{'ratio' + key[m]:>17}" for m in samplers) for v in variants))
    for name, toml, xml, spp, pixels, extra in jobs:
        row = {"scene": name, "spp": spp, "pixels": pixels}
        line = f"{name:14} {spp:5d} "
        for m in samplers:
            more = tuple(extra) + (("--sampler", "independent") if m == "independent" else ())
            tw = time_weft(toml, spp, os.path.join(tmp, name + ".exr"), more)
            row["weft" + key[m] + "_s"] = tw
            row["weft" + key[m] + "_samples_per_s"] = pixels * spp / tw
            line += f"{tw:18.3f} "
        for v in variants:
            tm = time_mitsuba(v, xml, spp)
            row[v + "_s"] = tm
            line += f"{tm:14.3f} "
            for m in samplers:
                r = tm / row["weft" + key[m] + "_s"]
                row[v + "_ratio" + key[m]] = r
                line += f"{r:17.2f} "
        print(line)
        rows.append(row)
    print("ratio = Mitsuba time / weft time (above 1: weft is faster); _independent: weft with "
          "--sampler independent, Mitsuba's sampler")
    if args.json:
        json.dump({"mitsuba": mitsuba.__version__, "rows": rows}, open(args.json, "w"), indent=1)


if __name__ == "__main__":
    main()
