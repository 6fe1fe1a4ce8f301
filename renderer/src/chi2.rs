//! χ² goodness-of-fit tests of sampling routines, as Mitsuba 3's `chi2.py` and pbrt-v4's
//! `bsdfs_test.cpp` run them: draw many samples, histogram them over a fixed partition of the
//! domain, integrate the routine's claimed density over each cell, and ask whether the counts
//! could have come from that density. A wrong pdf that is right on average (which image means
//! cannot see) fails here. Used by the tests of every warp, BSDF and light.
//!
//! The sphere of directions is cut into cells equal in solid angle: bins uniform in z = cos θ
//! and in φ (dω = dz dφ). Cells expecting fewer than [`MIN_EXPECTED`] samples are pooled, as
//! Mitsuba does; a sample in a cell of zero density fails the test outright.

use crate::sampling::Rng;
use glam::{Vec2, Vec3};
use statrs::distribution::{ChiSquared, ContinuousCDF};
use std::f64::consts::PI;

/// Cells expecting fewer samples than this are pooled into one.
pub const MIN_EXPECTED: f64 = 5.0;

/// The significance level of one test before the Šidák correction.
pub const SIGNIFICANCE: f64 = 0.01;

/// The per-test level that keeps the chance of any false failure among `tests` at
/// [`SIGNIFICANCE`].
pub fn sidak(tests: usize) -> f64 {
    1.0 - (1.0 - SIGNIFICANCE).powf(1.0 / tests.max(1) as f64)
}

/// The p-value of `observed` counts against `expected` (same partition; the expected counts
/// may sum to less than the samples drawn when the routine can fail). 0 when a sample falls
/// where the density claims none.
pub fn p_value(observed: &[f64], expected: &[f64]) -> f64 {
    assert_eq!(observed.len(), expected.len());
    let mut cells: Vec<(f64, f64)> = expected
        .iter()
        .copied()
        .zip(observed.iter().copied())
        .collect();
    if cells.iter().any(|&(e, o)| e <= 0.0 && o > 0.0) {
        return 0.0;
    }
    cells.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut pooled_e, mut pooled_o) = (0.0, 0.0);
    let mut stat = 0.0;
    let mut dof = 0usize;
    for (e, o) in cells {
        if e <= 0.0 {
            continue;
        }
        if e < MIN_EXPECTED || pooled_e > 0.0 && pooled_e < MIN_EXPECTED {
            pooled_e += e;
            pooled_o += o;
            continue;
        }
        stat += (o - e) * (o - e) / e;
        dof += 1;
    }
    if pooled_o > 0.0 || pooled_e > 0.0 {
        // An empty pool with samples in it: count it against one expected sample.
        let e = pooled_e.max(1.0);
        stat += (pooled_o - pooled_e) * (pooled_o - pooled_e) / e;
        dof += 1;
    }
    if dof < 2 {
        return 1.0;
    }
    match ChiSquared::new((dof - 1) as f64) {
        Ok(d) => 1.0 - d.cdf(stat),
        Err(_) => 0.0,
    }
}

