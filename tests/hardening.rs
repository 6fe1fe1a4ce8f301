//! The hardening contract (RELIABILITY.md), one test per class of hostile input: exit code 2,
//! one line naming the file, no panic text, the old output untouched, no temporary files left,
//! and every written image finite. The write path under faults (classes 7 and 8) is in
//! `write_path.rs`.

mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// A scene in `dir`, `name`, of a sphere whose diffuse albedo is texture `t` given by `table`.
fn sphere_scene(dir: &Path, name: &str, table: &str) -> PathBuf {
    let scene = dir.join(name);
    std::fs::write(
        &scene,
        format!(
            "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n[textures.t]\n{table}\n\
             [materials.m]\ntype = \"diffuse\"\nalbedo = \"t\"\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"m\"\n"
        ),
    )
    .unwrap();
    scene
}

fn box_gltf() -> serde_json::Value {
    let text = std::fs::read_to_string(Path::new(ROOT).join("scenes/box.gltf")).unwrap();
    serde_json::from_str(&text).unwrap()
}

/// Writes a glTF document beside a copy of its image and renders it, expecting failure.
fn gltf_failure(doc: &serde_json::Value) -> String {
    let (d, out) = out_dir("exr");
    std::fs::copy(
        Path::new(ROOT).join("scenes/checker.png"),
        d.path().join("checker.png"),
    )
    .unwrap();
    let scene = d.path().join("s.gltf");
    std::fs::write(&scene, serde_json::to_string(doc).unwrap()).unwrap();
    let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out), "--spp", "1"], &out);
    assert!(e.contains("s.gltf"), "{e}");
    e
}

#[test]
fn class_1_gltf_node_cycles_are_refused_at_once() {
    let mut g = box_gltf();
    g["nodes"][0]["children"] = serde_json::json!([1]);
    g["nodes"][1]["children"] = serde_json::json!([0]);
    weft_bin(); // built (once) before the clock starts
    let t = Instant::now();
    let e = gltf_failure(&g);
    assert!(
        e.contains("more than one parent") || e.contains("own descendant"),
        "{e}"
    );
    assert!(t.elapsed() < Duration::from_secs(20));
    let mut g = box_gltf();
    g["nodes"][0]["children"] = serde_json::json!([0]);
    let e = gltf_failure(&g);
    assert!(e.contains("trees"), "{e}");
}

/// CRC-32 of the PNG specification (to forge headers in tests).
fn crc32(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
    }
    !c
}

/// A few hundred bytes of PNG whose header claims `w` × `h`.
fn huge_png(w: u32, h: u32) -> Vec<u8> {
    let mut png = Vec::new();
    image::RgbImage::new(4, 4)
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    png[16..20].copy_from_slice(&w.to_be_bytes());
    png[20..24].copy_from_slice(&h.to_be_bytes());
    let crc = crc32(&png[12..29]);
    png[29..33].copy_from_slice(&crc.to_be_bytes());
    png
}

#[test]
fn class_2_images_claiming_huge_sizes_are_refused_before_decoding() {
    let (d, out) = out_dir("exr");
    let tex = d.path().join("huge.png");
    std::fs::write(&tex, huge_png(40000, 20000)).unwrap();
    let scene = sphere_scene(d.path(), "s.toml", "type = \"image\"\npath = \"huge.png\"");
    let args = ["render", s(&scene), "-o", s(&out), "--max-memory", "4G"];
    let e = expect_one_line_failure(&args, &out);
    assert!(e.contains("huge.png") && e.contains("40000×20000"), "{e}");
    assert!(e.contains("memory limit of 4.0 GiB"), "{e}");
    // The synthesis loader refuses the same file the same way.
    let (_d2, out2) = out_dir("png");
    let args = [
        "synth",
        "quilt",
        s(&tex),
        "-o",
        s(&out2),
        "--size",
        "32x32",
        "--max-memory",
        "4G",
    ];
    let e = expect_one_line_failure(&args, &out2);
    assert!(e.contains("huge.png") && e.contains("memory limit"), "{e}");
    // An EXR whose data window is enormous.
    let mut exr = Vec::new();
    image::DynamicImage::ImageRgb32F(image::Rgb32FImage::new(4, 4))
        .write_to(
            &mut std::io::Cursor::new(&mut exr),
            image::ImageFormat::OpenExr,
        )
        .unwrap();
    let key = b"dataWindow\0box2i\0";
    let at = exr.windows(key.len()).position(|w| w == key).unwrap() + key.len() + 4;
    exr[at + 8..at + 12].copy_from_slice(&300_000i32.to_le_bytes());
    exr[at + 12..at + 16].copy_from_slice(&300_000i32.to_le_bytes());
    let bad = d.path().join("window.exr");
    std::fs::write(&bad, &exr).unwrap();
    let (_d3, out3) = out_dir("png");
    let args = ["synth", "quilt", s(&bad), "-o", s(&out3), "--size", "32x32"];
    let e = expect_one_line_failure(&args, &out3);
    assert!(e.contains("window.exr"), "{e}");
}

