//! The reference suite and the power of its statistical test: `weft regress` passes on every
//! scene of `reference/references.toml`; on the textured-quad reference a render with a new
//! seed passes (null test), while a 2% brightness bias, a one-texel uv shift and
//! nearest-instead-of-bilinear lookups each fail at the suite's test spp; the smallest
//! detected brightness bias is recorded for a low-noise and a path-traced scene.

mod common;

use common::run_weft;
use std::path::{Path, PathBuf};
use weft_render::io::read_rgb_exr;
use weft_render::metrics::welch::{same_renderer_mean_z, welch, WelchResult, MEAN_Z_LIMIT};
use weft_render::regress::{self, manifest, Entry, Rendered};
use weft_render::texture::FilterKind;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// Brightness biases swept by the power test, smallest first.
const BIASES: [f32; 12] = [
    0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5,
];

/// The smallest of [`BIASES`] the test detects on `quad_direct` at its test spp (64) against
/// its 1024-spp reference. Direct light from a directional source on a flat texture leaves
/// texel-sized patches of nearly zero variance: there the floor of the test's float precision
/// (`NUMERIC_REL`, 1e-4 relative) is the only noise, and 0.05% (t ≈ 3.5) stays under Šidák's
/// threshold.
const QUAD_SMALLEST_BIAS: f32 = 0.001;

/// The same on the Cornell box (path traced, max_depth 8, 64 spp against 2048). Its emitter's
/// pixels are exact, so they too catch 0.1%; over the noisy pixels alone (relative standard
/// error above 0.1% in both), noise limits it to this: at 64 spp a pixel's standard error is
/// several percent, and a per-pixel test Šidák-corrected over 196,608 channels needs t ≈ 5.
const CORNELL_SMALLEST_BIAS: f32 = 0.001;
const CORNELL_NOISY_SMALLEST_BIAS: f32 = 0.2;

/// What `weft regress` adds for that case: the image-mean z score (per channel, with the
/// reference's per-sample variance) on the same noisy pixels detects this.
const CORNELL_NOISY_SMALLEST_BIAS_MEAN_Z: f32 = 0.01;

fn refs() -> PathBuf {
    Path::new(ROOT).join("reference")
}

fn scenes() -> PathBuf {
    Path::new(ROOT).join("scenes")
}

fn entry(name: &str) -> Entry {
    manifest::load(&refs())
        .unwrap()
        .into_iter()
        .find(|e| e.name == name)
        .unwrap_or_else(|| panic!("{name} is not in references.toml"))
}

struct Reference {
    mean: Vec<f32>,
    var: Vec<f32>,
    spp: u32,
}

fn reference(name: &str) -> Reference {
    let (img, var, json) = regress::reference_files(&refs(), name);
    Reference {
        mean: read_rgb_exr(&img).unwrap().2,
        var: read_rgb_exr(&var).unwrap().2,
        spp: regress::read_info(&json).unwrap().spp,
    }
}

fn test(r: &Rendered, spp: u32, reference: &Reference) -> WelchResult {
    welch(
        &r.mean,
        &r.var,
        spp as f64,
        &reference.mean,
        &reference.var,
        reference.spp as f64,
    )
}

fn render(scenes: &Path, e: &Entry, seed: u64) -> Rendered {
    regress::render_entry(scenes, e, e.test_spp, seed, None, None).unwrap()
}

/// A brightness bias `b`: every mean × (1 + b), its variance × (1 + b)².
fn biased(r: &Rendered, b: f32) -> Rendered {
    Rendered {
        width: r.width,
        height: r.height,
        mean: r.mean.iter().map(|v| v * (1.0 + b)).collect(),
        var: r.var.iter().map(|v| v * (1.0 + b) * (1.0 + b)).collect(),
        var_xyz: r.var_xyz.clone(),
        seconds: r.seconds,
    }
}

#[test]
fn null_test_and_brightness_bias() {
    let e = entry("quad_direct");
    let reference = reference("quad_direct");
    let new = render(&scenes(), &e, 7);
    let null = test(&new, e.test_spp, &reference);
    assert!(null.passed, "a new seed must pass: {null:?}");
    let two = test(&biased(&new, 0.02), e.test_spp, &reference);
    assert!(!two.passed, "a 2% bias must fail: {two:?}");
    // Detection power: at most the recorded smallest detected bias (a more powerful test may
    // detect a smaller one).
    let found = smallest_detected(&e, &new, &reference);
    assert!(
        found.is_some_and(|b| b <= QUAD_SMALLEST_BIAS),
        "detected {found:?}, recorded {}",
        QUAD_SMALLEST_BIAS
    );
}

