//! Random numbers and the warps that turn them into directions and points.
//!
//! The generator is PCG32 (O'Neill 2014), hand-written here rather than taken from `rand`
//! because references depend on its exact output stream: it must never change with a crate
//! upgrade. Each pixel sample gets its own stream, seeded from (seed, pixel, sample index),
//! so renders are bit-identical whatever the thread count. This is weft's one random-number
//! policy, which weft-synth follows too (see `weft_synth::rng`).

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, PI};

/// A PCG32 generator: 64-bit state, 32-bit output, selectable stream.
#[derive(Clone, Debug)]
pub struct Rng {
    state: u64,
    inc: u64,
}

/// SplitMix64 finaliser: a cheap, well-mixed hash used to derive stream seeds.
pub const fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

impl Rng {
    /// A generator at `state` on stream `stream` (PCG's standard seeding).
    pub fn new(state: u64, stream: u64) -> Self {
        let mut r = Rng {
            state: 0,
            inc: (stream << 1) | 1,
        };
        r.next_u32();
        r.state = r.state.wrapping_add(state);
        r.next_u32();
        r
    }

    /// The stream for one pixel sample: independent of the order samples are taken in.
    pub fn for_sample(seed: u64, pixel: u64, sample: u64) -> Self {
        let s = mix64(seed ^ mix64(pixel.wrapping_mul(0x2545_f491_4f6c_dd1d) ^ mix64(sample)));
        Rng::new(s, mix64(s ^ 0xda3e_39cb_94b9_5bdb))
    }

    /// The next 32 uniformly distributed bits.
    #[inline]
    pub fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// A uniform float in [0, 1), with 24 bits of precision (never returns 1).
    #[inline]
    pub fn next_f32(&mut self) -> f32 {
        (self.next_u32() >> 8) as f32 * (1.0 / 16_777_216.0)
    }

    /// Two uniform floats in [0, 1)².
    #[inline]
    pub fn next_2d(&mut self) -> Vec2 {
        let x = self.next_f32();
        Vec2::new(x, self.next_f32())
    }

    /// Four uniform floats in [0, 1)⁴ (in x, y, z, w order).
    #[inline]
    pub fn next_4d(&mut self) -> glam::Vec4 {
        let a = self.next_2d();
        let b = self.next_2d();
        glam::Vec4::new(a.x, a.y, b.x, b.y)
    }
}

/// Maps the unit square to the unit disk, preserving area (Shirley–Chiu concentric map).
pub fn square_to_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, std::f32::consts::FRAC_PI_4 * (o.y / o.x))
    } else {
        (
            o.y,
            std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (o.x / o.y),
        )
    };
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// Cosine-weighted direction on the +z hemisphere; its pdf is `cos θ / π`.
pub fn square_to_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = square_to_disk_concentric(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    Vec3::new(d.x, d.y, z)
}

/// Density of [`square_to_cosine_hemisphere`] for a local direction.
pub fn cosine_hemisphere_pdf(v: Vec3) -> f32 {
    v.z.max(0.0) * FRAC_1_PI
}

/// Uniform direction on the unit sphere; its pdf is `1 / 4π`.
pub fn square_to_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.y;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * u.x;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Density of [`square_to_uniform_sphere`].
pub const UNIFORM_SPHERE_PDF: f32 = 0.25 * FRAC_1_PI;

/// Uniform barycentrics (b1, b2) on a triangle.
pub fn square_to_triangle(u: Vec2) -> Vec2 {
    let t = (1.0 - u.x).max(0.0).sqrt();
    Vec2::new(1.0 - t, u.y * t)
}

/// Values of one sample dimension at and near both ends of [0, 1), for tests that every
/// sampling routine stays finite there (samplers return exactly 0 about once in 2²⁴ draws).
#[cfg(test)]
pub(crate) const UNIT_EDGES: [f32; 5] = [0.0, 1e-7, 0.5, 0.999_999, 1.0 - f32::EPSILON / 2.0];

/// Every point of the unit square whose coordinates are both [`UNIT_EDGES`].
#[cfg(test)]
pub(crate) fn unit_square_edges() -> impl Iterator<Item = Vec2> {
    UNIT_EDGES
        .into_iter()
        .flat_map(|x| UNIT_EDGES.map(|y| Vec2::new(x, y)))
}

