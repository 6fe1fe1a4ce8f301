//! BTF synthesis end to end: a window of the captured pebble tile (a window is not periodic, as
//! real samples are not) synthesized larger in the plane — its measures against a random
//! tiling and the sample tiled edge to edge, its far-field appearance rendered against the
//! sample's, determinism, and bad input.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use weft_render::btf::{self, synthesis};

const PEBBLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf/pebbles_btf.exr");
const SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf");

/// The 48 × 48 window of the 64² pebble capture at (7, 11), written into `dir`.
fn sample(dir: &Path) -> PathBuf {
    let full = btf::file::read_any(Path::new(PEBBLES)).unwrap();
    let crop = synthesis::crop(&full, 7, 11, 48, 48).unwrap();
    let path = dir.join("sample.exr");
    btf::file::write(&crop, &path).unwrap();
    path
}

fn synth(sample: &Path, out: &Path, extra: &[&str]) -> String {
    let mut args = vec!["btf", "synth", s(sample), "-o", s(out), "--size", "96x96"];
    args.extend_from_slice(extra);
    let (code, stdout, err) = run_weft(&args);
    assert_eq!(code, 0, "{err}");
    stdout
}

fn measures(report: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(report.join("report.json")).unwrap();
    serde_json::from_str::<serde_json::Value>(&text).unwrap()["measures"].clone()
}

/// Quilting and graphcut on the geometry maps: more coherent than blocks laid at random,
/// seams less visible than the sample tiled edge to edge, the tile mean at every dome pair
/// within 2% of the sample's; the result is a BTF every tool reads.
#[test]
fn plane_synthesis_beats_tiling_and_keeps_the_tile_means() {
    let d = tempfile::tempdir().unwrap();
    let sample = sample(d.path());
    for method in ["quilt", "graphcut"] {
        let out = d.path().join(format!("{method}.exr"));
        let report = d.path().join(method);
        synth(
            &sample,
            &out,
            &["--method", method, "--report", s(&report), "--seed", "3"],
        );
        let m = measures(&report);
        let f = |k: &str| m[k].as_f64().unwrap();
        eprintln!("{method}: {m}");
        assert!(
            f("coherence") < 0.8 * f("random_coherence"),
            "{method}: coherence {} vs random tiling {}",
            f("coherence"),
            f("random_coherence")
        );
        assert!(
            f("seam_energy") < f("tiled_seam_energy"),
            "{method}: seam energy {} vs the sample tiled {}",
            f("seam_energy"),
            f("tiled_seam_energy")
        );
        assert!(f("worst_mean_error") < 0.02, "{method}: {m}");
        assert!(report.join("report.html").exists() && report.join("result.png").exists());
        let b = btf::file::read_any(&out).unwrap();
        assert_eq!((b.width, b.height, b.pairs()), (96, 96, 41 * 41));
        let (code, info, err) = run_weft(&["btf", "info", s(&out)]);
        assert_eq!(code, 0, "{err}");
        assert!(info.contains("96"), "{info}");
    }
    // Without mean matching the copies' bias shows (and is reported, not hidden).
    let out = d.path().join("raw.exr");
    let report = d.path().join("raw");
    synth(
        &sample,
        &out,
        &["--no-mean-match", "--report", s(&report), "--seed", "3"],
    );
    let m = measures(&report);
    let raw = m["worst_mean_error"].as_f64().unwrap();
    assert!(
        (raw - m["copied_worst_mean_error"].as_f64().unwrap()).abs() < 1e-9 && raw > 0.02,
        "{m}"
    );
}