#[test]
fn class_3_mtl_colours_with_too_few_numbers() {
    let (d, out) = out_dir("png");
    std::fs::write(d.path().join("m.mtl"), "newmtl a\nKd 0.5 0.5\n").unwrap();
    let obj = d.path().join("m.obj");
    std::fs::write(
        &obj,
        "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n",
    )
    .unwrap();
    let e = expect_one_line_failure(&["render", s(&obj), "-o", s(&out)], &out);
    assert!(
        e.contains("m.mtl:2:1") && e.contains("three numbers"),
        "{e}"
    );
}

#[test]
fn class_4_gltf_accessors_the_crate_does_not_validate() {
    let g = box_gltf();
    let pos = g["meshes"][0]["primitives"][0]["attributes"]["POSITION"]
        .as_u64()
        .unwrap() as usize;
    let view = g["accessors"][pos]["bufferView"].as_u64().unwrap() as usize;
    let mut small_stride = g.clone();
    small_stride["bufferViews"][view]["byteStride"] = serde_json::json!(4);
    let e = gltf_failure(&small_stride);
    assert!(e.contains("byte stride of 4"), "{e}");
    let idx = g["meshes"][0]["primitives"][0]["indices"].as_u64().unwrap() as usize;
    let mut float_indices = g.clone();
    float_indices["accessors"][idx]["componentType"] = serde_json::json!(5126);
    let e = gltf_failure(&float_indices);
    assert!(e.contains("indices") && e.contains("F32"), "{e}");
    let mut no_accessors = g.clone();
    no_accessors.as_object_mut().unwrap().remove("accessors");
    gltf_failure(&no_accessors);
    let mut too_many = g.clone();
    let count = too_many["accessors"][pos]["count"].as_u64().unwrap();
    too_many["accessors"][pos]["count"] = serde_json::json!(count * 1000);
    let e = gltf_failure(&too_many);
    assert!(e.contains("runs past the end"), "{e}");
}

fn nan_exemplar(dir: &Path) -> PathBuf {
    let mut img = image::Rgb32FImage::from_pixel(16, 16, image::Rgb([0.5, 0.5, 0.5]));
    img.put_pixel(3, 5, image::Rgb([f32::NAN, 0.0, 0.0]));
    img.put_pixel(4, 5, image::Rgb([f32::INFINITY, 0.0, 0.0]));
    let p = dir.join("nan.exr");
    image::DynamicImage::ImageRgb32F(img).save(&p).unwrap();
    p
}

#[test]
fn class_5_non_finite_exemplars_are_refused_by_every_method() {
    let d = tempfile::tempdir().unwrap();
    let ex = nan_exemplar(d.path());
    for method in ["optimize", "graphcut", "tile-blend", "quilt"] {
        let (_o, out) = out_dir("exr");
        let args = ["synth", method, s(&ex), "-o", s(&out), "--size", "32x32"];
        let e = expect_one_line_failure(&args, &out);
        assert!(
            e.contains("nan.exr") && e.contains("texel (3, 5) is NaN"),
            "{method}: {e}"
        );
    }
    let (_o, out) = out_dir("wvol");
    let args = [
        "synth",
        "solid",
        s(&ex),
        "-o",
        s(&out),
        "--size",
        "32x32x32",
    ];
    let e = expect_one_line_failure(&args, &out);
    assert!(e.contains("nan.exr"), "{e}");
    // The same exemplar as a scene's volume texture, and as an image texture.
    for table in [
        "type = \"volume\"\nexemplar = \"nan.exr\"\nresolution = [32, 32, 32]",
        "type = \"image\"\npath = \"nan.exr\"",
    ] {
        let scene = sphere_scene(d.path(), "v.toml", table);
        let (_o, out) = out_dir("exr");
        let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
        assert!(e.contains("nan.exr") && e.contains("finite"), "{e}");
    }
}

