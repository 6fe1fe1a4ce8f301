//! Quality metrics of a synthesized texture against its exemplar:
//!
//! - bidirectional similarity (Simakov et al. 2008): *coherence*, the distance from each output
//!   patch to its nearest exemplar patch (is everything in the output from the exemplar?), and
//!   *completeness*, the reverse (is everything in the exemplar in the output?), as means and
//!   95th / 99th percentiles, since seams and broken structure live in the tail;
//! - the exact-copy fraction: output patches found verbatim in the exemplar;
//! - per-channel histogram Wasserstein-1 distance;
//! - the distance between radially averaged log power spectra;
//! - seam energy: the gradient across block boundaries (a grid of the given step) and across
//!   the wrap, each relative to the gradient elsewhere (1 means invisible);
//! - sharpness: the detail energy of the finest bands of an undecimated Laplacian pyramid
//!   relative to the exemplar's (1 means as sharp; averaging overlapping neighbourhoods, as
//!   optimization-based methods can, shows as values well below 1 in the finest band).
//!
//! Patch distance: root mean square difference per value over 7 × 7 patches (all channels).
//! Nearest neighbours come from a kd-tree (kiddo) over the patches' 16 leading principal
//! components, re-ranked exactly over the 16 nearest there: exact in practice for textures,
//! and a few seconds instead of hours for a 512² output.

use crate::masked_ssd::Correlator;
use crate::nearest::Index;
pub use crate::sharpness::{local_sharpness, sharpness, SHARPNESS_BANDS, SHARPNESS_TILE};
use crate::Image;
use rayon::prelude::*;
use rustfft::num_complex::Complex;
use rustfft::FftPlanner;

/// Side of the patches the similarity metrics compare.
pub const PATCH: usize = 7;

/// Mean and tail of a distribution of distances.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct Spread {
    /// Mean.
    pub mean: f64,
    /// 95th percentile.
    pub p95: f64,
    /// 99th percentile.
    pub p99: f64,
}

