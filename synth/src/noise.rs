//! Perlin's gradient noise (Perlin 1985, with the quintic fade and gradient set of his 2002
//! "Improving Noise"), in 2D and 3D, seeded, optionally periodic.
//!
//! Range: 2D values lie in [−1, 1] (unit gradients bound |n| by √2/2; the result is scaled
//! by √2); 3D values lie in [−1, 1] as well (the 12 edge gradients bound |n| by about 1; the
//! unit test samples 10⁶ points). Noise is 0 at every lattice point. With a period p > 0 the
//! lattice wraps every p cells, so the noise tiles with that period.

use rand::seq::SliceRandom;
use rand::SeedableRng;

/// A seeded gradient-noise generator.
#[derive(Clone, Debug)]
pub struct Perlin {
    perm: [u8; 512],
}

fn fade(t: f64) -> f64 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn lerp(t: f64, a: f64, b: f64) -> f64 {
    a + t * (b - a)
}

fn grad2(h: u8, x: f64, y: f64) -> f64 {
    // Eight unit directions.
    let (gx, gy) = match h & 7 {
        0 => (1.0, 0.0),
        1 => (-1.0, 0.0),
        2 => (0.0, 1.0),
        3 => (0.0, -1.0),
        4 => (
            std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ),
        5 => (
            -std::f64::consts::FRAC_1_SQRT_2,
            std::f64::consts::FRAC_1_SQRT_2,
        ),
        6 => (
            std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        ),
        _ => (
            -std::f64::consts::FRAC_1_SQRT_2,
            -std::f64::consts::FRAC_1_SQRT_2,
        ),
    };
    gx * x + gy * y
}

fn grad3(h: u8, x: f64, y: f64, z: f64) -> f64 {
    // Perlin 2002: the 12 cube-edge directions (4 repeated to fill 16).
    match h & 15 {
        0 | 12 => x + y,
        1 | 14 => -x + y,
        2 => x - y,
        3 => -x - y,
        4 => x + z,
        5 => -x + z,
        6 => x - z,
        7 => -x - z,
        8 => y + z,
        9 | 13 => -y + z,
        10 => y - z,
        _ => -y - z,
    }
}

/// Lattice coordinate `i` wrapped to the period (0: no wrap) and into the table.
fn wrap(i: i64, period: u32) -> usize {
    let i = if period > 0 {
        i.rem_euclid(period as i64)
    } else {
        i
    };
    (i & 255) as usize
}

impl Perlin {
    /// A generator whose permutation table is shuffled from `seed`.
    pub fn new(seed: u64) -> Self {
        let mut p: Vec<u8> = (0..=255u8).collect();
        p.shuffle(&mut rand_pcg::Pcg64Mcg::seed_from_u64(seed));
        let mut perm = [0u8; 512];
        for i in 0..512 {
            perm[i] = p[i & 255];
        }
        Perlin { perm }
    }

    fn hash2(&self, x: usize, y: usize) -> u8 {
        self.perm[self.perm[x] as usize + y]
    }

    fn hash3(&self, x: usize, y: usize, z: usize) -> u8 {
        self.perm[self.perm[self.perm[x] as usize + y] as usize + z]
    }

    /// 2D noise at (x, y) in lattice units; the lattice wraps every `period` cells (0: never).
    /// A period above 256 is taken modulo the 256-entry table.
    pub fn noise2(&self, x: f64, y: f64, period: u32) -> f64 {
        let (xi, yi) = (x.floor() as i64, y.floor() as i64);
        let (xf, yf) = (x - xi as f64, y - yi as f64);
        let (x0, x1) = (wrap(xi, period), wrap(xi + 1, period));
        let (y0, y1) = (wrap(yi, period), wrap(yi + 1, period));
        let (u, v) = (fade(xf), fade(yf));
        let a = lerp(
            u,
            grad2(self.hash2(x0, y0), xf, yf),
            grad2(self.hash2(x1, y0), xf - 1.0, yf),
        );
        let b = lerp(
            u,
            grad2(self.hash2(x0, y1), xf, yf - 1.0),
            grad2(self.hash2(x1, y1), xf - 1.0, yf - 1.0),
        );
        lerp(v, a, b) * std::f64::consts::SQRT_2
    }

    /// 3D noise at (x, y, z) in lattice units, wrapping every `period` cells (0: never).
    pub fn noise3(&self, x: f64, y: f64, z: f64, period: u32) -> f64 {
        let (xi, yi, zi) = (x.floor() as i64, y.floor() as i64, z.floor() as i64);
        let (xf, yf, zf) = (x - xi as f64, y - yi as f64, z - zi as f64);
        let (x0, x1) = (wrap(xi, period), wrap(xi + 1, period));
        let (y0, y1) = (wrap(yi, period), wrap(yi + 1, period));
        let (z0, z1) = (wrap(zi, period), wrap(zi + 1, period));
        let (u, v, w) = (fade(xf), fade(yf), fade(zf));
        let g = |xa, ya, za, dx, dy, dz| grad3(self.hash3(xa, ya, za), dx, dy, dz);
        let a = lerp(
            v,
            lerp(
                u,
                g(x0, y0, z0, xf, yf, zf),
                g(x1, y0, z0, xf - 1.0, yf, zf),
            ),
            lerp(
                u,
                g(x0, y1, z0, xf, yf - 1.0, zf),
                g(x1, y1, z0, xf - 1.0, yf - 1.0, zf),
            ),
        );
        let b = lerp(
            v,
            lerp(
                u,
                g(x0, y0, z1, xf, yf, zf - 1.0),
                g(x1, y0, z1, xf - 1.0, yf, zf - 1.0),
            ),
            lerp(
                u,
                g(x0, y1, z1, xf, yf - 1.0, zf - 1.0),
                g(x1, y1, z1, xf - 1.0, yf - 1.0, zf - 1.0),
            ),
        );
        lerp(w, a, b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn documented_range_zero_at_lattice_points_and_periodic() {
        let p = Perlin::new(3);
        let (mut lo2, mut hi2, mut lo3, mut hi3) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut s = 1u64;
        for _ in 0..1_000_000 {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let a = (s >> 11) as f64 / (1u64 << 53) as f64 * 64.0;
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let b = (s >> 11) as f64 / (1u64 << 53) as f64 * 64.0;
            let n2 = p.noise2(a, b, 0);
            let n3 = p.noise3(a, b, a * 0.37 + b * 0.11, 0);
            (lo2, hi2, lo3, hi3) = (lo2.min(n2), hi2.max(n2), lo3.min(n3), hi3.max(n3));
        }
        assert!(
            lo2 >= -1.0 && hi2 <= 1.0 && hi2 > 0.7 && lo2 < -0.7,
            "2D [{lo2}, {hi2}]"
        );
        assert!(
            lo3 >= -1.0 && hi3 <= 1.0 && hi3 > 0.7 && lo3 < -0.7,
            "3D [{lo3}, {hi3}]"
        );
        assert_eq!(p.noise2(5.0, 7.0, 0), 0.0);
        assert!((p.noise2(1.3, 2.7, 8) - p.noise2(9.3, 10.7, 8)).abs() < 1e-12);
        assert!((p.noise3(1.3, 2.7, 0.4, 5) - p.noise3(6.3, 2.7, 5.4, 5)).abs() < 1e-12);
        assert_ne!(Perlin::new(4).noise2(1.3, 2.7, 0), p.noise2(1.3, 2.7, 0));
    }
}
