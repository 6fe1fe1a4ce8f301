//! Atlas textures end to end: a generated atlas that loads back as the mesh's own, seams of
//! graphcut surface quilting against a flat quilt mapped through the same uvs and against a
//! baked solid texture, determinism across thread counts, and bad meshes.

mod common;
use common::*;
use std::path::Path;

const BUNNY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/atlas/bunny.obj");
const PEBBLES: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/textures/pebbles_color.png"
);

fn eval(exemplar: &str, atlas: &Path, mesh: &Path) -> serde_json::Value {
    let (code, out, err) = run_weft(&[
        "synth-eval",
        exemplar,
        s(atlas),
        "--mesh",
        s(mesh),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["seam_edges"].as_u64().unwrap() > 100, "{out}");
    assert!(v["work_images"].as_u64().unwrap() >= 32, "{out}");
    v
}

fn seams(exemplar: &str, atlas: &Path, mesh: &Path) -> f64 {
    eval(exemplar, atlas, mesh)["across"].as_f64().unwrap()
}

/// The worst mip level's bleed fraction.
fn worst_bleed(v: &serde_json::Value) -> f64 {
    v["mip_bleed"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["fraction"].as_f64().unwrap())
        .fold(0.0, f64::max)
}

/// The bunny with a generated 512² atlas, written and read back as the mesh's own uvs.
fn bunny_atlas(dir: &Path) -> std::path::PathBuf {
    let uv = dir.join("bunny_uv.obj");
    let (code, _, err) = run_weft(&["atlas", BUNNY, "-o", s(&uv), "--resolution", "512"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("generated atlas"), "{err}");
    let charts: usize = err
        .split(" charts")
        .next()
        .and_then(|t| t.rsplit(' ').next())
        .and_then(|t| t.parse().ok())
        .unwrap();
    assert!(charts >= 20, "{err}");
    uv
}

#[test]
fn surface_quilting_hides_the_seams_a_flat_quilt_shows() {
    let dir = tempfile::tempdir().unwrap();
    let uv = bunny_atlas(dir.path());
    let gc = dir.path().join("graphcut.png");
    let (code, _, err) = run_weft(&[
        "synth",
        "atlas",
        s(&uv),
        PEBBLES,
        "-o",
        s(&gc),
        "--size",
        "512",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let flat = dir.path().join("flat.png");
    let (code, _, err) = run_weft(&[
        "synth",
        "quilt",
        PEBBLES,
        "-o",
        s(&flat),
        "--size",
        "512x512",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let (g, f) = (eval(PEBBLES, &gc, &uv), eval(PEBBLES, &flat, &uv));
    let (on_surface, mapped) = (g["across"].as_f64().unwrap(), f["across"].as_f64().unwrap());
    let coherence = |v: &serde_json::Value| v["coherence"]["mean"].as_f64().unwrap();
    eprintln!(
        "seam visibility: graphcut on the surface {on_surface:.3}, flat quilt mapped {mapped:.3}; \
         coherence on work images {:.4} vs {:.4}; worst mip bleed {:.4} vs {:.4}",
        coherence(&g),
        coherence(&f),
        worst_bleed(&g),
        worst_bleed(&f)
    );
    assert!(on_surface <= 1.2, "graphcut seams {on_surface}");
    assert!(mapped >= 2.0, "a flat quilt's seams {mapped}");
    // The per-texel baseline on the surface hides seams too.
    let px = dir.path().join("pixel.png");
    let (code, _, err) = run_weft(&[
        "synth",
        "atlas",
        s(&uv),
        PEBBLES,
        "-o",
        s(&px),
        "--size",
        "512",
        "--method",
        "pixel",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let pixel = seams(PEBBLES, &px, &uv);
    eprintln!("seam visibility of the pixel method on the surface: {pixel:.3}");
    assert!(pixel <= 1.2, "pixel seams {pixel}");
    // Measured on the same work images, the surface quilt is as coherent as the flat one.
    assert!(coherence(&g) <= 1.1 * coherence(&f), "{g}\n{f}");
    // Gutters filled across the seams: no level bleeds; the flat quilt's unrelated gutter
    // content does.
    assert!(worst_bleed(&g) <= 0.01, "{g}");
    assert!(worst_bleed(&f) > 0.01, "{f}");
}

#[test]
fn a_baked_solid_has_no_seams() {
    let dir = tempfile::tempdir().unwrap();
    let uv = bunny_atlas(dir.path());
    // A smooth periodic solid: sums of sines along each axis, three channels.
    let n = 32;
    let mut v = weft_synth::volume::Volume::new(n, n, n, 3);
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let t =
                    |k: usize, f: usize| (std::f32::consts::TAU * (k * f) as f32 / n as f32).sin();
                let i = v.index(x, y, z);
                v.data[i] = 0.5 + 0.2 * t(x, 1) + 0.2 * t(y, 2);
                v.data[i + 1] = 0.5 + 0.2 * t(y, 1) + 0.2 * t(z, 3);
                v.data[i + 2] = 0.5 + 0.2 * t(z, 1) + 0.2 * t(x, 2);
            }
        }
    }
    let vol = dir.path().join("solid.wvol");
    v.save(&vol).unwrap();
    let out = dir.path().join("solid.exr");
    let (code, _, err) = run_weft(&[
        "synth",
        "atlas",
        s(&uv),
        s(&vol),
        "-o",
        s(&out),
        "--size",
        "512",
        "--method",
        "solid",
        "--texel-size",
        "0.05",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    // Any exemplar with three channels will do for the metric, which reads only the atlas.
    let v = eval(PEBBLES, &out, &uv);
    let ratio = v["across"].as_f64().unwrap();
    assert!(worst_bleed(&v) <= 0.01, "{v}");
    eprintln!("seam visibility of the baked solid: {ratio:.3}");
    assert!(ratio <= 1.0, "solid seams {ratio}");
}

#[test]
fn surface_synthesis_is_deterministic_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str| {
        let out = dir.path().join(format!("t{threads}.exr"));
        let uv = dir.path().join(format!("t{threads}.obj"));
        let (code, _, err) = run_weft(&[
            "synth",
            "atlas",
            BUNNY,
            PEBBLES,
            "-o",
            s(&out),
            "--size",
            "256",
            "--patch",
            "16",
            "--seed",
            "7",
            "--threads",
            threads,
            "--uv-out",
            s(&uv),
            "--coords",
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
        (std::fs::read(&out).unwrap(), std::fs::read(&uv).unwrap())
    };
    let (a, b) = (run("1"), run("2"));
    assert!(a.0 == b.0, "the coordinates differ between 1 and 2 threads");
    assert!(a.1 == b.1, "the atlas differs between 1 and 2 threads");
}

#[test]
fn bad_meshes_fail_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let write = |name: &str, text: &str| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let no_faces = write("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
    let flat = write("line.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");
    let field = write("keys.txt", "0 1 0\n");
    let never = dir.path().join("never.obj");
    for (args, want) in [
        (
            vec!["synth", "atlas", s(&no_faces), PEBBLES, "-o", s(&out)],
            "faces",
        ),
        (
            vec!["synth", "atlas", s(&flat), PEBBLES, "-o", s(&out)],
            "no area",
        ),
        (vec!["atlas", s(&flat), "-o", s(&never)], "no area"),
        (
            vec![
                "synth",
                "atlas",
                BUNNY,
                PEBBLES,
                "-o",
                s(&out),
                "--up",
                "0,0,0",
            ],
            "non-zero",
        ),
        (
            vec![
                "synth",
                "atlas",
                BUNNY,
                PEBBLES,
                "-o",
                s(&out),
                "--field",
                s(&field),
            ],
            "line 1",
        ),
    ] {
        let err = expect_one_line_failure(&args, &out);
        assert!(err.contains(want), "{args:?}: {err}");
    }
}

#[test]
fn a_gltf_mesh_gets_an_atlas_and_a_surface_texture() {
    let dir = tempfile::tempdir().unwrap();
    let gltf = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/box.gltf");
    let uv = dir.path().join("box_uv.obj");
    let (code, _, err) = run_weft(&["atlas", gltf, "-o", s(&uv), "--resolution", "128"]);
    assert_eq!(code, 0, "{err}");
    // The cube's own uvs repeat the image on every face, so an atlas is generated: six charts.
    assert!(
        err.contains("generated atlas") && err.contains(" 6 charts"),
        "{err}"
    );
    let text = std::fs::read_to_string(&uv).unwrap();
    assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 12);
    let out = dir.path().join("box.png");
    let (code, _, err) = run_weft(&[
        "synth",
        "atlas",
        gltf,
        PEBBLES,
        "-o",
        s(&out),
        "--size",
        "128",
        "--uv-out",
        s(&uv),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, json, err) = run_weft(&["synth-eval", PEBBLES, s(&out), "--mesh", s(&uv), "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    // The cube's 12 edges between faces are seams; the texture crosses them unbroken.
    assert!(v["seam_edges"].as_u64().unwrap() >= 12, "{v}");
    assert!(v["across"].as_f64().unwrap() <= 1.2, "{v}");
}
