//! BTFs end to end: capture from microgeometry against the microgeometry rendered as geometry,
//! the flat Lambertian tile, angular interpolation left one direction out, the white furnace,
//! determinism, Bonn DFMF import, and bad input.

mod common;
use common::*;
use std::path::Path;
use weft_render::btf::{self, Dome, InterpolationKind};

const TILE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf/ridges.toml");
const SCENES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf");

fn mean(path: &Path) -> [f64; 3] {
    let (w, h, px) = weft_render::io::read_rgb_exr(path).unwrap();
    let mut m = [0.0f64; 3];
    for p in px.chunks_exact(3) {
        for c in 0..3 {
            m[c] += p[c] as f64;
        }
    }
    m.map(|v| v / (w * h) as f64)
}

fn capture(tile: &str, out: &Path, extra: &[&str]) {
    let mut args = vec!["btf", "capture", tile, "-o", s(out), "-q"];
    args.extend_from_slice(extra);
    let (code, _, err) = run_weft(&args);
    assert_eq!(code, 0, "{err}");
}

fn dir(t: f64, p: f64) -> [f64; 3] {
    let (t, p) = (t.to_radians(), p.to_radians());
    [t.sin() * p.cos(), t.sin() * p.sin(), t.cos()]
}

/// A far, narrow view of the 64 × 64 tiled floor from (θ, φ = 0) spanning exactly 10 periods
/// across the ridges, lit from `light` with unit irradiance; `body` holds the shapes.
fn far_view(view_theta: f64, light: (f64, f64), body: &str) -> String {
    let v = dir(view_theta, 0.0);
    let l = dir(light.0, light.1);
    let d = 1000.0;
    let fov = 2.0 * (10.0 * v[2] / (2.0 * d)).atan().to_degrees();
    format!(
        "[film]\nwidth = 32\nheight = 32\nspp = 128\npixel_filter = \"box\"\n\
         [camera]\neye = [{}, 32.0, {}]\ntarget = [32.0, 32.0, 0.0]\nup = [0.0, 0.0, 1.0]\nfov = {fov}\nfov_axis = \"y\"\n\
         [integrator]\ntype = \"path\"\nmax_depth = 4\n\
         [[lights]]\ntype = \"directional\"\ndirection = [{}, {}, {}]\nirradiance = [1.0, 1.0, 1.0]\n{body}",
        32.0 + v[0] * d,
        v[2] * d,
        -l[0],
        -l[1],
        -l[2]
    )
}

const GEOMETRY: &str = "[materials.terracotta]\ntype = \"diffuse\"\nalbedo = [0.6, 0.25, 0.12]\n\
    [materials.glaze]\ntype = \"roughplastic\"\ndiffuse_reflectance = [0.75, 0.75, 0.7]\nalpha = 0.25\n\
    [[shapes]]\ntype = \"obj\"\npath = \"SCENES/tiled_floor.obj\"\nmaterial = \"terracotta\"\n\
    [[shapes]]\ntype = \"obj\"\npath = \"SCENES/tiled_ridges.obj\"\nmaterial = \"glaze\"\n";

