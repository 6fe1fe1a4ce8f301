//! Graphcut texture painting end to end: a rust stain painted into an ellipse in the plane and
//! onto the bunny's surface covers the target, and its seams across the transition zone are
//! cheaper than a verbatim paste's; bad masks are one-line errors.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use weft_synth::Image;

const BRICKS: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/textures/bricks_color.png"
);
const BUNNY: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/atlas/bunny.obj");

/// The pebbles with a rust stain of wobbly outline in the middle, and the stain's mask.
fn stained(dir: &Path) -> (PathBuf, PathBuf) {
    let mut ex = Image::load(Path::new(BRICKS)).unwrap();
    let mut mask = Image::new(ex.width, ex.height, 1);
    let c = (ex.width as f32 * 0.5, ex.height as f32 * 0.5);
    for y in 0..ex.height {
        for x in 0..ex.width {
            let (dx, dy) = (x as f32 - c.0, y as f32 - c.1);
            let r = 34.0 + 5.0 * (5.0 * dy.atan2(dx)).sin();
            if dx.hypot(dy) <= r {
                mask.pixel_mut(x, y)[0] = 1.0;
                let px = ex.pixel_mut(x, y);
                for (k, rust) in [0.42f32, 0.16, 0.05].iter().enumerate() {
                    px[k] = px[k] * 0.35 + rust;
                }
            }
        }
    }
    let (e, m) = (dir.join("stained.png"), dir.join("stain_mask.png"));
    ex.save(&e, false).unwrap();
    mask.save(&m, false).unwrap();
    (e, m)
}

fn paint(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["synth", "paint"];
    all.extend_from_slice(args);
    all.extend_from_slice(&["--json", "-q"]);
    let (code, out, err) = run_weft(&all);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&out).unwrap()
}

#[test]
fn painting_covers_the_target_with_cheaper_seams_than_a_verbatim_paste() {
    let dir = tempfile::tempdir().unwrap();

    let (ex, feature) = stained(dir.path());
    // An ellipse larger than the stain, off centre.
    let mut target = Image::new(200, 160, 1);
    for y in 0..160 {
        for x in 0..200 {
            let (u, v) = ((x as f32 - 110.0) / 62.0, (y as f32 - 76.0) / 38.0);
            if u * u + v * v <= 1.0 {
                target.pixel_mut(x, y)[0] = 1.0;
            }
        }
    }
    let t = dir.path().join("target.png");
    target.save(&t, false).unwrap();
    let args = |out: &Path| {
        vec![
            s(&ex).to_string(),
            "--feature".into(),
            s(&feature).into(),
            "--target".into(),
            s(&t).into(),
            "-o".into(),
            s(out).into(),
        ]
    };
    let out = dir.path().join("painted.png");
    let a = args(&out);
    let painted = paint(&a.iter().map(String::as_str).collect::<Vec<_>>());
    let vout = dir.path().join("verbatim.png");
    let mut b = args(&vout);
    b.push("--verbatim".into());
    let verbatim = paint(&b.iter().map(String::as_str).collect::<Vec<_>>());
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    eprintln!("plane: painted {painted}\nverbatim {verbatim}");
    assert!(f(&painted, "coverage") >= 0.9, "{painted}");
    assert!(f(&painted, "spill") <= 0.1, "{painted}");
    assert!(
        f(&painted, "seam_energy") < f(&verbatim, "seam_energy"),
        "{painted} vs {verbatim}"
    );
    if let Some(keep) = std::env::var_os("WEFT_TEST_KEEP") {
        for f in [
            "stained.png",
            "stain_mask.png",
            "target.png",
            "painted.png",
            "verbatim.png",
        ] {
            std::fs::copy(dir.path().join(f), Path::new(&keep).join(f)).unwrap();
        }
    }
    // The output is the target's size, stained inside the target and plain outside it.
    let img = Image::load(&out).unwrap();
    assert_eq!((img.width, img.height), (200, 160));
    let (stain, plain) = feature_means(&ex, &feature);
    let (inside, outside) = means(&img, &target);
    let near = |a: [f32; 3], b: [f32; 3]| -> f32 { (0..3).map(|k| (a[k] - b[k]).powi(2)).sum() };
    assert!(
        near(inside, stain) < near(inside, plain),
        "{inside:?} {stain:?} {plain:?}"
    );
    assert!(near(outside, plain) < near(outside, stain), "{outside:?}");
}

/// The mean colour of `img` where `mask` is ≥ ½ and where it is not.
fn means(img: &Image, mask: &Image) -> ([f32; 3], [f32; 3]) {
    let (mut a, mut b, mut na, mut nb) = ([0.0f32; 3], [0.0f32; 3], 0.0, 0.0);
    for (px, m) in img.data.chunks_exact(img.channels).zip(&mask.data) {
        let (acc, n) = if *m >= 0.5 {
            (&mut a, &mut na)
        } else {
            (&mut b, &mut nb)
        };
        for k in 0..3 {
            acc[k] += px[k];
        }
        *n += 1.0;
    }
    (a.map(|v| v / na), b.map(|v| v / nb))
}

