//! Fuzz seeds and readers for scenes: weft TOML, OBJ and MTL, glTF and GLB, and the
//! reference manifest.

use crate::targets::files_with;
use std::path::Path;
use weft_render::scene::{Overrides, Scene};

pub(crate) fn all_toml(root: &Path) -> Vec<Vec<u8>> {
    let mut s = files_with(&root.join("scenes"), "toml");
    s.extend(files_with(&root.join("scenes/filters"), "toml"));
    s
}

/// Whether a scene synthesizes from an exemplar when it loads (seconds, not microseconds).
pub(crate) fn synthesizes(scene: &[u8]) -> bool {
    let t = String::from_utf8_lossy(scene);
    t.contains("\"synth\"") || t.contains("exemplar")
}

pub(crate) fn toml_seeds(root: &Path) -> Vec<Vec<u8>> {
    // Scenes with a BTF material load megabytes per input; the `btf` target reads BTFs.
    all_toml(root)
        .into_iter()
        .filter(|s| !synthesizes(s) && !String::from_utf8_lossy(s).contains("\"btf\""))
        .collect()
}

pub(crate) fn synth_toml_seeds(root: &Path) -> Vec<Vec<u8>> {
    all_toml(root)
        .into_iter()
        .filter(|s| synthesizes(s))
        .collect()
}

pub(crate) fn obj_seeds(root: &Path) -> Vec<Vec<u8>> {
    let mut s = files_with(&root.join("scenes"), "obj");
    s.extend(files_with(&root.join("scenes/filters"), "obj"));
    s
}

pub(crate) fn mtl_seeds(_: &Path) -> Vec<Vec<u8>> {
    vec![
        b"newmtl a\nKd 0.8 0.2 0.1\nKs 0.1 0.1 0.1\nNs 20\nmap_Kd checker.png\n".to_vec(),
        b"newmtl a\nKa 0 0 0\nKd 1 1 1\nKe 2 2 2\nd 1\nillum 2\nNi 1.5\n".to_vec(),
        b"newmtl b\nKd 0.5 0.5 0.5\nnewmtl a\nKd 0.1 0.9 0.1\nmap_Kd textures/brick.png\n".to_vec(),
    ]
}

pub(crate) fn gltf_seeds(root: &Path) -> Vec<Vec<u8>> {
    files_with(&root.join("scenes"), "gltf")
}

/// box.gltf as a GLB: its base64 buffer moved into the binary chunk.
pub(crate) fn glb_seeds(root: &Path) -> Vec<Vec<u8>> {
    let Ok(text) = std::fs::read(root.join("scenes/box.gltf")) else {
        return Vec::new();
    };
    let Ok(mut json) = serde_json::from_slice::<serde_json::Value>(&text) else {
        return Vec::new();
    };
    let uri = json["buffers"][0]["uri"].as_str().unwrap_or_default();
    let Some(b64) = uri.split("base64,").nth(1) else {
        return Vec::new();
    };
    let mut bin = base64::decode(b64).unwrap_or_default();
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    json["buffers"][0] = serde_json::json!({ "byteLength": bin.len() });
    let mut js = serde_json::to_vec(&json).unwrap_or_default();
    while js.len() % 4 != 0 {
        js.push(b' ');
    }
    let glb = gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: 0,
        },
        json: js.into(),
        bin: Some(bin.into()),
    };
    glb.to_vec().map(|v| vec![v]).unwrap_or_default()
}

pub(crate) fn run_scene(file: &Path) -> Result<(), String> {
    let o = Overrides {
        size: Some((4, 4)),
        spp: Some(1),
        ..Default::default()
    };
    let scene = Scene::load_with(file, &o).map_err(|e| e.to_string())?;
    let accel = weft_render::accel::Accel::build(&scene);
    let opts = weft_render::render::RenderOptions {
        crop: None,
        threads: Some(1),
        aovs: weft_render::film::Aovs {
            albedo: true,
            normal: true,
            depth: true,
            ..Default::default()
        },
        progress: None,
    };
    let out = weft_render::render::render(&scene, &accel, &opts);
    match out.pixels.iter().find(|v| !v.is_finite()) {
        Some(v) => panic!("the render holds a non-finite value {v}"),
        None => Ok(()),
    }
}

pub(crate) fn manifest_seeds(root: &Path) -> Vec<Vec<u8>> {
    std::fs::read(root.join("reference/references.toml"))
        .map(|b| vec![b])
        .unwrap_or_default()
}

pub(crate) fn run_manifest(file: &Path) -> Result<(), String> {
    let text = weft_render::io::read_text(file)?;
    weft_render::regress::manifest::parse(file, &text)
        .map(drop)
        .map_err(|e| e.to_string())
}

pub(crate) fn run_mtl(file: &Path) -> Result<(), String> {
    run_scene(&file.with_file_name("uses_mtl.obj"))
}
