//! Inverse texture synthesis from the command line: on an input of three textures side by side
//! the compaction is more complete than a centre crop of its size; `--report` writes the
//! energy-versus-size curve; control channels compact with the texture and steer `optimize`.

mod common;

use common::{random_tiling, run_weft};
use std::path::Path;
use weft_synth::{metrics, Image};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Three textures side by side (480 × 160): the colour bricks, the pebbles and a 160² crop of
/// scikit-image's grey brick wall; and a control map marking the bricks (0) and the rest (1).
fn two_textures(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf) {
    let tex = Path::new(ROOT).join("scenes/textures");
    let a = Image::load(&tex.join("bricks_color.png")).unwrap();
    let b = Image::load(&tex.join("pebbles_color.png")).unwrap();
    let g = Image::load(&tex.join("brick.png")).unwrap();
    let mut both = Image::new(480, 160, 3);
    let mut control = Image::new(480, 160, 1);
    for y in 0..160 {
        for x in 0..480 {
            let px: Vec<f32> = match x / 160 {
                0 => a.pixel(x, y).to_vec(),
                1 => b.pixel(x - 160, y).to_vec(),
                _ => vec![g.pixel(x - 320, y)[0]; 3],
            };
            both.pixel_mut(x, y).copy_from_slice(&px);
            control.pixel_mut(x, y)[0] = if x < 160 { 0.0 } else { 1.0 };
        }
    }
    let (p, c) = (dir.join("both.png"), dir.join("control.png"));
    both.save(&p, false).unwrap();
    control.save(&c, false).unwrap();
    (p, c)
}

/// Recorded: the compaction's completeness p99 is at most this fraction of a centre crop's
/// (measured 0.122 against 0.181, 0.67; the crop sees only the pebbles).
const COMPLETENESS_RATIO: f64 = 0.85;

