//! Khronos's TextureTransformTest model (tests/data/gltf-transform): each transformed quad's
//! arrow must point at its "Correct" marker, not at its "Error" or "Not supported" markers, in
//! the rendered albedo. And glTF samplers choose the texture filter.

mod common;
use common::{out_dir, run_weft, s};
use glam::Vec3;
use std::path::Path;

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/tests/data/gltf-transform/TextureTransformTest.gltf"
);

const W: usize = 600;
const H: usize = 400;
const EYE: f32 = 4.0;
const FOV: f32 = 60.0;

/// World centre and side of every marker quad, by node name, from the file's node tree
/// (translations and uniform scales only).
fn markers() -> Vec<(String, Vec3, f32)> {
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(MODEL).unwrap()).unwrap();
    let nodes = json["nodes"].as_array().unwrap();
    let v3 = |v: &serde_json::Value, d: f32| -> Vec3 {
        v.as_array().map_or(Vec3::splat(d), |a| {
            Vec3::new(
                a[0].as_f64().unwrap() as f32,
                a[1].as_f64().unwrap() as f32,
                a[2].as_f64().unwrap() as f32,
            )
        })
    };
    let mut out = Vec::new();
    for parent in nodes {
        let base = v3(&parent["translation"], 0.0);
        for c in parent["children"].as_array().into_iter().flatten() {
            let child = &nodes[c.as_u64().unwrap() as usize];
            out.push((
                child["name"].as_str().unwrap().to_owned(),
                base + v3(&child["translation"], 0.0),
                v3(&child["scale"], 1.0).x,
            ));
        }
    }
    out
}

/// The pixel a world point projects to under the test's camera.
fn project(p: Vec3) -> (f32, f32) {
    let t = (0.5 * FOV.to_radians()).tan();
    let depth = EYE - p.z;
    let x = W as f32 * 0.5 * (1.0 + p.x / depth / t);
    let y = H as f32 * 0.5 - W as f32 * 0.5 * p.y / depth / t;
    (x, y)
}

