//! Samples per second of the path integrator on the Cornell box (`scenes/cornell.toml`,
//! 256 × 256, max_depth 8), rendering on all cores as `weft render` does; and the cost of one
//! camera sample's offset drawn from the Gaussian pixel filter.
//!
//! `cargo bench --bench path`; figures are recorded in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use weft_render::accel::Accel;
use weft_render::film::PixelFilter;
use weft_render::render::{render, RenderOptions};
use weft_render::scene::{Overrides, Scene};

fn path(c: &mut Criterion) {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell.toml");
    let scene = Scene::load_with(
        std::path::Path::new(file),
        &Overrides {
            spp: Some(4),
            // Mitsuba's independent sampler, so that the two renderers do the same work.
            sampler: Some(weft_render::sampler::SamplerKind::Independent),
            ..Default::default()
        },
    )
    .expect("cornell loads");
    let accel = Accel::build(&scene);
    let samples = scene.film.width as u64 * scene.film.height as u64 * 4;
    let mut g = c.benchmark_group("path");
    g.sample_size(10);
    g.throughput(Throughput::Elements(samples));
    g.bench_function("cornell_256x256_4spp", |b| {
        b.iter(|| render(&scene, &accel, &RenderOptions::default()))
    });
    g.finish();
}

/// The Gaussian pixel filter's inversion, one 2D offset per camera sample: 65,536 random
/// points per iteration (random, so that the table reads miss the cache as in a render).
fn pixel_filter(c: &mut Criterion) {
    let mut r = weft_render::sampling::Rng::new(1, 2);
    let us: Vec<glam::Vec2> = (0..1 << 16).map(|_| r.next_2d()).collect();
    let mut g = c.benchmark_group("pixel_filter");
    g.throughput(Throughput::Elements(us.len() as u64));
    g.bench_function("gaussian_offsets", |b| {
        b.iter(|| {
            us.iter()
                .map(|&u| PixelFilter::Gaussian.sample(u))
                .sum::<glam::Vec2>()
        })
    });
    g.finish();
}

criterion_group!(benches, path, pixel_filter);
criterion_main!(benches);
