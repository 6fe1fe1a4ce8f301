//! Graphcut textures and texture transfer from the command line and from scene files:
//! byte-identical output across thread counts, a seamless wrap with `--tileable`, transfer
//! following its target, all four exemplar methods in one scene (cached), and bad input
//! refused with one line and exit code 2.

mod common;

use common::{render_bytes, run_weft};
use std::path::{Path, PathBuf};
use weft_synth::{metrics, Image};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn texture(name: &str) -> PathBuf {
    Path::new(ROOT).join("scenes/textures").join(name)
}

fn synth(args: &[&str]) -> (i32, String) {
    let mut a = vec!["synth"];
    a.extend_from_slice(args);
    a.push("-q");
    let (code, _, err) = run_weft(&a);
    (code, err)
}

#[test]
fn byte_identical_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let bricks = texture("bricks_color.png");
    let target = Path::new(ROOT).join("scenes/checker.png");
    let runs: [&[&str]; 3] = [
        &["graphcut", "--placement", "sub-patch", "--patch", "40"],
        &["graphcut", "--placement", "entire", "--refine", "4"],
        &[
            "transfer",
            "--target",
            target.to_str().unwrap(),
            "--patch",
            "16",
        ],
    ];
    for (k, extra) in runs.iter().enumerate() {
        for ext in ["png", "exr"] {
            let outs: Vec<Vec<u8>> = ["1", "2"]
                .iter()
                .map(|t| {
                    let out = dir.path().join(format!("{k}_{t}.{ext}"));
                    let mut a = extra.to_vec();
                    a.extend_from_slice(&[
                        bricks.to_str().unwrap(),
                        "-o",
                        out.to_str().unwrap(),
                        "--size",
                        "200x176",
                        "--seed",
                        "3",
                        "--threads",
                        t,
                    ]);
                    let (code, err) = synth(&a);
                    assert_eq!(code, 0, "{extra:?}: {err}");
                    std::fs::read(out).unwrap()
                })
                .collect();
            assert!(
                outs[0] == outs[1],
                "{extra:?} .{ext} differs across threads"
            );
        }
    }
}

#[test]
fn tileable_graphcut_wraps_without_a_seam() {
    let dir = tempfile::tempdir().unwrap();
    let ex = texture("bricks_color.png");
    let m = |tileable: bool| {
        let out = dir.path().join(format!("g{tileable}.png"));
        let mut a = vec![
            "graphcut",
            ex.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--size",
            "192x192",
            "--patch",
            "48",
        ];
        if tileable {
            a.push("--tileable");
        }
        let (code, err) = synth(&a);
        assert_eq!(code, 0, "{err}");
        let e = Image::load(&ex).unwrap();
        metrics::evaluate(&e, &Image::load(&out).unwrap(), None).wrap_coherence_ratio
    };
    let (plain, tiled) = (m(false), m(true));
    // Measured: tiled 0.70, plain 20.3 (a tileable wrap is as coherent as the interior).
    assert!((tiled - 1.0).abs() <= 0.5, "tileable wrap ratio {tiled}");
    assert!(plain > 2.0, "plain wrap ratio {plain}");
}

#[test]
fn transfer_follows_its_target() {
    let dir = tempfile::tempdir().unwrap();
    let target = Path::new(ROOT).join("scenes/checker.png");
    let out = dir.path().join("t.png");
    let (code, err) = synth(&[
        "transfer",
        texture("pebbles_color.png").to_str().unwrap(),
        "--target",
        target.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "128x128",
        "--patch",
        "16",
    ]);
    assert_eq!(code, 0, "{err}");
    let a = Image::load(&out).unwrap().luminance();
    let b = Image::load(&target).unwrap().resized(128, 128).luminance();
    let mean = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
    let (ma, mb) = (mean(&a), mean(&b));
    let cov: f64 = a
        .iter()
        .zip(&b)
        .map(|(&x, &y)| (x as f64 - ma) * (y as f64 - mb))
        .sum();
    let var = |v: &[f32], m: f64| v.iter().map(|&x| (x as f64 - m).powi(2)).sum::<f64>();
    let r = cov / (var(&a, ma) * var(&b, mb)).sqrt();
    // Measured about 0.8: pebbles on sand, arranged as the checkerboard.
    assert!(r > 0.6, "correlation with the target {r}");
}

