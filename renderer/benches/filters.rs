//! Texture filter cost: ns per lookup for every filter at anisotropy 1, 4 and 16 on a 1024²
//! texture (texels per lookup printed beside), trilinear also through the batched entry
//! point, EWA and trilinear also 37 × 12 tiles out on a repeating texture, and the pyramid
//! build time for a 4096² RGBA texture.
//! `cargo bench -p weft-render --bench filters`; figures in BENCHMARKS.md.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{Vec2, Vec4};
use weft_render::sampling::Rng;
use weft_render::texture::{
    FilterKind, FilterStats, Image, ImageTexture, MipMap, UvFootprint, Wrap,
};

/// A noise texture (hash per texel), so no filter can shortcut.
fn noise(n: usize) -> Image {
    let mut img = Image::filled(n, n, Vec4::ONE);
    let mut r = Rng::new(5, 6);
    for t in &mut img.texels {
        *t = Vec4::new(r.next_f32(), r.next_f32(), r.next_f32(), 1.0);
    }
    img
}

/// 4096 footprints with random position and angle, minor semi-axis log-uniform in [1, 8]
/// texels (a uniform mipmap-level fraction, not one pinned to a level boundary), major
/// `aniso` × that.
fn footprints(n: usize, aniso: f32) -> Vec<UvFootprint> {
    let mut r = Rng::new(9, 10);
    (0..4096)
        .map(|_| {
            let a = r.next_f32() * std::f32::consts::TAU;
            let (s, c) = a.sin_cos();
            let minor = (3.0 * r.next_f32()).exp2() / n as f32;
            UvFootprint {
                uv: r.next_2d(),
                duv_dx: Vec2::new(c, s) * minor * aniso,
                duv_dy: Vec2::new(-s, c) * minor,
            }
        })
        .collect()
}

fn lookups(c: &mut Criterion) {
    let n = 1024;
    let mut tex = ImageTexture::new(noise(n), Wrap::default(), FilterKind::Ewa, 16.0);
    tex.prepare(FilterKind::Ewa);
    tex.prepare(FilterKind::Ripmap);
    for aniso in [1.0f32, 4.0, 16.0] {
        let fps = footprints(n, aniso);
        let mut g = c.benchmark_group(format!("lookup/aniso{aniso}"));
        g.throughput(Throughput::Elements(fps.len() as u64));
        for name in FilterKind::NAMES {
            let kind: FilterKind = name.parse().unwrap();
            let mut stats = FilterStats::default();
            let mut rng = Rng::new(1, 1);
            for fp in &fps {
                tex.lookup(fp, kind, rng.next_4d(), &mut stats);
            }
            eprintln!(
                "aniso {aniso:>2}: {name:<10} {:.2} texels/lookup",
                stats.texels_per_lookup()
            );
            g.bench_function(name, |b| b.iter(|| sum_lookups(&tex, &fps, kind)));
        }
        // Trilinear through the batched entry point (footprints in SIMD lanes), the same
        // lookups as above, bit for bit.
        let us = vec![Vec4::splat(0.37); fps.len()];
        let mut out = vec![Vec4::ZERO; fps.len()];
        g.bench_function("trilinear_batch", |b| {
            b.iter(|| {
                let mut s = FilterStats::default();
                tex.lookup_batch(&fps, FilterKind::Trilinear, &us, &mut out, &mut s);
                out.iter().copied().sum::<Vec4>()
            })
        });
        // EWA and trilinear on a tiled surface: the same footprints 37 and 12 copies of the
        // texture out, where every index wraps (a floor's uvs run over many tiles).
        let tiled: Vec<UvFootprint> = fps
            .iter()
            .map(|fp| UvFootprint {
                uv: fp.uv + Vec2::new(37.0, 12.0),
                ..*fp
            })
            .collect();
        for (name, kind) in [
            ("ewa_tiled", FilterKind::Ewa),
            ("trilinear_tiled", FilterKind::Trilinear),
        ] {
            g.bench_function(name, |b| b.iter(|| sum_lookups(&tex, &tiled, kind)));
        }
        g.finish();
    }
}

/// The sum of one `kind` lookup of `tex` per footprint of `fps` (fixed stochastic
/// dimensions): what each timed iteration does.
fn sum_lookups(tex: &ImageTexture, fps: &[UvFootprint], kind: FilterKind) -> Vec4 {
    let mut s = FilterStats::default();
    fps.iter()
        .map(|fp| tex.lookup(fp, kind, Vec4::splat(0.37), &mut s))
        .fold(Vec4::ZERO, |acc, v| acc + v)
}

fn pyramid(c: &mut Criterion) {
    let img = noise(4096);
    let mut g = c.benchmark_group("pyramid");
    g.sample_size(10);
    g.bench_function("mipmap_4096_rgba_lanczos3", |b| {
        b.iter(|| MipMap::build(&img, Wrap::default()))
    });
    g.finish();
}

criterion_group!(benches, lookups, pyramid);
criterion_main!(benches);