/// The check that makes a BTF trustworthy: the captured BTF tiled on a plane and the tiled
/// microgeometry, seen from far enough that a pixel covers several periods, agree in their
/// image means — within 1% at dome directions and within 2% between them (barycentric).
#[test]
fn captured_btf_on_a_plane_matches_the_microgeometry() {
    let d = tempfile::tempdir().unwrap();
    let btf = d.path().join("ridges.exr");
    capture(
        TILE,
        &btf,
        &[
            "--texels",
            "12",
            "--spp",
            "16",
            "--terms",
            "40",
            "--max-depth",
            "4",
        ],
    );
    let plane = format!(
        "[materials.b]\ntype = \"btf\"\npath = \"{}\"\nfilter = \"ewa\"\n\
         [[shapes]]\ntype = \"obj\"\npath = \"SCENES/tiled_floor.obj\"\nmaterial = \"b\"\n",
        s(&btf)
    );
    // UBO2014: rings at 37.5° (φ from 0) and 45° (every 20°): (37.5, 0) and (45, 100) are
    // dome directions; 41° and 56° lie between rings.
    for (view, light, tol) in [(37.5, (45.0, 100.0), 0.01), (41.0, (56.0, 110.0), 0.02)] {
        let mut means = Vec::new();
        for body in [GEOMETRY.to_string(), plane.clone()] {
            let scene = d.path().join("s.toml");
            std::fs::write(
                &scene,
                far_view(view, light, &body.replace("SCENES", SCENES)),
            )
            .unwrap();
            let out = d.path().join("s.exr");
            let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&out), "-q"]);
            assert_eq!(code, 0, "{err}");
            means.push(mean(&out));
        }
        let (g, b) = (means[0], means[1]);
        let lum = |m: [f64; 3]| m.iter().sum::<f64>();
        let rel = lum(b) / lum(g) - 1.0;
        eprintln!(
            "view {view}°, light {light:?}: BTF/geometry − 1 = {:+.3}%",
            100.0 * rel
        );
        assert!(
            rel.abs() < tol,
            "view {view}°, light {light:?}: geometry {g:?}, BTF {b:?}, {:.2}% apart (limit {}%)",
            100.0 * rel,
            100.0 * tol
        );
    }
}

/// The committed scene pair: ridges_btf.exr (UBO2014, 32², 24 terms) on the plane against
/// the microgeometry, between dome directions: within 2%.
#[test]
fn committed_btf_scene_matches_its_geometry() {
    let d = tempfile::tempdir().unwrap();
    let mut means = Vec::new();
    for name in ["ridges_geometry.toml", "ridges_plane.toml"] {
        let out = d.path().join(format!("{name}.exr"));
        let scene = format!("{SCENES}/{name}");
        let (code, _, err) = run_weft(&["render", &scene, "-o", s(&out), "-q", "--spp", "128"]);
        assert_eq!(code, 0, "{err}");
        means.push(mean(&out));
    }
    let rel = means[1].iter().sum::<f64>() / means[0].iter().sum::<f64>() - 1.0;
    eprintln!("ridges_plane / ridges_geometry − 1 = {:+.3}%", 100.0 * rel);
    assert!(rel.abs() < 0.02, "{means:?}: {:.2}%", 100.0 * rel);
}

/// A flat Lambertian tile of albedo ρ reads ρ·cosθi/π at every texel and pair (the
/// convention: cosine included), exactly, since a flat floor has no interreflection.
#[test]
fn flat_lambertian_tile_reads_rho_cos_over_pi() {
    let (d, tile) = scene_file(
        "flat.toml",
        &format!(
            "[btf]\ntexels = 4\ndome = \"coarse\"\nspp = 2\n\
             [materials.m]\ntype = \"diffuse\"\nalbedo = 0.4\n\
             [[shapes]]\ntype = \"obj\"\npath = \"{SCENES}/floor.obj\"\nmaterial = \"m\"\n"
        ),
    );
    let out = d.path().join("flat.exr");
    capture(s(&tile), &out, &[]);
    let b = btf::file::read(&out).unwrap();
    assert_eq!((b.width, b.height, b.pairs()), (4, 4, 41 * 41));
    let lights = b.lights.vectors();
    let mut worst = 0.0f32;
    for t in 0..b.texels() {
        for v in 0..b.views.len() {
            for (l, dir) in lights.iter().enumerate() {
                let want = 0.4 * dir.z / std::f32::consts::PI;
                let got = b.value(t, v, l);
                worst = worst.max(((got - glam::Vec3::splat(want)).abs() / want).max_element());
            }
        }
    }
    assert!(worst < 1e-4, "worst relative error {worst}");
}

/// Leaving one view direction out of the captured BTF and interpolating it from the rest:
/// barycentric beats IDW, which beats nearest.
#[test]
fn leave_one_out_orders_barycentric_idw_nearest() {
    let d = tempfile::tempdir().unwrap();
    let out = d.path().join("r.exr");
    capture(
        TILE,
        &out,
        &[
            "--texels",
            "8",
            "--spp",
            "8",
            "--dome",
            "coarse",
            "--max-depth",
            "2",
        ],
    );
    let b = btf::file::read(&out).unwrap();
    let errs: Vec<f64> = InterpolationKind::ALL
        .into_iter()
        .map(|k| btf::leave_one_out::view_error(&b, k))
        .collect();
    assert!(
        errs[0] < errs[1] && errs[1] < errs[2],
        "barycentric {:.4}, idw {:.4}, nearest {:.4}",
        errs[0],
        errs[1],
        errs[2]
    );
}