#[test]
fn class_6_parameters_that_overflow_are_named() {
    let (_d, out) = out_dir("png");
    for (flag, value) in [("--lacunarity", "1e30"), ("--frequency", "1e30")] {
        let args = [
            "procedural",
            "fbm",
            "-o",
            s(&out),
            "--size",
            "16x16",
            flag,
            value,
        ];
        let e = expect_one_line_failure(&args, &out);
        assert!(e.contains(&flag[2..]) && e.contains("finest octave"), "{e}");
    }
    let args = [
        "procedural",
        "fbm",
        "-o",
        s(&out),
        "--size",
        "16x16",
        "--persistence",
        "nan",
    ];
    let e = expect_one_line_failure(&args, &out);
    assert!(e.contains("persistence") && e.contains("finite"), "{e}");
    let d = tempfile::tempdir().unwrap();
    for (table, key) in [
        ("pattern = \"fbm\"\nsolid = true\nscale = 1e30", "scale"),
        (
            "pattern = \"fbm\"\nresolution = [16, 16]\nfrequency = 1e30",
            "frequency",
        ),
        (
            "pattern = \"marble\"\nresolution = [16, 16]\nstripes = 1e38",
            "stripes",
        ),
        (
            "pattern = \"fbm\"\nresolution = [16, 16]\nlacunarity = inf",
            "lacunarity",
        ),
    ] {
        let table = format!("type = \"procedural\"\n{table}");
        let scene = sphere_scene(d.path(), "p.toml", &table);
        let (_o, out) = out_dir("exr");
        let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
        assert!(e.contains("p.toml:") && e.contains(key), "{key}: {e}");
    }
    // In range, every layer of the render is finite, albedo included.
    let (_o, out) = out_dir("exr");
    let scene = Path::new(ROOT).join("scenes/solid.toml");
    let (code, _, err) = run_weft(&[
        "render",
        s(&scene),
        "-o",
        s(&out),
        "--spp",
        "2",
        "--size",
        "48x32",
        "--aov",
        "albedo,normal,depth",
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let img = exr::prelude::read_all_flat_layers_from_file(&out).unwrap();
    let values: usize = img.layer_data[0]
        .channel_data
        .list
        .iter()
        .map(|c| {
            let n = c.sample_data.len();
            assert!(
                (0..n).all(|i| c.sample_data.value_by_flat_index(i).to_f32().is_finite()),
                "{} has non-finite values",
                c.name
            );
            n
        })
        .sum();
    assert_eq!(values, 48 * 32 * 10);
}

#[test]
fn class_10_fifos_and_bad_outputs_fail_at_once() {
    let d = tempfile::tempdir().unwrap();
    let fifo = d.path().join("scene.toml");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if made.is_ok_and(|s| s.success()) {
        let (_o, out) = out_dir("exr");
        weft_bin(); // built (once) before the clock starts
        let t = Instant::now();
        let e = expect_one_line_failure(&["render", s(&fifo), "-o", s(&out)], &out);
        assert!(e.contains("not a regular file"), "{e}");
        assert!(t.elapsed() < Duration::from_secs(20));
        let (_o, out) = out_dir("png");
        let fifo_ex = d.path().join("ex.png");
        std::process::Command::new("mkfifo")
            .arg(&fifo_ex)
            .status()
            .unwrap();
        let args = [
            "synth",
            "quilt",
            s(&fifo_ex),
            "-o",
            s(&out),
            "--size",
            "32x32",
        ];
        let e = expect_one_line_failure(&args, &out);
        assert!(e.contains("not a regular file"), "{e}");
    }
    // Outputs are checked before a render that would take minutes.
    let scene = Path::new(ROOT).join("scenes/cornell.toml");
    let missing = d.path().join("no/such/folder/out.exr");
    weft_bin(); // built (once) before the clock starts
    let t = Instant::now();
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&missing), "--spp", "100000"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("does not exist") && err.lines().count() == 1,
        "{err}"
    );
    assert!(t.elapsed() < Duration::from_secs(20), "{:?}", t.elapsed());
    let folder = d.path().join("a.exr");
    std::fs::create_dir(&folder).unwrap();
    let (code, _, err) = run_weft(&["render", s(&scene), "-o", s(&folder), "--spp", "100000"]);
    assert_eq!(code, 2);
    assert!(err.contains("is a directory"), "{err}");
}

