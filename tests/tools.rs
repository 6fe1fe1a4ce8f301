//! Everyday tools around renders: several outputs from one render, the settings in EXR
//! headers (read back by `weft compare`), and `weft tonemap`.

mod common;
use common::{expect_one_line_failure, run_weft, s};
use std::path::Path;

const BOX: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/box.gltf");

/// Decoded 8-bit RGB of a PNG.
fn png(p: &Path) -> (u32, u32, Vec<u8>) {
    let img = image::open(p).unwrap().to_rgb8();
    (img.width(), img.height(), img.into_raw())
}

fn render(out: &[&Path], extra: &[&str]) {
    let mut args = vec!["render", BOX, "--size", "32x24", "--spp", "4", "--quiet"];
    for o in out {
        args.extend(["-o", s(o)]);
    }
    args.extend(extra);
    let (code, _, err) = run_weft(&args);
    assert_eq!(code, 0, "{err}");
}

#[test]
fn one_render_writes_every_output_with_its_settings_in_the_header() {
    let d = tempfile::tempdir().unwrap();
    let (exr, png_out) = (d.path().join("a.exr"), d.path().join("a.png"));
    render(
        &[&exr, &png_out],
        &["--seed", "7", "--sampler", "independent"],
    );
    // The PNG is the EXR clamped: `weft tonemap` with the clamp curve gives the same bytes.
    let again = d.path().join("again.png");
    let (code, _, err) = run_weft(&["tonemap", s(&exr), "-o", s(&again)]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(png(&png_out), png(&again));
    let meta = weft_render::io::read_exr_metadata(&exr).unwrap();
    let get = |k: &str| meta.iter().find(|(m, _)| m == k).map(|(_, v)| v.as_str());
    assert_eq!(get("spp"), Some("4"));
    assert_eq!(get("seed"), Some("7"));
    assert_eq!(get("sampler"), Some("independent"));
    assert_eq!(get("integrator"), Some("path"));
    assert_eq!(get("filter"), Some("trilinear"));
    assert_eq!(get("scene"), Some(BOX));
    assert_eq!(get("version"), Some(env!("CARGO_PKG_VERSION")));
    // The same output twice is refused before rendering.
    let (code, _, err) = run_weft(&["render", BOX, "-o", s(&exr), "-o", s(&exr), "--quiet"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("given twice"), "{err}");
}

#[test]
fn compare_reads_the_sample_counts_from_the_headers() {
    let d = tempfile::tempdir().unwrap();
    let (a, b) = (d.path().join("a.exr"), d.path().join("b.exr"));
    let var = ["--aov", "variance", "--sampler", "independent"];
    render(&[&a], &[&["--seed", "1"][..], &var[..]].concat());
    render(&[&b], &[&["--seed", "2"][..], &var[..]].concat());
    let (code, out, err) = run_weft(&["compare", s(&a), s(&b), "--json"]);
    assert!(code == 0 || code == 1, "{err}");
    let j: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(
        (j["spp_a"].as_u64(), j["spp_b"].as_u64()),
        (Some(4), Some(4))
    );
    assert!(j["welch"]["pass_rate"].as_f64().unwrap() > 0.9, "{out}");
    // A file without weft's header needs the count given.
    let plain = d.path().join("plain.exr");
    let (w, h, px) = weft_render::io::read_rgb_exr(&a).unwrap();
    weft_render::io::output::write_rgb(w, h, px, &plain).unwrap();
    let (code, _, err) = run_weft(&["compare", s(&plain), s(&b), "--var-a", s(&a)]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("--spp-a") && err.contains("plain.exr"),
        "{err}"
    );
}

/// The sRGB byte of display-linear `v`.
fn srgb8(v: f32) -> u8 {
    (weft_render::color::linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

#[test]
fn tonemap_applies_exposure_and_each_curve() {
    let d = tempfile::tempdir().unwrap();
    let exr = d.path().join("in.exr");
    // Three greys: 0.18, 1, 4.
    let px = vec![0.18, 0.18, 0.18, 1.0, 1.0, 1.0, 4.0, 4.0, 4.0];
    weft_render::io::output::write_rgb(3, 1, px, &exr).unwrap();
    let out = d.path().join("out.png");
    let cases: [(&str, &str, [f32; 3]); 4] = [
        ("clamp", "0", [0.18, 1.0, 1.0]),
        ("clamp", "-2", [0.045, 0.25, 1.0]),
        ("reinhard", "0", [0.18 / 1.18, 0.5, 0.8]),
        ("aces", "0", [0.2669, 0.8038, 0.9734]),
    ];
    for (op, ev, want) in cases {
        let (code, _, err) = run_weft(&[
            "tonemap",
            s(&exr),
            "-o",
            s(&out),
            "--operator",
            op,
            "--exposure",
            ev,
        ]);
        assert_eq!(code, 0, "{err}");
        let (_, _, got) = png(&out);
        for (k, w) in want.iter().enumerate() {
            let g = got[3 * k] as i32;
            assert!(
                (g - srgb8(*w) as i32).abs() <= 1,
                "{op} at {ev} EV, grey {k}: {g} vs {}",
                srgb8(*w)
            );
        }
    }
    let e = expect_one_line_failure(
        &["tonemap", s(&exr), "-o", s(&out), "--layer", "albedo"],
        &out,
    );
    assert!(e.contains("no layer `albedo`"), "{e}");
}

#[test]
fn tonemap_shows_layers() {
    let d = tempfile::tempdir().unwrap();
    let exr = d.path().join("a.exr");
    render(&[&exr], &["--aov", "albedo,normal,depth"]);
    let (_, _, albedo) =
        weft_render::io::read_exr_channels(&exr, ["albedo.R", "albedo.G", "albedo.B"])
            .unwrap()
            .unwrap();
    let (_, _, normal) =
        weft_render::io::read_exr_channels(&exr, ["normal.X", "normal.Y", "normal.Z"])
            .unwrap()
            .unwrap();
    for (layer, want) in [
        ("albedo", albedo.clone()),
        ("normal", normal.iter().map(|n| 0.5 * (n + 1.0)).collect()),
    ] {
        let out = d.path().join(format!("{layer}.png"));
        let (code, _, err) = run_weft(&["tonemap", s(&exr), "-o", s(&out), "--layer", layer]);
        assert_eq!(code, 0, "{err}");
        let (w, h, got) = png(&out);
        assert_eq!((w, h), (32, 24));
        for (g, v) in got.iter().zip(&want) {
            assert!(
                (*g as i32 - srgb8(*v) as i32).abs() <= 1,
                "{layer}: {g} vs {v}"
            );
        }
    }
    // Depth: divided by its largest value, so the farthest hit is white.
    let out = d.path().join("depth.png");
    let (code, _, err) = run_weft(&["tonemap", s(&exr), "-o", s(&out), "--layer", "depth"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(png(&out).2.iter().max(), Some(&255));
}

#[test]
fn lookup_skips_a_header_writes_one_and_seeds_the_stochastic_filter() {
    let d = tempfile::tempdir().unwrap();
    let tex = d.path().join("t.exr");
    let mut img = weft_synth::Image::new(16, 16, 3);
    for (i, v) in img.data.iter_mut().enumerate() {
        *v = ((i * 37) % 101) as f32 / 100.0;
    }
    img.save(&tex, false).unwrap();
    let fp = d.path().join("fp.csv");
    let mut csv = String::from("u,v,dudx,dvdx,dudy,dvdy\n");
    for k in 0..20 {
        csv += &format!("{},{},0.2,0.05,-0.03,0.1\n", 0.05 * k as f32, 0.3);
    }
    std::fs::write(&fp, csv).unwrap();
    let run = |filter: &str, seed: &str| -> String {
        let out = d.path().join(format!("{filter}_{seed}.csv"));
        let (code, _, err) = run_weft(&[
            "lookup",
            s(&tex),
            "--footprints",
            s(&fp),
            "--filter",
            filter,
            "--seed",
            seed,
            "-o",
            s(&out),
        ]);
        assert_eq!(code, 0, "{err}");
        std::fs::read_to_string(out).unwrap()
    };
    let a = run("stochastic", "1");
    assert!(a.starts_with("r,g,b,texels\n"), "{a}");
    assert_eq!(a.lines().count(), 21);
    assert_eq!(a, run("stochastic", "1"));
    assert_ne!(a, run("stochastic", "2"));
    assert_eq!(run("ewa", "1"), run("ewa", "2"));
}

#[test]
fn albedo_scenes_get_no_lighting_note() {
    let (_d, p) = common::scene_file(
        "a.toml",
        "[film]\nwidth = 8\nheight = 8\nspp = 1\n[integrator]\ntype = \"albedo\"\n\
         [[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n",
    );
    let out = p.with_extension("png");
    let (code, _, err) = run_weft(&["render", s(&p), "-o", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("no camera") && !err.contains("no lights"),
        "{err}"
    );
    let p2 = p.with_file_name("b.toml");
    std::fs::write(
        &p2,
        std::fs::read_to_string(&p)
            .unwrap()
            .replace("albedo", "path"),
    )
    .unwrap();
    let (code, _, err) = run_weft(&["render", s(&p2), "-o", s(&out)]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("no lights; adding a grey sky"), "{err}");
}

#[test]
fn maketx_levels_read_back_from_scenes_and_lookups() {
    let d = tempfile::tempdir().unwrap();
    let checker = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/checker.png");
    let (mip, rip) = (d.path().join("mip.exr"), d.path().join("rip.exr"));
    for (out, extra) in [(&mip, None), (&rip, Some("--ripmap"))] {
        let mut args = vec!["maketx", checker, "-o", s(out)];
        args.extend(extra);
        let (code, _, err) = run_weft(&args);
        assert_eq!(code, 0, "{err}");
    }
    let scene = |tex: &Path, levels: &str, filter: &str| {
        format!(
            "[film]\nwidth = 48\nheight = 32\nspp = 2\n[camera]\neye = [0, 0.3, 0]\ntarget = [0, 0, -6]\n\
             [integrator]\ntype = \"albedo\"\n[textures.t]\npath = \"{}\"\nlevels = \"{levels}\"\nfilter = \"{filter}\"\n\
             [materials.m]\ntype = \"diffuse\"\nalbedo = \"t\"\n\
             [[shapes]]\ntype = \"obj\"\npath = \"{}\"\nmaterial = \"m\"\n",
            tex.display(),
            concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/filters/floor.obj")
        )
    };
    // Pixels only: the headers name the scene files, which differ.
    let render_scene = |text: String, name: &str| -> Vec<f32> {
        let p = d.path().join(name);
        std::fs::write(&p, text).unwrap();
        common::render_bytes(&p, &p.with_extension("exr"));
        weft_render::io::read_rgb_exr(&p.with_extension("exr"))
            .unwrap()
            .2
    };
    // weft's own levels from a file render exactly as the levels weft builds.
    for (file, filter) in [(&mip, "trilinear"), (&rip, "ripmap"), (&rip, "ewa")] {
        let a = render_scene(scene(file, "file", filter), "a.toml");
        let b = render_scene(scene(file, "build", filter), "b.toml");
        assert!(
            a == b,
            "{filter} on {}: the file's levels render differently",
            file.display()
        );
    }
    // Wrong files are refused at the key.
    let p = d.path().join("bad.toml");
    std::fs::write(&p, scene(Path::new(checker), "file", "trilinear")).unwrap();
    let out = d.path().join("bad.exr");
    let e = expect_one_line_failure(&["render", s(&p), "-o", s(&out)], &out);
    assert!(e.contains("levels") && e.contains("has no levels"), "{e}");
    std::fs::write(&p, scene(&mip, "file", "ripmap")).unwrap();
    let e = expect_one_line_failure(&["render", s(&p), "-o", s(&out)], &out);
    assert!(e.contains("needs a ripmap file"), "{e}");
}
