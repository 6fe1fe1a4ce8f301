//! Coherence and completeness of a surface texture (Simakov et al.'s bidirectional similarity,
//! as [`crate::metrics`] measures flat results), measured on work images — local flattenings of
//! the surface by the discrete exponential map surface graphcut grows its patches with — so that
//! distortion and broken structure on the surface count against a method, wherever the atlas's
//! charts and seams fall.
//!
//! `count` work images of `side` exemplar pixels are taken around seeds spread evenly over the
//! samples; each pixel holds the value of the first sample (in breadth-first order from the
//! seed) that lands on it. Images with more than 10% of their pixels empty (at mesh boundaries)
//! are dropped; the rest have their holes filled from their neighbours.

use super::graph::Surface;
use crate::metrics::Spread;
use crate::Image;

/// Work images, and how well they agree with the exemplar.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SurfaceSimilarity {
    /// Work image → exemplar nearest-patch distances.
    pub coherence: Spread,
    /// Exemplar → work images nearest-patch distances.
    pub completeness: Spread,
    /// Work images measured (of those asked for).
    pub images: usize,
}

/// Largest share of a work image's pixels that may be empty.
const MAX_HOLES: f64 = 0.1;

/// The work images of side `side` around `count` seeds, from per-sample `values`.
pub fn work_images(
    s: &Surface,
    values: &[f32],
    channels: usize,
    count: usize,
    side: usize,
) -> Vec<Image> {
    let n = s.mcgim.len();
    let b = side + 1;
    let half = side as f32 * 0.5;
    (0..count.min(n))
        .filter_map(|k| {
            let seed = (k * n + n / 2) / count.max(1);
            let (members, w) = s.work_patch(seed.min(n - 1), side);
            let mut img = Image::new(b, b, channels);
            let mut filled = vec![false; b * b];
            for (&q, wq) in members.iter().zip(&w) {
                let x = ((wq.x + half).round() as usize).min(side);
                let y = ((wq.y + half).round() as usize).min(side);
                if !filled[y * b + x] {
                    filled[y * b + x] = true;
                    let q = q as usize;
                    img.pixel_mut(x, y)
                        .copy_from_slice(&values[q * channels..(q + 1) * channels]);
                }
            }
            let holes = filled.iter().filter(|&&f| !f).count();
            if holes as f64 > MAX_HOLES * (b * b) as f64 {
                return None;
            }
            fill_holes(&mut img, &mut filled);
            Some(img)
        })
        .collect()
}

/// Fills empty pixels from filled 4-neighbours, pass by pass (in scan order: deterministic).
fn fill_holes(img: &mut Image, filled: &mut [bool]) {
    let (w, h) = (img.width, img.height);
    while filled.iter().any(|&f| !f) {
        let before = filled.to_vec();
        for y in 0..h {
            for x in 0..w {
                if before[y * w + x] {
                    continue;
                }
                let from = [
                    (x + 1, y),
                    (x.wrapping_sub(1), y),
                    (x, y + 1),
                    (x, y.wrapping_sub(1)),
                ]
                .into_iter()
                .find(|&(a, c)| a < w && c < h && before[c * w + a]);
                if let Some((a, c)) = from {
                    let v = img.pixel(a, c).to_vec();
                    img.pixel_mut(x, y).copy_from_slice(&v);
                    filled[y * w + x] = true;
                }
            }
        }
        if filled == &before[..] {
            break;
        }
    }
}

/// Coherence and completeness of per-sample `values` against `ex` over `count` work images of
/// `side` pixels.
pub fn similarity(
    s: &Surface,
    values: &[f32],
    ex: &Image,
    count: usize,
    side: usize,
) -> SurfaceSimilarity {
    let images = work_images(s, values, ex.channels, count, side);
    let (coherence, completeness) = crate::metrics::similarity(ex, &images);
    SurfaceSimilarity {
        coherence,
        completeness,
        images: images.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::plane::Plane;

    #[test]
    fn work_images_of_a_plane_are_crops_of_it() {
        // An exemplar of smooth noise-like values, laid on a plane of its own size.
        let (w, h) = (96, 80);
        let mut ex = Image::new(w, h, 1);
        for (i, v) in ex.data.iter_mut().enumerate() {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            *v = 0.5 + 0.25 * (0.7 * x).sin() * (0.45 * y).cos() + 0.1 * (0.31 * x * y).sin();
        }
        let plane = Plane::new(w, h).unwrap();
        let s = plane.surface();
        let values = plane.samples(&ex);
        let sim = similarity(&s, &values, &ex, 16, 16);
        assert!(sim.images >= 8, "{}", sim.images);
        // Exact crops, but for the few holes filled at the plane's edge.
        assert!(
            sim.coherence.p95 < 1e-6 && sim.coherence.mean < 0.01,
            "{:?}",
            sim.coherence
        );
        // A different texture is far from it.
        let flipped: Vec<f32> = values.iter().map(|v| 1.0 - v).collect();
        let other = similarity(&s, &flipped, &ex, 16, 16);
        assert!(other.coherence.mean > 0.05, "{:?}", other.coherence);
    }
}