/// The sample and the synthesized BTF, each on a plane seen from far away (ten sample periods
/// across 32 pixels), agree in their image means within 2%.
#[test]
fn synthesized_plane_from_afar_looks_like_the_sample() {
    let d = tempfile::tempdir().unwrap();
    let sample = sample(d.path());
    let out = d.path().join("big.exr");
    synth(&sample, &out, &["--method", "graphcut", "-q"]);
    let dir = |t: f64, p: f64| {
        let (t, p) = (f64::to_radians(t), f64::to_radians(p));
        [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
    };
    for (view, light) in [((0.0, 0.0), (30.0, 45.0)), ((50.0, 0.0), (40.0, 160.0))] {
        let (v, l) = (dir(view.0, view.1), dir(light.0, light.1));
        let dist = 1000.0;
        let fov = 2.0 * (10.0 * v[2] / (2.0 * dist)).atan().to_degrees();
        let mut means = Vec::new();
        // The sample's period is one unit of the tiled floor's uv; the result's twice that.
        for (btf, scale) in [(&sample, 1.0), (&out, 0.5)] {
            let scene = d.path().join("s.toml");
            std::fs::write(
                &scene,
                format!(
                    "[film]\nwidth = 32\nheight = 32\nspp = 64\npixel_filter = \"box\"\n\
                     [camera]\neye = [{}, 32.0, {}]\ntarget = [32.0, 32.0, 0.0]\nup = [0.0, 1.0, 0.0]\nfov = {fov}\n\
                     [integrator]\ntype = \"path\"\nmax_depth = 2\n\
                     [[lights]]\ntype = \"directional\"\ndirection = [{}, {}, {}]\nirradiance = [1.0, 1.0, 1.0]\n\
                     [materials.b]\ntype = \"btf\"\npath = \"{}\"\nfilter = \"ewa\"\nuv_scale = {scale}\n\
                     [[shapes]]\ntype = \"obj\"\npath = \"{SCENES}/tiled_floor.obj\"\nmaterial = \"b\"\n",
                    32.0 + v[0] * dist,
                    v[2] * dist,
                    -l[0],
                    -l[1],
                    -l[2],
                    s(btf)
                ),
            )
            .unwrap();
            let img = d.path().join("s.exr");
            let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&img), "-q"]);
            assert_eq!(code, 0, "{err}");
            let (w, h, px) = weft_render::io::read_rgb_exr(&img).unwrap();
            means.push(px.iter().map(|&v| v as f64).sum::<f64>() / (w * h) as f64);
        }
        let rel = means[1] / means[0] - 1.0;
        eprintln!(
            "view {view:?}, light {light:?}: synthesized / sample − 1 = {:+.3}%",
            100.0 * rel
        );
        assert!(
            rel.abs() < 0.02,
            "view {view:?}, light {light:?}: {means:?}"
        );
    }
}

/// The same seed gives the same bytes on one thread and on two; another seed does not.
#[test]
fn btf_synthesis_is_bit_identical_across_thread_counts() {
    let d = tempfile::tempdir().unwrap();
    let sample = sample(d.path());
    for method in ["quilt", "graphcut"] {
        let mut runs = Vec::new();
        for (threads, seed) in [("1", "5"), ("2", "5"), ("2", "6")] {
            let out = d.path().join(format!("{method}{threads}{seed}.exr"));
            synth(
                &sample,
                &out,
                &[
                    "--method",
                    method,
                    "--threads",
                    threads,
                    "--seed",
                    seed,
                    "-q",
                ],
            );
            runs.push(std::fs::read(&out).unwrap());
        }
        assert!(
            runs[0] == runs[1],
            "{method}: thread count changed the output"
        );
        assert!(runs[1] != runs[2], "{method}: the seed changed nothing");
    }
}

/// Bad samples, sizes and flags: one line naming the problem, exit 2, outputs untouched.
#[test]
fn bad_btf_synthesis_input_is_one_line_and_exit_2() {
    let (d, out) = out_dir("exr");
    let sample = sample(d.path());
    let missing = d.path().join("missing.exr");
    let e = expect_one_line_failure(
        &["btf", "synth", s(&missing), "-o", s(&out), "--size", "8x8"],
        &out,
    );
    assert!(e.contains("missing.exr"), "{e}");
    let e = expect_one_line_failure(
        &["btf", "synth", s(&sample), "-o", s(&out), "--size", "0x8"],
        &out,
    );
    assert!(e.contains("size"), "{e}");
    let e = expect_one_line_failure(
        &[
            "btf",
            "synth",
            s(&sample),
            "-o",
            s(&out),
            "--size",
            "64x64",
            "--k",
            "2",
        ],
        &out,
    );
    assert!(e.contains("--k") && e.contains("quilt"), "{e}");
    let e = expect_one_line_failure(
        &[
            "btf",
            "synth",
            s(&sample),
            "-o",
            s(&out),
            "--size",
            "64x64",
            "--patch",
            "400",
        ],
        &out,
    );
    assert!(e.contains("patch"), "{e}");
    // An uncompressed BTF cannot be matched on its maps.
    let full = d.path().join("full.exr");
    let b = btf::file::read_any(&sample).unwrap();
    let mut raw = synthesis::crop(&b, 0, 0, 4, 4).unwrap();
    raw.data = btf::BtfData::Full(raw.matrix());
    raw.error = None;
    btf::file::write(&raw, &full).unwrap();
    let e = expect_one_line_failure(
        &["btf", "synth", s(&full), "-o", s(&out), "--size", "8x8"],
        &out,
    );
    assert!(e.contains("full.exr") && e.contains("compress"), "{e}");
}
