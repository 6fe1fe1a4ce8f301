//! Renders split over processes (`weft render --tile I/N`, `--crop`) and put back together
//! (`weft merge`): the merged file is byte-identical to the single render, AOVs and variance
//! layers included, whatever the split; parts that do not fit together are refused with one
//! line and exit code 2.

mod common;

use common::run_weft;
use std::path::{Path, PathBuf};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn scene() -> String {
    Path::new(ROOT)
        .join("scenes/default.toml")
        .to_string_lossy()
        .into_owned()
}

/// `weft render` of the default scene, small and quick, with `extra` arguments, to `out`.
fn render(out: &Path, extra: &[&str]) -> (i32, String) {
    let scene = scene();
    let size = if extra.contains(&"--size") {
        &[][..]
    } else {
        &["--size", "61x37"][..]
    };
    let mut args = vec!["render", scene.as_str(), "-o", out.to_str().unwrap()];
    args.extend_from_slice(size);
    args.extend_from_slice(&["--spp", "8", "--aov", "albedo,depth,variance", "-q"]);
    args.extend_from_slice(extra);
    let (code, _, err) = run_weft(&args);
    (code, err)
}

fn merge(parts: &[PathBuf], out: &Path) -> (i32, String) {
    let mut args = vec!["merge".to_owned()];
    args.extend(parts.iter().map(|p| p.to_string_lossy().into_owned()));
    args.extend(["-o".into(), out.to_string_lossy().into_owned(), "-q".into()]);
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (code, _, err) = run_weft(&args);
    (code, err)
}

#[test]
fn tiles_merge_into_the_single_render_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let whole = dir.path().join("whole.exr");
    assert_eq!(render(&whole, &[]).0, 0);
    let whole = std::fs::read(&whole).unwrap();
    // 37 rows in 5 parts (8, 8, 7, 7, 7 rows), each its own process, merged out of order.
    let parts: Vec<PathBuf> = (0..5)
        .rev()
        .map(|i| {
            let p = dir.path().join(format!("part{i}.exr"));
            let threads = if i % 2 == 0 { "1" } else { "2" };
            let (code, err) = render(&p, &["--tile", &format!("{i}/5"), "--threads", threads]);
            assert_eq!(code, 0, "{err}");
            p
        })
        .collect();
    let merged = dir.path().join("merged.exr");
    let (code, err) = merge(&parts, &merged);
    assert_eq!(code, 0, "{err}");
    assert!(
        std::fs::read(&merged).unwrap() == whole,
        "the merged tiles differ from the single render"
    );
    // A crop holds exactly the single render's pixels there, and crops merge too.
    let crops = ["0,0,20,37", "20,0,61,10", "20,10,40,37", "40,10,61,37"];
    let parts: Vec<PathBuf> = crops
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let p = dir.path().join(format!("crop{k}.exr"));
            let (code, err) = render(&p, &["--crop", c]);
            assert_eq!(code, 0, "{err}");
            p
        })
        .collect();
    let (w, h, rgb) = weft_render::io::read_rgb_exr(&parts[2]).unwrap();
    let (fw, _, full) = weft_render::io::read_rgb_exr(&dir.path().join("merged.exr")).unwrap();
    assert_eq!((w, h), (20, 27));
    for y in 0..h {
        for x in 0..w {
            let (a, b) = ((y * w + x) * 3, ((y + 10) * fw + x + 20) * 3);
            assert_eq!(rgb[a..a + 3], full[b..b + 3], "crop pixel ({x}, {y})");
        }
    }
    let merged = dir.path().join("merged_crops.exr");
    let (code, err) = merge(&parts, &merged);
    assert_eq!(code, 0, "{err}");
    assert!(std::fs::read(&merged).unwrap() == whole);
}

#[test]
fn parts_that_do_not_fit_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let part = |name: &str, extra: &[&str]| {
        let p = dir.path().join(name);
        let (code, err) = render(&p, extra);
        assert_eq!(code, 0, "{err}");
        p
    };
    let a = part("a.exr", &["--tile", "0/2"]);
    let b = part("b.exr", &["--tile", "1/2"]);
    let b_seed = part("b_seed.exr", &["--tile", "1/2", "--seed", "9"]);
    let b_big = part("b_big.exr", &["--tile", "1/2", "--size", "61x38"]);
    let out = dir.path().join("out.exr");
    std::fs::write(&out, b"keep me").unwrap();
    let cases: [(&[PathBuf], &str); 4] = [
        (std::slice::from_ref(&a), "uncovered"),
        (&[a.clone(), b.clone(), a.clone()], "is also in"),
        (&[a.clone(), b_seed], "other settings"),
        (&[a.clone(), b_big], "image"),
    ];
    for (parts, what) in cases {
        let (code, err) = merge(parts, &out);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains(what) && err.trim().lines().count() == 1,
            "{err}"
        );
    }
    assert_eq!(std::fs::read(&out).unwrap(), b"keep me");
    // Bad splits and outputs, before any rendering.
    for (extra, what) in [
        (&["--tile", "2/2"][..], "does not exist"),
        (&["--tile", "0/40"][..], "only 37 rows"),
        (&["--crop", "0,0,62,10"][..], "not a non-empty rectangle"),
        (&["--crop", "5,5,5,9"][..], "not a non-empty rectangle"),
    ] {
        let (code, err) = render(&dir.path().join("x.exr"), extra);
        assert_eq!(code, 2, "{extra:?}: {err}");
        assert!(err.contains(what), "{extra:?}: {err}");
    }
    let scene = scene();
    let png = dir.path().join("x.png");
    let (code, _, err) = run_weft(&[
        "render",
        &scene,
        "-o",
        png.to_str().unwrap(),
        "--tile",
        "0/2",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("written as .exr"), "{err}");
}

