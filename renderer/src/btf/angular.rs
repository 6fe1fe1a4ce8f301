//! Angular interpolation between a BTF's sampled directions: one trait, three methods
//! (`barycentric`, `idw`, `nearest`), each turning a (view, light) pair of unit vectors into
//! weights on the stored pairs.

use super::barycentric::Barycentric;
use super::dome::Dome;
use super::idw::InverseDistance;
use super::nearest::Nearest;
use glam::Vec3;
use serde::Deserialize;

/// Most stored pairs any method weighs (barycentric: 3 views × 3 lights).
pub const MAX_PAIRS: usize = 9;

/// Smallest stored light cosine divided by (a stored light at the horizon carries B = 0).
const MIN_STORED_COS: f32 = 1e-2;

/// Weights on stored (view, light) pairs, summing to 1 (or empty below the horizon).
#[derive(Clone, Copy, Debug, Default)]
pub struct PairWeights {
    /// (view index, light index, weight); the first `len` are used.
    pub pairs: [(u32, u32, f32); MAX_PAIRS],
    /// How many entries of `pairs` are used.
    pub len: usize,
}

impl PairWeights {
    /// Appends one weighted pair.
    pub fn push(&mut self, view: u32, light: u32, w: f32) {
        self.pairs[self.len] = (view, light, w);
        self.len += 1;
    }

    /// Scales each weight by cosθ of the query light over cosθ of the stored light, so that
    /// what is interpolated across light directions is B / cosθi (the BSDF), not B: past the
    /// dome's last ring a value then falls off with the light's cosine as a surface's does,
    /// instead of staying at the ring's (which would create energy at grazing light), and
    /// a Lambertian tile is interpolated exactly. `stored_cos` holds the light dome's cosθ.
    pub fn per_cosine(mut self, light_cos: f32, stored_cos: &[f32]) -> Self {
        for p in &mut self.pairs[..self.len] {
            p.2 *= light_cos / stored_cos[p.1 as usize].max(MIN_STORED_COS);
        }
        self
    }

    /// The used entries.
    pub fn as_slice(&self) -> &[(u32, u32, f32)] {
        &self.pairs[..self.len]
    }
}

/// An angular interpolation method over a view dome and a light dome.
pub trait AngularInterpolation: Send + Sync {
    /// Weights for `view` and `light` (unit vectors in the tile frame, z up); empty when
    /// either lies below the horizon (z ≤ 0), where a BTF is zero.
    fn weights(&self, view: Vec3, light: Vec3) -> PairWeights;
}

/// The names the `interpolation` key accepts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum InterpolationKind {
    /// Barycentric weights on a Delaunay triangulation of each dome in the parabolic
    /// projection, for view and light separately (9 pairs).
    #[default]
    Barycentric,
    /// Inverse distance weighting, 1/d⁴, of the 4 nearest pairs in the 6D (view, light) space.
    Idw,
    /// The nearest stored view and the nearest stored light.
    Nearest,
}

impl InterpolationKind {
    /// Every method, in the docs' order.
    pub const ALL: [InterpolationKind; 3] = [
        InterpolationKind::Barycentric,
        InterpolationKind::Idw,
        InterpolationKind::Nearest,
    ];

    /// The name the scene format and the CLI use.
    pub fn name(self) -> &'static str {
        match self {
            InterpolationKind::Barycentric => "barycentric",
            InterpolationKind::Idw => "idw",
            InterpolationKind::Nearest => "nearest",
        }
    }

    /// The method over these domes, with its search structures built.
    pub fn build(self, views: &Dome, lights: &Dome) -> Box<dyn AngularInterpolation> {
        match self {
            InterpolationKind::Barycentric => Box::new(Barycentric::new(views, lights)),
            InterpolationKind::Idw => Box::new(InverseDistance::new(views, lights)),
            InterpolationKind::Nearest => Box::new(Nearest::new(views, lights)),
        }
    }
}

impl std::str::FromStr for InterpolationKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                format!("unknown interpolation `{s}`, expected barycentric, idw or nearest")
            })
    }
}

/// Indices of the `K` directions of `dirs` nearest to `v` (largest dot product), nearest
/// first, with their Euclidean distances.
pub(crate) fn nearest_k<const K: usize>(dirs: &[Vec3], v: Vec3) -> [(u32, f32); K] {
    let mut best = [(0u32, f32::NEG_INFINITY); K];
    for (i, d) in dirs.iter().enumerate() {
        let c = d.dot(v);
        if c > best[K - 1].1 {
            let mut j = K - 1;
            while j > 0 && best[j - 1].1 < c {
                best[j] = best[j - 1];
                j -= 1;
            }
            best[j] = (i as u32, c);
        }
    }
    // |a − b|² = 2 − 2 a·b for unit vectors.
    best.map(|(i, c)| (i, (2.0 - 2.0 * c).max(0.0).sqrt()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_method_sums_to_one_and_is_zero_below_the_horizon() {
        let d = Dome::ubo2014();
        for kind in InterpolationKind::ALL {
            let m = kind.build(&d, &d);
            let mut rng = crate::sampling::Rng::new(3, 7);
            for _ in 0..500 {
                let a = crate::sampling::square_to_cosine_hemisphere(rng.next_2d());
                let b = crate::sampling::square_to_cosine_hemisphere(rng.next_2d());
                let w = m.weights(a, b);
                let s: f32 = w.as_slice().iter().map(|p| p.2).sum();
                assert!((s - 1.0).abs() < 1e-4, "{}: sum {s}", kind.name());
                assert!(w.as_slice().iter().all(|p| p.2 >= -1e-6));
            }
            assert_eq!(m.weights(Vec3::new(0.0, 0.6, -0.8), Vec3::Z).len, 0);
            assert_eq!(m.weights(Vec3::Z, Vec3::new(0.6, 0.0, -0.8)).len, 0);
        }
    }

    #[test]
    fn every_method_reproduces_a_stored_pair() {
        let d = Dome::coarse();
        let v = d.vectors();
        for kind in InterpolationKind::ALL {
            let m = kind.build(&d, &d);
            let w = m.weights(v[7], v[30]);
            let top =
                w.as_slice()
                    .iter()
                    .copied()
                    .fold((0, 0, 0.0f32), |a, p| if p.2 > a.2 { p } else { a });
            assert_eq!((top.0, top.1), (7, 30), "{}", kind.name());
            assert!(top.2 > 0.999, "{}: {}", kind.name(), top.2);
        }
    }

    #[test]
    fn names_parse() {
        for k in InterpolationKind::ALL {
            assert_eq!(k.name().parse::<InterpolationKind>(), Ok(k));
        }
        assert!("linear".parse::<InterpolationKind>().is_err());
    }
}
