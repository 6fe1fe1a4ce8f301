//! Helpers shared by the end-to-end tests: write a scene, render it through the library.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use weft_render::accel::Accel;
use weft_render::render::{render, RenderOptions, RenderOutput};
use weft_render::scene::Scene;

/// Writes `toml` as `name` in a fresh temporary directory and returns (dir, path).
pub fn scene_file(name: &str, toml: &str) -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(name);
    std::fs::write(&path, toml).unwrap();
    (dir, path)
}

/// Loads and renders a scene file with default options.
pub fn render_file(path: &Path) -> RenderOutput {
    let scene = Scene::load(path).unwrap_or_else(|e| panic!("{e}"));
    let accel = Accel::build(&scene);
    render(&scene, &accel, &RenderOptions::default())
}

/// Mean RGB over a pixel rectangle [x0, x1) × [y0, y1).
pub fn mean_rgb(out: &RenderOutput, x0: usize, x1: usize, y0: usize, y1: usize) -> [f64; 3] {
    let mut acc = [0.0f64; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            let p = out.rgb(x, y);
            for c in 0..3 {
                acc[c] += p[c] as f64;
            }
        }
    }
    let n = ((x1 - x0) * (y1 - y0)) as f64;
    acc.map(|a| a / n)
}

/// Path of the `weft` binary, built once per test run with the test's own profile.
///
/// The binary belongs to the `weft-cli` package, so Cargo does not build it for this
/// package's tests by itself; this asks Cargo to, once (it is a no-op when up to date).
pub fn weft_bin() -> PathBuf {
    static BIN: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    BIN.get_or_init(|| {
        let exe = std::env::current_exe().unwrap();
        let profile_dir = exe.parent().unwrap().parent().unwrap().to_path_buf();
        let mut cmd = std::process::Command::new(env!("CARGO"));
        cmd.args(["build", "-q", "-p", "weft-cli", "--bin", "weft"]);
        if !cfg!(debug_assertions) {
            cmd.arg("--release");
        }
        let status = cmd.status().expect("cargo runs");
        assert!(status.success(), "building the weft binary failed");
        profile_dir.join("weft")
    })
    .clone()
}

/// Runs `weft` with `args`; returns (exit code, stdout, stderr).
pub fn run_weft(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(weft_bin())
        .args(args)
        .output()
        .expect("weft runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Random non-overlapping `b`-pixel blocks of `ex` filling `w` × `h` (a simple LCG, so the
/// baseline is the same on every run): what every synthesis method must beat. Also returns
/// each output pixel's source in the exemplar, for seam measures.
pub fn random_tiling(
    ex: &weft_synth::Image,
    w: usize,
    h: usize,
    b: usize,
    seed: u32,
) -> (weft_synth::Image, Vec<[i32; 2]>) {
    let mut out = weft_synth::Image::new(w, h, ex.channels);
    let mut src = vec![[0i32; 2]; w * h];
    let mut s = seed;
    let mut next = |n: usize| {
        s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        (s >> 8) as usize % n
    };
    for by in (0..h).step_by(b) {
        for bx in (0..w).step_by(b) {
            let (sx, sy) = (next(ex.width - b + 1), next(ex.height - b + 1));
            for j in 0..b.min(h - by) {
                for i in 0..b.min(w - bx) {
                    out.pixel_mut(bx + i, by + j)
                        .copy_from_slice(ex.pixel(sx + i, sy + j));
                    src[(by + j) * w + bx + i] = [(sx + i) as i32, (sy + j) as i32];
                }
            }
        }
    }
    (out, src)
}

/// Renders `scene` with the `weft` binary at 4 spp, quietly, to `out`; returns the file's
/// bytes (for bit-identity checks between runs).
pub fn render_bytes(scene: &Path, out: &Path) -> Vec<u8> {
    let (code, _, err) = run_weft(&[
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--spp",
        "4",
        "-q",
    ]);
    assert_eq!(code, 0, "{}: {err}", scene.display());
    std::fs::read(out).unwrap()
}

/// Runs `weft args` in a folder holding `out` (pre-filled with old bytes) and checks the
/// failure contract; returns the error line.
pub fn expect_one_line_failure(args: &[&str], out: &Path) -> String {
    std::fs::write(out, b"old output").unwrap();
    let before: Vec<_> = listing(out.parent().unwrap());
    let (code, stdout, stderr) = run_weft(args);
    assert_eq!(code, 2, "{args:?}: stdout {stdout} stderr {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "want one line: {stderr:?}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(
        !lines[0].contains('\u{1b}'),
        "raw control bytes echoed: {stderr:?}"
    );
    assert_eq!(
        std::fs::read(out).unwrap(),
        b"old output",
        "old output touched"
    );
    assert_eq!(listing(out.parent().unwrap()), before, "files left behind");
    lines[0].to_string()
}

pub fn listing(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// A folder with an output to protect, `out.EXT`.
pub fn out_dir(ext: &str) -> (tempfile::TempDir, PathBuf) {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join(format!("out.{ext}"));
    (d, out)
}