/// `weft filters --shard I/N` renders bands of every image; `--merge` scores them into the
/// report an unsplit evaluation writes: the same images byte for byte, the same metrics and
/// texel counts, whatever order the shards come in. A missing or repeated shard is refused.
#[test]
fn filter_evaluation_shards_merge_into_the_unsplit_report() {
    let dir = tempfile::tempdir().unwrap();
    let scene = Path::new(ROOT).join("scenes/filters/grazing.toml");
    let scene = scene.to_str().unwrap();
    // The ground truth at the scene's own 16 spp makes bilinear under sobol identical to it
    // (infinite PSNR), which the report's plots must survive.
    let common = [
        "--filters",
        "bilinear,ewa",
        "--gt-spp",
        "16",
        "--frames",
        "2",
    ];
    let evaluate = |out: &Path, extra: &[&str]| {
        let mut args = vec!["filters", scene, "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let (code, _, err) = run_weft(&args);
        (code, err)
    };
    let whole = dir.path().join("whole");
    let mut extra = common.to_vec();
    extra.extend(["--threads", "2"]);
    let (code, err) = evaluate(&whole, &extra);
    assert_eq!(code, 0, "{err}");
    let shards: Vec<PathBuf> = (0..3).map(|i| dir.path().join(format!("s{i}"))).collect();
    for (i, s) in shards.iter().enumerate() {
        let tile = format!("{i}/3");
        let mut extra = common.to_vec();
        extra.extend(["--shard", tile.as_str(), "--threads", "1"]);
        let (code, err) = evaluate(s, &extra);
        assert_eq!(code, 0, "shard {i}: {err}");
        assert!(s.join("shard.json").exists() && s.join("ewa_sobol_f1.exr").exists());
        assert!(!s.join("report.json").exists(), "a shard scores nothing");
    }
    let merged = dir.path().join("merged");
    let reversed: Vec<&str> = shards.iter().rev().map(|p| p.to_str().unwrap()).collect();
    let mut args = vec!["--merge"];
    args.extend(&reversed);
    let (code, err) = evaluate(&merged, &args);
    assert_eq!(code, 0, "{err}");
    for f in [
        "ground_truth.exr",
        "ground_truth_f1.exr",
        "ewa_center.exr",
        "ewa_sobol.exr",
        "bilinear_center.png",
        "ewa_sobol_flip.png",
    ] {
        let a = std::fs::read(whole.join(f)).unwrap();
        let b = std::fs::read(merged.join(f)).unwrap_or_else(|e| panic!("{f}: {e}"));
        assert!(a == b, "{f} differs from the unsplit evaluation's");
    }
    let json = |d: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(d.join("report.json")).unwrap()).unwrap()
    };
    let (a, b) = (json(&whole), json(&merged));
    let ra = a["results"].as_array().unwrap();
    let rb = b["results"].as_array().unwrap();
    assert_eq!(ra.len(), 4);
    for (x, y) in ra.iter().zip(rb) {
        for key in [
            "filter",
            "sampler",
            "rmse",
            "psnr",
            "ssim",
            "flip_mean",
            "flip_p95",
            "texels_per_lookup",
            "max_texels",
            "lookups",
            "flicker_per_frame",
        ] {
            assert_eq!(x[key], y[key], "{key} of {}", x["filter"]);
        }
        assert!(y["render_s"].as_f64().unwrap() > 0.0);
    }
    assert!(merged.join("report.html").exists());
    // Two shards only, or one of them twice: refused in one line, exit 2.
    for given in [&[0usize, 1][..], &[0, 1, 1]] {
        let out = dir.path().join("bad");
        let mut args = vec!["--merge"];
        args.extend(given.iter().map(|&i| shards[i].to_str().unwrap()));
        let (code, err) = evaluate(&out, &args);
        assert_eq!(code, 2, "{given:?}: {err}");
        assert!(
            err.trim().lines().count() == 1 && (err.contains("missing") || err.contains("again")),
            "{given:?}: {err}"
        );
    }
}
