//! BTF synthesis on surfaces end to end: the indirection's sources and azimuths agree with
//! each other on a flat quad (the spatial turn and the angular turn are one rotation), seams
//! on the bunny's generated atlas stay invisible on the front-lit slice, the `btf` material
//! renders through `atlas`, determinism, and bad input.

mod common;
use common::*;
use glam::Vec2;
use std::path::{Path, PathBuf};
use weft_render::btf::atlas::Indirection;

const PEBBLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf/pebbles_btf.exr");
const BUNNY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/atlas/bunny.obj");

/// The unit square in z = 0 with uv = (x, y): ∂p/∂u = +x, ∂p/∂v = +y.
fn quad(dir: &Path) -> PathBuf {
    let p = dir.join("quad.obj");
    std::fs::write(
        &p,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    p
}

fn synth(mesh: &Path, out: &Path, extra: &[&str]) {
    let mut args = vec![
        "btf",
        "synth",
        PEBBLES,
        "--mesh",
        s(mesh),
        "-o",
        s(out),
        "-q",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = run_weft(&args);
    assert_eq!(code, 0, "{err}");
}

/// On the flat quad one atlas texel is one sample texel, and inside a patch the sample is laid
/// rigidly: a step along +u (right) or +v (one atlas row up) moves the source by R(−α)·e_x or
/// R(−α)·e_y in tile coordinates, α the texel's azimuth. The renderer turns directions by the
/// same α, so this checks that the spatial and angular turns agree — with the opposite sign,
/// almost no step would fit.
#[test]
fn azimuths_turn_the_sample_as_its_sources_do() {
    let d = tempfile::tempdir().unwrap();
    let mesh = quad(d.path());
    for (up, rotations) in [("0,1,0", "72"), ("1,1,0", "1")] {
        let out = d.path().join("ind.exr");
        synth(
            &mesh,
            &out,
            &["--size", "64", "--up", up, "--rotations", rotations],
        );
        let ind = Indirection::read(&out).unwrap();
        let n = ind.width;
        let (mut fit, mut flipped, mut pairs) = (0, 0, 0);
        for y in 1..n {
            for x in 0..n - 1 {
                let i = y * n + x;
                let a = ind.azimuth[i];
                let turn = |v: Vec2, a: f32| {
                    Vec2::new(
                        a.cos() * v.x + a.sin() * v.y,
                        -a.sin() * v.x + a.cos() * v.y,
                    )
                };
                for (j, step) in [(i + 1, Vec2::X), (i - n, Vec2::Y)] {
                    pairs += 1;
                    let moved = ind.src[j] - ind.src[i];
                    fit += ((moved - turn(step, a)).length() < 0.05) as usize;
                    flipped += ((moved - turn(step, -a)).length() < 0.05) as usize;
                }
            }
        }
        let (fit, flipped) = (fit as f64 / pairs as f64, flipped as f64 / pairs as f64);
        eprintln!("up {up}, {rotations} rotations: {fit:.3} of steps fit α, {flipped:.3} fit −α");
        assert!(
            fit > 0.8,
            "up {up}: only {fit:.3} of steps follow the azimuth"
        );
        if up == "1,1,0" {
            // The field at 45° with no rotation: α is 45° everywhere, so −α fits nothing.
            assert!(ind
                .azimuth
                .iter()
                .all(|a| (a - std::f32::consts::FRAC_PI_4).abs() < 1e-4));
            assert!(flipped < 0.05, "{flipped}");
        }
    }
}

/// The pebble BTF quilted over the bunny's generated atlas: on the slice seen and lit along
/// the normal, seams are no more visible than 1.2 × the texture's own texel-to-texel change;
/// one thread and two give the same bytes; the scene renders it.
#[test]
fn bunny_seams_stay_hidden_and_the_material_renders_it() {
    let d = tempfile::tempdir().unwrap();
    let (out, uv, report) = (
        d.path().join("ind.exr"),
        d.path().join("bunny.obj"),
        d.path().join("report"),
    );
    synth(
        Path::new(BUNNY),
        &out,
        &[
            "--size",
            "256",
            "--uv-out",
            s(&uv),
            "--report",
            s(&report),
            "--threads",
            "2",
        ],
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(report.join("report.json")).unwrap())
            .unwrap();
    let across = json["seams"]["across"].as_f64().unwrap();
    eprintln!("bunny seam visibility: {across:.3}");
    assert!(json["seams"]["seam_edges"].as_u64().unwrap() > 50, "{json}");
    assert!(across <= 1.2, "{json}");
    assert!(report.join("slice.png").exists() && report.join("report.html").exists());
    let one = d.path().join("one.exr");
    synth(Path::new(BUNNY), &one, &["--size", "256", "--threads", "1"]);
    assert!(
        std::fs::read(&one).unwrap() == std::fs::read(&out).unwrap(),
        "thread count changed the indirection"
    );
    let scene = d.path().join("s.toml");
    std::fs::write(
        &scene,
        format!(
            "[film]\nwidth = 48\nheight = 40\nspp = 4\n[camera]\neye = [0.0, 0.9, 3.2]\ntarget = [0.0, 0.55, 0.0]\nfov = 30.0\n\
             [materials.p]\ntype = \"btf\"\npath = \"{PEBBLES}\"\natlas = \"{}\"\nfilter = \"ewa\"\n\
             [[shapes]]\ntype = \"obj\"\npath = \"{}\"\nmaterial = \"p\"\ntransform = {{ scale = 0.15 }}\n\
             [[lights]]\ntype = \"directional\"\ndirection = [-0.5, -0.5, -0.6]\nirradiance = [3.0, 3.0, 3.0]\n",
            s(&out),
            s(&uv)
        ),
    )
    .unwrap();
    let img = d.path().join("s.exr");
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&img), "-q"]);
    assert_eq!(code, 0, "{err}");
    let (_, _, px) = weft_render::io::read_rgb_exr(&img).unwrap();
    let lit = px.chunks_exact(3).filter(|p| p[0] > 0.01).count();
    assert!(lit > 200, "the bunny covers {lit} pixels");
}

