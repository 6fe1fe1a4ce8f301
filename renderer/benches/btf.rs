//! BTF lookup cost: ns per lookup (filter the geometry maps over a footprint, then evaluate B
//! at a random view and light) for every angular interpolation × a choice of texture filters,
//! on the committed ridges BTF (UBO2014 dome, 32² texels, 24 terms); texels per lookup and
//! stored pairs per evaluation printed beside. `cargo bench -p weft-render --bench btf`;
//! figures in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{Vec2, Vec3};
use std::path::Path;
use weft_render::btf::{BtfTexture, InterpolationKind};
use weft_render::sampling::{square_to_cosine_hemisphere, Rng};
use weft_render::texture::{FilterKind, FilterStats};

const BTF: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/btf/ridges_btf.exr");

/// Footprints of 1–4 texels (a 32-texel tile), anisotropy up to 4, random directions.
fn queries(n: usize) -> Vec<(Vec2, Vec2, Vec2, Vec3, Vec3)> {
    let mut r = Rng::new(3, 4);
    (0..n)
        .map(|_| {
            let a = r.next_f32() * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            let minor = (1.0 + 3.0 * r.next_f32()) / 32.0;
            let aniso = 1.0 + 3.0 * r.next_f32();
            (
                r.next_2d(),
                Vec2::new(c, s) * minor * aniso,
                Vec2::new(-s, c) * minor,
                square_to_cosine_hemisphere(r.next_2d()),
                square_to_cosine_hemisphere(r.next_2d()),
            )
        })
        .collect()
}

fn lookups(c: &mut Criterion) {
    let btf = weft_render::btf::file::read(Path::new(BTF)).expect("scenes/btf/ridges_btf.exr");
    let qs = queries(2048);
    for interp in InterpolationKind::ALL {
        let mut g = c.benchmark_group(format!("btf/{}", interp.name()));
        g.throughput(Throughput::Elements(qs.len() as u64));
        for filter in [
            FilterKind::Bilinear,
            FilterKind::Trilinear,
            FilterKind::Ewa,
            FilterKind::Area,
        ] {
            let tex = BtfTexture::new(&btf, filter, 16.0, interp).unwrap();
            let mut stats = FilterStats::default();
            let mut pairs = 0u64;
            for &(uv, dx, dy, v, l) in &qs {
                let s = tex.lookup(uv, dx, dy, filter, glam::Vec4::splat(0.5), &mut stats);
                tex.eval(&s, v, l);
                pairs += s.pairs.get();
            }
            eprintln!(
                "{:<11} {:<9} {:.1} texels/lookup, {:.2} pairs/evaluation",
                interp.name(),
                filter.name(),
                stats.texels as f64 / qs.len() as f64,
                pairs as f64 / qs.len() as f64
            );
            g.bench_function(filter.name(), |b| {
                b.iter(|| {
                    let mut st = FilterStats::default();
                    let mut acc = Vec3::ZERO;
                    for &(uv, dx, dy, v, l) in &qs {
                        let s = tex.lookup(uv, dx, dy, filter, glam::Vec4::splat(0.5), &mut st);
                        acc += tex.eval(&s, v, l);
                    }
                    acc
                })
            });
        }
        g.finish();
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(3));
    targets = lookups
}
criterion_main!(benches);