impl Spread {
    fn of(mut v: Vec<f64>) -> Self {
        if v.is_empty() {
            return Spread::default();
        }
        v.sort_by(f64::total_cmp);
        let q = |p: f64| v[((p * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
        Spread {
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p95: q(0.95),
            p99: q(0.99),
        }
    }
}

/// Every metric of [`evaluate`].
#[derive(Clone, Debug, serde::Serialize)]
pub struct Metrics {
    /// Output → exemplar nearest-patch distances.
    pub coherence: Spread,
    /// Exemplar → output nearest-patch distances.
    pub completeness: Spread,
    /// Fraction of output patches found verbatim (distance < 1e-6) in the exemplar.
    pub exact_copy_fraction: f64,
    /// Wasserstein-1 distance between the value histograms, per channel.
    pub histogram_w1: Vec<f64>,
    /// RMS difference of the radially averaged log10 power spectra (mean over channels).
    pub spectrum_distance: f64,
    /// Mean |gradient| across the block grid over the mean elsewhere (`None` without a grid).
    pub seam_energy: Option<f64>,
    /// Mean |gradient| across the wrap (right edge to left, bottom to top) over the interior's
    /// (both plus 0.1% of the exemplar's standard deviation, so a flat interior stays finite).
    /// On regular textures a single line of pixel pairs depends on where the structure falls
    /// (a mortar edge is a legitimate gradient); `wrap_coherence_ratio` does not.
    pub wrap_seam_energy: f64,
    /// Mean coherence of the patches that straddle the wrap over that of the patches that
    /// straddle the middle row and column: a seam makes patches the exemplar does not have
    /// (1 means the wrap is as good as any interior line; both plus 0.1% of the exemplar's
    /// standard deviation, so an interior of exact copies gives a large finite ratio).
    pub wrap_coherence_ratio: f64,
    /// Detail energy of the finest [`SHARPNESS_BANDS`] bands over the exemplar's, finest first.
    pub sharpness: [f64; SHARPNESS_BANDS],
    /// [`local_sharpness`]: the least detailed tenth of the result against the exemplar's.
    pub local_sharpness: f64,
}

/// `img` rolled by half its size, so that its wrap seams cross its middle.
fn rolled(img: &Image) -> Image {
    let (w, h) = (img.width, img.height);
    let mut out = Image::new(w, h, img.channels);
    for y in 0..h {
        for x in 0..w {
            let src = img.pixel((x + w / 2) % w, (y + h / 2) % h).to_vec();
            out.pixel_mut(x, y).copy_from_slice(&src);
        }
    }
    out
}

/// The patches of `img` (stride 1) whose window crosses pixel column `cx` or row `cy` seams,
/// i.e. contains both `cx − 1` and `cx` (or rows `cy − 1` and `cy`).
fn straddling(img: &Image, cx: usize, cy: usize) -> Vec<Vec<f32>> {
    let mut out = Vec::new();
    for y in 0..=img.height - PATCH {
        for x in 0..=img.width - PATCH {
            let across_x = x < cx && cx < x + PATCH;
            let across_y = y < cy && cy < y + PATCH;
            if !(across_x || across_y) {
                continue;
            }
            out.push(patch_at(img, x, y));
        }
    }
    out
}

/// The 7 × 7 patch of `img` with top-left corner (x, y), flattened.
fn patch_at(img: &Image, x: usize, y: usize) -> Vec<f32> {
    let mut p = Vec::with_capacity(PATCH * PATCH * img.channels);
    for j in 0..PATCH {
        let i = img.index(x, y + j);
        p.extend_from_slice(&img.data[i..i + PATCH * img.channels]);
    }
    p
}

/// The 7 × 7 patches of `img` with top-left corners on a `stride` grid, flattened.
fn patches(img: &Image, stride: usize) -> Vec<Vec<f32>> {
    let mut out = Vec::new();
    if img.width < PATCH || img.height < PATCH {
        return out;
    }
    for y in (0..=img.height - PATCH).step_by(stride) {
        for x in (0..=img.width - PATCH).step_by(stride) {
            out.push(patch_at(img, x, y));
        }
    }
    out
}

/// A set of patches with its search index, built once and queried many times.
struct PatchSet {
    patches: Vec<Vec<f32>>,
    index: Option<Index>,
}

impl PatchSet {
    fn new(patches: Vec<Vec<f32>>) -> Self {
        let index =
            (!patches.is_empty()).then(|| Index::build(patches.len(), |i| patches[i].clone()));
        PatchSet { patches, index }
    }

    /// Distance from each query patch to its nearest patch of the set.
    fn nearest(&self, queries: &[Vec<f32>]) -> Vec<f64> {
        let Some(index) = &self.index else {
            return Vec::new();
        };
        queries
            .par_iter()
            .map(|q| {
                let d2 = index
                    .nearest(q, |i| crate::nearest::distance2(q, &self.patches[i]))
                    .1;
                (d2 / q.len() as f64).sqrt()
            })
            .collect()
    }
}

/// Bidirectional similarity of several images taken together against `exemplar`: coherence
/// over every 7 × 7 patch of every image (stride 2), completeness of the exemplar's patches
/// against all of theirs (the surface metrics measure work images this way).
pub fn similarity(exemplar: &Image, images: &[Image]) -> (Spread, Spread) {
    let coh = coherence(exemplar, images);
    let all: Vec<Vec<f32>> = images.iter().flat_map(|i| patches(i, 1)).collect();
    let comp = PatchSet::new(all).nearest(&patches(exemplar, 2));
    (coh, Spread::of(comp))
}

/// The coherence half of [`similarity`]: the distance of every 7 × 7 patch of the images
/// (stride 2) to its nearest patch of `exemplar`, RMS per value.
pub fn coherence(exemplar: &Image, images: &[Image]) -> Spread {
    let ex = PatchSet::new(patches(exemplar, 1));
    let out: Vec<Vec<f32>> = images.iter().flat_map(|i| patches(i, 2)).collect();
    Spread::of(ex.nearest(&out))
}

/// Wasserstein-1 distance between two samples of values, from 1024 quantiles.
fn wasserstein1(mut a: Vec<f32>, mut b: Vec<f32>) -> f64 {
    a.sort_by(f32::total_cmp);
    b.sort_by(f32::total_cmp);
    let q = |v: &[f32], t: f64| {
        v[((t * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)] as f64
    };
    let n = 1024;
    (0..n)
        .map(|i| {
            let t = (i as f64 + 0.5) / n as f64;
            (q(&a, t) - q(&b, t)).abs()
        })
        .sum::<f64>()
        / n as f64
}

/// Radially averaged log10 power spectrum of one plane, in 32 bins up to Nyquist.
fn radial_log_spectrum(plane: &[f32], w: usize, h: usize) -> Vec<f64> {
    let mean = plane.iter().map(|&v| v as f64).sum::<f64>() / plane.len() as f64;
    let mut d: Vec<Complex<f64>> = plane
        .iter()
        .map(|&v| Complex::new(v as f64 - mean, 0.0))
        .collect();
    let mut planner = FftPlanner::new();
    let (row, col) = (planner.plan_fft_forward(w), planner.plan_fft_forward(h));
    for r in d.chunks_mut(w) {
        row.process(r);
    }
    let mut c = vec![Complex::default(); h];
    for x in 0..w {
        for y in 0..h {
            c[y] = d[y * w + x];
        }
        col.process(&mut c);
        for y in 0..h {
            d[y * w + x] = c[y];
        }
    }
    const BINS: usize = 32;
    let (mut sum, mut cnt) = (vec![0.0f64; BINS], vec![0usize; BINS]);
    for y in 0..h {
        for x in 0..w {
            let fy = (y.min(h - y)) as f64 / h as f64;
            let fx = (x.min(w - x)) as f64 / w as f64;
            let r = (fx * fx + fy * fy).sqrt() / 0.5;
            if r <= 0.0 || r >= 1.0 {
                continue;
            }
            let k = ((r * BINS as f64) as usize).min(BINS - 1);
            sum[k] += d[y * w + x].norm_sqr() / (w * h) as f64;
            cnt[k] += 1;
        }
    }
    (0..BINS)
        .map(|k| (sum[k] / cnt[k].max(1) as f64 + 1e-12).log10())
        .collect()
}

/// Mean |difference| between horizontally and vertically adjacent pixels, split by whether
/// the pair straddles a seam: (across seams, elsewhere).
/// Root mean square, over channels, of the exemplar's per-channel standard deviation.
fn exemplar_sigma(ex: &Image) -> f64 {
    let var = (0..ex.channels)
        .map(|c| {
            let p = ex.plane(c);
            let n = p.len().max(1) as f64;
            let m = p.iter().map(|&v| v as f64).sum::<f64>() / n;
            p.iter().map(|&v| (v as f64 - m).powi(2)).sum::<f64>() / n
        })
        .sum::<f64>()
        / ex.channels.max(1) as f64;
    var.sqrt()
}

fn gradient_split(
    img: &Image,
    is_seam_x: impl Fn(usize, usize) -> bool,
    is_seam_y: impl Fn(usize, usize) -> bool,
    wrap: bool,
) -> (f64, f64) {
    let (w, h) = (img.width, img.height);
    let (mut s, mut ns, mut o, mut no) = (0.0f64, 0usize, 0.0f64, 0usize);
    let diff = |a: &[f32], b: &[f32]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() as f64)
            .sum::<f64>()
            / a.len() as f64
    };
    for y in 0..h {
        for x in 0..w {
            let xn = if x + 1 < w {
                Some(x + 1)
            } else if wrap {
                Some(0)
            } else {
                None
            };
            if let Some(xn) = xn {
                let g = diff(img.pixel(x, y), img.pixel(xn, y));
                if is_seam_x(x, y) {
                    (s, ns) = (s + g, ns + 1);
                } else {
                    (o, no) = (o + g, no + 1);
                }
            }
            let yn = if y + 1 < h {
                Some(y + 1)
            } else if wrap {
                Some(0)
            } else {
                None
            };
            if let Some(yn) = yn {
                let g = diff(img.pixel(x, y), img.pixel(x, yn));
                if is_seam_y(x, y) {
                    (s, ns) = (s + g, ns + 1);
                } else {
                    (o, no) = (o + g, no + 1);
                }
            }
        }
    }
    (s / ns.max(1) as f64, o / no.max(1) as f64)
}

/// Seam energy of a result whose every pixel copies a known exemplar pixel (`sources`, row-major
/// (x, y) per pixel, as graphcut reports them): across the seams — neighbours whose sources are
/// not adjacent in the exemplar, wherever the cuts put them — the mean difference between the
/// two pixels, relative to the mean difference the exemplar itself has there (between each
/// pair's first source and that source's neighbour, or the neighbour before it at the
/// exemplar's last column or row). 1: the seams are invisible; a seam
/// that hides along an edge of the texture is not penalised for the edge.
pub fn seam_energy_of_sources(exemplar: &Image, result: &Image, sources: &[[i32; 2]]) -> f64 {
    let (w, h) = (result.width, result.height);
    let diff = |a: &[f32], b: &[f32]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs() as f64)
            .sum::<f64>()
            / a.len() as f64
    };
    let ex_at = |p: [i32; 2]| {
        let x = p[0].clamp(0, exemplar.width as i32 - 1) as usize;
        let y = p[1].clamp(0, exemplar.height as i32 - 1) as usize;
        exemplar.pixel(x, y)
    };
    let (mut across, mut natural) = (0.0f64, 0.0f64);
    for y in 0..h {
        for x in 0..w {
            let a = sources[y * w + x];
            for (d, q) in [([1, 0], (x + 1, y)), ([0, 1], (x, y + 1))] {
                if q.0 >= w || q.1 >= h {
                    continue;
                }
                let b = sources[q.1 * w + q.0];
                if b == [a[0] + d[0], a[1] + d[1]] {
                    continue;
                }
                across += diff(result.pixel(x, y), result.pixel(q.0, q.1));
                // The exemplar's own step there; at its last column or row, the step into it
                // (clamping would compare the pixel with itself and count nothing).
                let next = [a[0] + d[0], a[1] + d[1]];
                let inside = next[0] < exemplar.width as i32 && next[1] < exemplar.height as i32;
                natural += if inside {
                    diff(ex_at(a), ex_at(next))
                } else {
                    diff(ex_at([a[0] - d[0], a[1] - d[1]]), ex_at(a))
                };
            }
        }
    }
    across / natural.max(1e-12)
}

