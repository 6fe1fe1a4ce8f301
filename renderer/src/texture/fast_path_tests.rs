//! The fast EWA and trilinear paths against straightforward versions of the same algorithms
//! (the code they replaced, kept here as the reference): every result must be bit-identical,
//! over random footprints, wrap modes, falloffs, biases and anisotropy caps.

// Bilinear on one level: `bilinear_at` itself is not a fast path, so it is its own reference.
use super::bilinear::bilinear_at as bilinear_ref;
use super::ellipse::Ellipse;
use super::ewa::{ellipse_at_level, ewa_level_of, ewa_weight, DEFAULT_ALPHA};
use super::pyramid::{blend_levels, level_of};
use super::round::{ceil_to_int, floor};
use super::*;
use crate::sampling::Rng;
use glam::{Vec2, Vec4};

fn mip_bilinear_ref(mip: &MipMap, l: usize, uv: Vec2, wrap: Wrap) -> Vec4 {
    let img = &mip.levels[l.min(mip.levels.len() - 1)];
    let (x, y) = img.uv_to_texel(uv);
    bilinear_ref(img, wrap, x, y)
}

fn trilinear_ref(tex: &ImageTexture, fp: &UvFootprint) -> Vec4 {
    let mip = tex.mip.as_ref().unwrap();
    let e = Ellipse::from_footprint(fp, tex.image.width, tex.image.height, f32::INFINITY);
    let level = level_of(e.major_len() * tex.lod_bias.exp2(), mip.levels.len());
    let l0 = floor(level).max(0.0) as usize;
    let f = level - l0 as f32;
    if f <= 0.0 || l0 + 1 >= mip.levels.len() {
        return mip_bilinear_ref(mip, l0, fp.uv, tex.wrap);
    }
    mip_bilinear_ref(mip, l0, fp.uv, tex.wrap) * (1.0 - f)
        + mip_bilinear_ref(mip, l0 + 1, fp.uv, tex.wrap) * f
}

/// EWA on one level: rows found and summed one after the other.
fn ewa_level_ref(img: &Image, wrap: Wrap, c: Vec2, major: Vec2, minor: Vec2, alpha: f32) -> Vec4 {
    let (la2, lb2) = (major.length_squared(), minor.length_squared());
    let a = major.x * major.x / (la2 * la2) + minor.x * minor.x / (lb2 * lb2);
    let b = 2.0 * (major.x * major.y / (la2 * la2) + minor.x * minor.y / (lb2 * lb2));
    let cc = major.y * major.y / (la2 * la2) + minor.y * minor.y / (lb2 * lb2);
    let ey = (major.y * major.y + minor.y * minor.y).sqrt();
    let (mut acc, mut wsum) = (Vec4::ZERO, 0.0);
    let y0 = ceil_to_int(c.y - ey - 0.5) as i64;
    let y1 = floor(c.y + ey - 0.5) as i64;
    for y in y0..=y1 {
        let dy = y as f32 + 0.5 - c.y;
        let (qb, qc) = (b * dy, cc * dy * dy - 1.0);
        let disc = qb * qb - 4.0 * a * qc;
        if disc < 0.0 {
            continue;
        }
        let sq = disc.sqrt();
        let (dx0, dx1) = ((-qb - sq) / (2.0 * a), (-qb + sq) / (2.0 * a));
        let x0 = ceil_to_int(c.x + dx0 - 0.5) as i64;
        let x1 = floor(c.x + dx1 - 0.5) as i64;
        let yy = wrap.v.apply(y, img.height);
        let ccdy2 = cc * dy * dy;
        for x in x0..=x1 {
            let dx = x as f32 + 0.5 - c.x;
            let r2 = a * dx * dx + b * dx * dy + ccdy2;
            if r2 >= 1.0 {
                continue;
            }
            let w = if alpha == DEFAULT_ALPHA {
                let r2 = (i_of(r2) as f32 + 0.5) / 256.0;
                ewa_weight(r2, DEFAULT_ALPHA)
            } else {
                ewa_weight(r2, alpha)
            };
            acc += img.texel(wrap.u.apply(x, img.width), yy) * w;
            wsum += w;
        }
    }
    if wsum > 0.0 {
        acc / wsum
    } else {
        bilinear_ref(img, wrap, c.x, c.y)
    }
}

/// The weight table's index for r² (256 entries over [0, 1)).
fn i_of(r2: f32) -> usize {
    ((r2 * 256.0) as usize).min(255)
}

