//! Optimization-based and pixel synthesis, solid textures and volume textures from the command
//! line and from scene files: byte-identical across thread counts, a solid's slices alike along
//! its three axes and better than random tiling, synth-eval of a volume, volume textures that
//! render (and are cached), and bad input refused with one line and exit code 2.

mod common;

use common::{random_tiling, render_bytes, run_weft};
use std::path::{Path, PathBuf};
use weft_synth::volume::Volume;
use weft_synth::{metrics, Image};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn texture(name: &str) -> PathBuf {
    Path::new(ROOT).join("scenes/textures").join(name)
}

fn weft(args: &[&str]) -> (i32, String, String) {
    run_weft(args)
}

#[test]
fn byte_identical_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let ex = texture("pebbles_color.png");
    let e = ex.to_str().unwrap();
    let runs: [(&[&str], &str); 4] = [
        (
            &["synth", "optimize", e, "--size", "96x80", "--levels", "2"],
            "png",
        ),
        (&["synth", "pixel", e, "--size", "96x80"], "png"),
        (
            &["synth", "pixel", e, "--size", "24x20", "--order", "grow"],
            "png",
        ),
        (
            &["synth", "solid", e, "--size", "32x32x32", "--levels", "1"],
            "wvol",
        ),
    ];
    for (k, (args, ext)) in runs.iter().enumerate() {
        let outs: Vec<Vec<u8>> = ["1", "2"]
            .iter()
            .map(|t| {
                let out = dir.path().join(format!("{k}_{t}.{ext}"));
                let mut a = args.to_vec();
                a.extend_from_slice(&["-o", out.to_str().unwrap(), "--threads", t, "-q"]);
                a.extend_from_slice(&["--seed", "6"]);
                let (code, _, err) = weft(&a);
                assert_eq!(code, 0, "{args:?}: {err}");
                std::fs::read(out).unwrap()
            })
            .collect();
        assert!(outs[0] == outs[1], "{args:?} differs across threads");
    }
}

/// Recorded: a solid's per-axis slice p99 coherences lie within this ratio of each other
/// (measured 0.0801–0.0847 on the pebbles at 64³, seed 2: 1.06), and below random 32-pixel
/// tiling's at a slice's size (0.0946) by this factor (measured 0.895). p99 coherence rewards
/// blur — plain EM's washed-out solid scored 0.62 of random — so the sharpness floors below
/// hold the other side of the trade.
const AXIS_SPREAD: f64 = 1.15;
const SOLID_VS_RANDOM: f64 = 0.95;
/// The house sharpness floors (tests/synth_margins.rs), on every axis's slices: the finest
/// band's detail energy and its least detailed tenth, over the exemplar's. Measured on the
/// pebbles at 64³, seed 2: 0.98–1.01 and 1.06–1.12; plain EM gave 0.29–0.31 and 0.29–0.32.
const SHARPNESS_MIN: f64 = 0.65;
const LOCAL_SHARPNESS_MIN: f64 = 0.5;
/// Recorded: the finest-band sharpness of the slices along an axis, averaged over those at
/// each position modulo 4, varies within this ratio — the solid is not layered. Measured 1.08–1.10
/// on the pebbles; a fixed sparse site grid gave 0.78, 1.00, 0.85, 1.4 on the gravel (1.8).
const LAYER_SPREAD: f64 = 1.15;