fn feature_means(ex: &Path, feature: &Path) -> ([f32; 3], [f32; 3]) {
    means(&Image::load(ex).unwrap(), &Image::load(feature).unwrap())
}

#[test]
fn painting_on_the_bunny_covers_a_target_in_atlas_space() {
    use weft_synth::surface::{field::Field, mcgim::Mcgim, mesh::SurfaceMesh};
    let dir = tempfile::tempdir().unwrap();
    let (ex, feature) = stained(dir.path());
    let uv = dir.path().join("bunny_uv.obj");
    let (code, _, err) = run_weft(&["atlas", BUNNY, "-o", s(&uv), "--resolution", "256"]);
    assert_eq!(code, 0, "{err}");
    // The target: the atlas texels within 40 texel sizes of a point on the bunny's back,
    // spread over several charts.
    let d = weft_render::scene::obj::load_as_scene(&uv).unwrap();
    let m = &d.meshes[0];
    let mesh = SurfaceMesh {
        positions: m
            .positions
            .iter()
            .map(|p| glam::Vec3::new(p.x, p.y, p.z))
            .collect(),
        uvs: m.uvs.iter().map(|t| glam::Vec2::new(t.x, t.y)).collect(),
        faces: m.indices.clone(),
    };
    let g = Mcgim::new(&mesh, 256, &Field::default());
    let top = (0..g.len())
        .max_by(|&a, &b| g.position[a].y.total_cmp(&g.position[b].y))
        .unwrap();
    let r = 40.0 * g.texel_world;
    let mut target = Image::new(256, 256, 1);
    let mut charts = std::collections::BTreeSet::new();
    for (p, &t) in g.texel.iter().enumerate() {
        if g.position[p].distance(g.position[top]) <= r {
            target.data[t as usize] = 1.0;
            charts.insert(g.chart[p]);
        }
    }
    assert!(
        charts.len() >= 2,
        "the target lies in {} charts",
        charts.len()
    );
    let t = dir.path().join("target.png");
    target.save(&t, false).unwrap();
    let run = |out: &Path, verbatim: bool| {
        let mut a = vec![
            s(&ex),
            "--feature",
            s(&feature),
            "--target",
            s(&t),
            "--mesh",
        ];
        a.extend_from_slice(&[s(&uv), "-o", s(out)]);
        if verbatim {
            a.push("--verbatim");
        }
        paint(&a)
    };
    let out = dir.path().join("painted.png");
    let painted = run(&out, false);
    let verbatim = run(&dir.path().join("verbatim.png"), true);
    eprintln!("bunny: painted {painted}\nverbatim {verbatim}");
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    assert!(f(&painted, "coverage") >= 0.9, "{painted}");
    assert!(f(&painted, "seam_energy") < f(&verbatim, "seam_energy"));
    // The atlas texture is the atlas's size, gutters filled.
    let img = Image::load(&out).unwrap();
    assert_eq!((img.width, img.height), (256, 256));
}

#[test]
fn bad_masks_are_one_line_errors() {
    let dir = tempfile::tempdir().unwrap();
    let (ex, feature) = stained(dir.path());
    let out = dir.path().join("out.png");
    let empty = dir.path().join("empty.png");
    Image::new(64, 64, 1).save(&empty, false).unwrap();
    let small = dir.path().join("small.png");
    let mut m = Image::new(32, 32, 1);
    m.data.fill(1.0);
    m.save(&small, false).unwrap();
    for (args, want) in [
        (
            vec![s(&ex), "--feature", s(&feature), "--target", s(&empty)],
            "target mask marks nothing",
        ),
        (
            vec![s(&ex), "--feature", s(&small), "--target", s(&small)],
            "the feature mask is 32x32",
        ),
        (
            vec![
                s(&ex),
                "--feature",
                s(&feature),
                "--target",
                s(&small),
                "--mesh",
                BUNNY,
            ],
            "not an atlas",
        ),
        (
            vec![
                s(&ex),
                "--feature",
                s(&feature),
                "--target",
                s(&small),
                "--background",
                s(&empty),
            ],
            "the background is 64x64",
        ),
    ] {
        let mut all = vec!["synth", "paint"];
        all.extend_from_slice(&args);
        all.extend_from_slice(&["-o", s(&out)]);
        let e = expect_one_line_failure(&all, &out);
        assert!(e.contains(want), "{e}");
    }
}

#[test]
fn painting_is_deterministic_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let (ex, feature) = stained(dir.path());
    let mut target = Image::new(96, 80, 1);
    for y in 20..60 {
        for x in 30..70 {
            target.pixel_mut(x, y)[0] = 1.0;
        }
    }
    let t = dir.path().join("target.png");
    target.save(&t, false).unwrap();
    let bytes = |threads: &str| {
        let out = dir.path().join(format!("coords{threads}.exr"));
        let (code, _, err) = run_weft(&[
            "synth",
            "paint",
            s(&ex),
            "--feature",
            s(&feature),
            "--target",
            s(&t),
            "-o",
            s(&out),
            "--coords",
            "--threads",
            threads,
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
        std::fs::read(out).unwrap()
    };
    assert_eq!(bytes("1"), bytes("2"));
}