fn ewa_ref(tex: &ImageTexture, fp: &UvFootprint) -> Vec4 {
    let mip = tex.mip.as_ref().unwrap();
    let e = Ellipse::from_footprint(fp, tex.image.width, tex.image.height, tex.max_anisotropy);
    if e.major_len() < 1.0 {
        let (x, y) = tex.image.uv_to_texel(fp.uv);
        return bilinear_ref(&tex.image, tex.wrap, x, y);
    }
    let level = ewa_level_of(&e, mip, tex.lod_bias);
    blend_levels(level, mip.levels.len(), |l| {
        let img = &mip.levels[l];
        let (c, ma, mi) = ellipse_at_level(&e, &tex.image, img, 1.0);
        ewa_level_ref(img, tex.wrap, c, ma, mi, tex.ewa_alpha)
    })
    .0
}

/// A noise texture of `w` × `h` with all pyramids built.
fn noise_texture(w: usize, h: usize, wrap: Wrap) -> ImageTexture {
    let mut img = Image::filled(w, h, Vec4::ONE);
    let mut r = Rng::new(3, 4);
    for t in &mut img.texels {
        *t = Vec4::new(r.next_f32(), r.next_f32() - 0.5, r.next_f32() * 8.0, 1.0);
    }
    let mut t = ImageTexture::new(img, wrap, FilterKind::Ewa, 16.0);
    t.prepare(FilterKind::Ewa);
    t
}

/// Random footprints: anywhere in [−1.5, 2.5)² (so every wrap mode is exercised), random
/// angle, minor semi-axis log-uniform over 1/8 … 64 texels, eccentricity 1 … 64.
fn random_footprints(w: usize, h: usize, n: usize, seed: u64) -> Vec<UvFootprint> {
    let mut r = Rng::new(seed, 1);
    (0..n)
        .map(|_| {
            let (s, c) = (r.next_f32() * std::f32::consts::TAU).sin_cos();
            let minor = (9.0 * r.next_f32() - 3.0).exp2();
            let major = minor * (6.0 * r.next_f32()).exp2();
            let uv = r.next_2d() * 4.0 - Vec2::splat(1.5);
            UvFootprint {
                uv,
                duv_dx: Vec2::new(c * major / w as f32, s * major / h as f32),
                duv_dy: Vec2::new(-s * minor / w as f32, c * minor / h as f32),
            }
        })
        .collect()
}

fn same_bits(a: Vec4, b: Vec4) -> bool {
    a.to_array()
        .iter()
        .zip(b.to_array())
        .all(|(x, y)| x.to_bits() == y.to_bits())
}

#[test]
fn fast_paths_are_bit_identical_to_the_straightforward_filters() {
    let modes = [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Mirror];
    let mut checked = 0;
    for (i, (w, h)) in [(64usize, 64usize), (37, 90), (128, 16)]
        .into_iter()
        .enumerate()
    {
        for (j, &m) in modes.iter().enumerate() {
            let wrap = Wrap {
                u: m,
                v: modes[(j + i) % 3],
            };
            let mut tex = noise_texture(w, h, wrap);
            for (k, (alpha, bias, cap)) in [
                (DEFAULT_ALPHA, 0.0, 16.0),
                (3.0, 0.7, 64.0),
                (DEFAULT_ALPHA, -1.3, 4.0),
            ]
            .into_iter()
            .enumerate()
            {
                tex.ewa_alpha = alpha;
                tex.lod_bias = bias;
                tex.max_anisotropy = cap;
                let near = random_footprints(w, h, 400, (i * 9 + j * 3 + k) as u64);
                // The same footprints many copies of the image away (a tiled floor's uvs),
                // where the spans are shifted by whole periods, and past 2²³ texels.
                let far = near.iter().zip(FAR_TILES.iter().cycle()).map(|(fp, &t)| {
                    let mut fp = *fp;
                    fp.uv += t;
                    fp
                });
                for fp in near.iter().copied().chain(far) {
                    let mut s = FilterStats::default();
                    let got = tex.lookup(&fp, FilterKind::Trilinear, Vec4::ZERO, &mut s);
                    assert!(same_bits(got, trilinear_ref(&tex, &fp)), "trilinear {fp:?}");
                    let want = ewa_ref(&tex, &fp);
                    let got = tex.lookup(&fp, FilterKind::Ewa, Vec4::ZERO, &mut s);
                    assert!(same_bits(got, want), "ewa {fp:?}");
                    // Both of EWA's paths, whichever the lookup took on this CPU.
                    for rows8 in [false, super::ewa::rows8_available()] {
                        let got = super::ewa::lookup_with(&tex, &fp, Vec4::ZERO, &mut s, rows8);
                        assert!(same_bits(got, want), "ewa (rows8 {rows8}) {fp:?}");
                    }
                    checked += 1;
                }
            }
        }
    }
    assert_eq!(checked, 3 * 3 * 3 * 800);
}