#[test]
fn a_compaction_is_more_complete_than_a_crop() {
    let dir = tempfile::tempdir().unwrap();
    let (input, _) = two_textures(dir.path());
    let out = dir.path().join("z.png");
    let report = dir.path().join("report");
    let (code, _, err) = run_weft(&[
        "synth",
        "inverse",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "96x96",
        "--report",
        report.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let x = Image::load(&input).unwrap();
    let z = Image::load(&out).unwrap();
    let mut crop = Image::new(96, 96, 3);
    for y in 0..96 {
        for i in 0..96 {
            crop.pixel_mut(i, y)
                .copy_from_slice(x.pixel(240 - 48 + i, 80 - 48 + y));
        }
    }
    let (mz, mc) = (
        metrics::evaluate(&x, &z, None),
        metrics::evaluate(&x, &crop, None),
    );
    assert!(
        mz.completeness.p99 <= COMPLETENESS_RATIO * mc.completeness.p99,
        "compaction {} vs crop {}",
        mz.completeness.p99,
        mc.completeness.p99
    );
    // Its own coherence beats random non-overlapping 32-pixel tiling of the input (recorded:
    // at most 0.8 of it).
    let (random, _) = random_tiling(&x, 96, 96, 32, 5);
    let mr = metrics::evaluate(&x, &random, None);
    assert!(
        mz.coherence.p99 <= 0.8 * mr.coherence.p99,
        "coherence p99: compaction {} vs random tiling {}",
        mz.coherence.p99,
        mr.coherence.p99
    );
    // The report: four sizes, the inverse energy falling as the compaction grows.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("report.json")).unwrap())
            .unwrap();
    let pts = json.as_array().unwrap();
    assert_eq!(pts.len(), 4);
    let inv: Vec<f64> = pts.iter().map(|p| p["inverse"].as_f64().unwrap()).collect();
    assert!(inv[3] < inv[0], "inverse energy against size {inv:?}");
    for f in ["energy.svg", "report.html", "compaction_24x24.png"] {
        assert!(report.join(f).exists(), "{f}");
    }
}

#[test]
fn control_channels_compact_and_steer_optimize() {
    let dir = tempfile::tempdir().unwrap();
    let (input, control) = two_textures(dir.path());
    let z = dir.path().join("z.png");
    let stack = format!("{},{}", input.display(), control.display());
    let (code, _, err) = run_weft(&[
        "synth",
        "inverse",
        &stack,
        "-o",
        z.to_str().unwrap(),
        "--size",
        "64x64",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let zc = dir.path().join("z_1.png");
    assert!(zc.exists(), "the compacted control map");
    // A new control map: pebbles on top, bricks below.
    let mut user = Image::new(96, 96, 1);
    for y in 0..96 {
        for x in 0..96 {
            user.pixel_mut(x, y)[0] = if y < 48 { 1.0 } else { 0.0 };
        }
    }
    let user_path = dir.path().join("user.png");
    user.save(&user_path, false).unwrap();
    let out = dir.path().join("o.png");
    let zstack = format!("{},{}", z.display(), zc.display());
    let (code, _, err) = run_weft(&[
        "synth",
        "optimize",
        &zstack,
        "-o",
        out.to_str().unwrap(),
        "--size",
        "96x96",
        "--control",
        user_path.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    // The bricks are red (R well above B); the pebbles are not: the bottom must be redder.
    let o = Image::load(&out).unwrap();
    let redness = |y0: usize, y1: usize| {
        (y0..y1)
            .flat_map(|y| (0..96).map(move |x| (x, y)))
            .map(|(x, y)| o.pixel(x, y)[0] - o.pixel(x, y)[2])
            .sum::<f32>()
            / (96 * (y1 - y0)) as f32
    };
    let (top, bottom) = (redness(4, 40), redness(56, 92));
    assert!(bottom > top + 0.1, "redness top {top} bottom {bottom}");
}

#[test]
fn inverse_is_byte_identical_across_threads_and_refuses_bad_sizes() {
    let dir = tempfile::tempdir().unwrap();
    let (input, _) = two_textures(dir.path());
    let i = input.to_str().unwrap();
    let outs: Vec<Vec<u8>> = ["1", "2"]
        .iter()
        .map(|t| {
            let o = dir.path().join(format!("z{t}.png"));
            let (code, _, err) = run_weft(&[
                "synth",
                "inverse",
                i,
                "-o",
                o.to_str().unwrap(),
                "--size",
                "48x48",
                "--levels",
                "2",
                "--threads",
                t,
                "-q",
            ]);
            assert_eq!(code, 0, "{err}");
            std::fs::read(o).unwrap()
        })
        .collect();
    assert!(outs[0] == outs[1], "inverse differs across threads");
    let o = dir.path().join("big.png");
    for (size, what) in [("512x64", "must not be larger"), ("8x8", "too small")] {
        let (code, _, err) = run_weft(&[
            "synth",
            "inverse",
            i,
            "-o",
            o.to_str().unwrap(),
            "--size",
            size,
            "-q",
        ]);
        assert_eq!(code, 2, "{size}: {err}");
        assert!(err.contains(what) && !o.exists(), "{size}: {err}");
    }
}

#[test]
fn a_stationary_compaction_is_never_worse_than_the_best_crop() {
    // fBm noise: stationary, no structure to gather; a random start used to average it flat.
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("noise.png");
    let (code, _, err) = run_weft(&[
        "procedural",
        "fbm",
        "-o",
        input.to_str().unwrap(),
        "--size",
        "160x160",
        "--seed",
        "4",
    ]);
    assert_eq!(code, 0, "{err}");
    let out = dir.path().join("z.png");
    let (code, _, err) = run_weft(&[
        "synth",
        "inverse",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--size",
        "48x48",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let x = Image::load(&input).unwrap();
    let z = Image::load(&out).unwrap();
    let phi = |img: &Image| {
        let (f, i) = weft_synth::inverse::energies(&x, img, false);
        i + f
    };
    // Every crop of the grid the compaction starts from (and a few more) scores no better
    // (8-bit rounding of the saved file allowed for).
    let pz = phi(&z);
    for (x0, y0) in [(0, 0), (112, 0), (0, 112), (112, 112), (37, 37), (56, 80)] {
        let c = x.crop(x0, y0, 48, 48);
        let pc = phi(&c);
        assert!(
            pz <= pc * 1.02 + 1e-6,
            "compaction Φ {pz} vs crop at ({x0}, {y0}) {pc}"
        );
    }
    // Not a flat blob: it keeps the input's contrast.
    let sd = |img: &Image| {
        let p = img.plane(0);
        let m = p.iter().sum::<f32>() / p.len() as f32;
        (p.iter().map(|v| (v - m).powi(2)).sum::<f32>() / p.len() as f32).sqrt()
    };
    assert!(
        sd(&z) > 0.7 * sd(&x),
        "contrast {} vs the input's {}",
        sd(&z),
        sd(&x)
    );
}