/// Every metric of `result` against `exemplar`; `grid` is the block step of a patch method
/// (seams between pixel k·step − 1 and k·step), if known.
pub fn evaluate(exemplar: &Image, result: &Image, grid: Option<usize>) -> Metrics {
    assert_eq!(exemplar.channels, result.channels, "channel counts differ");
    let ex = PatchSet::new(patches(exemplar, 1));
    let out = patches(result, 2);
    let coh = ex.nearest(&out);
    let exact = coh.iter().filter(|&&d| d < 1e-6).count() as f64 / coh.len().max(1) as f64;
    let comp = PatchSet::new(patches(result, 1)).nearest(&patches(exemplar, 2));
    let histogram_w1 = (0..exemplar.channels)
        .map(|c| wasserstein1(exemplar.plane(c), result.plane(c)))
        .collect();
    let spectrum_distance = (0..exemplar.channels)
        .map(|c| {
            let a = radial_log_spectrum(&exemplar.plane(c), exemplar.width, exemplar.height);
            let b = radial_log_spectrum(&result.plane(c), result.width, result.height);
            (a.iter().zip(&b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
        })
        .sum::<f64>()
        / exemplar.channels as f64;
    let seam_energy = grid.filter(|&s| s > 1).map(|s| {
        let (a, b) = gradient_split(
            result,
            |x, _| (x + 1) % s == 0,
            |_, y| (y + 1) % s == 0,
            false,
        );
        a / b.max(1e-12)
    });
    let (w, h) = (result.width, result.height);
    let (a, b) = gradient_split(result, |x, _| x + 1 == w, |_, y| y + 1 == h, true);
    let r = rolled(result);
    let across = ex.nearest(&straddling(&r, w - w / 2, h - h / 2));
    let middle = ex.nearest(&straddling(result, w / 2, h / 2));
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    // Ratios of distances and gradients get a floor of 0.1% of the exemplar's standard
    // deviation on both sides: an interior of exact copies (distance 0) would otherwise make
    // the ratio explode (≈ 1e10) instead of saying how much worse the wrap is.
    let floor = 1e-3 * exemplar_sigma(exemplar).max(1e-6);
    let ratio = |a: f64, b: f64| (a + floor) / (b + floor);
    let wrap_coherence_ratio = ratio(mean(&across), mean(&middle));
    Metrics {
        coherence: Spread::of(coh),
        completeness: Spread::of(comp),
        exact_copy_fraction: exact,
        histogram_w1,
        spectrum_distance,
        seam_energy,
        sharpness: sharpness(exemplar, result),
        local_sharpness: local_sharpness(exemplar, result),
        wrap_seam_energy: ratio(a, b),
        wrap_coherence_ratio,
    }
}

/// How a volume's slices along one axis compare with that axis's exemplar.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SliceMetrics {
    /// Coherence of the slices (their patches against the exemplar's), pooled.
    pub coherence: Spread,
    /// Per-channel histogram Wasserstein-1 distance of the slices, pooled.
    pub histogram_w1: Vec<f64>,
    /// [`sharpness`] of every slice, per band (finest first), averaged over them.
    pub sharpness: [f64; SHARPNESS_BANDS],
    /// [`local_sharpness`] of every slice, averaged over them.
    pub local_sharpness: f64,
}

/// Per-axis metrics of a solid texture (slices orthogonal to x, y and z, each against its
/// exemplar: `exemplars` holds one for all axes or three). Coherence and histograms come from
/// three slices per axis, near a quarter, half and three quarters of the way along it but
/// offset by 0, 1 and 2 voxels, so that they fall at different phases of any layering with a
/// period of a few voxels; sharpness, being cheap, is averaged over every slice. A solid that
/// is isotropic in its exemplar's sense scores alike on all three axes.
pub fn evaluate_volume(exemplars: &[Image], v: &crate::volume::Volume) -> [SliceMetrics; 3] {
    let len = [v.width, v.height, v.depth];
    std::array::from_fn(|axis| {
        let ex = &exemplars[if exemplars.len() == 3 { axis } else { 0 }];
        let set = PatchSet::new(patches(ex, 1));
        let slices: Vec<Image> = [1, 2, 3]
            .iter()
            .map(|&q| v.slice(axis, (len[axis] * q / 4 + q - 1) % len[axis]))
            .collect();
        let queries: Vec<Vec<f32>> = slices.iter().flat_map(|s| patches(s, 2)).collect();
        let histogram_w1 = (0..ex.channels)
            .map(|c| {
                let pooled: Vec<f32> = slices.iter().flat_map(|s| s.plane(c)).collect();
                wasserstein1(ex.plane(c), pooled)
            })
            .collect();
        let detail = crate::sharpness::Detail::of(ex);
        let (sharp, local): (Vec<_>, Vec<_>) = (0..len[axis])
            .into_par_iter()
            .map(|k| {
                let s = v.slice(axis, k);
                (detail.sharpness(&s), detail.local_sharpness(&s))
            })
            .unzip();
        let k = len[axis] as f64;
        SliceMetrics {
            coherence: Spread::of(set.nearest(&queries)),
            histogram_w1,
            sharpness: std::array::from_fn(|b| sharp.iter().map(|p| p[b]).sum::<f64>() / k),
            local_sharpness: local.iter().sum::<f64>() / k,
        }
    })
}

// The correlator is the exact alternative to the kd-tree for one query; the tests use it to
// check the tree's answers.
#[doc(hidden)]
pub fn exact_nearest(exemplar: &Image, patch: &[f32]) -> f64 {
    let corr = Correlator::new(
        &exemplar.data,
        exemplar.width,
        exemplar.height,
        exemplar.channels,
    );
    let ssd = corr.ssd(patch, &[1.0; PATCH * PATCH], PATCH, PATCH);
    let mut best = f64::INFINITY;
    for y in 0..=exemplar.height - PATCH {
        for x in 0..=exemplar.width - PATCH {
            best = best.min(ssd[y * exemplar.width + x]);
        }
    }
    (best / patch.len() as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn noise(w: usize, h: usize, seed: u32) -> Image {
        let mut img = Image::new(w, h, 3);
        let mut s = seed;
        for v in &mut img.data {
            s = s.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            *v = (s >> 8) as f32 / 16_777_216.0;
        }
        img
    }

    #[test]
    fn a_copy_is_coherent_complete_and_exact() {
        let ex = noise(40, 40, 1);
        let m = evaluate(&ex, &ex.clone(), None);
        assert!(m.coherence.p99 < 1e-6 && m.completeness.p99 < 1e-6, "{m:?}");
        assert!((m.exact_copy_fraction - 1.0).abs() < 1e-9);
        assert!(m.histogram_w1.iter().all(|&d| d < 1e-9) && m.spectrum_distance < 1e-9);
        // Its interior is exact copies and its wrap is not: a large, finite ratio (the noise's
        // σ ≈ 0.29, so the floor is ≈ 3e-4 against wrap distances ≈ 0.3).
        assert!(
            m.wrap_coherence_ratio > 50.0 && m.wrap_coherence_ratio < 1e4,
            "{}",
            m.wrap_coherence_ratio
        );
    }

    #[test]
    fn unrelated_noise_is_far_and_the_tree_agrees_with_exact_search() {
        let ex = noise(40, 40, 1);
        let other = noise(40, 40, 2);
        let m = evaluate(&ex, &other, None);
        assert!(
            m.coherence.mean > 0.2 && m.exact_copy_fraction == 0.0,
            "{m:?}"
        );
        // Spot-check the kd-tree against the exact FFT search on a few patches.
        let qs = patches(&other, 9);
        let tree = PatchSet::new(patches(&ex, 1)).nearest(&qs);
        for (q, d) in qs.iter().zip(&tree).take(8) {
            let e = exact_nearest(&ex, q);
            assert!(*d >= e - 1e-9 && *d <= e * 1.15, "tree {d} exact {e}");
        }
    }
}