/// Power heuristic (β = 2) weight of strategy `a` against `b` for multiple importance sampling.
#[inline]
pub fn mis_power(a: f32, b: f32) -> f32 {
    let (a2, b2) = (a * a, b * b);
    if a2 + b2 == 0.0 || !a2.is_finite() {
        if a2.is_infinite() {
            return 1.0;
        }
        return 0.0;
    }
    a2 / (a2 + b2)
}

/// A piecewise-constant 1D distribution over [0, 1): sampling by inverting its CDF.
#[derive(Clone, Debug)]
pub struct Distribution1D {
    func: Vec<f32>,
    cdf: Vec<f32>,
    integral: f32,
}

impl Distribution1D {
    /// Builds the distribution from non-negative bin weights (all-zero becomes uniform).
    pub fn new(func: &[f32]) -> Self {
        let n = func.len().max(1);
        let mut cdf = vec![0.0f32; n + 1];
        let mut acc = 0.0f64;
        for (i, &f) in func.iter().enumerate() {
            acc += f.max(0.0) as f64 / n as f64;
            cdf[i + 1] = acc as f32;
        }
        let integral = acc as f32;
        let mut func = func.iter().map(|f| f.max(0.0)).collect::<Vec<_>>();
        if integral <= 0.0 {
            func = vec![1.0; n];
            for (i, c) in cdf.iter_mut().enumerate() {
                *c = i as f32 / n as f32;
            }
        } else {
            for c in cdf.iter_mut() {
                *c /= integral;
            }
        }
        cdf[n] = 1.0;
        Distribution1D {
            func,
            cdf,
            integral: integral.max(0.0),
        }
    }

    /// Number of bins.
    pub fn len(&self) -> usize {
        self.func.len()
    }

    /// True when the distribution has no bins (never, by construction; for clippy's sake).
    pub fn is_empty(&self) -> bool {
        self.func.is_empty()
    }

    /// Mean of the bin weights (the integral of the function over [0, 1)).
    pub fn integral(&self) -> f32 {
        self.integral
    }

    /// Samples a bin: returns (bin, continuous position in [0, 1), density at that position).
    pub fn sample(&self, u: f32) -> (usize, f32, f32) {
        let n = self.func.len();
        // Largest i with cdf[i] <= u.
        let i = match self.cdf.partition_point(|&c| c <= u) {
            0 => 0,
            p => (p - 1).min(n - 1),
        };
        let du = u - self.cdf[i];
        let width = self.cdf[i + 1] - self.cdf[i];
        let frac = if width > 0.0 {
            (du / width).clamp(0.0, 1.0)
        } else {
            0.5
        };
        let pos = ((i as f32 + frac) / n as f32).min(1.0 - f32::EPSILON);
        (i, pos, self.pdf_bin(i))
    }

