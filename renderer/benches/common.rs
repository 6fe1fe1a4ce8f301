//! Benchmark scenes shared by the ray and path benches.

#![allow(dead_code)]

use glam::{Vec2, Vec3};
use weft_render::camera::FovAxis;
use weft_render::scene::description::{CameraSpec, Description};
use weft_render::scene::{Mesh, Scene};

/// A unit sphere displaced by a sum of sines, `n` × `n` grid cells (2·n² triangles);
/// n = 708 gives ~1.0M triangles. The same mesh `benches/compare_mitsuba.py` writes.
pub fn displaced_sphere(n: usize) -> Mesh {
    let mut positions = Vec::with_capacity((n + 1) * (n + 1));
    let mut uvs = Vec::with_capacity(positions.capacity());
    for j in 0..=n {
        let v = j as f32 / n as f32;
        let theta = v * std::f32::consts::PI;
        for i in 0..=n {
            let u = i as f32 / n as f32;
            let phi = u * 2.0 * std::f32::consts::PI;
            let d = Vec3::new(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            );
            let r = 1.0
                + 0.05 * (12.0 * phi).sin() * (9.0 * theta).sin()
                + 0.02 * (40.0 * phi).sin() * (31.0 * theta).cos();
            positions.push(d * r);
            uvs.push(Vec2::new(u, 1.0 - v));
        }
    }
    let mut indices = Vec::with_capacity(2 * n * n);
    let row = (n + 1) as u32;
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * row + i;
            let (b, c, d) = (a + 1, a + row, a + row + 1);
            indices.push([a, c, b]);
            indices.push([b, c, d]);
        }
    }
    Mesh {
        name: "displaced sphere".into(),
        positions,
        normals: Vec::new(),
        uvs,
        indices,
        material: 0,
        emission: None,
        emission_texture: None,
        normal_map: None,
        world_to_object: glam::Mat4::IDENTITY,
    }
}

/// A scene holding only `mesh` under a white sky, seen from +z at distance 2.6 with a
/// 45° field of view, so that the displaced sphere fills the whole image.
pub fn scene_of(mesh: Mesh, width: u32, height: u32) -> Scene {
    let mut d = Description::new("bench".into());
    d.camera = Some(CameraSpec {
        eye: Vec3::new(0.0, 0.0, 2.6),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov: 45.0,
        fov_axis: FovAxis::X,
        ortho: None,
    });
    // A white sky of radiance 1, as the figures in BENCHMARKS.md were measured under.
    d.lights.push(weft_render::light::Light::Constant(
        weft_render::light::ConstantLight {
            radiance: Vec3::ONE,
        },
    ));
    d.film.width = width;
    d.film.height = height;
    d.meshes.push(mesh);
    d.build().expect("bench scene builds")
}
