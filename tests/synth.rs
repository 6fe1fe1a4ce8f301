//! weft-synth from the command line: image quilting is deterministic across thread counts,
//! beats random patch tiling on the metrics that see seams and broken structure, tiles
//! without a seam with `--tileable`, keeps the maps of a stack aligned, and refuses bad input.

mod common;

use common::{random_tiling, render_bytes, run_weft};
use std::path::{Path, PathBuf};
use weft_synth::{metrics, Image};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Recorded margins: quilting's p99 coherence is at most this fraction of random tiling's on
/// the brick exemplar, its block-boundary seam energy at most this fraction.
const COHERENCE_P99_RATIO: f64 = 0.8;
const SEAM_RATIO: f64 = 0.8;
/// A tileable output's wrap coherence ratio is within this of 1.
const WRAP_MARGIN: f64 = 0.5;

fn exemplar() -> PathBuf {
    Path::new(ROOT).join("scenes/textures/bricks_color.png")
}

/// Random non-overlapping `b`-pixel blocks of the exemplar: the baseline every method must beat.
fn quilt(out: &Path, extra: &[&str]) -> (i32, String) {
    let ex = exemplar();
    let mut args = vec![
        "synth",
        "quilt",
        ex.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "192x192",
        "--patch",
        "32",
        "--seed",
        "5",
        "-q",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = run_weft(&args);
    (code, err)
}

#[test]
fn deterministic_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let a = dir.path().join("a.png");
    let b = dir.path().join("b.png");
    assert_eq!(quilt(&a, &["--threads", "1"]).0, 0);
    assert_eq!(quilt(&b, &["--threads", "2"]).0, 0);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn quilting_beats_random_tiling() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("q.png");
    let (code, err) = quilt(&out, &[]);
    assert_eq!(code, 0, "{err}");
    let ex = Image::load(&exemplar()).unwrap();
    let q = Image::load(&out).unwrap();
    // Quilting's blocks start every patch − overlap = 27 pixels; the baseline's every 32.
    let mq = metrics::evaluate(&ex, &q, Some(27));
    let r = random_tiling(&ex, 192, 192, 32, 9).0;
    let mr = metrics::evaluate(&ex, &r, Some(32));
    assert!(
        mq.coherence.p99 <= COHERENCE_P99_RATIO * mr.coherence.p99,
        "coherence p99: quilt {} vs random {}",
        mq.coherence.p99,
        mr.coherence.p99
    );
    let (sq, sr) = (mq.seam_energy.unwrap(), mr.seam_energy.unwrap());
    assert!(
        sq <= SEAM_RATIO * sr,
        "seam energy: quilt {sq} vs random {sr}"
    );
}

#[test]
fn tileable_output_wraps_without_a_seam() {
    let dir = tempfile::tempdir().unwrap();
    let plain = dir.path().join("p.png");
    let tiled = dir.path().join("t.png");
    assert_eq!(quilt(&plain, &[]).0, 0);
    assert_eq!(quilt(&tiled, &["--tileable"]).0, 0);
    let ex = Image::load(&exemplar()).unwrap();
    let mp = metrics::evaluate(&ex, &Image::load(&plain).unwrap(), None);
    let mt = metrics::evaluate(&ex, &Image::load(&tiled).unwrap(), None);
    // The wrap of a tileable quilt is as coherent as its interior (within the recorded
    // margin); a plain quilt's wrap is a seam.
    assert!(
        (mt.wrap_coherence_ratio - 1.0).abs() <= WRAP_MARGIN,
        "tileable wrap coherence ratio {}",
        mt.wrap_coherence_ratio
    );
    assert!(
        mp.wrap_coherence_ratio > 1.0 + 2.0 * WRAP_MARGIN,
        "plain {} tileable {}",
        mp.wrap_coherence_ratio,
        mt.wrap_coherence_ratio
    );
}