/// A white (ρ = 1) ridged tile's BTF on a sphere in a white furnace: no pixel brighter than
/// the environment (energy is not created), and most of it kept.
#[test]
fn white_btf_in_a_furnace_creates_no_energy() {
    let (d, tile) = scene_file(
        "white.toml",
        &format!(
            "[btf]\ntexels = 8\ndome = \"coarse\"\nspp = 8\nmax_depth = 8\n\
             [materials.w]\ntype = \"diffuse\"\nalbedo = 1.0\n\
             [[shapes]]\ntype = \"obj\"\npath = \"{SCENES}/floor.obj\"\nmaterial = \"w\"\n\
             [[shapes]]\ntype = \"obj\"\npath = \"{SCENES}/ridge.obj\"\nmaterial = \"w\"\n"
        ),
    );
    let btf = d.path().join("white.exr");
    capture(s(&tile), &btf, &["--terms", "32"]);
    let scene = d.path().join("furnace.toml");
    std::fs::write(
        &scene,
        format!(
            "[film]\nwidth = 24\nheight = 24\nspp = 64\npixel_filter = \"box\"\n\
             [camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 34.0\n\
             [integrator]\ntype = \"path\"\nmax_depth = 2\n\
             [materials.w]\ntype = \"btf\"\npath = \"{}\"\nuv_scale = [6, 3]\n\
             [[shapes]]\ntype = \"sphere\"\nradius = 1.0\nmaterial = \"w\"\n\
             [[lights]]\ntype = \"constant\"\nradiance = [1.0, 1.0, 1.0]\n",
            s(&btf)
        ),
    )
    .unwrap();
    let out = render_file(&scene);
    // The sphere's inscribed square, a third of the image on each side of the centre.
    let m = mean_rgb(&out, 8, 16, 8, 16);
    let px: Vec<f64> = (8..16)
        .flat_map(|y| (8..16).map(move |x| (x, y)))
        .map(|(x, y)| out.rgb(x, y).iter().map(|&v| v as f64).sum::<f64>() / 3.0)
        .collect();
    let mu = px.iter().sum::<f64>() / px.len() as f64;
    let sd = (px.iter().map(|v| (v - mu) * (v - mu)).sum::<f64>() / (px.len() - 1) as f64).sqrt();
    let worst = px.iter().copied().fold(0.0f64, f64::max);
    assert!(m.iter().all(|&v| v <= 1.0), "mean {m:?}");
    assert!(m.iter().all(|&v| v > 0.8), "mean {m:?}: energy lost");
    // No pixel beyond 1 by more than its noise (the spread of the block's pixels).
    assert!(
        worst < 1.0 + 5.0 * sd,
        "brightest pixel {worst}, pixel spread {sd}"
    );
}

