//! The `weft` command: outputs, determinism across thread counts, and atomic writes.

mod common;
use common::*;

const SCENE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/default.toml");

/// The same scene and seed give bit-identical EXR files whatever `--threads` is.
#[test]
fn output_is_bit_identical_across_thread_counts() {
    let dir = tempfile::tempdir().unwrap();
    let mut files = Vec::new();
    for threads in ["1", "2", "3"] {
        let out = dir.path().join(format!("t{threads}.exr"));
        let (code, _, err) = run_weft(&[
            "render",
            SCENE,
            "-o",
            out.to_str().unwrap(),
            "--spp",
            "4",
            "--size",
            "96x54",
            "--threads",
            threads,
            "--aov",
            "albedo,normal,depth",
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
        files.push(std::fs::read(&out).unwrap());
    }
    assert!(
        files[0] == files[1] && files[1] == files[2],
        "renders differ between thread counts"
    );
    // And a different seed gives a different image (the seed is really used).
    let out = dir.path().join("seed.exr");
    let (code, _, _) = run_weft(&[
        "render",
        SCENE,
        "-o",
        out.to_str().unwrap(),
        "--spp",
        "4",
        "--size",
        "96x54",
        "--seed",
        "7",
        "--aov",
        "albedo,normal,depth",
        "-q",
    ]);
    assert_eq!(code, 0);
    assert_ne!(std::fs::read(&out).unwrap(), files[0]);
}

/// EXR output carries RGB plus the requested AOV layers under OpenEXR channel names.
#[test]
fn exr_has_rgb_and_named_aov_layers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("aov.exr");
    let (code, _, err) = run_weft(&[
        "render",
        SCENE,
        "-o",
        out.to_str().unwrap(),
        "--spp",
        "2",
        "--size",
        "64x36",
        "--aov",
        "albedo,normal,depth",
    ]);
    assert_eq!(code, 0, "{err}");
    // The summary line reports time, samples/s and rays/s.
    assert!(err.contains("samples/s") && err.contains("rays/s"), "{err}");
    let img = exr::prelude::read_all_flat_layers_from_file(&out).unwrap();
    let layer = &img.layer_data[0];
    let mut names: Vec<String> = layer
        .channel_data
        .list
        .iter()
        .map(|c| c.name.to_string())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "B", "G", "R", "albedo.B", "albedo.G", "albedo.R", "depth.Z", "normal.X", "normal.Y",
            "normal.Z"
        ]
    );
    assert_eq!(layer.size.width(), 64);
    assert_eq!(layer.size.height(), 36);
    // Depth at the bottom centre pixel is the distance to the floor: positive and finite.
    let depth = layer
        .channel_data
        .list
        .iter()
        .find(|c| c.name.to_string() == "depth.Z")
        .unwrap();
    let v = depth.sample_data.value_by_flat_index(35 * 64 + 32).to_f32();
    assert!(v > 0.5 && v < 5.0, "depth {v}");
}