/// Bad meshes, flags, indirections and material keys: one line, exit 2, outputs untouched.
#[test]
fn bad_surface_input_is_one_line_and_exit_2() {
    let (d, out) = out_dir("exr");
    let mesh = quad(d.path());
    let base = ["btf", "synth", PEBBLES, "--mesh", s(&mesh), "-o", s(&out)];
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [base, extra].concat()
    }
    let e = expect_one_line_failure(&with(&base, &["--method", "quilt"]), &out);
    assert!(e.contains("quilt") && e.contains("--mesh"), "{e}");
    let e = expect_one_line_failure(&with(&base, &["--size", "8"]), &out);
    assert!(e.contains("--size"), "{e}");
    let e = expect_one_line_failure(&with(&base, &["--tileable"]), &out);
    assert!(e.contains("--tileable"), "{e}");
    let e = expect_one_line_failure(
        &[
            "btf",
            "synth",
            PEBBLES,
            "-o",
            s(&out),
            "--size",
            "8x8",
            "--rotations",
            "4",
        ],
        &out,
    );
    assert!(e.contains("--rotations") && e.contains("--mesh"), "{e}");
    let png = d.path().join("out.png");
    let e = expect_one_line_failure(
        &["btf", "synth", PEBBLES, "--mesh", s(&mesh), "-o", s(&png)],
        &png,
    );
    assert!(e.contains("out.png") && e.contains("exr"), "{e}");
    let bad_mesh = d.path().join("bad.obj");
    std::fs::write(&bad_mesh, "v 0 0 0\nf 1 2 3\n").unwrap();
    let e = expect_one_line_failure(
        &[
            "btf",
            "synth",
            PEBBLES,
            "--mesh",
            s(&bad_mesh),
            "-o",
            s(&out),
        ],
        &out,
    );
    assert!(e.contains("bad.obj"), "{e}");
    // An indirection that reads outside the sample, and keys that do not apply with `atlas`.
    let ind = d.path().join("ind.exr");
    weft_render::io::output::write_rgb(
        2,
        2,
        vec![1.0, 1.0, 0.0, 70.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0, 0.0],
        &ind,
    )
    .unwrap();
    let scene = d.path().join("s.toml");
    for (extra, want) in [
        ("", "outside the 64×64 sample"),
        ("uv_scale = 2\n", "uv_scale"),
    ] {
        std::fs::write(
            &scene,
            format!("[materials.p]\ntype = \"btf\"\npath = \"{PEBBLES}\"\natlas = \"ind.exr\"\n{extra}[[shapes]]\ntype = \"obj\"\npath = \"quad.obj\"\nmaterial = \"p\"\n"),
        )
        .unwrap();
        let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
        assert!(e.contains(want), "{e}");
        if extra.is_empty() {
            assert!(e.contains("ind.exr") && e.contains("(1, 0)"), "{e}");
        }
    }
}
