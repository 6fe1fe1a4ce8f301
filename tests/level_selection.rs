//! Level selection, in the style of OpenImageIO's `testtex --filtertest`: a texture whose
//! every mip level is a distinct constant colour (`type = "levels"`) is looked up with the
//! minor axis fixed at 4 texels, eccentricity 1–32 and angle 0–2π, and the level each
//! filter read is decoded from the colour.

use glam::{Vec2, Vec4};
use weft_render::texture::pyramid::{level_count, level_from_marker};
use weft_render::texture::{FilterKind, FilterStats, ImageTexture, UvFootprint};

const SIZE: usize = 1024;
const MINOR: f32 = 4.0;

fn footprint(ecc: f32, angle: f32) -> UvFootprint {
    let (s, c) = angle.sin_cos();
    let n = SIZE as f32;
    UvFootprint {
        uv: Vec2::new(0.37, 0.61),
        duv_dx: Vec2::new(c, s) * (MINOR * ecc / n),
        duv_dy: Vec2::new(-s, c) * (MINOR / n),
    }
}

fn level_read(t: &ImageTexture, k: FilterKind, fp: &UvFootprint, u: Vec4) -> f32 {
    let c = t.lookup(fp, k, u, &mut FilterStats::default());
    level_from_marker(c, level_count(SIZE, SIZE))
}

#[test]
fn each_filter_reads_the_level_its_footprint_calls_for() {
    let t = ImageTexture::level_markers(SIZE, FilterKind::Ewa, 16.0);
    let eccs = [1.0f32, 2.0, 4.0, 8.0, 16.0, 32.0];
    for &e in &eccs {
        for a in 0..16 {
            let angle = a as f32 / 16.0 * std::f32::consts::TAU;
            let fp = footprint(e, angle);
            // Isotropic: the major axis sets the level.
            let want_tri = (MINOR * e).log2();
            // Anisotropic: the minor axis, grown once eccentricity passes max_anisotropy (16).
            let want_aniso = (MINOR * (e / 16.0).max(1.0)).log2();
            let tri = level_read(&t, FilterKind::Trilinear, &fp, Vec4::ZERO);
            assert!(
                (tri - want_tri).abs() < 0.05,
                "trilinear e={e} a={a}: {tri} vs {want_tri}"
            );
            let got = level_read(&t, FilterKind::Aniso, &fp, Vec4::ZERO);
            assert!(
                (got - want_aniso).abs() < 0.05,
                "aniso e={e} a={a}: {got} vs {want_aniso}"
            );
            // EWA reads LEVEL_BIAS levels coarser (−1: one level finer than the minor axis's).
            let want_ewa = want_aniso + weft_render::texture::ewa::LEVEL_BIAS;
            let got = level_read(&t, FilterKind::Ewa, &fp, Vec4::ZERO);
            assert!(
                (got - want_ewa).abs() < 0.05,
                "ewa e={e} a={a}: {got} vs {want_ewa}"
            );
            // The pixel-area filter reads the level of the (clamped) minor singular value, half
            // a level finer.
            let want_area = want_aniso + weft_render::texture::area::LEVEL_OFFSET;
            let got = level_read(&t, FilterKind::Area, &fp, Vec4::ZERO);
            assert!(
                (got - want_area).abs() < 0.05,
                "area e={e} a={a}: {got} vs {want_area}"
            );
            // Stochastic picks one of EWA's two levels; on average, EWA's level.
            let mut rng = weft_render::sampling::Rng::new(a as u64, e as u64);
            let mean: f32 = (0..400)
                .map(|_| level_read(&t, FilterKind::Stochastic, &fp, rng.next_4d()))
                .sum::<f32>()
                / 400.0;
            assert!(
                (mean - want_ewa).abs() < 0.1,
                "stochastic e={e} a={a}: {mean} vs {want_ewa}"
            );
            for k in [FilterKind::Point, FilterKind::Bilinear] {
                assert_eq!(
                    level_read(&t, k, &fp, Vec4::ZERO),
                    0.0,
                    "{k:?} reads level 0"
                );
            }
            // Ripmap is exact for axis-aligned footprints only.
            if a % 4 == 0 {
                let got = level_read(&t, FilterKind::Ripmap, &fp, Vec4::ZERO);
                assert!(
                    (got - MINOR.log2()).abs() < 0.05,
                    "ripmap e={e} a={a}: {got}"
                );
            }
        }
    }
}

/// `lod_bias` moves every mip-based filter's level by that many levels.
#[test]
fn lod_bias_shifts_every_mip_based_filter() {
    let mut t = ImageTexture::level_markers(SIZE, FilterKind::Ewa, 16.0);
    let fp = footprint(4.0, 0.3);
    let before: Vec<f32> = [
        FilterKind::Trilinear,
        FilterKind::Aniso,
        FilterKind::Ewa,
        FilterKind::Area,
    ]
    .iter()
    .map(|&k| level_read(&t, k, &fp, Vec4::ZERO))
    .collect();
    t.lod_bias = 1.25;
    for (i, k) in [
        FilterKind::Trilinear,
        FilterKind::Aniso,
        FilterKind::Ewa,
        FilterKind::Area,
    ]
    .into_iter()
    .enumerate()
    {
        let after = level_read(&t, k, &fp, Vec4::ZERO);
        assert!(
            (after - before[i] - 1.25).abs() < 0.05,
            "{k:?}: {} → {after}",
            before[i]
        );
    }
}
