//! Conformance over third-party assets: the Open Asset Import Library's test models (Debian's
//! `assimp-testmodels`, which `.ci/run` unpacks into `target/assimp-testmodels`). Every glTF 2.0
//! and OBJ file either renders or fails with a clean one-line error naming the file (exit 2,
//! no panic); the well-formed sample models must render.
//!
//! Where the package is not unpacked (a plain `cargo test` on a machine without it, or a
//! machine where apt cannot fetch it) the tests say they are skipped and pass.

mod common;
use common::{run_weft, s};
use std::path::{Path, PathBuf};

/// The models folder: `$WEFT_ASSIMP_MODELS`, the unpacked package in target/, or the
/// installed package.
fn models() -> Option<PathBuf> {
    let candidates = [
        std::env::var_os("WEFT_ASSIMP_MODELS").map(PathBuf::from),
        Some(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("target/assimp-testmodels/usr/share/assimp/models"),
        ),
        Some(PathBuf::from("/usr/share/assimp/models")),
    ];
    let found = candidates.into_iter().flatten().find(|p| p.is_dir());
    if found.is_none() {
        eprintln!(
            "skipped: Debian's assimp-testmodels not found (run .ci/run, or `apt-get download \
             assimp-testmodels && dpkg -x assimp-testmodels_*.deb target/assimp-testmodels`)"
        );
    }
    found
}

/// Every file under `dir` whose extension is one of `exts`, sorted.
fn files(dir: &Path, exts: &[&str]) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_owned()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).into_iter().flatten().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p
                .extension()
                .and_then(|x| x.to_str())
                .is_some_and(|x| exts.contains(&x.to_ascii_lowercase().as_str()))
            {
                out.push(p);
            }
        }
    }
    out.sort();
    out
}

/// Renders every file at 64×48, 1 spp; returns the ones that rendered. A failure must be one
/// line naming the file, with exit code 2.
fn render_all(files: &[PathBuf]) -> Vec<PathBuf> {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    let mut rendered = Vec::new();
    for f in files {
        let _ = std::fs::remove_file(&out);
        let (code, _, err) = run_weft(&[
            "render",
            s(f),
            "-o",
            s(&out),
            "--size",
            "64x48",
            "--spp",
            "1",
            "--quiet",
        ]);
        match code {
            0 => {
                let img = image::open(&out)
                    .unwrap_or_else(|e| panic!("{}: rendered, but the PNG: {e}", f.display()));
                assert_eq!((img.width(), img.height()), (64, 48), "{}", f.display());
                rendered.push(f.clone());
            }
            2 => {
                let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("note:")).collect();
                assert_eq!(lines.len(), 1, "{}: not one line:\n{err}", f.display());
                // The file, or one it refers to (an MTL library, a buffer) beside it.
                let folder = s(f.parent().unwrap());
                assert!(
                    lines[0].starts_with("error: ") && lines[0].contains(folder),
                    "{}: the error does not name the file: {}",
                    f.display(),
                    lines[0]
                );
                assert!(!out.exists(), "{}: failed but wrote output", f.display());
            }
            c => panic!("{}: exit code {c}:\n{err}", f.display()),
        }
    }
    rendered
}

/// Asserts every file whose path ends in one of `must` is among `rendered`.
fn check_rendered(rendered: &[PathBuf], all: &[PathBuf], must: &[&str]) {
    for m in must {
        assert!(all.iter().any(|p| p.ends_with(m)), "the package has no {m}");
        assert!(
            rendered.iter().any(|p| p.ends_with(m)),
            "{m} did not render"
        );
    }
}

#[test]
fn every_gltf_model_renders_or_fails_in_one_line() {
    let Some(m) = models() else { return };
    let all = files(&m.join("glTF2"), &["gltf", "glb"]);
    assert!(all.len() >= 40, "only {} glTF files", all.len());
    let rendered = render_all(&all);
    check_rendered(
        &rendered,
        &all,
        &[
            "2CylinderEngine-glTF-Binary/2CylinderEngine.glb",
            "BoxTextured-glTF/BoxTextured.gltf",
            "BoxTextured-glTF-Binary/BoxTextured.glb",
            "BoxTextured-glTF-Embedded/BoxTextured.gltf",
            "BoxTexcoords-glTF/boxTexcoords.gltf",
            "cameras/Cameras.gltf",
            "ClearCoat-glTF/ClearCoatTest.gltf",
            "glTF-Sample-Models/AnimatedMorphCube-glTF/AnimatedMorphCube.gltf",
            "simple_skin/simple_skin.gltf",
            "textureTransform/TextureTransformTest.gltf",
        ],
    );
    eprintln!("{} of {} glTF files rendered", rendered.len(), all.len());
}

#[test]
fn every_obj_model_renders_or_fails_in_one_line() {
    let Some(m) = models() else { return };
    let all = files(&m.join("OBJ"), &["obj"]);
    assert!(all.len() >= 20, "only {} OBJ files", all.len());
    let rendered = render_all(&all);
    check_rendered(
        &rendered,
        &all,
        &[
            "spider.obj",
            "WusonOBJ.obj",
            "box.obj",
            "box_UTF16BE.obj",
            "empty_mat.obj",
            "cube_mtllib_after_g.obj",
            "regr01.obj",
        ],
    );
    eprintln!("{} of {} OBJ files rendered", rendered.len(), all.len());
}

#[test]
fn draco_and_unknown_required_extensions_say_so_first() {
    let Some(m) = models() else { return };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.png");
    for (file, says) in [
        ("glTF2/draco/2CylinderEngine.gltf", "Draco-compressed"),
        (
            "glTF2/BoxTextured-glTF-techniqueWebGL/BoxTextured.gltf",
            "requires the extension KHR_technique_webgl",
        ),
    ] {
        let err =
            common::expect_one_line_failure(&["render", s(&m.join(file)), "-o", s(&out)], &out);
        assert!(err.contains(says), "{file}: {err}");
    }
}

#[test]
fn sample_models_keep_their_samplers_and_cameras() {
    use weft_render::scene::{CameraOverrides, Overrides, Scene};
    use weft_render::texture::FilterKind;
    let Some(m) = models() else { return };
    // BoxTextured's sampler: minFilter NEAREST_MIPMAP_LINEAR → the default mip filter.
    let s = Scene::load(&m.join("glTF2/BoxTextured-glTF/BoxTextured.gltf")).unwrap();
    assert_eq!(s.textures[0].filter, FilterKind::Trilinear);
    // Cameras.gltf: a perspective camera 0 and an orthographic camera 1.
    let cams = m.join("glTF2/cameras/Cameras.gltf");
    let with = |i: usize| Overrides {
        camera: CameraOverrides {
            index: Some(i),
            ..Default::default()
        },
        ..Default::default()
    };
    let persp = Scene::load_with(&cams, &with(0)).unwrap();
    assert!(persp.camera_spec.ortho.is_none());
    let ortho = Scene::load_with(&cams, &with(1)).unwrap();
    assert!(ortho.camera_spec.ortho.is_some_and(|h| h > 0.0));
    let e = Scene::load_with(&cams, &with(7)).unwrap_err().to_string();
    assert!(e.contains("--camera 7") && e.contains("2 cameras"), "{e}");
}