/// Dark (arrow) albedo pixels on a surface (`normal` non-zero: misses are black too) in the
/// ring between 0.6 and 2 marker sides around `centre`.
fn dark_around(albedo: &[f32], normal: &[f32], centre: Vec3, side: f32) -> usize {
    let (cx, cy) = project(centre);
    let (ex, _) = project(centre + Vec3::X * side);
    let px = ex - cx;
    let mut n = 0;
    for y in 0..H {
        for x in 0..W {
            let r = ((x as f32 + 0.5 - cx).powi(2) + (y as f32 + 0.5 - cy).powi(2)).sqrt();
            let a = &albedo[3 * (y * W + x)..3 * (y * W + x) + 3];
            let hit = normal[3 * (y * W + x) + 2].abs() > 0.5;
            if hit && r > 0.6 * px && r < 2.0 * px && a.iter().all(|&v| v < 0.1) {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn every_transformed_arrow_points_at_its_correct_marker() {
    let (_d, out) = out_dir("exr");
    let (code, _, err) = run_weft(&[
        "render",
        MODEL,
        "-o",
        s(&out),
        "--size",
        &format!("{W}x{H}"),
        "--spp",
        "4",
        "--eye",
        &format!("0,0,{EYE}"),
        "--target",
        "0,0,0",
        "--fov",
        &FOV.to_string(),
        "--aov",
        "albedo,normal",
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let (w, h, albedo) =
        weft_render::io::read_exr_channels(&out, ["albedo.R", "albedo.G", "albedo.B"])
            .unwrap()
            .unwrap();
    assert_eq!((w, h), (W, H));
    let (_, _, normal) =
        weft_render::io::read_exr_channels(&out, ["normal.X", "normal.Y", "normal.Z"])
            .unwrap()
            .unwrap();
    let marks = markers();
    let mut checked = 0;
    for quad in ["Rotation", "Scale", "All"] {
        let correct = marks
            .iter()
            .find(|m| m.0 == format!("{quad} - Correct"))
            .unwrap();
        let at_correct = dark_around(&albedo, &normal, correct.1, correct.2);
        assert!(
            at_correct > 20,
            "{quad}: only {at_correct} arrow pixels next to the Correct marker"
        );
        for wrong in ["Error", "Not Supported"] {
            if let Some(m) = marks.iter().find(|m| m.0 == format!("{quad} - {wrong}")) {
                let n = dark_around(&albedo, &normal, m.1, m.2);
                assert!(
                    n * 10 < at_correct,
                    "{quad}: {n} arrow pixels next to the {wrong} marker, {at_correct} next to Correct"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 3, "the model's wrong markers were not all found");
}

/// box.gltf with its sampler's filters replaced, in a folder of its own (with its image).
fn box_with_sampler(dir: &Path, min: Option<u32>, mag: Option<u32>) -> std::path::PathBuf {
    let src = concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/box.gltf");
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    let sampler = &mut json["samplers"][0];
    let obj = sampler.as_object_mut().unwrap();
    obj.remove("minFilter");
    obj.remove("magFilter");
    if let Some(m) = min {
        obj.insert("minFilter".into(), m.into());
    }
    if let Some(m) = mag {
        obj.insert("magFilter".into(), m.into());
    }
    for img in json["images"].as_array().unwrap() {
        if let Some(uri) = img["uri"].as_str().filter(|u| !u.starts_with("data:")) {
            let from = Path::new(src).parent().unwrap().join(uri);
            std::fs::copy(from, dir.join(uri)).unwrap();
        }
    }
    let p = dir.join(format!("box_{min:?}_{mag:?}.gltf"));
    std::fs::write(&p, serde_json::to_string(&json).unwrap()).unwrap();
    p
}

#[test]
fn gltf_samplers_choose_the_texture_filter() {
    use weft_render::scene::{Overrides, Scene};
    use weft_render::texture::FilterKind;
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (Some(9728), None, FilterKind::Point),
        (Some(9729), None, FilterKind::Bilinear),
        (Some(9984), None, FilterKind::Trilinear),
        (Some(9987), Some(9729), FilterKind::Trilinear),
        (None, Some(9728), FilterKind::Point),
        (None, None, FilterKind::Trilinear),
    ];
    for (min, mag, want) in cases {
        let p = box_with_sampler(dir.path(), min, mag);
        let scene = Scene::load_with(&p, &Overrides::default()).unwrap();
        assert_eq!(scene.textures[0].filter, want, "min {min:?} mag {mag:?}");
        // The scene-wide default changes only the textures that chose no filter of their own.
        let o = Overrides {
            default_filter: Some(FilterKind::Ewa),
            ..Default::default()
        };
        let scene = Scene::load_with(&p, &o).unwrap();
        let defaulted = want == FilterKind::Trilinear;
        assert_eq!(
            scene.textures[0].filter,
            if defaulted { FilterKind::Ewa } else { want },
            "min {min:?} mag {mag:?} with --default-filter ewa"
        );
    }
}

#[test]
fn an_emissive_texture_glows_in_its_pattern_and_keeps_the_default_lighting() {
    let dir = tempfile::tempdir().unwrap();
    let plain = box_with_sampler(dir.path(), Some(9729), None);
    let mut json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&plain).unwrap()).unwrap();
    let mat = &mut json["materials"][0];
    mat["emissiveFactor"] = serde_json::json!([2.0, 2.0, 2.0]);
    mat["emissiveTexture"] = serde_json::json!({"index": 0});
    let glowing = dir.path().join("glowing.gltf");
    std::fs::write(&glowing, serde_json::to_string(&json).unwrap()).unwrap();
    let render = |p: &Path, out: &str| -> (Vec<f32>, Vec<f32>, String) {
        let out = dir.path().join(out);
        let (code, _, err) = run_weft(&[
            "render",
            s(p),
            "-o",
            s(&out),
            "--size",
            "64x64",
            "--spp",
            "16",
            "--aov",
            "albedo",
            "--seed",
            "3",
        ]);
        assert_eq!(code, 0, "{err}");
        let rgb = weft_render::io::read_rgb_exr(&out).unwrap().2;
        let alb = weft_render::io::read_exr_channels(&out, ["albedo.R", "albedo.G", "albedo.B"])
            .unwrap()
            .unwrap()
            .2;
        (rgb, alb, err)
    };
    let (a, albedo, _) = render(&plain, "plain.exr");
    let (b, _, err) = render(&glowing, "glow.exr");
    assert!(err.contains("no lights; adding a grey sky"), "{err}");
    // Where the box is, the added radiance follows the texture: it correlates with the
    // albedo (the same checker times the base colour).
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for k in 0..albedo.len() / 3 {
        let al: f32 = albedo[3 * k..3 * k + 3].iter().sum();
        if al > 0.0 {
            xs.push(al as f64);
            ys.push(
                (0..3)
                    .map(|c| (b[3 * k + c] - a[3 * k + c]) as f64)
                    .sum::<f64>(),
            );
        }
    }
    assert!(xs.len() > 500, "the box covers {} pixels", xs.len());
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (mx, my) = (mean(&xs), mean(&ys));
    let cov: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let vx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    let vy: f64 = ys.iter().map(|y| (y - my).powi(2)).sum();
    let r = cov / (vx * vy).sqrt();
    assert!(r > 0.9, "emission follows the texture with correlation {r}");
    assert!(my > 0.5, "the emission adds only {my}");
}

#[test]
fn a_normal_map_bends_the_shading_normals_by_its_angle_and_scale() {
    let dir = tempfile::tempdir().unwrap();
    let plain = box_with_sampler(dir.path(), Some(9729), None);
    // A constant map: 30° towards +u, encoded (n + 1)/2.
    let theta = 30f32.to_radians();
    let mut map = weft_synth::Image::new(4, 4, 3);
    for px in map.data.chunks_exact_mut(3) {
        px.copy_from_slice(&[0.5 * (theta.sin() + 1.0), 0.5, 0.5 * (theta.cos() + 1.0)]);
    }
    map.save(&dir.path().join("normal.png"), false).unwrap();
    let with_map = |scale: f32, name: &str| {
        let mut json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&plain).unwrap()).unwrap();
        json["images"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"uri": "normal.png"}));
        let img = json["images"].as_array().unwrap().len() - 1;
        json["textures"]
            .as_array_mut()
            .unwrap()
            .push(serde_json::json!({"source": img, "sampler": 0}));
        let tex = json["textures"].as_array().unwrap().len() - 1;
        json["materials"][0]["normalTexture"] = serde_json::json!({"index": tex, "scale": scale});
        let p = dir.path().join(name);
        std::fs::write(&p, serde_json::to_string(&json).unwrap()).unwrap();
        p
    };
    let normals = |p: &Path| -> Vec<Vec3> {
        let out = p.with_extension("exr");
        let (code, _, err) = run_weft(&[
            "render",
            s(p),
            "-o",
            s(&out),
            "--size",
            "48x48",
            "--spp",
            "1",
            "--sampler",
            "center",
            "--aov",
            "normal",
            "--quiet",
        ]);
        assert_eq!(code, 0, "{err}");
        weft_render::io::read_exr_channels(&out, ["normal.X", "normal.Y", "normal.Z"])
            .unwrap()
            .unwrap()
            .2
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2]))
            .collect()
    };
    let base = normals(&plain);
    for (scale, want) in [(1.0f32, 30.0f32), (0.0, 0.0)] {
        let bent = normals(&with_map(scale, &format!("map{scale}.gltf")));
        let angles: Vec<f32> = base
            .iter()
            .zip(&bent)
            .filter(|(a, _)| a.length() > 0.5)
            .map(|(a, b)| a.dot(*b).clamp(-1.0, 1.0).acos().to_degrees())
            .collect();
        assert!(angles.len() > 300, "{} box pixels", angles.len());
        // Each pixel is bent by the map's angle, or not at all where the bent normal would
        // face away from the viewer (the top face, seen at a grazing angle).
        let bent = angles.iter().filter(|a| (**a - want).abs() < 1.0).count();
        let kept = angles.iter().filter(|a| **a < 1.0).count();
        let expected = if want > 0.0 { bent + kept } else { bent };
        assert_eq!(
            expected,
            angles.len(),
            "scale {scale}: angles other than {want}° and 0°"
        );
        assert!(
            bent as f64 > 0.6 * angles.len() as f64,
            "scale {scale}: only {bent} of {} pixels bent by {want}°",
            angles.len()
        );
    }
}