    /// Density (with respect to [0, 1)) of bin `i`.
    pub fn pdf_bin(&self, i: usize) -> f32 {
        if self.integral > 0.0 {
            self.func[i] / self.integral
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warps_are_finite_at_the_edges_of_the_unit_square() {
        let d = Distribution1D::new(&[0.0, 2.0, 0.0, 0.0, 1.0, 0.0]);
        for x in UNIT_EDGES {
            let (i, pos, pdf) = d.sample(x);
            assert!(
                [1, 4].contains(&i) && (0.0..1.0).contains(&pos) && pdf > 0.0,
                "{x}"
            );
        }
        for u in unit_square_edges() {
            let disk = square_to_disk_concentric(u);
            assert!(disk.is_finite() && disk.length() <= 1.0 + 1e-6, "{u}");
            let h = square_to_cosine_hemisphere(u);
            assert!(
                h.is_finite() && h.z >= 0.0 && (h.length() - 1.0).abs() < 1e-5,
                "{u}"
            );
            let s = square_to_uniform_sphere(u);
            assert!(s.is_finite() && (s.length() - 1.0).abs() < 1e-5, "{u}");
            let b = square_to_triangle(u);
            assert!(b.min_element() >= 0.0 && b.x + b.y <= 1.0 + 1e-6, "{u}");
        }
    }

    #[test]
    fn pcg32_matches_reference_stream() {
        // Reference output of pcg32_srandom(42, 54) from the PCG paper's demo program.
        let mut r = Rng::new(42, 54);
        let got: Vec<u32> = (0..3).map(|_| r.next_u32()).collect();
        assert_eq!(got, vec![0xa15c02b7, 0x7b47f409, 0xba1d3330]);
    }

    #[test]
    fn distribution_samples_proportionally() {
        let d = Distribution1D::new(&[1.0, 3.0]);
        assert_eq!(d.sample(0.2).0, 0);
        assert_eq!(d.sample(0.3).0, 1);
        assert!((d.pdf_bin(1) - 1.5).abs() < 1e-6);
        assert!((d.integral() - 2.0).abs() < 1e-6);
    }

    use crate::chi2::{sidak, test_plane, test_sphere, SphereGrid};

    /// Warps tested here, for the Šidák correction.
    const TESTS: usize = 6;

    #[test]
    fn cosine_warp_matches_its_density_and_the_test_can_fail() {
        let a = sidak(TESTS);
        let cos = |d: Vec3| cosine_hemisphere_pdf(d) as f64;
        let o = test_sphere(
            SphereGrid::default(),
            200_000,
            1,
            |_, u| Some(square_to_cosine_hemisphere(u)),
            cos,
        );
        assert!(o.p_value > a, "cosine warp: p = {}", o.p_value);
        assert!((o.pdf_integral - 1.0).abs() < 2e-3, "{}", o.pdf_integral);
        // A uniform hemisphere warp with the cosine density, and the cosine warp with the
        // uniform hemisphere's density, must both be rejected.
        let uniform_hemi = |u: Vec2| {
            let d = square_to_uniform_sphere(u);
            Vec3::new(d.x, d.y, d.z.abs())
        };
        let o = test_sphere(
            SphereGrid::default(),
            200_000,
            2,
            |_, u| Some(uniform_hemi(u)),
            cos,
        );
        assert!(
            o.p_value < 1e-12,
            "uniform warp passed as cosine: p = {}",
            o.p_value
        );
        let flat = |d: Vec3| {
            if d.z > 0.0 {
                0.5 * FRAC_1_PI as f64
            } else {
                0.0
            }
        };
        let o = test_sphere(
            SphereGrid::default(),
            200_000,
            3,
            |_, u| Some(square_to_cosine_hemisphere(u)),
            flat,
        );
        assert!(
            o.p_value < 1e-12,
            "cosine warp passed as uniform: p = {}",
            o.p_value
        );
    }

    #[test]
    fn uniform_sphere_warp_matches_its_density() {
        let o = test_sphere(
            SphereGrid::default(),
            200_000,
            4,
            |_, u| Some(square_to_uniform_sphere(u)),
            |_| UNIFORM_SPHERE_PDF as f64,
        );
        assert!(o.p_value > sidak(TESTS), "p = {}", o.p_value);
        assert!((o.pdf_integral - 1.0).abs() < 1e-3);
    }

    #[test]
    fn triangle_and_disk_warps_are_uniform_in_area() {
        let tri = |p: Vec2| if p.x + p.y <= 1.0 { 2.0 } else { 0.0 };
        let o = test_plane(
            [0.0, 1.0, 0.0, 1.0],
            24,
            200_000,
            5,
            square_to_triangle,
            tri,
        );
        assert!(o.p_value > sidak(TESTS), "triangle: p = {}", o.p_value);
        let disk = |p: Vec2| {
            if p.length_squared() <= 1.0 {
                FRAC_1_PI as f64
            } else {
                0.0
            }
        };
        let o = test_plane(
            [-1.0, 1.0, -1.0, 1.0],
            24,
            200_000,
            6,
            square_to_disk_concentric,
            disk,
        );
        assert!(o.p_value > sidak(TESTS), "disk: p = {}", o.p_value);
    }

    #[test]
    fn distribution_bins_follow_the_function_and_positions_stay_in_their_bin() {
        let f = [0.5f32, 3.0, 0.0, 1.5, 7.0, 2.0];
        let d = Distribution1D::new(&f);
        let total: f32 = f.iter().sum();
        let n = 100_000;
        let mut r = Rng::new(9, 9);
        let mut observed = vec![0.0; f.len()];
        for _ in 0..n {
            let (i, pos, pdf) = d.sample(r.next_f32());
            let bin = ((pos * f.len() as f32) as usize).min(f.len() - 1);
            assert_eq!(bin, i, "a sample's position lies in its bin");
            assert!((pdf - d.pdf_bin(i)).abs() < 1e-6);
            observed[i] += 1.0;
        }
        let expected: Vec<f64> = f.iter().map(|&v| (v / total) as f64 * n as f64).collect();
        let p = crate::chi2::p_value(&observed, &expected);
        assert!(p > sidak(TESTS), "p = {p}");
    }
}