/// PNG output is sRGB-encoded: a plane of albedo 0.2 under irradiance π (radiance 0.2)
/// encodes to 124 (sRGB of 0.2 ≈ 0.4845).
#[test]
fn png_output_is_srgb_encoded() {
    let (dir, p) = scene_file(
        "p.toml",
        r#"
[film]
width = 8
height = 8
spp = 1
[camera]
eye = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
[integrator]
type = "direct"
[materials.m]
type = "diffuse"
albedo = 0.2
[[shapes]]
type = "quad"
material = "m"
transform = { scale = 10.0 }
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
irradiance = [3.14159265, 3.14159265, 3.14159265]
"#,
    );
    let out = dir.path().join("o.png");
    let (code, _, err) = run_weft(&[
        "render",
        p.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let img = image::open(&out).unwrap().to_rgb8();
    assert_eq!(img.get_pixel(4, 4).0, [124, 124, 124]);
}

/// OBJ and glTF files render directly, with a framing camera and a sky, said in one line each.
#[test]
fn obj_and_gltf_render_directly_with_defaults() {
    let dir = tempfile::tempdir().unwrap();
    for scene in ["scenes/plane.obj", "scenes/box.gltf"] {
        let out = dir.path().join("o.exr");
        let path = format!("{}/{scene}", env!("CARGO_MANIFEST_DIR"));
        let (code, _, err) = run_weft(&[
            "render",
            &path,
            "-o",
            out.to_str().unwrap(),
            "--spp",
            "1",
            "--size",
            "32x32",
        ]);
        assert_eq!(code, 0, "{scene}: {err}");
        assert!(
            err.contains("no camera") || scene.ends_with(".gltf"),
            "{scene}: {err}"
        );
        assert!(err.contains("no lights"), "{scene}: {err}");
        let (w, h, px) = weft_render::io::read_rgb_exr(&out).unwrap();
        assert_eq!((w, h), (32, 32), "{scene}");
        assert!(
            px.iter().all(|v| v.is_finite()),
            "{scene}: non-finite pixels"
        );
        if scene.ends_with(".gltf") {
            // The box is framed: a good part of the image is not the sky's colour.
            let sky = &px[0..3];
            let object = px
                .chunks_exact(3)
                .filter(|p| (0..3).any(|c| (p[c] - sky[c]).abs() > 1e-3))
                .count();
            assert!(
                object > w * h / 10,
                "{scene}: {object} pixels show the model"
            );
        }
    }
}

/// `weft filters` writes images, FLIP maps, report.json and report.html, and prints a table;
/// `--frames` adds a flicker figure per filter.
#[test]
fn filters_evaluator_writes_its_report() {
    let dir = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/filters/grazing.toml");
    let out = dir.path().join("rep");
    let (code, stdout, err) = run_weft(&[
        "filters",
        scene,
        "--out",
        out.to_str().unwrap(),
        "--filters",
        "bilinear,ewa",
        "--gt-spp",
        "32",
        "--frames",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("ewa") && stdout.contains("report:"),
        "{stdout}"
    );
    for f in [
        "report.json",
        "report.html",
        "ground_truth.exr",
        "ground_truth.png",
        "ewa_center.png",
        "ewa_center_flip.png",
        "ewa_sobol.png",
        "bilinear_sobol.exr",
        "bilinear_center.exr",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let json = std::fs::read_to_string(out.join("report.json")).unwrap();
    for key in [
        "\"rmse\"",
        "\"psnr\"",
        "\"ssim\"",
        "\"flip_mean\"",
        "\"flip_p95\"",
        "\"render_s\"",
        "\"texels_per_lookup\"",
        "\"flicker\"",
        "\"sampler\": \"center\"",
        "\"sampler\": \"sobol\"",
    ] {
        assert!(json.contains(key), "{key} missing from report.json");
    }
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("<svg")
            && html.contains("ewa_center_flip.png")
            && html.contains("tonemapping")
    );
}

/// `--stats` prints, per filter used, texels per lookup and pyramid memory.
#[test]
fn render_stats_report_texels_and_pyramid_memory() {
    let dir = tempfile::tempdir().unwrap();
    let scene = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/filters/grazing.toml");
    let out = dir.path().join("s.exr");
    let (code, _, err) = run_weft(&[
        "render",
        scene,
        "-o",
        out.to_str().unwrap(),
        "--spp",
        "1",
        "--filter",
        "ewa",
        "--stats",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let row = err
        .lines()
        .find(|l| l.starts_with("ewa"))
        .unwrap_or_else(|| panic!("{err}"));
    let cols: Vec<&str> = row.split_whitespace().collect();
    let texels: f64 = cols[2].parse().unwrap();
    // EWA reads one level finer than the minor axis's (`ewa::LEVEL_BIAS`): measured 55 per
    // lookup on this scene at 1 spp.
    assert!(texels > 4.0 && texels < 80.0, "{row}");
    // The 256² RGBA-float checker's mipmap: 256²·16 B · 4/3 ≈ 1.33 MiB.
    assert!(row.contains("1.33 MiB"), "{row}");
}

/// `weft export mitsuba` writes scene.xml with the conventions that keep the two renderers
/// comparable, and every file it refers to.
#[test]
fn mitsuba_export_keeps_the_conventions() {
    let dir = tempfile::tempdir().unwrap();
    for (scene, filter) in [("default.toml", "gaussian"), ("cornell.toml", "box")] {
        let out = dir.path().join(scene);
        let path = format!("{}/scenes/{scene}", env!("CARGO_MANIFEST_DIR"));
        let (code, _, err) = run_weft(&["export", "mitsuba", &path, out.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        let xml = std::fs::read_to_string(out.join("scene.xml")).unwrap();
        for want in [
            "component_format\" value=\"float32\"",
            &format!("<rfilter type=\"{filter}\"/>"),
            "fov_axis",
            "<bsdf type=\"twosided\">",
        ] {
            assert!(xml.contains(want), "{scene}: `{want}` missing");
        }
        // Every referenced file exists.
        for part in xml.split("name=\"filename\" value=\"").skip(1) {
            let file = part.split('"').next().unwrap();
            assert!(out.join(file).exists(), "{scene}: {file} missing");
        }
    }
    let cornell = std::fs::read_to_string(dir.path().join("cornell.toml/scene.xml")).unwrap();
    assert_eq!(cornell.matches("<emitter type=\"area\">").count(), 1);
    assert!(cornell.contains("max_depth\" value=\"8\""));
    let default = std::fs::read_to_string(dir.path().join("default.toml/scene.xml")).unwrap();
    assert!(
        default.contains("int_ior\" value=\"1.5\"") && default.contains("ext_ior\" value=\"1\"")
    );
    assert!(
        default.contains("filter_type\" value=\"bilinear\""),
        "non-Mitsuba filters export as bilinear"
    );
    // The checker is baked to a linear EXR of its own size; the floor keeps its 2 triangles.
    let img =
        exr::prelude::read_all_flat_layers_from_file(dir.path().join("default.toml/texture0.exr"))
            .unwrap();
    assert_eq!(
        (
            img.layer_data[0].size.width(),
            img.layer_data[0].size.height()
        ),
        (256, 256)
    );
    let obj = std::fs::read_to_string(dir.path().join("default.toml/mesh0.obj")).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("f ")).count(), 2);
    assert!(
        obj.contains("vt 30 30"),
        "uvs written as weft has them (Mitsuba flips OBJ v itself)"
    );
    // `--filter point` exports nearest lookups.
    let out = dir.path().join("point");
    let path = format!("{}/scenes/default.toml", env!("CARGO_MANIFEST_DIR"));
    let (code, _, _) = run_weft(&[
        "export",
        "mitsuba",
        &path,
        out.to_str().unwrap(),
        "--filter",
        "point",
    ]);
    assert_eq!(code, 0);
    assert!(std::fs::read_to_string(out.join("scene.xml"))
        .unwrap()
        .contains("filter_type\" value=\"nearest\""));
}

/// `weft compare` with variance layers: two seeds of the same scene pass the Welch test, a 2%
/// brighter environment fails it (exit 1); the sphere fills the frame, so every pixel is a
/// noisy estimate and the decision is purely statistical.
#[test]
fn compare_passes_the_null_and_detects_a_two_percent_bias() {
    let scene = |radiance: f32| {
        format!(
            "[film]\nwidth = 24\nheight = 24\nspp = 4096\n[camera]\neye = [0.0, 0.0, 4.0]\ntarget = [0.0, 0.0, 0.0]\nfov = 20.0\n\
             [integrator]\ntype = \"path\"\nmax_depth = 4\n[materials.m]\ntype = \"diffuse\"\nalbedo = [0.7, 0.5, 0.3]\n\
             [[shapes]]\ntype = \"sphere\"\nmaterial = \"m\"\n[[lights]]\ntype = \"constant\"\nradiance = [{radiance}, {radiance}, {radiance}]\n"
        )
    };
    let dir = tempfile::tempdir().unwrap();
    let (s1, s2) = (dir.path().join("a.toml"), dir.path().join("b.toml"));
    std::fs::write(&s1, scene(1.0)).unwrap();
    std::fs::write(&s2, scene(1.02)).unwrap();
    let render = |s: &std::path::Path, seed: &str, out: &str| {
        let o = dir.path().join(out);
        let (code, _, err) = run_weft(&[
            "render",
            s.to_str().unwrap(),
            "-o",
            o.to_str().unwrap(),
            "--aov",
            "variance",
            "--seed",
            seed,
            // The Welch test needs unbiased per-pixel variances: independent samples.
            "--sampler",
            "independent",
            "-q",
        ]);
        assert_eq!(code, 0, "{err}");
        o
    };
    let a = render(&s1, "1", "a.exr");
    let b = render(&s1, "2", "b.exr");
    let c = render(&s2, "3", "c.exr");
    let spp = ["--spp-a", "4096", "--spp-b", "4096"];
    let (code, out, _) = run_weft(
        &[
            &["compare", a.to_str().unwrap(), b.to_str().unwrap()],
            &spp[..],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "null test failed: {out}");
    assert!(out.contains("PASS"), "{out}");
    let (code, out, _) = run_weft(
        &[
            &[
                "compare",
                a.to_str().unwrap(),
                c.to_str().unwrap(),
                "--json",
            ],
            &spp[..],
        ]
        .concat(),
    );
    assert_eq!(code, 1, "2% bias not detected: {out}");
    assert!(
        out.contains("\"passed\": false") && out.contains("\"flip_mean\""),
        "{out}"
    );
    // Samples are drawn from the pixel filter, never shared between pixels: a Gaussian render
    // has a variance layer too.
    let g = dir.path().join("g.toml");
    std::fs::write(
        &g,
        scene(1.0).replace("spp = 4096", "spp = 4\npixel_filter = \"gaussian\""),
    )
    .unwrap();
    let (code, _, err) = run_weft(&[
        "render",
        g.to_str().unwrap(),
        "-o",
        dir.path().join("g.exr").to_str().unwrap(),
        "--aov",
        "variance",
    ]);
    assert_eq!(code, 0, "{err}");
    let var = weft_render::io::exr::read_exr_channels(
        &dir.path().join("g.exr"),
        ["variance.R", "variance.G", "variance.B"],
    )
    .unwrap();
    assert!(var.is_some_and(|(_, _, v)| v.iter().any(|&x| x > 0.0)));
}
