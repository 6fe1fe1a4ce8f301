//! Tone mapping: scene-referred linear RGB to display values in [0, 1], for looking at renders
//! (`weft tonemap`). Each operator is a few lines of arithmetic, hand-written (no crate offers
//! them as plain functions over pixels).

use glam::Vec3;

/// The tone-mapping curves `weft tonemap` offers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Operator {
    /// Clip to [0, 1] (what a PNG written by `weft render` is).
    #[default]
    Clamp,
    /// Reinhard et al. 2002's global operator on luminance, L / (1 + L), colours scaled alike.
    Reinhard,
    /// Narkowicz 2015's fit of the ACES reference rendering transform, per channel.
    Aces,
}

impl std::str::FromStr for Operator {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "clamp" => Ok(Operator::Clamp),
            "reinhard" => Ok(Operator::Reinhard),
            "aces" => Ok(Operator::Aces),
            _ => Err(format!(
                "unknown operator `{s}`, expected clamp, reinhard or aces"
            )),
        }
    }
}

/// Rec. 709 luminance of linear RGB.
fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}

/// Maps linear `c`, scaled by 2^`exposure`, to display-linear values in [0, 1] (encode with
/// [`crate::color::linear_to_srgb`] for an image file). Non-finite or negative inputs give 0.
pub fn tonemap(c: Vec3, exposure: f32, op: Operator) -> Vec3 {
    let c = (c * exposure.exp2()).max(Vec3::ZERO);
    let c = if c.is_finite() { c } else { Vec3::ZERO };
    let out = match op {
        Operator::Clamp => c,
        Operator::Reinhard => {
            let l = luminance(c);
            if l > 0.0 {
                c * (1.0 / (1.0 + l))
            } else {
                Vec3::ZERO
            }
        }
        Operator::Aces => {
            let (a, b, cc, d, e) = (2.51, 0.03, 2.43, 0.59, 0.14);
            (c * (a * c + b)) / (c * (cc * c + d) + e)
        }
    };
    out.clamp(Vec3::ZERO, Vec3::ONE)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operators_meet_their_definitions() {
        let grey = Vec3::splat(0.18);
        assert_eq!(tonemap(grey, 0.0, Operator::Clamp), grey);
        assert_eq!(tonemap(grey, 1.0, Operator::Clamp), Vec3::splat(0.36));
        assert_eq!(tonemap(Vec3::splat(4.0), 0.0, Operator::Clamp), Vec3::ONE);
        // Reinhard: luminance 1 maps to 1/2, hue kept.
        let r = tonemap(Vec3::ONE, 0.0, Operator::Reinhard);
        assert!((r - Vec3::splat(0.5)).abs().max_element() < 1e-6, "{r}");
        let red = tonemap(Vec3::new(2.0, 0.0, 0.0), 0.0, Operator::Reinhard);
        assert!(red.y == 0.0 && red.z == 0.0 && red.x > 0.0);
        // ACES fit: 0 → 0.03·0/0.14 = 0, large → 2.51/2.43 clipped to 1, 0.18 → 0.267.
        assert_eq!(tonemap(Vec3::ZERO, 0.0, Operator::Aces), Vec3::ZERO);
        assert_eq!(tonemap(Vec3::splat(1e4), 0.0, Operator::Aces), Vec3::ONE);
        let g = tonemap(grey, 0.0, Operator::Aces).x;
        assert!((g - 0.2670).abs() < 1e-3, "{g}");
        assert_eq!(
            tonemap(Vec3::new(f32::NAN, -1.0, 0.5), 0.0, Operator::Aces).x,
            0.0
        );
    }
}
