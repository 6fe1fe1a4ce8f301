//! Radiometric ground truths the renderer must reproduce.

mod common;
use common::*;

/// A diffuse plane of albedo ρ under directional irradiance π along its normal has radiance ρ
/// (Lambertian: L = ρ/π · E).
#[test]
fn diffuse_plane_under_irradiance_pi_renders_its_albedo() {
    for integrator in ["direct", "path"] {
        let (_d, p) = scene_file(
            "plane.toml",
            &format!(
                r#"
[film]
width = 32
height = 32
spp = 4
[camera]
eye = [0.0, 0.0, 3.0]
target = [0.0, 0.0, 0.0]
fov = 30.0
[integrator]
type = "{integrator}"
max_depth = 8
[materials.m]
type = "diffuse"
albedo = [0.2, 0.5, 0.8]
[[shapes]]
type = "quad"
material = "m"
transform = {{ scale = 10.0 }}
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
irradiance = [3.14159265, 3.14159265, 3.14159265]
"#
            ),
        );
        let out = render_file(&p);
        let m = mean_rgb(&out, 0, 32, 0, 32);
        for (got, want) in m.iter().zip([0.2, 0.5, 0.8]) {
            assert!((got - want).abs() < 1e-4, "{integrator}: got {m:?}");
        }
    }
}

/// White furnace: an albedo-1 diffuse sphere in a constant environment of radiance L
/// returns L everywhere, with every bounce accounted for.
#[test]
fn white_furnace_returns_the_environment_radiance() {
    for (integrator, depth) in [("path", -1), ("direct", 2)] {
        let (_d, p) = scene_file(
            "furnace.toml",
            &format!(
                r#"
[film]
width = 24
height = 24
spp = 64
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov = 30.0
[integrator]
type = "{integrator}"
max_depth = {depth}
[materials.white]
type = "diffuse"
albedo = [1.0, 1.0, 1.0]
[[shapes]]
type = "sphere"
radius = 1.0
material = "white"
[[lights]]
type = "constant"
radiance = [0.5, 0.5, 0.5]
"#
            ),
        );
        let out = render_file(&p);
        // The sphere covers the centre 8×8 pixels entirely (its radius subtends ±14.5°).
        let m = mean_rgb(&out, 8, 16, 8, 16);
        for c in m {
            assert!((c - 0.5).abs() < 0.005, "{integrator}: sphere mean {m:?}");
        }
        // The background is the environment itself, exactly.
        assert_eq!(out.rgb(0, 0), [0.5, 0.5, 0.5]);
    }
}

/// A point light of intensity I at height h over a diffuse plane of albedo ρ gives radiance
/// ρ/π · I/h² directly below it: doubling h divides it by four.
#[test]
fn point_light_falls_off_with_the_inverse_square() {
    let render_at = |h: f32| -> f64 {
        let (_d, p) = scene_file(
            "point.toml",
            &format!(
                r#"
[film]
width = 9
height = 9
spp = 16
[camera]
eye = [0.0, 0.0, 10.0]
target = [0.0, 0.0, 0.0]
fov = 0.5
[integrator]
type = "direct"
[materials.m]
type = "diffuse"
albedo = [0.6, 0.6, 0.6]
[[shapes]]
type = "quad"
material = "m"
transform = {{ scale = 5.0 }}
[[lights]]
type = "point"
position = [0.0, 0.0, {h}]
intensity = [2.0, 2.0, 2.0]
"#
            ),
        );
        mean_rgb(&render_file(&p), 4, 5, 4, 5)[0]
    };
    let (l1, l2) = (render_at(1.0), render_at(2.0));
    let want1 = 0.6 / std::f64::consts::PI * 2.0;
    assert!((l1 - want1).abs() < 1e-3 * want1, "h=1: {l1} vs {want1}");
    assert!((l1 / l2 - 4.0).abs() < 4e-3, "ratio {}", l1 / l2);
}

/// A glass sphere (ior 1.5) in a constant environment neither absorbs nor emits: with
/// unlimited depth it returns the environment's radiance (radiance scaling by 1/η² entering and
/// η² leaving cancels).
#[test]
fn glass_conserves_energy() {
    let (_d, p) = scene_file(
        "glass.toml",
        r#"
[film]
width = 24
height = 24
spp = 256
[camera]
eye = [0.0, 0.0, 4.0]
target = [0.0, 0.0, 0.0]
fov = 30.0
[integrator]
type = "path"
max_depth = -1
[materials.glass]
type = "dielectric"
ior = 1.5
[[shapes]]
type = "sphere"
radius = 1.0
material = "glass"
[[lights]]
type = "constant"
radiance = [1.0, 1.0, 1.0]
"#,
    );
    let out = render_file(&p);
    let m = mean_rgb(&out, 8, 16, 8, 16);
    for c in m {
        assert!((c - 1.0).abs() < 0.01, "glass sphere mean {m:?}");
    }
}

