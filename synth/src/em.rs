//! The machinery texture optimization's EM shares between its three users — `optimize`
//! (Kwatra et al. 2005), `inverse` (Wei et al. 2008) and `solid` (Kopf et al. 2007): sampled
//! neighbourhoods and their origins, the robust norm's exponent, per-channel histogram
//! matching, and a pyramid level's exemplar with the search index over its neighbourhoods.

use crate::nearest::{distance2, Index};
use crate::Image;

/// Samples per neighbourhood side.
pub(crate) const SAMPLES: usize = 8;
/// The robust norm's exponent r.
pub(crate) const ROBUST: f64 = 0.8;

/// The neighbourhood of `img` with top-left (x, y), `n` pixels wide, sampled every n / 8
/// pixels (wrapping on a torus, else clamped).
pub(crate) fn neighbourhood(img: &Image, x: usize, y: usize, n: usize, torus: bool) -> Vec<f32> {
    let s = n / SAMPLES;
    let mut v = Vec::with_capacity(SAMPLES * SAMPLES * img.channels);
    for j in 0..SAMPLES {
        for i in 0..SAMPLES {
            let (px, py) = (x + i * s, y + j * s);
            let (px, py) = if torus {
                (px % img.width, py % img.height)
            } else {
                (px.min(img.width - 1), py.min(img.height - 1))
            };
            v.extend_from_slice(img.pixel(px, py));
        }
    }
    v
}

/// Neighbourhood origins along an axis of `len` pixels: every `step`, plus the last that fits.
pub(crate) fn origins(len: usize, n: usize, step: usize, torus: bool) -> Vec<usize> {
    if torus {
        return (0..len).step_by(step).collect();
    }
    let last = len.saturating_sub(n);
    let mut v: Vec<usize> = (0..=last).step_by(step).collect();
    if v.last() != Some(&last) {
        v.push(last);
    }
    v
}

/// Matches each channel's histogram of `img` to `ex`'s (by rank; ties by position).
pub(crate) fn match_histograms(img: &mut Image, ex: &Image) {
    let ch = img.channels;
    let n = img.width * img.height;
    for c in 0..ch {
        let mut target = ex.plane(c);
        target.sort_by(f32::total_cmp);
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            img.data[a * ch + c]
                .total_cmp(&img.data[b * ch + c])
                .then(a.cmp(&b))
        });
        for (rank, &p) in order.iter().enumerate() {
            let q = ((rank as f64 + 0.5) / n as f64 * target.len() as f64) as usize;
            img.data[p * ch + c] = target[q.min(target.len() - 1)];
        }
    }
}

/// One level's exemplar and the index of its neighbourhoods of size n.
pub(crate) struct Level<'a> {
    pub ex: &'a Image,
    pub n: usize,
    index: Index,
}

impl<'a> Level<'a> {
    pub fn new(ex: &'a Image, n: usize) -> Self {
        let (nx, ny) = (ex.width - n + 1, ex.height - n + 1);
        let index = Index::build(nx * ny, |i| neighbourhood(ex, i % nx, i / nx, n, false));
        Level { ex, n, index }
    }

    /// The top-left of the exemplar neighbourhood nearest `q`, and the distance.
    pub fn nearest(&self, q: &[f32]) -> ((usize, usize), f64) {
        let nx = self.ex.width - self.n + 1;
        let (i, d2) = self.index.nearest(q, |i| {
            distance2(q, &neighbourhood(self.ex, i % nx, i / nx, self.n, false))
        });
        ((i % nx, i / nx), d2.sqrt())
    }
}