/// The smallest bias of [`BIASES`] whose biased render fails, if any.
fn smallest_detected(e: &Entry, new: &Rendered, reference: &Reference) -> Option<f32> {
    BIASES
        .iter()
        .copied()
        .find(|&b| !test(&biased(new, b), e.test_spp, reference).passed)
}

#[test]
fn smallest_bias_detected_on_a_noisy_scene() {
    let e = entry("cornell");
    let reference = reference("cornell");
    let new = render(&scenes(), &e, 7);
    assert!(test(&new, e.test_spp, &reference).passed, "null test");
    // Detection power: at most the recorded smallest detected bias (a more powerful test may
    // detect a smaller one).
    let found = smallest_detected(&e, &new, &reference);
    assert!(
        found.is_some_and(|b| b <= CORNELL_SMALLEST_BIAS),
        "detected {found:?}, recorded {}",
        CORNELL_SMALLEST_BIAS
    );
    // Only the pixels whose every channel is noisy in both images.
    let noisy: Vec<usize> = (0..new.mean.len() / 3)
        .filter(|&p| {
            (0..3).all(|c| {
                let i = p * 3 + c;
                let rel = |v: f32, m: f32| v.sqrt() > 1e-3 * m.abs();
                rel(new.var[i], new.mean[i]) && rel(reference.var[i], reference.mean[i])
            })
        })
        .collect();
    assert!(
        noisy.len() > new.mean.len() / 6,
        "{} noisy pixels",
        noisy.len()
    );
    let pick = |v: &[f32]| {
        noisy
            .iter()
            .flat_map(|&p| v[p * 3..p * 3 + 3].to_vec())
            .collect::<Vec<f32>>()
    };
    let sub = Rendered {
        width: noisy.len(),
        height: 1,
        mean: pick(&new.mean),
        var: pick(&new.var),
        var_xyz: Vec::new(),
        seconds: 0.0,
    };
    let sub_ref = Reference {
        mean: pick(&reference.mean),
        var: pick(&reference.var),
        spp: reference.spp,
    };
    // Detection power: at most the recorded smallest detected bias (a more powerful test may
    // detect a smaller one).
    let found = smallest_detected(&e, &sub, &sub_ref);
    assert!(
        found.is_some_and(|b| b <= CORNELL_NOISY_SMALLEST_BIAS),
        "detected {found:?}, recorded {}",
        CORNELL_NOISY_SMALLEST_BIAS
    );
    let z = |b: f32| {
        let x = biased(&sub, b);
        same_renderer_mean_z(
            &x.mean,
            e.test_spp as f64,
            &sub_ref.mean,
            &sub_ref.var,
            sub_ref.spp as f64,
        )
    };
    assert!(z(0.0).abs() < MEAN_Z_LIMIT, "null: z = {}", z(0.0));
    let found = BIASES.iter().copied().find(|&b| z(b).abs() > MEAN_Z_LIMIT);
    assert!(
        found.is_some_and(|b| b <= CORNELL_NOISY_SMALLEST_BIAS_MEAN_Z),
        "detected {found:?}, recorded {CORNELL_NOISY_SMALLEST_BIAS_MEAN_Z}"
    );
}

#[test]
fn one_texel_uv_shift_fails() {
    // The same scene with its texture rolled by one texel in u (repeat wrap): a uv shift.
    let dir = tempfile::tempdir().unwrap();
    let img = image::open(scenes().join("uvgrid.png")).unwrap().to_rgb8();
    let (w, h) = img.dimensions();
    let rolled = image::RgbImage::from_fn(w, h, |x, y| *img.get_pixel((x + 1) % w, y));
    rolled.save(dir.path().join("uvgrid.png")).unwrap();
    std::fs::copy(
        scenes().join("quad_direct.toml"),
        dir.path().join("quad_direct.toml"),
    )
    .unwrap();
    let e = entry("quad_direct");
    let shifted = test(
        &render(dir.path(), &e, 7),
        e.test_spp,
        &reference("quad_direct"),
    );
    assert!(!shifted.passed, "a one-texel shift must fail: {shifted:?}");
}

#[test]
fn nearest_instead_of_bilinear_fails() {
    let mut e = entry("quad_direct");
    e.filter = Some(FilterKind::Point);
    let nearest = test(
        &render(&scenes(), &e, 7),
        e.test_spp,
        &reference("quad_direct"),
    );
    assert!(!nearest.passed, "nearest lookups must fail: {nearest:?}");
}

