//! Bad input: one clear line naming the file (and line:column for TOML), exit code 2, no
//! panic, and the previous output left untouched.

mod common;
use common::*;
use std::path::Path;

const DATA: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data");

/// Renders `scene` over an existing output file and checks the failure contract.
/// Returns the error line.
fn expect_failure(scene: &Path, extra: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("keep.exr");
    std::fs::write(&out, b"previous render").unwrap();
    let mut args = vec![
        "render",
        scene.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, stdout, stderr) = run_weft(&args);
    assert_eq!(code, 2, "exit code for {scene:?}: stderr {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "want one line, got {stderr:?} / {stdout:?}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert_eq!(
        std::fs::read(&out).unwrap(),
        b"previous render",
        "the old output was touched"
    );
    let leftovers: Vec<_> = std::fs::read_dir(dir.path()).unwrap().collect();
    assert_eq!(leftovers.len(), 1, "temporary files left behind");
    lines[0].to_string()
}

fn write(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

const MINIMAL: &str =
    "[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n[[shapes]]\ntype = \"sphere\"\n";

#[test]
fn malformed_toml_names_line_and_column() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "bad.toml", "[film]\nwidth = 256\nheight = = 3\n");
    let e = expect_failure(&p, &[]);
    assert!(e.contains("bad.toml:3:"), "{e}");
}

#[test]
fn unknown_key_names_key_table_and_position() {
    let d = tempfile::tempdir().unwrap();
    let p = write(
        d.path(),
        "k.toml",
        &format!("[film]\nwidth = 16\nwidht = 16\n{MINIMAL}"),
    );
    let e = expect_failure(&p, &[]);
    assert!(
        e.contains("k.toml:3:1") && e.contains("widht") && e.contains("[film]"),
        "{e}"
    );
    let p = write(
        d.path(),
        "k2.toml",
        &format!("{MINIMAL}radius = 1.0\ncolour = [1.0, 0.0, 0.0]\n"),
    );
    let e = expect_failure(&p, &[]);
    assert!(
        e.contains("colour") && e.contains("[[shapes]] #1") && e.contains("k2.toml:7:"),
        "{e}"
    );
}

#[test]
fn key_of_another_type_is_rejected() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "t.toml", "[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n[[shapes]]\ntype = \"quad\"\nradius = 2.0\n");
    let e = expect_failure(&p, &[]);
    assert!(e.contains("radius") && e.contains("quad"), "{e}");
}

#[test]
fn missing_files_are_named() {
    let d = tempfile::tempdir().unwrap();
    let e = expect_failure(&d.path().join("nope.toml"), &[]);
    assert!(e.contains("nope.toml"), "{e}");
    let p = write(
        d.path(),
        "m.toml",
        &format!("{MINIMAL}[textures.t]\npath = \"missing.png\"\n"),
    );
    let e = expect_failure(&p, &[]);
    assert!(e.contains("missing.png"), "{e}");
    let p = write(
        d.path(),
        "o.toml",
        "[[shapes]]\ntype = \"obj\"\npath = \"gone.obj\"\n",
    );
    let e = expect_failure(&p, &[]);
    assert!(e.contains("gone.obj"), "{e}");
}

#[test]
fn corrupt_image_is_named() {
    let d = tempfile::tempdir().unwrap();
    // A PNG signature followed by garbage, and a truncated copy of a real PNG.
    std::fs::write(
        d.path().join("garbage.png"),
        b"\x89PNG\r\n\x1a\nthis is not a png",
    )
    .unwrap();
    let real = std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/checker.png")).unwrap();
    std::fs::write(d.path().join("cut.png"), &real[..real.len() / 2]).unwrap();
    for name in ["garbage.png", "cut.png"] {
        let p = write(
            d.path(),
            "c.toml",
            &format!("{MINIMAL}[textures.t]\npath = \"{name}\"\n"),
        );
        let e = expect_failure(&p, &[]);
        assert!(e.contains(name) && e.contains("decode"), "{e}");
    }
}

#[test]
fn obj_with_out_of_range_indices_or_nan_vertices() {
    let d = tempfile::tempdir().unwrap();
    let p = write(d.path(), "idx.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n");
    let e = expect_failure(&p, &[]);
    assert!(e.contains("idx.obj"), "{e}");
    let p = write(
        d.path(),
        "nan.obj",
        "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let e = expect_failure(&p, &[]);
    assert!(e.contains("nan.obj") && e.contains("non-finite"), "{e}");
    let p = write(
        d.path(),
        "inf.obj",
        "v 0 0 0\nv inf 0 0\nv 0 1 0\nf 1 2 3\n",
    );
    let e = expect_failure(&p, &[]);
    assert!(e.contains("non-finite"), "{e}");
}

#[test]
fn zero_and_absurd_sizes_are_refused() {
    let d = tempfile::tempdir().unwrap();
    for (film, what) in [
        ("width = 0", "width"),
        ("height = 20000", "height"),
        ("spp = 2000000", "spp"),
        ("spp = 0", "spp"),
    ] {
        let p = write(d.path(), "s.toml", &format!("[film]\n{film}\n{MINIMAL}"));
        let e = expect_failure(&p, &[]);
        assert!(e.contains("s.toml:2:") && e.contains(what), "{e}");
    }
    let ok = write(d.path(), "ok.toml", MINIMAL);
    for args in [
        ["--size", "0x10"],
        ["--size", "16385x16"],
        ["--spp", "0"],
        ["--spp", "1048577"],
    ] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("o.exr");
        let (code, _, err) = run_weft(&[
            "render",
            ok.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            args[0],
            args[1],
        ]);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert!(!out.exists());
    }
}

#[test]
fn broken_gltf_files_from_assimp_are_refused() {
    let cases = [
        "IndexOutOfRange/IndexOutOfRange.gltf",
        "IndexOutOfRange/AllIndicesOutOfRange.gltf",
        "MissingBin/BoxTextured.gltf",
        "wrongTypes/badArray.gltf",
        "wrongTypes/badExtension.gltf",
        "wrongTypes/badNumber.gltf",
        "wrongTypes/badObject.gltf",
        "wrongTypes/badString.gltf",
        "wrongTypes/badUint.gltf",
    ];
    for c in cases {
        let p = Path::new(DATA).join("gltf-broken").join(c);
        let e = expect_failure(&p, &[]);
        let file = Path::new(c).file_name().unwrap().to_str().unwrap();
        assert!(e.contains(file), "{c}: {e}");
    }
    let e = expect_failure(
        &Path::new(DATA).join("gltf-broken/MissingBin/BoxTextured.gltf"),
        &[],
    );
    assert!(e.contains("BoxTextured0.bin"), "{e}");
}

#[test]
fn unknown_output_type_and_aov_are_refused() {
    let d = tempfile::tempdir().unwrap();
    let ok = write(d.path(), "ok.toml", MINIMAL);
    let (code, _, err) = run_weft(&[
        "render",
        ok.to_str().unwrap(),
        "-o",
        d.path().join("o.tiff").to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("o.tiff"), "{err}");
    let (code, _, err) = run_weft(&[
        "render",
        ok.to_str().unwrap(),
        "-o",
        d.path().join("o.exr").to_str().unwrap(),
        "--aov",
        "albedo,speed",
    ]);
    assert_eq!(code, 2);
    assert!(err.contains("speed"), "{err}");
}