#[test]
fn a_solid_is_alike_along_its_three_axes() {
    let dir = tempfile::tempdir().unwrap();
    let ex = texture("pebbles_color.png");
    let out = dir.path().join("p.wvol");
    let (code, _, err) = weft(&[
        "synth",
        "solid",
        ex.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "64x64x64",
        "--seed",
        "2",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, json, err) = weft(&[
        "synth-eval",
        ex.to_str().unwrap(),
        out.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    let p99: Vec<f64> = ["x", "y", "z"]
        .iter()
        .map(|a| v[a]["coherence"]["p99"].as_f64().unwrap())
        .collect();
    let (lo, hi) = (
        p99.iter().cloned().fold(f64::INFINITY, f64::min),
        p99.iter().cloned().fold(0.0, f64::max),
    );
    assert!(hi / lo <= AXIS_SPREAD, "per-axis p99 {p99:?}");
    for a in ["x", "y", "z"] {
        let sharp = v[a]["sharpness"][0].as_f64().unwrap();
        let local = v[a]["local_sharpness"].as_f64().unwrap();
        assert!(
            sharp >= SHARPNESS_MIN && local >= LOCAL_SHARPNESS_MIN,
            "slices ⟂ {a}: sharpness {sharp}, local {local}"
        );
    }
    let e = Image::load(&ex).unwrap();
    let vol = Volume::load(&out).unwrap();
    for axis in 0..3 {
        let mut phase = [0.0f64; 4];
        for k in 0..64 {
            phase[k % 4] += metrics::sharpness(&e, &vol.slice(axis, k))[0] / 16.0;
        }
        let (lo, hi) = (
            phase.iter().cloned().fold(f64::INFINITY, f64::min),
            phase.iter().cloned().fold(0.0, f64::max),
        );
        eprintln!("axis {axis}: sharpness by slice position mod 4 {phase:.3?}");
        assert!(hi / lo <= LAYER_SPREAD, "axis {axis} layered: {phase:?}");
    }
    // Against random non-overlapping 32-pixel tiling of the exemplar, at a slice's size.
    let (random, _) = random_tiling(&e, 64, 64, 32, 17);
    let r = metrics::evaluate(&e, &random, None).coherence.p99;
    assert!(hi <= SOLID_VS_RANDOM * r, "solid p99 {hi} vs random {r}");
    // The volume file is what the format says.
    assert_eq!(
        (vol.width, vol.height, vol.depth, vol.channels),
        (64, 64, 64, 3)
    );
}

#[test]
fn volume_textures_in_scenes() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("textures")).unwrap();
    for t in ["pebbles_color.png", "bricks_color.png"] {
        std::fs::copy(texture(t), dir.path().join("textures").join(t)).unwrap();
    }
    let scene = dir.path().join("volume.toml");
    let text = std::fs::read_to_string(Path::new(ROOT).join("scenes/volume.toml"))
        .unwrap()
        .replace("[64, 64, 64]", "[32, 32, 32]");
    std::fs::write(&scene, &text).unwrap();
    let render = |out: &str| render_bytes(&scene, &dir.path().join(out));
    let first = render("a.exr");
    let cached = std::fs::read_dir(dir.path().join(".weft-cache"))
        .unwrap()
        .count();
    assert_eq!(cached, 2, "both solids cached");
    assert_eq!(render("b.exr"), first);
    // A .wvol file as a volume texture renders too.
    let wvol = std::fs::read_dir(dir.path().join(".weft-cache"))
        .unwrap()
        .next()
        .unwrap()
        .unwrap()
        .path();
    let from_file = text.replacen(
        "exemplar = \"textures/pebbles_color.png\"\nresolution = [32, 32, 32]\nseed = 1",
        &format!("path = \"{}\"", wvol.display()),
        1,
    );
    assert_ne!(from_file, text);
    std::fs::write(&scene, &from_file).unwrap();
    render("c.exr");
    let cases = [
        (
            text.replace("seed = 2\n", "seed = 2\ntile = 4\n"),
            "`tile` does not apply",
        ),
        (
            text.replacen("[32, 32, 32]", "[32, 32]", 1),
            "resolution is [x, y, z]",
        ),
        (
            text.replacen("[32, 32, 32]", "[32, 32, 8]", 1),
            "resolution is [x, y, z]",
        ),
        (
            from_file.replace(".wvol\"", ".wvol\"\nseed = 3"),
            "`seed` does not apply",
        ),
        (
            text.replacen("scale = 0.8", "scale = -1", 1),
            "scale must be positive",
        ),
    ];
    for (bad, what) in cases {
        assert_ne!(bad, text, "{what}: the case did not change the scene");
        std::fs::write(&scene, bad).unwrap();
        let (code, _, err) = weft(&["render", scene.to_str().unwrap(), "-o", "/tmp/never.exr"]);
        assert_eq!(code, 2, "{what}: {err}");
        assert!(
            err.contains(what) && err.lines().count() == 1,
            "{what}: {err}"
        );
    }
}

#[test]
fn bad_solid_and_pixel_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let ex = texture("pebbles_color.png");
    let e = ex.to_str().unwrap();
    let corrupt = dir.path().join("bad.wvol");
    std::fs::write(&corrupt, b"weft-volume 1\n4 4 4 3\nshort").unwrap();
    let out = dir.path().join("o.wvol");
    let o = out.to_str().unwrap();
    let png = dir.path().join("o.png");
    let p = png.to_str().unwrap();
    let cases: [(&[&str], &str); 6] = [
        (
            &["synth", "solid", e, "-o", o, "--size", "16x32x32"],
            "sides 32 to 256",
        ),
        (
            &["synth", "solid", e, "-o", p, "--size", "32x32x32"],
            "written as .wvol",
        ),
        (
            &[
                "synth", "solid", e, "-o", o, "--size", "32x32x32", "--levels", "0",
            ],
            "levels",
        ),
        (
            &["synth-eval", e, corrupt.to_str().unwrap()],
            "bytes of voxels",
        ),
        (
            &[
                "synth", "pixel", e, "-o", p, "--size", "32x32", "--window", "4",
            ],
            "window 4",
        ),
        (
            &[
                "synth", "pixel", e, "-o", p, "--size", "32x32", "--order", "spiral",
            ],
            "spiral",
        ),
    ];
    for (args, what) in cases {
        let (code, _, err) = weft(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
        assert!(
            !out.exists() && !png.exists(),
            "a failed run wrote its output"
        );
    }
}

#[test]
fn solids_move_with_their_objects() {
    // scenes/solid.toml with everything (camera, sphere, floor) moved 5 m along x renders the
    // same image: solid textures are evaluated in each shape's own coordinates.
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(Path::new(ROOT).join("scenes/solid.toml")).unwrap();
    let moved = text
        .replace("eye = [0.0, 1.0, 3.5]", "eye = [5.0, 1.0, 3.5]")
        .replace("target = [0.0, 0.5, 0.0]", "target = [5.0, 0.5, 0.0]")
        .replace("center = [0.0, 0.6, 0.0]", "center = [5.0, 0.6, 0.0]")
        .replace("scale = 20 }", "scale = 20, translate = [5.0, 0.0, 0.0] }");
    assert_eq!(moved.matches("5.0").count(), 4, "every edit applied");
    let render = |name: &str, scene: &str| {
        let s = dir.path().join(format!("{name}.toml"));
        std::fs::write(&s, scene).unwrap();
        let o = dir.path().join(format!("{name}.exr"));
        let (code, _, err) = weft(&[
            "render",
            s.to_str().unwrap(),
            "-o",
            o.to_str().unwrap(),
            "--spp",
            "4",
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
        let img = exr::prelude::read_first_rgba_layer_from_file(
            &o,
            |r, _| vec![0.0f32; r.width() * r.height() * 3],
            |px: &mut Vec<f32>, p, (r, g, b, _): (f32, f32, f32, f32)| {
                let i = (p.y() * 192 + p.x()) * 3;
                px[i..i + 3].copy_from_slice(&[r, g, b]);
            },
        )
        .unwrap();
        img.layer_data.channel_data.pixels
    };
    let (a, b) = (render("here", &text), render("there", &moved));
    let mean = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).sum::<f32>() / a.len() as f32;
    let level = a.iter().sum::<f32>() / a.len() as f32;
    // Float rounding of the moved rays only: under world-space evaluation the marble and the
    // wood would show other parts of their solids.
    assert!(
        mean < 0.002 * level,
        "mean |difference| {mean} at level {level}"
    );
}