/// A mirror floor reflects a textured wall: the camera sees each quadrant of the texture
/// where mirror geometry puts it (flipped top to bottom, not left to right), times the
/// mirror's reflectance. Also checks uv orientation and that +x is on the image's right.
#[test]
fn mirror_shows_the_texel_it_should() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::copy(
        concat!(env!("CARGO_MANIFEST_DIR"), "/scenes/quadrants.png"),
        dir.path().join("q.png"),
    )
    .unwrap();
    let path = dir.path().join("mirror.toml");
    std::fs::write(
        &path,
        r#"
[film]
width = 40
height = 40
spp = 4
[camera]
eye = [0.0, 1.0, 3.0]
target = [0.0, -1.0, -3.0]
fov = 16.0
[integrator]
type = "path"
max_depth = 3
[textures.q]
path = "q.png"
[materials.wall]
type = "diffuse"
albedo = "q"
[materials.mirror]
type = "mirror"
reflectance = [0.9, 0.8, 0.7]
[[shapes]]
type = "quad"
material = "mirror"
transform = { rotate = { axis = [1, 0, 0], angle = -90 }, scale = 20.0 }
[[shapes]]
type = "quad"
material = "wall"
transform = { translate = [0.0, 1.0, -3.0] }
[[lights]]
type = "directional"
direction = [0.0, 0.0, -1.0]
irradiance = [3.14159265, 3.14159265, 3.14159265]
"#,
    )
    .unwrap();
    let out = render_file(&path);
    let r = [0.9, 0.8, 0.7];
    // Screen quadrant → texture quadrant seen in the mirror.
    let cases = [
        ((10, 10), [0.0, 0.0, 1.0]), // upper left of the screen: the wall's lower left, blue
        ((30, 10), [1.0, 1.0, 1.0]), // upper right: lower right, white
        ((10, 30), [1.0, 0.0, 0.0]), // lower left: upper left, red
        ((30, 30), [0.0, 1.0, 0.0]), // lower right: upper right, green
    ];
    for ((x, y), texel) in cases {
        let got = out.rgb(x, y);
        for c in 0..3 {
            let want = r[c] * texel[c];
            assert!(
                (got[c] as f64 - want).abs() < 2e-3,
                "pixel ({x}, {y}): got {got:?}, want {texel:?} × {r:?}"
            );
        }
    }
}

/// An equirectangular map that varies only with azimuth lights an upward-facing albedo-1
/// plane with radiance equal to the map's mean (∫ L(φ) cos θ dω / π over the upper
/// hemisphere): exercises the map's importance sampling, its pdf in MIS, and its mapping.
#[test]
fn envmap_lighting_matches_its_analytic_integral() {
    let dir = tempfile::tempdir().unwrap();
    let cols = [4.0f32, 0.25, 1.0, 0.1, 2.5, 0.5, 8.0, 0.05];
    let mean = cols.iter().sum::<f32>() as f64 / cols.len() as f64;
    exr::prelude::write_rgb_file(dir.path().join("sky.exr"), 8, 4, |x, _y| {
        (cols[x], cols[x], cols[x])
    })
    .unwrap();
    for integrator in ["direct", "path"] {
        let path = dir.path().join("env.toml");
        std::fs::write(
            &path,
            format!(
                r#"
[film]
width = 16
height = 16
spp = 256
[camera]
eye = [0.0, 5.0, 0.0]
target = [0.0, 0.0, 0.0]
up = [0.0, 0.0, -1.0]
fov = 20.0
[integrator]
type = "{integrator}"
max_depth = 2
[materials.white]
type = "diffuse"
albedo = [1.0, 1.0, 1.0]
[[shapes]]
type = "quad"
material = "white"
transform = {{ rotate = {{ axis = [1, 0, 0], angle = -90 }}, scale = 5.0 }}
[[lights]]
type = "envmap"
path = "sky.exr"
"#
            ),
        )
        .unwrap();
        let out = render_file(&path);
        let m = mean_rgb(&out, 0, 16, 0, 16);
        assert!(
            (m[0] - mean).abs() < 0.01 * mean,
            "{integrator}: {m:?} vs {mean}"
        );
    }
}

/// An OBJ shape without a material (and no .mtl) gets the default 0.5 grey, not whichever
/// material the scene happens to define first.
#[test]
fn obj_without_material_gets_the_default_grey() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("q.obj"),
        "v -5 -5 0\nv 5 -5 0\nv 5 5 0\nv -5 5 0\nf 1 2 3\nf 1 3 4\n",
    )
    .unwrap();
    let path = dir.path().join("s.toml");
    std::fs::write(
        &path,
        "[film]\nwidth = 8\nheight = 8\nspp = 1\n[camera]\neye = [0.0, 0.0, 3.0]\ntarget = [0.0, 0.0, 0.0]\n\
         [integrator]\ntype = \"albedo\"\n[materials.red]\ntype = \"diffuse\"\nalbedo = [1.0, 0.0, 0.0]\n\
         [[shapes]]\ntype = \"obj\"\npath = \"q.obj\"\n",
    )
    .unwrap();
    let out = render_file(&path);
    assert_eq!(out.rgb(4, 4), [0.5, 0.5, 0.5]);
}