#[test]
fn every_toml_scene_has_a_reference() {
    let listed: Vec<String> = manifest::load(&refs())
        .unwrap()
        .into_iter()
        .map(|e| e.path)
        .collect();
    let mut stack = vec![scenes()];
    while let Some(d) = stack.pop() {
        for f in std::fs::read_dir(&d).unwrap() {
            let p = f.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                // BTF tile files (a [btf] table) are `weft btf capture` inputs, not scenes.
                if std::fs::read_to_string(&p).unwrap().contains("\n[btf]") {
                    continue;
                }
                let rel = p
                    .strip_prefix(scenes())
                    .unwrap()
                    .to_string_lossy()
                    .replace('\\', "/");
                assert!(
                    listed.contains(&rel),
                    "{rel} has no entry in reference/references.toml"
                );
                let (img, var, json) = regress::reference_files(&refs(), &rel.replace(".toml", ""));
                assert!(
                    img.exists() && var.exists() && json.exists(),
                    "{rel}: reference files missing"
                );
            }
        }
    }
}

#[test]
fn regress_passes_on_the_suite_and_writes_its_report() {
    let out = tempfile::tempdir().unwrap();
    let report = out.path().join("report");
    let (code, _, err) = run_weft(&[
        "regress",
        "--scenes",
        scenes().to_str().unwrap(),
        "--reference",
        refs().to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let json: String = std::fs::read_to_string(report.join("report.json")).unwrap();
    let n = manifest::load(&refs()).unwrap().len();
    // Each scene says `passed` twice (its verdict and its Welch test's), and none is false.
    assert_eq!(json.matches("\"problem\": null").count(), n, "{json}");
    assert!(!json.contains("\"passed\": false"), "{json}");
    let html = std::fs::read_to_string(report.join("report.html")).unwrap();
    assert!(html.contains(&format!("{n} of {n} scenes pass")) && html.contains("class=\"swap\""));
    assert!(
        report.join("cornell.ref.png").exists()
            && report.join("filters__grazing.diff.png").exists()
    );
}

#[test]
fn regress_fails_on_a_missing_reference_and_a_biased_scene() {
    let dir = tempfile::tempdir().unwrap();
    let (scn, refd) = (dir.path().join("scenes"), dir.path().join("reference"));
    std::fs::create_dir_all(&scn).unwrap();
    std::fs::create_dir_all(&refd).unwrap();
    for f in ["quad_direct.toml", "uvgrid.png", "point_plane.toml"] {
        std::fs::copy(scenes().join(f), scn.join(f)).unwrap();
    }
    std::fs::write(
        refd.join("references.toml"),
        "[defaults]\nspp = 256\n[[scene]]\npath = \"quad_direct.toml\"\n[[scene]]\npath = \"point_plane.toml\"\n",
    )
    .unwrap();
    let report = dir.path().join("report");
    let base: Vec<String> = [
        "regress",
        "--scenes",
        scn.to_str().unwrap(),
        "--reference",
        refd.to_str().unwrap(),
        "--report",
        report.to_str().unwrap(),
    ]
    .map(String::from)
    .to_vec();
    let run = |extra: &[&str]| {
        let mut a: Vec<&str> = base.iter().map(String::as_str).collect();
        a.extend_from_slice(extra);
        run_weft(&a)
    };
    // No references yet: a failure that says what to do.
    let (code, _, err) = run(&[]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("weft regress --update"), "{err}");
    let (code, _, err) = run(&["--update"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[]);
    assert_eq!(code, 0, "{err}");
    // Make the point light 3% brighter: that scene fails, the other still passes.
    let s = std::fs::read_to_string(scn.join("point_plane.toml")).unwrap();
    std::fs::write(
        scn.join("point_plane.toml"),
        s.replace(
            "intensity = [4.0, 3.6, 3.0]",
            "intensity = [4.12, 3.708, 3.09]",
        ),
    )
    .unwrap();
    let (code, _, err) = run(&[]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("point_plane") && err.contains("FAIL") && err.contains("1 of 2"),
        "{err}"
    );
    // A bad manifest is bad input: exit 2, one line naming the file and line.
    std::fs::write(
        refd.join("references.toml"),
        "[[scene]]\npath = \"x.toml\"\nspp = \"many\"\n",
    )
    .unwrap();
    let (code, _, err) = run(&[]);
    assert_eq!(code, 2);
    assert!(
        err.contains("references.toml:3:") && err.lines().count() == 1,
        "{err}"
    );
}

#[test]
fn a_reference_mixed_from_two_updates_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (scn, refd) = (dir.path().join("scenes"), dir.path().join("reference"));
    std::fs::create_dir_all(&scn).unwrap();
    std::fs::create_dir_all(&refd).unwrap();
    for f in ["quad_direct.toml", "uvgrid.png"] {
        std::fs::copy(scenes().join(f), scn.join(f)).unwrap();
    }
    std::fs::write(
        refd.join("references.toml"),
        "[defaults]\nspp = 64\n[[scene]]\npath = \"quad_direct.toml\"\n",
    )
    .unwrap();
    let report = dir.path().join("report");
    let run = |extra: &[&str]| {
        let mut a = vec![
            "regress",
            "--scenes",
            scn.to_str().unwrap(),
            "--reference",
            refd.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        run_weft(&a)
    };
    let (code, _, err) = run(&["--update"]);
    assert_eq!(code, 0, "{err}");
    let files: Vec<_> = std::fs::read_dir(&refd)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("quad_direct"))
        .collect();
    assert_eq!(files.len(), 4, "{files:?}");
    let old_var = std::fs::read(refd.join("quad_direct.var.exr")).unwrap();
    // A second update at another sample count, then the first update's variance put back:
    // what an update interrupted between two renames would leave.
    std::fs::write(
        refd.join("references.toml"),
        "[defaults]\nspp = 96\n[[scene]]\npath = \"quad_direct.toml\"\n",
    )
    .unwrap();
    let (code, _, err) = run(&["--update"]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(
        std::fs::read(refd.join("quad_direct.var.exr")).unwrap(),
        old_var
    );
    std::fs::write(refd.join("quad_direct.var.exr"), &old_var).unwrap();
    let (code, _, err) = run(&[]);
    assert_eq!(code, 1, "{err}");
    let json = std::fs::read_to_string(report.join("report.json")).unwrap();
    assert!(
        json.contains("does not match the hash its reference's JSON records"),
        "{json}"
    );
    // Updating again makes it whole.
    let (code, _, err) = run(&["--update"]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = run(&[]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn shards_split_a_suite_and_their_reports_merge() {
    let dir = tempfile::tempdir().unwrap();
    let (scn, refd) = (dir.path().join("scenes"), dir.path().join("reference"));
    std::fs::create_dir_all(&scn).unwrap();
    std::fs::create_dir_all(&refd).unwrap();
    for f in ["quad_direct.toml", "uvgrid.png", "point_plane.toml"] {
        std::fs::copy(scenes().join(f), scn.join(f)).unwrap();
    }
    std::fs::write(
        refd.join("references.toml"),
        "[defaults]\nspp = 64\n[[scene]]\npath = \"quad_direct.toml\"\n[[scene]]\npath = \"point_plane.toml\"\n",
    )
    .unwrap();
    let run = |report: &str, extra: &[&str]| {
        let report = dir.path().join(report);
        let mut a = vec![
            "regress",
            "--scenes",
            scn.to_str().unwrap(),
            "--reference",
            refd.to_str().unwrap(),
            "--report",
            report.to_str().unwrap(),
        ];
        a.extend_from_slice(extra);
        run_weft(&a)
    };
    assert_eq!(run("r", &["--update"]).0, 0);
    // Break the second scene, so the merged report has a pass and a failure.
    let s = std::fs::read_to_string(scn.join("point_plane.toml")).unwrap();
    std::fs::write(
        scn.join("point_plane.toml"),
        s.replace(
            "intensity = [4.0, 3.6, 3.0]",
            "intensity = [5.0, 4.5, 3.75]",
        ),
    )
    .unwrap();
    let (code, _, err) = run("s0", &["--shard", "0/2"]);
    assert_eq!(code, 0, "shard 0 holds quad_direct only: {err}");
    assert!(err.contains("1 of 1 scenes pass"), "{err}");
    let (code, _, err) = run("s1", &["--shard", "1/2"]);
    assert_eq!(code, 1, "shard 1 holds the broken point_plane: {err}");
    let (s0, s1) = (dir.path().join("s0"), dir.path().join("s1"));
    // Merged in the other order, the report still follows the manifest.
    let (code, _, err) = run(
        "m",
        &["--merge", s1.to_str().unwrap(), s0.to_str().unwrap()],
    );
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("1 of 2 scenes pass"), "{err}");
    let m = dir.path().join("m");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(m.join("report.json")).unwrap()).unwrap();
    let names: Vec<&str> = json["scenes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|o| o["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["quad_direct", "point_plane"]);
    assert!(json["scenes"][0]["passed"].as_bool().unwrap());
    assert!(!json["scenes"][1]["passed"].as_bool().unwrap());
    for f in [
        "quad_direct.new.png",
        "quad_direct.diff.png",
        "point_plane.ref.png",
    ] {
        assert!(m.join(f).exists(), "{f} not copied");
    }
    // A scene in two shards' reports, and a folder without a report, are refused.
    let (code, _, err) = run(
        "m2",
        &["--merge", s0.to_str().unwrap(), s0.to_str().unwrap()],
    );
    assert_eq!(code, 2);
    assert!(
        err.contains("is also in") && err.trim().lines().count() == 1,
        "{err}"
    );
    let (code, _, err) = run("m3", &["--merge", refd.to_str().unwrap()]);
    assert_eq!(code, 2);
    assert!(err.contains("report.json"), "{err}");
}
