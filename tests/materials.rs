//! Materials from scene files: glTF's metallic-roughness model mapped onto rough plastics and
//! rough conductors, and the TOML material tables' key checks.

mod common;

use common::*;
use weft_render::scene::{Material, Scene, Spectrum};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

/// scenes/box.gltf with its material's pbrMetallicRoughness replaced by `pbr` (JSON), in a
/// fresh folder beside a copy of the texture it uses.
fn box_with(pbr: &str) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(format!("{ROOT}/scenes/box.gltf")).unwrap();
    let mut g: serde_json::Value = serde_json::from_str(&text).unwrap();
    let base = g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"].clone();
    let mut p: serde_json::Value = serde_json::from_str(pbr).unwrap();
    p["baseColorTexture"] = base;
    g["materials"][0]["pbrMetallicRoughness"] = p;
    std::fs::copy(
        format!("{ROOT}/scenes/checker.png"),
        dir.path().join("checker.png"),
    )
    .unwrap();
    let path = dir.path().join("box.gltf");
    std::fs::write(&path, g.to_string()).unwrap();
    (dir, path)
}

#[test]
fn gltf_metallic_roughness_maps_to_plastic_or_metal() {
    // glTF's defaults (metallic 1, roughness 1): a metal, α = roughness².
    let (_d, p) = box_with("{}");
    let s = Scene::load(&p).unwrap();
    match &s.materials[0] {
        Material::RoughConductor {
            alpha,
            specular_reflectance: Spectrum::Texture(_),
            ..
        } => assert_eq!(*alpha, 1.0),
        m => panic!("default glTF material became {m:?}"),
    }
    let (_d, p) = box_with(r#"{"metallicFactor": 0.0, "roughnessFactor": 0.5}"#);
    let s = Scene::load(&p).unwrap();
    match &s.materials[0] {
        Material::RoughPlastic {
            alpha,
            int_ior,
            diffuse_reflectance: Spectrum::Texture(_),
            ..
        } => assert_eq!((*alpha, *int_ior), (0.25, 1.5)),
        m => panic!("a dielectric glTF material became {m:?}"),
    }
    assert!(
        s.notes.iter().all(|n| !n.contains("metallic")),
        "{:?}",
        s.notes
    );
    // In between, or with a metallic-roughness texture, a per-texel mixture.
    let (_d, p) = box_with(r#"{"metallicFactor": 0.3, "roughnessFactor": 0.2}"#);
    let s = Scene::load(&p).unwrap();
    match &s.materials[0] {
        Material::MetalRough {
            metallic,
            roughness,
            texture: None,
            ..
        } => assert_eq!((*metallic, *roughness), (0.3, 0.2)),
        m => panic!("a partly metallic glTF material became {m:?}"),
    }
    // The checker as the metallic-roughness texture: metal where it is white, plastic where
    // black. Every pixel is finite, and the render differs from the all-metal one.
    let (_d, p) = box_with(
        r#"{"metallicFactor": 1.0, "roughnessFactor": 0.8, "metallicRoughnessTexture": {"index": 0}}"#,
    );
    let s = Scene::load(&p).unwrap();
    let Material::MetalRough {
        texture: Some(t), ..
    } = &s.materials[0]
    else {
        panic!("{:?}", s.materials[0]);
    };
    assert_eq!(s.textures[*t].image.width, s.textures[0].image.width);
    let out = render_file(&p);
    assert!(out.pixels.iter().all(|v| v.is_finite()));
    let (_d2, p2) = box_with(r#"{"metallicFactor": 1.0, "roughnessFactor": 0.8}"#);
    let metal = render_file(&p2);
    let diff = out
        .pixels
        .iter()
        .zip(&metal.pixels)
        .map(|(a, b)| (a - b).abs() as f64)
        .sum::<f64>()
        / metal.pixels.iter().map(|&v| v.abs() as f64).sum::<f64>();
    assert!(
        diff > 2e-2,
        "per-texel metallic changed the image by only {diff} of its mean"
    );
    let e = weft_render::export::mitsuba::export(&s, &_d.path().join("x"))
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("per-texel metallic-roughness"), "{e}");
}

#[test]
fn material_tables_refuse_keys_of_other_types() {
    let scene = |mat: &str| {
        format!(
            "[materials.m]\n{mat}\n\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\n\n[[lights]]\ntype = \"constant\"\n"
        )
    };
    for (mat, what) in [
        (
            "type = \"roughconductor\"\nalbedo = 0.5",
            "key `albedo` does not apply",
        ),
        (
            "type = \"roughplastic\"\nalpha = -1",
            "alpha must be positive",
        ),
        (
            "type = \"roughplastic\"\ndiffuse_reflectance = \"nowhere\"",
            "not defined",
        ),
        ("type = \"diffuse\"\nior = 1.5", "key `ior` does not apply"),
        ("type = \"velvet\"", "unknown material type `velvet`"),
    ] {
        let (_d, p) = scene_file("m.toml", &scene(mat));
        let e = Scene::load(&p).err().unwrap().to_string();
        // Errors point at the offending key's line (2), or the type's.
        assert!(e.contains(what) && e.contains("m.toml:"), "{mat}: {e}");
        assert!(e.contains("[materials.m]"), "{mat}: {e}");
    }
    let (_d, p) = scene_file("m.toml", &scene("type = \"roughconductor\"\nalbedo = 0.5"));
    let e = Scene::load(&p).err().unwrap().to_string();
    assert!(e.contains("m.toml:3:"), "the key's own line: {e}");
}

#[test]
fn light_and_shape_entries_refuse_keys_of_other_types() {
    for (entry, what, line) in [
        (
            "[[lights]]\ntype = \"point\"\nposition = [0, 1, 0]\nradiance = [1, 1, 1]",
            "key `radiance` does not apply to a table of type `point`",
            4,
        ),
        (
            "[[lights]]\ntype = \"constant\"\n[[shapes]]\ntype = \"quad\"\nradius = 2",
            "key `radius` does not apply to a table of type `quad`",
            5,
        ),
        (
            "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]",
            "direction must be non-zero",
            3,
        ),
    ] {
        let (_d, p) = scene_file("e.toml", entry);
        let e = Scene::load(&p).err().unwrap().to_string();
        assert!(
            e.contains(what) && e.contains(&format!("e.toml:{line}:")),
            "{entry}: {e}"
        );
    }
}
