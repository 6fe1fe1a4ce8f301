//! Samples per second of the path integrator on the Cornell box (`scenes/cornell.toml`,
//! 256 × 256, max_depth 8), rendering on all cores as `weft render` does.
//!
//! `cargo bench --bench path`; figures are recorded in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use weft_render::accel::Accel;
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

criterion_group!(benches, path);
criterion_main!(benches);
