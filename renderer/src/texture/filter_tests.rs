//! Tests that pin down what each filter does on footprints with known answers.

use super::*;
use glam::{Vec2, Vec4};

/// A texture whose texel (x, y) is `f(x, y)` (grey), with all pyramids built.
fn texture(w: usize, h: usize, f: impl Fn(usize, usize) -> f32) -> ImageTexture {
    let mut img = Image::filled(w, h, Vec4::ONE);
    for y in 0..h {
        for x in 0..w {
            img.texels[y * w + x] = Vec4::new(f(x, y), f(x, y), f(x, y), 1.0);
        }
    }
    let mut t = ImageTexture::new(img, Wrap::default(), FilterKind::Ewa, 16.0);
    t.prepare(FilterKind::Trilinear);
    t.prepare(FilterKind::Ripmap);
    t
}

/// A footprint at texel centre (x, y) of a w × h image with screen derivatives given in
/// texels (x right, y down).
fn fp_texels(w: usize, h: usize, x: f32, y: f32, dx: Vec2, dy: Vec2) -> UvFootprint {
    let (w, h) = (w as f32, h as f32);
    UvFootprint {
        uv: Vec2::new(x / w, 1.0 - y / h),
        duv_dx: Vec2::new(dx.x / w, -dx.y / h),
        duv_dy: Vec2::new(dy.x / w, -dy.y / h),
    }
}

fn look(t: &ImageTexture, k: FilterKind, fp: &UvFootprint) -> f32 {
    t.lookup(fp, k, Vec4::splat(0.5), &mut FilterStats::default())
        .x
}

#[test]
fn trilinear_neither_aliases_nor_overblurs_a_minified_checker() {
    let t = texture(64, 64, |x, y| ((x + y) % 2) as f32);
    // One texel per pixel: level 0, the texel itself.
    let fp = fp_texels(64, 64, 10.5, 10.5, Vec2::X, Vec2::Y);
    assert!((look(&t, FilterKind::Trilinear, &fp) - 0.0).abs() < 1e-3);
    // Four texels per pixel: averaged to grey.
    let fp = fp_texels(64, 64, 10.5, 10.5, Vec2::X * 4.0, Vec2::Y * 4.0);
    assert!((look(&t, FilterKind::Trilinear, &fp) - 0.5).abs() < 0.02);
    // A checker of 4-texel squares at 2 texels per pixel keeps its contrast (level 1 of an
    // 8-texel period): no 2× over-blur to grey.
    let t = texture(64, 64, |x, y| ((x / 4 + y / 4) % 2) as f32);
    let fp = fp_texels(64, 64, 2.0, 2.0, Vec2::X * 2.0, Vec2::Y * 2.0);
    assert!(look(&t, FilterKind::Trilinear, &fp) < 0.15);
}

#[test]
fn ripmap_keeps_detail_across_an_axis_aligned_anisotropic_footprint() {
    // Horizontal stripes 8 texels tall; the footprint is 16 texels wide, 1 tall.
    let t = texture(64, 64, |_, y| ((y / 8) % 2) as f32);
    let fp = fp_texels(64, 64, 20.0, 12.0, Vec2::X * 16.0, Vec2::Y);
    assert!(look(&t, FilterKind::Ripmap, &fp) > 0.95);
    assert!(
        look(&t, FilterKind::Trilinear, &fp) < 0.8,
        "trilinear blurs it"
    );
}

#[test]
fn aniso_and_ewa_follow_a_diagonal_footprint() {
    // Diagonal stripes along (1, −1), 6 texels wide; a footprint long along the
    // stripes and one texel across them keeps the stripe's value.
    let t = texture(64, 64, |x, y| (((x + y) / 6) % 2) as f32);
    let along = Vec2::new(1.0, -1.0).normalize() * 12.0;
    let across = Vec2::new(1.0, 1.0).normalize() * 0.8;
    let fp = fp_texels(64, 64, 10.0, 10.5, along, across);
    for k in [FilterKind::Aniso, FilterKind::Ewa] {
        let v = look(&t, k, &fp);
        assert!(v > 0.85, "{k:?}: {v}");
    }
    assert!(
        look(&t, FilterKind::Ripmap, &fp) < 0.8,
        "ripmap cannot follow a diagonal"
    );
}

#[test]
fn ewa_reads_a_bounded_number_of_texels_at_anisotropy_16() {
    let t = texture(256, 256, |x, y| ((x * 7 + y * 3) % 5) as f32 / 4.0);
    let mut s = FilterStats::default();
    for i in 0..100 {
        let a = i as f32 * 0.0628;
        let major = Vec2::new(a.cos(), a.sin()) * 64.0;
        let minor = Vec2::new(-a.sin(), a.cos()) * 4.1;
        let fp = fp_texels(256, 256, 100.3, 77.7, major, minor);
        t.lookup(&fp, FilterKind::Ewa, Vec4::ZERO, &mut s);
    }
    // One level finer than the minor semi-axis's (`ewa::LEVEL_BIAS`): the ellipse spans
    // π · 31 · 2 ≈ 200 texels on the finer level, plus the coarser one's quarter when blended.
    assert!(s.texels_per_lookup() < 260.0, "{}", s.texels_per_lookup());
    assert_eq!(s.clamped, 0);
}

#[test]
fn stochastic_converges_to_the_ewa_average() {
    let t = texture(64, 64, |x, y| ((x / 3 + y / 5) % 2) as f32);
    let fp = fp_texels(
        64,
        64,
        30.0,
        30.0,
        Vec2::new(5.0, 2.0),
        Vec2::new(-1.0, 3.0),
    );
    let ewa = look(&t, FilterKind::Ewa, &fp);
    let mut rng = crate::sampling::Rng::new(3, 4);
    let mut s = FilterStats::default();
    let n = 20_000;
    let mean: f32 = (0..n)
        .map(|_| {
            t.lookup(&fp, FilterKind::Stochastic, rng.next_4d(), &mut s)
                .x
        })
        .sum::<f32>()
        / n as f32;
    // Stochastic filtering's expectation is the kernel over the continuous bilinear
    // reconstruction; EWA sums the kernel at texel centres. On this 3 × 5-texel block pattern,
    // with the ellipse's minor axis two texels wide on the finer level, the two differ by about
    // 0.038 (20,000 draws leave a standard error of 0.0035).
    assert!((mean - ewa).abs() < 0.05, "stochastic {mean} vs ewa {ewa}");
    assert_eq!(s.texels, n as u64, "one texel per lookup");
}

#[test]
fn constant_textures_stay_constant_under_every_filter() {
    let t = texture(37, 21, |_, _| 0.25);
    let fp = fp_texels(37, 21, 5.0, 7.0, Vec2::new(9.0, 1.0), Vec2::new(0.5, 3.0));
    for k in FilterKind::NAMES
        .iter()
        .map(|n| n.parse::<FilterKind>().unwrap())
    {
        assert!((look(&t, k, &fp) - 0.25).abs() < 1e-3, "{k:?}");
    }
}
