//! Rotated copies of a BTF, as surface synthesis matches them (Zhou et al. 2005 use 72).
//!
//! Turning a BTF turns its directions with it: B′(x, ωi, ωo) = B(R⁻¹x, R⁻¹ωi, R⁻¹ωo). So a
//! copy turned by α is the maps turned spatially — the same rotation weft-synth applies to
//! any exemplar ([`weft_synth::surface::exemplar::rotated`]) — and the angular data untouched,
//! looked up with both directions turned by −α about the normal (an azimuth offset): no
//! resampling of the 68,000 angular values per texel, only of the K maps.

use super::{Btf, BtfData};
use glam::Vec3;

/// `v` turned by `angle` radians about the tile normal (+z), counter-clockwise from +x
/// towards +y: the azimuth φ becomes φ + angle.
pub fn turn(v: Vec3, angle: f32) -> Vec3 {
    let (s, c) = angle.sin_cos();
    Vec3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
}

/// The maps of `btf` turned by `angle` radians counter-clockwise (from tile +x towards +y)
/// about the tile's centre, cropped to the largest square inside: texel u of the copy shows
/// `btf` at centre + R(−angle)(u − centre′), bilinearly. Look it up with directions
/// `turn(ω, −angle)`. Exact texel permutations at multiples of 90°.
pub fn turned_maps(btf: &Btf, angle: f32) -> Result<Btf, String> {
    let BtfData::Factored {
        terms,
        maps,
        factors,
    } = &btf.data
    else {
        return Err("only a factored BTF can be turned (its maps are)".into());
    };
    let stack = weft_synth::Image {
        width: btf.width,
        height: btf.height,
        channels: *terms,
        data: maps.clone(),
    };
    let r = weft_synth::surface::exemplar::rotated(&stack, -angle);
    Ok(Btf {
        width: r.width,
        height: r.height,
        data: BtfData::Factored {
            terms: *terms,
            maps: r.data,
            factors: factors.clone(),
        },
        error: None,
        ..btf.clone()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::btf::test_btf::anisotropic;
    use crate::btf::{BtfTexture, Dome, InterpolationKind};
    use crate::texture::{FilterKind, FilterStats};
    use glam::{Vec2, Vec4};

    /// The check: the sample turned by 90° and looked up with the azimuth offset equals
    /// the sample looked up with directions turned by −90°, at the texel the turn moved there.
    #[test]
    fn a_turned_copy_with_its_azimuth_offset_is_the_sample_turned() {
        let (w, h) = (9, 9);
        let b = anisotropic(&Dome::coarse(), w, h)
            .compress(16, 3)
            .unwrap()
            .0;
        let angle = std::f32::consts::FRAC_PI_2;
        let c = turned_maps(&b, angle).unwrap();
        assert_eq!((c.width, c.height), (w, h));
        let tex = |b: &Btf| {
            BtfTexture::new(b, FilterKind::Point, 1.0, InterpolationKind::Barycentric).unwrap()
        };
        let (tb, tc) = (tex(&b), tex(&c));
        let at = |t: &BtfTexture, x: usize, y: usize| {
            let p = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
            t.lookup(
                p,
                Vec2::ZERO,
                Vec2::ZERO,
                FilterKind::Point,
                Vec4::ZERO,
                &mut FilterStats::default(),
            )
        };
        let dir = |t: f32, p: f32| {
            let (t, p) = (t.to_radians(), p.to_radians());
            Vec3::new(t.sin() * p.cos(), t.sin() * p.sin(), t.cos())
        };
        let mut worst = 0.0f32;
        for (x, y) in [(0, 0), (2, 7), (8, 3), (4, 4)] {
            // Copy texel (x, y) shows the sample at centre + R(−90°)((x, y) − centre).
            let (sx, sy) = (y, w - 1 - x);
            for (v, l) in [
                (dir(30.0, 10.0), dir(50.0, 200.0)),
                (dir(60.0, 95.0), dir(20.0, 300.0)),
            ] {
                let copy = tc.eval(&at(&tc, x, y), turn(v, -angle), turn(l, -angle));
                let sample = tb.eval(&at(&tb, sx, sy), turn(v, -angle), turn(l, -angle));
                let turned_wrong = tb.eval(&at(&tb, sx, sy), v, l);
                worst = worst.max((copy - sample).abs().max_element() / sample.max_element());
                assert!(
                    (copy - turned_wrong).abs().max_element() > 1e-2 * sample.max_element(),
                    "the check must tell the offset from none"
                );
            }
        }
        assert!(worst < 1e-5, "relative difference {worst}");
    }

    #[test]
    fn turn_moves_the_azimuth_only() {
        let v = turn(Vec3::new(1.0, 0.0, 0.5), std::f32::consts::FRAC_PI_2);
        assert!((v - Vec3::new(0.0, 1.0, 0.5)).length() < 1e-6);
    }
}