/// ∫∫ f over [x0, x1] × [y0, y1], adaptively: a cell whose 4×4 midpoint samples and corners
/// are not nearly equal (an edge, a steep slope) is split in four, down to 4⁻⁶ of the rectangle, so the
/// quadrature error of the expected counts stays far below the counts' own noise for densities
/// with edges (triangles, disks, texels) and for a sphere light's rim, where the solid-angle
/// density has an integrable singularity.
fn integrate_rect(f: &dyn Fn(f64, f64) -> f64, x0: f64, x1: f64, y0: f64, y1: f64) -> f64 {
    const MAX_DEPTH: u32 = 6;
    fn rec(f: &dyn Fn(f64, f64) -> f64, r: [f64; 4], depth: u32) -> f64 {
        let n = 4;
        let (w, h) = ((r[1] - r[0]) / n as f64, (r[3] - r[2]) / n as f64);
        let (mut acc, mut lo, mut hi) = (0.0, f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..n {
            for j in 0..n {
                let v = f(r[0] + w * (i as f64 + 0.5), r[2] + h * (j as f64 + 0.5));
                acc += v;
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        // The corners too: an edge can clip a cell between its midpoints.
        for i in 0..=n {
            for j in 0..=n {
                let v = f(r[0] + w * i as f64, r[2] + h * j as f64);
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if depth == 0 || hi - lo <= 0.02 * hi.abs() {
            return acc * w * h;
        }
        let (xm, ym) = (0.5 * (r[0] + r[1]), 0.5 * (r[2] + r[3]));
        rec(f, [r[0], xm, r[2], ym], depth - 1)
            + rec(f, [xm, r[1], r[2], ym], depth - 1)
            + rec(f, [r[0], xm, ym, r[3]], depth - 1)
            + rec(f, [xm, r[1], ym, r[3]], depth - 1)
    }
    rec(f, [x0, x1, y0, y1], MAX_DEPTH)
}

/// What a test measured.
#[derive(Clone, Debug)]
pub struct Outcome {
    /// The χ² test's p-value.
    pub p_value: f64,
    /// The claimed density integrated over the whole domain (1 for a complete sampler).
    pub pdf_integral: f64,
    /// Fraction of draws that produced a sample.
    pub sampled: f64,
}

/// A partition of the sphere into `z_bins` × `phi_bins` cells of equal solid angle.
#[derive(Clone, Copy, Debug)]
pub struct SphereGrid {
    /// Bins in z = cos θ over [−1, 1].
    pub z_bins: usize,
    /// Bins in φ over [0, 2π).
    pub phi_bins: usize,
}

impl Default for SphereGrid {
    fn default() -> Self {
        SphereGrid {
            z_bins: 20,
            phi_bins: 40,
        }
    }
}

impl SphereGrid {
    fn cell(&self, d: Vec3) -> usize {
        let z = (d.z as f64).clamp(-1.0, 1.0);
        let phi = (d.y as f64).atan2(d.x as f64).rem_euclid(2.0 * PI);
        let iz = (((z + 1.0) * 0.5 * self.z_bins as f64) as usize).min(self.z_bins - 1);
        let ip = ((phi / (2.0 * PI) * self.phi_bins as f64) as usize).min(self.phi_bins - 1);
        iz * self.phi_bins + ip
    }

    /// The density integrated over each cell (dω = dz dφ).
    fn integrate(&self, pdf: &dyn Fn(Vec3) -> f64) -> Vec<f64> {
        let (dz, dp) = (2.0 / self.z_bins as f64, 2.0 * PI / self.phi_bins as f64);
        let f = |z: f64, phi: f64| {
            let r = (1.0 - z * z).max(0.0).sqrt();
            pdf(Vec3::new(
                (r * phi.cos()) as f32,
                (r * phi.sin()) as f32,
                z as f32,
            ))
        };
        let mut out = vec![0.0; self.z_bins * self.phi_bins];
        for iz in 0..self.z_bins {
            for ip in 0..self.phi_bins {
                let z0 = -1.0 + dz * iz as f64;
                let p0 = dp * ip as f64;
                out[iz * self.phi_bins + ip] = integrate_rect(&f, z0, z0 + dz, p0, p0 + dp);
            }
        }
        out
    }
}

/// Tests a direction sampler: `sample(u1, u2)` returns a unit direction or `None`; `pdf` is
/// its claimed solid-angle density. `n` draws from a PCG stream seeded by `seed`.
pub fn test_sphere(
    grid: SphereGrid,
    n: usize,
    seed: u64,
    sample: impl Fn(f32, Vec2) -> Option<Vec3>,
    pdf: impl Fn(Vec3) -> f64,
) -> Outcome {
    let mut rng = Rng::new(seed, 0x5eed);
    let mut observed = vec![0.0; grid.z_bins * grid.phi_bins];
    let mut got = 0usize;
    for _ in 0..n {
        let u1 = rng.next_f32();
        let u2 = rng.next_2d();
        if let Some(d) = sample(u1, u2) {
            if d.is_finite() {
                observed[grid.cell(d)] += 1.0;
                got += 1;
            }
        }
    }
    let density = grid.integrate(&pdf);
    let integral: f64 = density.iter().sum();
    let expected: Vec<f64> = density.iter().map(|p| p * n as f64).collect();
    Outcome {
        p_value: p_value(&observed, &expected),
        pdf_integral: integral,
        sampled: got as f64 / n as f64,
    }
}

/// Tests a sampler of points in the rectangle [x0, x1] × [y0, y1] (`bounds`) against its
/// area density, on a `bins` × `bins` grid.
pub fn test_plane(
    bounds: [f32; 4],
    bins: usize,
    n: usize,
    seed: u64,
    sample: impl Fn(Vec2) -> Vec2,
    pdf: impl Fn(Vec2) -> f64,
) -> Outcome {
    let [x0, x1, y0, y1] = bounds.map(|v| v as f64);
    let (w, h) = ((x1 - x0) / bins as f64, (y1 - y0) / bins as f64);
    let mut rng = Rng::new(seed, 0x9a1e);
    let mut observed = vec![0.0; bins * bins];
    for _ in 0..n {
        let p = sample(rng.next_2d());
        let ix = ((p.x as f64 - x0) / w).floor();
        let iy = ((p.y as f64 - y0) / h).floor();
        if ix < 0.0 || iy < 0.0 || ix >= bins as f64 || iy >= bins as f64 {
            return Outcome {
                p_value: 0.0,
                pdf_integral: f64::NAN,
                sampled: 1.0,
            };
        }
        observed[iy as usize * bins + ix as usize] += 1.0;
    }
    let f = |x: f64, y: f64| pdf(Vec2::new(x as f32, y as f32));
    let mut density = vec![0.0; bins * bins];
    for iy in 0..bins {
        for ix in 0..bins {
            let (cx, cy) = (x0 + w * ix as f64, y0 + h * iy as f64);
            density[iy * bins + ix] = integrate_rect(&f, cx, cx + w, cy, cy + h);
        }
    }
    let expected: Vec<f64> = density.iter().map(|p| p * n as f64).collect();
    Outcome {
        p_value: p_value(&observed, &expected),
        pdf_integral: density.iter().sum(),
        sampled: 1.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn p_values_accept_a_fit_and_reject_a_misfit() {
        let expected = vec![250.0; 4];
        assert!(p_value(&[260.0, 240.0, 255.0, 245.0], &expected) > 0.5);
        assert!(p_value(&[400.0, 200.0, 200.0, 200.0], &expected) < 1e-6);
        // Samples where the density is zero fail once there are more than a sliver of them.
        let mut e = vec![100.0; 50];
        let mut o = e.clone();
        e.push(0.0);
        o.push(40.0);
        assert!(p_value(&o, &e) < 1e-9);
        // Šidák: ten tests at 1% overall each run at about 0.1%.
        assert!((sidak(10) - 0.001005).abs() < 1e-5);
    }

    #[test]
    fn adaptive_quadrature_handles_edges_and_slopes() {
        // A disk's indicator: the area π/4 of a quarter disk in the unit square.
        let disk = |x: f64, y: f64| if x * x + y * y <= 1.0 { 1.0 } else { 0.0 };
        let v = integrate_rect(&disk, 0.0, 1.0, 0.0, 1.0);
        assert!((v - PI / 4.0).abs() < 2e-4, "{v}");
        // A steep smooth slope: ∫∫ e^(8x) = (e^8 − 1) / 8.
        let v = integrate_rect(&|x, _| (8.0 * x).exp(), 0.0, 1.0, 0.0, 1.0);
        let exact = (8f64.exp() - 1.0) / 8.0;
        assert!((v / exact - 1.0).abs() < 1e-4, "{v} vs {exact}");
    }
}