/// The same tile and seed give a bit-identical BTF file whatever the thread count.
#[test]
fn capture_is_bit_identical_across_thread_counts() {
    let d = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for t in ["1", "2", "3"] {
        let out = d.path().join(format!("t{t}.exr"));
        capture(
            TILE,
            &out,
            &[
                "--texels",
                "4",
                "--spp",
                "2",
                "--dome",
                "coarse",
                "--threads",
                t,
                "--terms",
                "8",
            ],
        );
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(files[0] == files[1] && files[1] == files[2]);
}

/// The BTF scene renders bit-identically whatever the thread count.
#[test]
fn btf_render_is_bit_identical_across_thread_counts() {
    let d = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf.toml");
    let mut files = Vec::new();
    for t in ["1", "3"] {
        let out = d.path().join(format!("t{t}.exr"));
        let (code, _, err) = run_weft(&[
            "render",
            scene,
            "-o",
            s(&out),
            "--spp",
            "2",
            "--size",
            "64x40",
            "--threads",
            t,
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(files[0] == files[1]);
}

/// A DFMF file (written in colour model 11, half floats) imports through the command line,
/// and `info` and `slice` read the result.
#[test]
fn dfmf_imports_and_the_tools_read_it() {
    let d = tempfile::tempdir().unwrap();
    let flat = btf::Btf {
        views: Dome::coarse(),
        lights: Dome::coarse(),
        width: 3,
        height: 2,
        data: btf::BtfData::Full(
            (0..6 * 41 * 41)
                .flat_map(|i| {
                    let l = Dome::coarse().vectors()[i % 41];
                    [0.3 * l.z, 0.2 * l.z, 0.1 * l.z]
                })
                .collect(),
        ),
        error: None,
    };
    let dfmf = d.path().join("m.btf");
    std::fs::write(&dfmf, btf::dfmf::encode(&flat, 11, 2, true).unwrap()).unwrap();
    let out = d.path().join("m.exr");
    let (code, stdout, err) = run_weft(&["btf", "import", s(&dfmf), "-o", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("3×2 texels"), "{stdout}");
    let (code, stdout, _) = run_weft(&["btf", "info", s(&out)]);
    assert_eq!(code, 0);
    assert!(
        stdout.contains("views: 41") && stdout.contains("factored"),
        "{stdout}"
    );
    let (code, stdout, _) = run_weft(&["btf", "info", s(&dfmf)]);
    assert_eq!(code, 0);
    assert!(stdout.contains("colour model 11"), "{stdout}");
    let png = d.path().join("slice.exr");
    let (code, _, err) = run_weft(&[
        "btf",
        "slice",
        s(&out),
        "--light",
        "60,0",
        "--view",
        "0,0",
        "-o",
        s(&png),
    ]);
    assert_eq!(code, 0, "{err}");
    let m = mean(&png);
    assert!((m[0] - 0.15).abs() < 2e-3, "{m:?}");
}

/// Bad BTF files, tiles, material keys and arguments: one line, exit 2, outputs untouched.
#[test]
fn bad_btf_input_is_one_line_and_exit_2() {
    let (d, out) = out_dir("exr");
    let junk = d.path().join("junk.btf");
    std::fs::write(&junk, b"!DFMF08FCR\x05\x00").unwrap();
    let e = expect_one_line_failure(&["btf", "import", s(&junk), "-o", s(&out)], &out);
    assert!(e.contains("junk.btf") && e.contains("truncated"), "{e}");
    let e = expect_one_line_failure(
        &["btf", "compress", s(&junk), "-o", s(&out), "--terms", "4"],
        &out,
    );
    assert!(e.contains("junk.btf"), "{e}");
    let tile = d.path().join("t.toml");
    std::fs::write(&tile, "[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 0]\n").unwrap();
    let e = expect_one_line_failure(&["btf", "capture", s(&tile), "-o", s(&out)], &out);
    assert!(e.contains("t.toml:1:1") && e.contains("[camera]"), "{e}");
    std::fs::write(&tile, "[btf]\ndome = \"nowhere.txt\"\n").unwrap();
    let e = expect_one_line_failure(&["btf", "capture", s(&tile), "-o", s(&out)], &out);
    assert!(e.contains("dome"), "{e}");
    let scene = d.path().join("s.toml");
    std::fs::write(
        &scene,
        format!("[materials.b]\ntype = \"btf\"\npath = \"{SCENES}/ridges_btf.exr\"\ninterpolation = \"cubic\"\n[[shapes]]\ntype = \"quad\"\nmaterial = \"b\"\n"),
    )
    .unwrap();
    let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
    assert!(
        e.contains("s.toml:4") && e.contains("unknown interpolation"),
        "{e}"
    );
    let e = expect_one_line_failure(
        &[
            "btf",
            "slice",
            &format!("{SCENES}/ridges_btf.exr"),
            "--light",
            "95,0",
            "--view",
            "0,0",
            "-o",
            s(&out),
        ],
        &out,
    );
    assert!(e.contains("[0, 90]"), "{e}");
}