#[test]
fn class_11_memory_is_estimated_and_refused_with_both_figures() {
    let scene = Path::new(ROOT).join("scenes/default.toml");
    let (_d, out) = out_dir("exr");
    let args = [
        "render",
        s(&scene),
        "-o",
        s(&out),
        "--size",
        "16384x16384",
        "--pixel-filter",
        "box",
        "--aov",
        "albedo,normal,depth,variance",
        "--max-memory",
        "16G",
    ];
    let e = expect_one_line_failure(&args, &out);
    assert!(e.contains("16384×16384 with 13 channels"), "{e}");
    assert!(
        e.contains("needs about 80.0 GiB, more than the memory limit of 16.0 GiB"),
        "{e}"
    );
    let args = [
        "render",
        s(&scene),
        "-o",
        s(&out),
        "--size",
        "16384x16384",
        "--max-memory",
        "8G",
    ];
    let e = expect_one_line_failure(&args, &out);
    assert!(
        e.contains("with 3 channels") && e.contains("limit of 8.0 GiB"),
        "{e}"
    );
    // Synthesis sizes, naming the output.
    let ex = Path::new(ROOT).join("scenes/textures/brick.png");
    let (_d, out) = out_dir("png");
    let args = [
        "synth",
        "quilt",
        s(&ex),
        "-o",
        s(&out),
        "--size",
        "16384x16384",
        "--max-memory",
        "1G",
    ];
    let e = expect_one_line_failure(&args, &out);
    assert!(
        e.contains("out.png") && e.contains("synthesizing a 16384×16384"),
        "{e}"
    );
    // Textures.
    let (_d, out) = out_dir("exr");
    let args = ["render", s(&scene), "-o", s(&out), "--max-memory", "1M"];
    let e = expect_one_line_failure(&args, &out);
    assert!(e.contains("memory limit of 1.0 MiB"), "{e}");
}

#[test]
fn class_13_messages_are_one_escaped_line() {
    let (d, out) = out_dir("exr");
    // Argument errors: one line, not clap's usage block.
    let e = expect_one_line_failure(&["render", "x.toml", "-o", s(&out), "--bogus"], &out);
    assert!(e.contains("--bogus") && e.contains("weft --help"), "{e}");
    let e = expect_one_line_failure(&["render", "x.toml", "-o", s(&out), "--spp", "0"], &out);
    assert!(e.contains("--spp"), "{e}");
    // Control bytes from the input are escaped, not echoed.
    let scene = d.path().join("ctl.toml");
    std::fs::write(&scene, "[film]\nwidth = \"\u{1b}[31mred\"\n").unwrap();
    let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
    assert!(e.contains("ctl.toml:2:"), "{e}");
    // A key holding an escape character (TOML's \u001b) is echoed escaped.
    let scene = d.path().join("key.toml");
    let toml = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n[[shapes]]\ntype = \"sphere\"\n\"w\\u001b[31m\" = 1\n";
    std::fs::write(&scene, toml).unwrap();
    let e = expect_one_line_failure(&["render", s(&scene), "-o", s(&out)], &out);
    assert!(e.contains("key.toml:") && e.contains("\\u{1b}[31m"), "{e}");
    // A file name with a newline stays on one line.
    let odd = d.path().join("two\nlines.toml");
    std::fs::write(&odd, "[film]\nwidth = = 1\n").unwrap();
    let e = expect_one_line_failure(&["render", s(&odd), "-o", s(&out)], &out);
    assert!(e.contains("two\\nlines.toml"), "{e}");
    // Synthesis size errors name the file being made.
    let ex = Path::new(ROOT).join("scenes/textures/brick.png");
    let (_o, out2) = out_dir("png");
    let args = [
        "synth",
        "inverse",
        s(&ex),
        "-o",
        s(&out2),
        "--size",
        "4000x4000",
    ];
    let e = expect_one_line_failure(&args, &out2);
    assert!(e.contains("out.png") && e.contains("4000x4000"), "{e}");
    let args = [
        "synth",
        "graphcut",
        s(&ex),
        "-o",
        s(&out2),
        "--size",
        "64x64",
        "--patch",
        "3000",
    ];
    let e = expect_one_line_failure(&args, &out2);
    assert!(e.contains("out.png: patch 3000"), "{e}");
}

/// A reader that goes away (`weft … | head -1`) ends weft quietly, not in a panic.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let ex = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenes/textures/pebbles_color.png"
    );
    let mut child = std::process::Command::new(weft_bin())
        .args(["synth-eval", ex, ex, "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(out.status.code(), Some(0), "{err}");
}