#[test]
fn stacked_maps_stay_aligned() {
    // A second map that is a function of the first (its inverse) must still be after synthesis.
    let dir = tempfile::tempdir().unwrap();
    let ex = Image::load(&exemplar()).unwrap();
    let mut inv = ex.clone();
    for v in &mut inv.data {
        *v = 1.0 - *v;
    }
    let inv_path = dir.path().join("inv.png");
    inv.save(&inv_path, true).unwrap();
    let out = dir.path().join("s.png");
    let stack = format!("{},{}", exemplar().display(), inv_path.display());
    let (code, _, err) = run_weft(&[
        "synth",
        "quilt",
        &stack,
        "-o",
        out.to_str().unwrap(),
        "--size",
        "128x128",
        "--patch",
        "24",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let a = Image::load(&out).unwrap();
    let b = Image::load(&dir.path().join("s_1.png")).unwrap();
    let worst = a
        .data
        .iter()
        .zip(&b.data)
        .map(|(x, y)| (x + y - 1.0).abs())
        .fold(0.0, f32::max);
    assert!(worst <= 1.0 / 255.0 + 1e-6, "maps drifted apart: {worst}");
}

#[test]
fn bad_input_gets_one_line_and_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o.png");
    let o = out.to_str().unwrap();
    let corrupt = dir.path().join("corrupt.png");
    std::fs::write(&corrupt, b"not a png").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                "synth".into(),
                "quilt".into(),
                "/nonexistent.png".into(),
                "-o".into(),
                o.into(),
                "--size".into(),
                "64x64".into(),
            ],
            "nonexistent.png",
        ),
        (
            vec![
                "synth".into(),
                "quilt".into(),
                corrupt.display().to_string(),
                "-o".into(),
                o.into(),
                "--size".into(),
                "64x64".into(),
            ],
            "corrupt.png",
        ),
        (
            vec![
                "synth".into(),
                "quilt".into(),
                exemplar().display().to_string(),
                "-o".into(),
                o.into(),
                "--size".into(),
                "64x64".into(),
                "--patch".into(),
                "4096".into(),
            ],
            "patch 4096",
        ),
        (
            vec![
                "synth".into(),
                "quilt".into(),
                exemplar().display().to_string(),
                "-o".into(),
                o.into(),
                "--size".into(),
                "0x64".into(),
            ],
            "size",
        ),
    ];
    for (args, what) in cases {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, _, err) = run_weft(&a);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(err.contains(what), "{args:?}: {err}");
        assert_eq!(
            err.lines().filter(|l| l.starts_with("error")).count(),
            1,
            "{args:?}: {err}"
        );
        assert!(!out.exists(), "a failed run wrote its output");
    }
}

#[test]
fn procedural_kinds_from_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    for kind in weft_synth::procedural::Kind::NAMES {
        let a = dir.path().join(format!("{kind}_a.png"));
        let b = dir.path().join(format!("{kind}_b.exr"));
        let (code, _, err) = run_weft(&[
            "procedural",
            kind,
            "-o",
            a.to_str().unwrap(),
            "--size",
            "64x48",
            "--seed",
            "4",
            "--tileable",
        ]);
        assert_eq!(code, 0, "{kind}: {err}");
        let (code, _, err) = run_weft(&[
            "procedural",
            kind,
            "-o",
            b.to_str().unwrap(),
            "--size",
            "64x48",
            "--seed",
            "4",
            "--tileable",
        ]);
        assert_eq!(code, 0, "{kind}: {err}");
        // EXR holds RGB: a one-channel image is written as grey.
        let (pa, pb) = (
            Image::load(&a).unwrap(),
            Image::load(&b).unwrap().channels_range(0, 1),
        );
        assert_eq!((pa.width, pa.height, pa.channels), (64, 48, 1));
        // The PNG is the EXR quantised to 8 bits: the same texture, deterministically.
        let worst = pa
            .data
            .iter()
            .zip(&pb.data)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f32::max);
        assert!(worst <= 0.5 / 255.0 + 1e-6, "{kind}: {worst}");
    }
    let o = dir.path().join("bad.png");
    let (code, _, err) = run_weft(&[
        "procedural",
        "fbm",
        "-o",
        o.to_str().unwrap(),
        "--size",
        "64x64",
        "--tileable",
        "--frequency",
        "7.5",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("integer frequency") && !o.exists(), "{err}");
}

