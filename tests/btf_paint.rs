//! BTF painting end to end: the pebble sample's largest quartz pebble painted where target
//! masks say, in the plane and on a mesh, against the verbatim paste; determinism; bad input.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use weft_render::btf::{self, InterpolationKind};

const PEBBLES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/btf/pebbles_btf.exr");
const FEATURE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenes/btf/pebbles_feature.png"
);

/// An n × n mask, white inside discs (centre x, y, radius in texels).
fn discs(dir: &Path, name: &str, n: u32, discs: &[(f32, f32, f32)]) -> PathBuf {
    let img = image::GrayImage::from_fn(n, n, |x, y| {
        let on = discs
            .iter()
            .any(|&(cx, cy, r)| (x as f32 + 0.5 - cx).hypot(y as f32 + 0.5 - cy) < r);
        image::Luma([if on { 255 } else { 0 }])
    });
    let p = dir.join(name);
    img.save(&p).unwrap();
    p
}

fn paint(target: &Path, out: &Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "btf",
        "paint",
        PEBBLES,
        "--feature",
        FEATURE,
        "--target",
        s(target),
        "-o",
        s(out),
        "--json",
        "-q",
    ];
    args.extend_from_slice(extra);
    let (code, stdout, err) = run_weft(&args);
    assert_eq!(code, 0, "{err}");
    serde_json::from_str(&stdout).unwrap()
}

/// Two pebbles painted on a 96² plane: the targets are mostly covered, nothing spills, the seams near
/// the targets cost less than pasting the feature verbatim (which covers less, too), and the
/// painted BTF is bright quartz there and dark soil around.
#[test]
fn painting_in_the_plane_covers_the_target_with_cheaper_seams_than_a_paste() {
    let d = tempfile::tempdir().unwrap();
    let target = discs(
        d.path(),
        "t.png",
        96,
        &[(30.0, 30.0, 5.0), (66.0, 60.0, 5.0)],
    );
    let out = d.path().join("p.exr");
    let p = paint(&target, &out, &["--seed", "1"]);
    let v = paint(
        &target,
        &d.path().join("v.exr"),
        &["--seed", "1", "--verbatim"],
    );
    let f = |j: &serde_json::Value, k: &str| j[k].as_f64().unwrap();
    eprintln!("painted {p}\nverbatim {v}");
    // Over seeds 0–7 coverage runs 84–95% (the pebble is not quite a disc); verbatim 38–44%.
    assert!(f(&p, "coverage") >= 0.8, "{p}");
    assert!(f(&p, "spill") <= 0.05, "{p}");
    assert!(f(&p, "seam_energy") < f(&v, "seam_energy"), "{p} vs {v}");
    assert!(f(&p, "coverage") > f(&v, "coverage"), "{p} vs {v}");
    let b = btf::file::read_any(&out).unwrap();
    assert_eq!((b.width, b.height), (96, 96));
    let interp = InterpolationKind::Barycentric.build(&b.views, &b.lights);
    let slice = b.slice(glam::Vec3::Z, glam::Vec3::Z, interp.as_ref());
    let lum = |x: usize, y: usize| slice[(y * 96 + x) * 3..][..3].iter().sum::<f32>();
    let (centre, soil) = (lum(30, 30).min(lum(66, 60)), lum(48, 90).min(lum(10, 80)));
    eprintln!("slice: pebble centres {centre:.4}, elsewhere {soil:.4}");
    assert!(
        centre > 2.0 * soil,
        "the targets are not quartz: {centre} vs {soil}"
    );
}

/// On the flat quad's atlas with 72 rotations: the targets covered, one thread and two agree
/// bit for bit, and the indirection renders through the `btf` material.
#[test]
fn painting_on_a_mesh_covers_the_target_and_is_deterministic() {
    let d = tempfile::tempdir().unwrap();
    let mesh = d.path().join("quad.obj");
    std::fs::write(
        &mesh,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n",
    )
    .unwrap();
    let target = discs(
        d.path(),
        "t.png",
        64,
        &[(20.0, 20.0, 5.0), (44.0, 40.0, 5.0)],
    );
    let mut bytes = Vec::new();
    for threads in ["1", "2"] {
        let out = d.path().join(format!("ind{threads}.exr"));
        let p = paint(&target, &out, &["--mesh", s(&mesh), "--threads", threads]);
        assert!(p["coverage"].as_f64().unwrap() >= 0.9, "{p}");
        bytes.push(std::fs::read(&out).unwrap());
    }
    assert!(bytes[0] == bytes[1], "thread count changed the painting");
    let scene = d.path().join("s.toml");
    std::fs::write(
        &scene,
        format!(
            "[film]\nwidth = 32\nheight = 32\nspp = 4\n[camera]\neye = [0.5, 0.5, 2.0]\ntarget = [0.5, 0.5, 0.0]\nfov = 30.0\n\
             [materials.p]\ntype = \"btf\"\npath = \"{PEBBLES}\"\natlas = \"ind1.exr\"\n\
             [[shapes]]\ntype = \"obj\"\npath = \"quad.obj\"\nmaterial = \"p\"\n\
             [[lights]]\ntype = \"directional\"\ndirection = [0.0, 0.0, -1.0]\nirradiance = [3.0, 3.0, 3.0]\n"
        ),
    )
    .unwrap();
    let img = d.path().join("s.exr");
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&img), "-q"]);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn bad_paint_input_is_one_line_and_exit_2() {
    let (d, out) = out_dir("exr");
    let target = discs(d.path(), "t.png", 40, &[(20.0, 20.0, 5.0)]);
    let wide = image::GrayImage::new(40, 30);
    let wide_path = d.path().join("wide.png");
    wide.save(&wide_path).unwrap();
    let base = |feature: &str, target: &Path| {
        vec![
            "btf".to_string(),
            "paint".into(),
            PEBBLES.into(),
            "--feature".into(),
            feature.into(),
            "--target".into(),
            s(target).into(),
            "-o".into(),
            s(&out).into(),
        ]
    };
    let run = |args: Vec<String>| {
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        expect_one_line_failure(&refs, &out)
    };
    let e = run(base(s(&target), &target));
    assert!(e.contains("t.png") && e.contains("64x64"), "{e}");
    let e = run(base(FEATURE, &wide_path));
    assert!(e.contains("nothing") || e.contains("marks"), "{e}");
    let mesh = d.path().join("quad.obj");
    std::fs::write(
        &mesh,
        "v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let mut args = base(FEATURE, &wide_path);
    args.extend(["--mesh".into(), s(&mesh).into()]);
    let e = run(args);
    assert!(e.contains("wide.png") && e.contains("square"), "{e}");
}
