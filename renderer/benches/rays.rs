//! Rays per second on a ~1M-triangle displaced sphere, for each BVH layout: primary
//! (closest hit from the camera), shadow (early-exit occlusion towards a light) and diffuse
//! bounce (closest hit along cosine-sampled directions from the primary hits). Each set is
//! timed one ray at a time (`Accel::intersect`, `Accel::occluded`) and as one batch traced
//! several rays side by side (`Accel::intersect_batch`, `Accel::occluded_batch`; `_batch`).
//!
//! `cargo bench --bench rays`; figures are recorded in BENCHMARKS.md.

mod common;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{Vec2, Vec3};
use weft_render::accel::{Accel, BvhLayout};
use weft_render::geometry::{offset_origin, Frame, Ray};
use weft_render::sampling::{square_to_cosine_hemisphere, Rng};

const W: u32 = 256;
const H: u32 = 256;

fn rays(c: &mut Criterion) {
    let scene = common::scene_of(common::displaced_sphere(708), W, H);
    eprintln!("triangles: {}", scene.triangle_count());
    let camera_rays: Vec<Ray> = (0..H)
        .flat_map(|y| (0..W).map(move |x| (x, y)))
        .map(|(x, y)| {
            scene
                .camera
                .generate_ray(Vec2::new(x as f32 + 0.5, y as f32 + 0.5))
                .0
        })
        .collect();
    let light = Vec3::new(3.0, 4.0, 5.0);
    for layout in BvhLayout::ALL {
        let accel = Accel::build_with(&scene, layout);
        // Hit points and their normals, for the secondary rays.
        let hits: Vec<(Vec3, Vec3, Vec3)> = camera_rays
            .iter()
            .filter_map(|r| {
                accel.intersect_surface(&scene, r).map(|si| {
                    let n = if si.ng.dot(r.d) < 0.0 { si.ng } else { -si.ng };
                    (si.p, si.p_error, n)
                })
            })
            .collect();
        let mut rng = Rng::new(1, 2);
        let bounce: Vec<Ray> = hits
            .iter()
            .map(|&(p, e, n)| {
                let d = Frame::from_normal(n).to_world(square_to_cosine_hemisphere(rng.next_2d()));
                Ray::new(offset_origin(p, e, n, d), d)
            })
            .collect();
        let shadow: Vec<(Vec3, Vec3, f32)> = hits
            .iter()
            .map(|&(p, e, n)| {
                let to = light - p;
                let d = to.normalize();
                (offset_origin(p, e, n, d), d, to.length())
            })
            .collect();
        eprintln!(
            "{layout:?}: {} of {} camera rays hit",
            hits.len(),
            camera_rays.len()
        );
        let mut g = c.benchmark_group(format!("rays/{layout:?}"));
        g.sample_size(10);
        g.throughput(Throughput::Elements(camera_rays.len() as u64));
        g.bench_function("primary", |b| {
            b.iter(|| {
                camera_rays
                    .iter()
                    .filter(|r| accel.intersect(r).is_some())
                    .count()
            })
        });
        g.throughput(Throughput::Elements(shadow.len() as u64));
        g.bench_function("shadow", |b| {
            b.iter(|| {
                shadow
                    .iter()
                    .filter(|(o, d, t)| accel.occluded(*o, *d, *t))
                    .count()
            })
        });
        g.throughput(Throughput::Elements(bounce.len() as u64));
        g.bench_function("diffuse_bounce", |b| {
            b.iter(|| {
                bounce
                    .iter()
                    .filter(|r| accel.intersect(r).is_some())
                    .count()
            })
        });
        let closest_batch = |rays: &[Ray]| {
            let mut n = 0;
            accel.intersect_batch(
                rays.len(),
                |i| rays[i],
                |_, h| n += usize::from(h.is_some()),
            );
            n
        };
        g.throughput(Throughput::Elements(camera_rays.len() as u64));
        g.bench_function("primary_batch", |b| b.iter(|| closest_batch(&camera_rays)));
        g.throughput(Throughput::Elements(shadow.len() as u64));
        g.bench_function("shadow_batch", |b| {
            b.iter(|| {
                let mut n = 0;
                let seg = |i: usize| shadow[i];
                accel.occluded_batch(shadow.len(), seg, |_, blocked| n += usize::from(blocked));
                n
            })
        });
        g.throughput(Throughput::Elements(bounce.len() as u64));
        g.bench_function("diffuse_bounce_batch", |b| {
            b.iter(|| closest_batch(&bounce))
        });
        g.finish();
    }
}

criterion_group!(benches, rays);
criterion_main!(benches);