#[test]
fn every_exemplar_method_in_one_scene() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("textures")).unwrap();
    for t in ["bricks_color.png", "pebbles_color.png", "gravel.png"] {
        std::fs::copy(texture(t), dir.path().join("textures").join(t)).unwrap();
    }
    std::fs::copy(
        Path::new(ROOT).join("scenes/checker.png"),
        dir.path().join("checker.png"),
    )
    .unwrap();
    let scene = dir.path().join("synth_methods.toml");
    std::fs::copy(Path::new(ROOT).join("scenes/synth_methods.toml"), &scene).unwrap();
    let render = |out: &str| render_bytes(&scene, &dir.path().join(out));
    let first = render("a.exr");
    let cached = std::fs::read_dir(dir.path().join(".weft-cache"))
        .unwrap()
        .count();
    assert_eq!(cached, 4, "the four synthesized textures are cached");
    assert_eq!(render("b.exr"), first);
    // Bad tables: one line naming the file, exit 2.
    let text = std::fs::read_to_string(&scene).unwrap();
    let cases = [
        (
            text.replace("placement = \"entire\"", "placement = \"diagonal\""),
            "unknown placement `diagonal`",
        ),
        (
            text.replace("tile = 64", "tile = 64\nk = 0.5"),
            "`k` does not apply",
        ),
        (
            text.replace("target = \"checker.png\"\n", ""),
            "needs `target`",
        ),
        (
            text.replace("target = \"checker.png\"", "target = \"nowhere.png\""),
            "nowhere.png",
        ),
        (
            text.replace("method = \"tile-blend\"", "method = \"wang\""),
            "unknown synthesis method `wang`",
        ),
    ];
    for (bad, what) in cases {
        std::fs::write(&scene, bad).unwrap();
        let (code, _, err) = run_weft(&["render", scene.to_str().unwrap(), "-o", "/tmp/never.exr"]);
        assert_eq!(code, 2, "{what}: {err}");
        assert!(
            err.contains(what) && err.lines().count() == 1,
            "{what}: {err}"
        );
    }
}

#[test]
fn bad_graphcut_and_transfer_arguments() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.png");
    let ex = texture("bricks_color.png");
    let (e, o) = (ex.to_str().unwrap(), out.to_str().unwrap());
    let cases: [(&[&str], &str); 5] = [
        (
            &[
                "graphcut",
                e,
                "-o",
                o,
                "--size",
                "64x64",
                "--placement",
                "entire",
                "--patch",
                "8",
            ],
            "drop --patch",
        ),
        (
            &[
                "graphcut",
                e,
                "-o",
                o,
                "--size",
                "64x64",
                "--placement",
                "nope",
            ],
            "nope",
        ),
        (
            &[
                "graphcut",
                e,
                "-o",
                o,
                "--size",
                "100x100",
                "--tileable",
                "--placement",
                "entire",
            ],
            "larger than the 160x160 patch",
        ),
        (
            &[
                "transfer",
                e,
                "-o",
                o,
                "--size",
                "64x64",
                "--target",
                "/nonexistent.png",
            ],
            "nonexistent.png",
        ),
        (
            &[
                "transfer", e, "-o", o, "--size", "64x64", "--target", e, "--alpha", "2",
            ],
            "alpha 2",
        ),
    ];
    for (args, what) in cases {
        let (code, err) = synth(args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
        assert!(!out.exists(), "a failed run wrote its output");
    }
}
