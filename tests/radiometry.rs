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
