//! The seam cost of graphcut textures (Kwatra et al. 2003): between output pixels s and
//! t = s + d, where patch A shows exemplar pixel a at s and patch B shows b,
//! M = (‖A(s) − B(s)‖ + ‖A(t) − B(t)‖) / (‖G_A^d(s)‖ + ‖G_A^d(t)‖ + ‖G_B^d(s)‖ + ‖G_B^d(t)‖ + ε):
//! the colour mismatch normalised by the gradients along d, so seams hide in busy regions
//! and avoid flat ones. The gradients are forward differences along d (one per patch, so
//! G(s) = G(t)); ε is the exemplar's mean gradient, which bounds the cost in flat regions.

use crate::Image;

/// Seam costs against one exemplar.
pub struct SeamCost<'a> {
    ex: &'a Image,
    eps: f64,
}

/// Euclidean distance between two pixels' channel vectors.
pub fn dist(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) as f64).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// ε of the seam cost: the exemplar's mean gradient (mean distance between horizontally and
/// vertically adjacent pixels), at least 10⁻⁶.
pub fn mean_gradient(ex: &Image) -> f64 {
    let (w, h) = (ex.width, ex.height);
    let mut sum = 0.0;
    let mut n = 0usize;
    for y in 0..h {
        for x in 0..w {
            if x + 1 < w {
                sum += dist(ex.pixel(x, y), ex.pixel(x + 1, y));
                n += 1;
            }
            if y + 1 < h {
                sum += dist(ex.pixel(x, y), ex.pixel(x, y + 1));
                n += 1;
            }
        }
    }
    (sum / n.max(1) as f64).max(1e-6)
}

/// M for the pair (s, t): patch A shows `a_s`, `a_t` there and patch B `b_s`, `b_t`; one
/// gradient per patch (G(s) = G(t)), hence the factor 2.
pub fn kwatra(a_s: &[f32], a_t: &[f32], b_s: &[f32], b_t: &[f32], eps: f64) -> f64 {
    let mismatch = dist(a_s, b_s) + dist(a_t, b_t);
    let gradient = 2.0 * (dist(a_s, a_t) + dist(b_s, b_t));
    mismatch / (gradient + eps)
}

impl<'a> SeamCost<'a> {
    /// Seam costs for patches of `ex`.
    pub fn new(ex: &'a Image) -> Self {
        SeamCost {
            ex,
            eps: mean_gradient(ex),
        }
    }

    /// Exemplar pixel (x, y), clamped to the exemplar (a patch's neighbour just past its edge).
    fn at(&self, p: [i32; 2]) -> &[f32] {
        let x = p[0].clamp(0, self.ex.width as i32 - 1) as usize;
        let y = p[1].clamp(0, self.ex.height as i32 - 1) as usize;
        self.ex.pixel(x, y)
    }

    /// M between s and s + d when A shows exemplar pixel `a` at s and B shows `b` (each patch
    /// then shows a + d and b + d at s + d).
    pub fn cost(&self, a: [i32; 2], b: [i32; 2], d: [i32; 2]) -> f64 {
        if a == b {
            return 0.0;
        }
        let (a1, b1) = ([a[0] + d[0], a[1] + d[1]], [b[0] + d[0], b[1] + d[1]]);
        kwatra(self.at(a), self.at(a1), self.at(b), self.at(b1), self.eps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn busy_regions_hide_seams() {
        // Left: two flat blocks (0.2 above, 0.6 below); right: a one-pixel checker.
        let mut ex = Image::new(8, 8, 1);
        for y in 0..8 {
            for x in 0..8 {
                ex.pixel_mut(x, y)[0] = match (x < 4, y < 4) {
                    (true, true) => 0.2,
                    (true, false) => 0.6,
                    _ => ((x + y) % 2) as f32,
                };
            }
        }
        let s = SeamCost::new(&ex);
        assert_eq!(s.cost([3, 3], [3, 3], [1, 0]), 0.0);
        // Flat against flat: mismatch 0.4 + 0.4, no gradient.
        let flat = s.cost([0, 0], [0, 5], [1, 0]);
        assert!((flat - 0.8 / s.eps).abs() < 1e-6, "{flat}");
        // Checker against its inverse: mismatch 1 + 1, gradients 1 and 1, doubled.
        let busy = s.cost([4, 0], [4, 1], [1, 0]);
        assert!((busy - 2.0 / (4.0 + s.eps)).abs() < 1e-12, "{busy}");
        assert!(busy < flat / 2.0, "busy {busy} flat {flat}");
    }
}