/// Whole and fractional tile offsets for the far copies of the random footprints: near the
/// origin, a thousand tiles out on either side, and far enough that columns pass 2²³.
const FAR_TILES: [Vec2; 4] = [
    Vec2::new(37.0, -12.0),
    Vec2::new(-1000.5, 3.25),
    Vec2::new(2.0, 1000.0),
    Vec2::new(7.0e4, -7.0e4),
];

/// Footprints where the major axis's branches and guards matter: zero, axis-aligned (the
/// off-diagonal term zero, either axis longer), tiny, huge, infinite and NaN derivatives.
fn degenerate_footprints() -> Vec<UvFootprint> {
    let d = [
        (Vec2::ZERO, Vec2::ZERO),
        (Vec2::new(0.1, 0.0), Vec2::new(0.0, 0.02)),
        (Vec2::new(0.0, 0.1), Vec2::new(0.02, 0.0)),
        (Vec2::new(1e-30, 0.0), Vec2::new(0.0, 1e-30)),
        (Vec2::new(1e20, 3e19), Vec2::new(-2e19, 1e20)),
        (Vec2::new(f32::INFINITY, 0.0), Vec2::new(0.0, 0.01)),
        // Squares overflow to an infinite eigenvalue with a finite off-diagonal term.
        (Vec2::new(1e20, 0.0), Vec2::new(0.0, 0.01)),
        (Vec2::new(f32::NAN, 0.1), Vec2::new(0.0, 0.01)),
        (Vec2::new(0.3, 0.3), Vec2::new(0.3, 0.3)),
        (Vec2::new(-0.0, 0.0), Vec2::new(0.0, -0.0)),
    ];
    d.iter()
        .enumerate()
        .map(|(i, &(dx, dy))| UvFootprint {
            uv: Vec2::new(0.1 * i as f32, 0.7 - 0.05 * i as f32),
            duv_dx: dx,
            duv_dy: dy,
        })
        .collect()
}

#[test]
fn batched_lookups_are_bit_identical_to_single_ones() {
    let mut tex = noise_texture(37, 90, Wrap::default());
    tex.prepare(FilterKind::Ripmap);
    let mut fps = random_footprints(37, 90, 301, 77);
    // Degenerate ones in every lane position, and an odd length for the tail.
    for (k, fp) in degenerate_footprints().into_iter().enumerate() {
        for lane in 0..4 {
            fps.insert(4 * (k * 4 + lane) + lane, fp);
        }
    }
    let mut r = Rng::new(8, 9);
    let us: Vec<Vec4> = fps.iter().map(|_| r.next_4d()).collect();
    for bias in [0.0, 0.7, -1.3] {
        tex.lod_bias = bias;
        for name in FilterKind::NAMES {
            let kind: FilterKind = name.parse().unwrap();
            let (mut one, mut many) = (FilterStats::default(), FilterStats::default());
            let single: Vec<Vec4> = fps
                .iter()
                .zip(&us)
                .map(|(fp, u)| tex.lookup(fp, kind, *u, &mut one))
                .collect();
            let mut batch = vec![Vec4::splat(-1.0); fps.len()];
            tex.lookup_batch(&fps, kind, &us, &mut batch, &mut many);
            for (i, (a, b)) in single.iter().zip(&batch).enumerate() {
                assert!(same_bits(*a, *b), "{name} bias {bias}: {:?}", fps[i]);
            }
            assert_eq!(one, many, "{name}");
        }
    }
    // The lanes' major axes themselves, before the level clamps hide small differences.
    for f in fps.chunks_exact(4) {
        let lanes = Ellipse::major_len_of4([&f[0], &f[1], &f[2], &f[3]], 37, 90);
        for k in 0..4 {
            let one = Ellipse::major_len_of(&f[k], 37, 90);
            let same = lanes[k].to_bits() == one.to_bits() || (one.is_nan() && lanes[k].is_nan());
            assert!(same, "{:?}: {} against {one}", f[k], lanes[k]);
        }
    }
}