#[test]
fn synth_and_procedural_textures_in_scenes() {
    // A copy of scenes/synth.toml with its exemplar, so the cache lands in a fresh folder.
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir_all(dir.path().join("textures")).unwrap();
    std::fs::copy(exemplar(), dir.path().join("textures/bricks_color.png")).unwrap();
    let scene = dir.path().join("synth.toml");
    std::fs::copy(Path::new(ROOT).join("scenes/synth.toml"), &scene).unwrap();
    let render = |out: &str| render_bytes(&scene, &dir.path().join(out));
    let first = render("a.exr");
    let cache: Vec<_> = std::fs::read_dir(dir.path().join(".weft-cache"))
        .unwrap()
        .collect();
    assert_eq!(cache.len(), 1, "one synthesized texture cached");
    // The second load reads the cache, and renders the same image bit for bit.
    assert_eq!(render("b.exr"), first);
    // A key of another texture type is an error naming the table, line and column.
    let bad = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("pattern = \"marble\"", "pattern = \"marble\"\npatch = 3");
    std::fs::write(&scene, bad).unwrap();
    let (code, _, err) = run_weft(&["render", scene.to_str().unwrap(), "-o", "/tmp/never.exr"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("synth.toml:")
            && err.contains("`patch` does not apply")
            && err.contains("procedural"),
        "{err}"
    );
    let bad = std::fs::read_to_string(&scene)
        .unwrap()
        .replace("patch = 3\n", "")
        .replace(
            "exemplar = \"textures/bricks_color.png\"",
            "exemplar = \"textures/missing.png\"",
        );
    std::fs::write(&scene, bad).unwrap();
    let (code, _, err) = run_weft(&["render", scene.to_str().unwrap(), "-o", "/tmp/never.exr"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("missing.png") && err.lines().count() == 1,
        "{err}"
    );
}

/// Tile-blend on scikit-image's gravel (a stochastic texture, its domain) against random
/// tiling with blocks of its cell size: lower p99 coherence and seam energy by recorded
/// margins, and the exemplar's histogram kept.
const TILE_BLEND_COHERENCE_P99_RATIO: f64 = 0.95; // measured 0.93 (0.0857 vs 0.0919)
const TILE_BLEND_SEAM_RATIO: f64 = 0.5; // measured 0.31 (0.97 vs 3.11)

#[test]
fn tile_blend_beats_random_tiling_on_gravel() {
    let dir = tempfile::tempdir().unwrap();
    let ex_path = Path::new(ROOT).join("scenes/textures/gravel.png");
    let out = dir.path().join("tb.png");
    let (code, _, err) = run_weft(&[
        "synth",
        "tile-blend",
        ex_path.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "256x256",
        "--tile",
        "64",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let ex = Image::load(&ex_path).unwrap();
    let tb = Image::load(&out).unwrap();
    let mt = metrics::evaluate(&ex, &tb, Some(64));
    let mr = metrics::evaluate(&ex, &random_tiling(&ex, 256, 256, 64, 3).0, Some(64));
    assert!(
        mt.coherence.p99 <= TILE_BLEND_COHERENCE_P99_RATIO * mr.coherence.p99,
        "{} vs {}",
        mt.coherence.p99,
        mr.coherence.p99
    );
    let (st, sr) = (mt.seam_energy.unwrap(), mr.seam_energy.unwrap());
    assert!(st <= TILE_BLEND_SEAM_RATIO * sr, "seam {st} vs {sr}");
    assert!(
        mt.histogram_w1[0] < 0.01,
        "histogram W1 {}",
        mt.histogram_w1[0]
    );
}

#[test]
fn solid_textures_render_and_refuse_2d_keys_and_export() {
    let scene = Path::new(ROOT).join("scenes/solid.toml");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.exr");
    let (code, _, err) = run_weft(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--spp",
        "2",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run_weft(&[
        "export",
        "mitsuba",
        scene.to_str().unwrap(),
        dir.path().join("x").to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("solid"), "{err}");
    let bad = std::fs::read_to_string(&scene).unwrap().replace(
        "solid = true\nscale = 0.8",
        "solid = true\nscale = 0.8\nresolution = [64, 64]",
    );
    let bad_path = dir.path().join("bad.toml");
    std::fs::write(&bad_path, bad).unwrap();
    let (code, _, err) = run_weft(&[
        "render",
        bad_path.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(
        err.contains("bad.toml:") && err.contains("no resolution"),
        "{err}"
    );
}
