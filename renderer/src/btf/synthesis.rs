//! BTF synthesis in the plane (Liu et al. 2004; Zhou et al. 2005, §III): a larger BTF made
//! from a small sample by any pixel-copying method of weft-synth — quilting, graphcut, pixel
//! synthesis — matched not on the ~68,000 values of each texel but on its first few principal
//! coordinates, and then read through the sources the method chose.
//!
//! - **Features.** A factored texel's values are g(x)·P (maps g, angular factors P), so the
//!   distance between two texels is √((g − g′)ᵀ PPᵀ (g − g′)). With PPᵀ = LLᵀ, h = Lᵀg is an
//!   isometric embedding whatever basis the file's factors are in (weft's SVD gives orthonormal
//!   P, a DFMF import need not); the features are the first `n` principal coordinates of h over
//!   the sample's texels — the SVD of the mean-free texel matrix, which is what an SSD sees (the
//!   uncentred first SVD term is mostly the mean, which differences cancel). n = 40 by default,
//!   as in the paper; with n ≥ K the features lose nothing.
//! - **Result.** Every output texel copies a sample texel, so the output's maps are the sample's
//!   maps gathered through the sources (all K of them, not only the matched ones) and its
//!   angular factors and domes are the sample's: every BTF tool reads it as it reads the sample.
//!   A colour texture is the same computation on a stack of three maps
//!   ([`weft_synth::source_map`]).

use super::{Btf, BtfData};
use faer::{Mat, Side};
use glam::Vec3;
use weft_synth::{Options, Synthesizer};

/// Principal coordinates patch matching and seam costs are computed on (Zhou et al. 2005).
pub const MATCH_TERMS: usize = 40;

/// The maps and factors of a factored BTF, or why it is not one.
fn factored(btf: &Btf) -> Result<(usize, &[f32], &[f32]), String> {
    match &btf.data {
        BtfData::Factored {
            terms,
            maps,
            factors,
        } => Ok((*terms, maps, factors)),
        BtfData::Full(_) => Err(format!(
            "the BTF is stored uncompressed ({} texels × {} pairs); compress it first, e.g. `weft btf compress IN -o OUT --terms 40`",
            btf.texels(),
            btf.pairs()
        )),
    }
}

/// The sample's texels as an image of `min(n, K)` channels whose Euclidean distances are the
/// BTF's own distances projected on its `n` leading principal axes (see the module docs).
pub fn geometry_features(btf: &Btf, n: usize) -> Result<weft_synth::Image, String> {
    let (k, maps, factors) = factored(btf)?;
    if n == 0 {
        return Err("at least one matching term is needed".into());
    }
    let texels = btf.texels();
    let pairs = btf.pairs();
    // PPᵀ over every pair and colour, in f64, summed in a fixed order.
    let mut gram = Mat::<f64>::zeros(k, k);
    for p in 0..pairs {
        let row = &factors[p * k * 3..(p + 1) * k * 3];
        for a in 0..k {
            let pa = &row[a * 3..a * 3 + 3];
            for b in 0..=a {
                let pb = &row[b * 3..b * 3 + 3];
                gram[(a, b)] += (0..3).map(|c| pa[c] as f64 * pb[c] as f64).sum::<f64>();
            }
        }
    }
    for a in 0..k {
        for b in 0..a {
            gram[(b, a)] = gram[(a, b)];
        }
    }
    let eig = gram
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| format!("the factors' Gram matrix has no eigendecomposition ({e:?})"))?;
    let lam = eig.S().column_vector();
    let l = Mat::<f64>::from_fn(k, k, |i, j| eig.U()[(i, j)] * lam[j].max(0.0).sqrt());
    // h = Lᵀ g per texel, then its mean and covariance.
    let g = Mat::<f64>::from_fn(texels, k, |t, j| maps[t * k + j] as f64);
    let mut h = &g * &l;
    let mean: Vec<f64> = (0..k)
        .map(|j| (0..texels).map(|t| h[(t, j)]).sum::<f64>() / texels as f64)
        .collect();
    for t in 0..texels {
        for (j, m) in mean.iter().enumerate() {
            h[(t, j)] -= m;
        }
    }
    let cov = h.transpose() * &h;
    let eig = cov
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| format!("the texel covariance has no eigendecomposition ({e:?})"))?;
    // Eigenvalues come in nondecreasing order: the leading axes are the last columns.
    let n = n.min(k);
    let axes = Mat::<f64>::from_fn(k, n, |i, j| eig.U()[(i, k - 1 - j)]);
    let f = &h * &axes;
    let mut img = weft_synth::Image::new(btf.width, btf.height, n);
    for t in 0..texels {
        for j in 0..n {
            img.data[t * n + j] = f[(t, j)] as f32;
        }
    }
    Ok(img)
}

/// The BTF whose texel (x, y) is `btf`'s texel `sources[y · width + x]` (all maps), with the
/// same domes and angular factors. The factorization error is not carried over: it was
/// measured on the sample's texels, not on these.
pub fn gather(btf: &Btf, sources: &[[i32; 2]], width: usize, height: usize) -> Result<Btf, String> {
    let (k, maps, factors) = factored(btf)?;
    let stack = weft_synth::Image {
        width: btf.width,
        height: btf.height,
        channels: k,
        data: maps.to_vec(),
    };
    let out = weft_synth::source_map::gather(&stack, sources, width, height)
        .map_err(|e| e.to_string())?;
    Ok(Btf {
        views: btf.views.clone(),
        lights: btf.lights.clone(),
        width,
        height,
        data: BtfData::Factored {
            terms: k,
            maps: out.data,
            factors: factors.to_vec(),
        },
        error: None,
    })
}

/// The `w` × `h` window of `btf` whose top-left texel is (`x0`, `y0`): a sample cut from a
/// larger capture (a window of a periodic capture is no longer periodic, as real samples are not).
pub fn crop(btf: &Btf, x0: usize, y0: usize, w: usize, h: usize) -> Result<Btf, String> {
    if w == 0 || h == 0 || x0 + w > btf.width || y0 + h > btf.height {
        return Err(format!(
            "a {w}×{h} window at ({x0}, {y0}) does not fit the {}×{} BTF",
            btf.width, btf.height
        ));
    }
    let sources: Vec<[i32; 2]> = (0..h)
        .flat_map(|y| (0..w).map(move |x| [(x0 + x) as i32, (y0 + y) as i32]))
        .collect();
    let mut out = gather(btf, &sources, w, h)?;
    out.error = btf.error;
    Ok(out)
}

/// The tile mean of B at every stored (view, light) pair, in pair order: Σ_k mean(g_k)·p_k,
/// what the tile looks like from far away, where rendering filters the maps over the whole
/// tile before evaluating (and clamping) B. Close up, each texel's value is clamped at zero
/// on its own; where a truncated factorization dips below zero that mean is larger.
pub fn tile_means(btf: &Btf) -> Result<Vec<Vec3>, String> {
    let (k, maps, factors) = factored(btf)?;
    let mean: Vec<f32> = map_means(k, maps).into_iter().map(|m| m as f32).collect();
    Ok((0..btf.pairs())
        .map(|p| super::factored_value(&mean, factors, p))
        .collect())
}

/// The per-map tile means of a factored BTF.
fn map_means(k: usize, maps: &[f32]) -> Vec<f64> {
    let t = maps.len() / k;
    (0..k)
        .map(|j| (0..t).map(|i| maps[i * k + j] as f64).sum::<f64>() / t as f64)
        .collect()
}

/// Shifts every geometry map of `out` by a constant so that its tile mean is `sample`'s. B is
/// linear in the maps, so the mean appearance at every (view, light) pair is then the
/// sample's (before clamping): synthesis that copied some texels more often than others keeps
/// its structure but not the bias that over-representation gave the far field. Both BTFs must
/// share their angular factors (as [`gather`]'s results do).
pub fn match_means(sample: &Btf, out: &mut Btf) -> Result<(), String> {
    let (k, maps, _) = factored(sample)?;
    let target = map_means(k, maps);
    let BtfData::Factored { terms, maps, .. } = &mut out.data else {
        return Err("the synthesized BTF is not factored".into());
    };
    if *terms != k {
        return Err(format!("the BTFs have {k} and {terms} terms"));
    }
    let have = map_means(k, maps);
    let shift: Vec<f32> = target
        .iter()
        .zip(&have)
        .map(|(t, h)| (t - h) as f32)
        .collect();
    for g in maps.chunks_exact_mut(k) {
        for (v, d) in g.iter_mut().zip(&shift) {
            *v += d;
        }
    }
    Ok(())
}

/// A synthesized BTF and what made it.
pub struct Synthesized {
    /// The result: the sample's maps gathered through `sources`.
    pub btf: Btf,
    /// Per output texel, row-major, the sample texel (x, y) it copies.
    pub sources: Vec<[i32; 2]>,
    /// The sample's matching features ([`geometry_features`]).
    pub features: weft_synth::Image,
}

/// Synthesizes a `width` × `height` BTF from `sample` with `method`, matching on `terms`
/// principal coordinates, with [`match_means`] applied when `match_mean`; bit-identical for a
/// seed on any thread count.
pub fn synthesize(
    sample: &Btf,
    method: &dyn Synthesizer,
    width: usize,
    height: usize,
    terms: usize,
    match_mean: bool,
    o: &Options,
) -> Result<Synthesized, String> {
    let features = geometry_features(sample, terms)?;
    let sources = method
        .sources(&features, width, height, o)
        .map_err(|e| e.to_string())?;
    let mut btf = gather(sample, &sources, width, height)?;
    if match_mean {
        match_means(sample, &mut btf)?;
    }
    Ok(Synthesized {
        btf,
        sources,
        features,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::btf::test_btf::analytic;
    use crate::btf::Dome;

    fn sample() -> Btf {
        analytic(&Dome::coarse(), 12, 10).compress(12, 1).unwrap().0
    }

    /// Feature distances are BTF distances: with every term kept, ‖f(a) − f(b)‖ equals the
    /// RMS of B(a) − B(b) over all pairs and colours times √columns, whatever basis the
    /// factors are in (here scrambled by an invertible mix of the terms).
    #[test]
    fn features_measure_the_btfs_own_distances() {
        let mut b = sample();
        let BtfData::Factored {
            terms,
            maps,
            factors,
        } = &mut b.data
        else {
            unreachable!()
        };
        let k = *terms;
        // g' = g M, P' = M⁻¹ P with M = I + 0.5 e_0 e_1ᵀ (M⁻¹ = I − 0.5 e_0 e_1ᵀ).
        for t in 0..maps.len() / k {
            maps[t * k + 1] += 0.5 * maps[t * k];
        }
        for p in 0..factors.len() / (3 * k) {
            for c in 0..3 {
                let v1 = factors[(p * k + 1) * 3 + c];
                factors[(p * k) * 3 + c] -= 0.5 * v1;
            }
        }
        let f = geometry_features(&b, 64).unwrap();
        assert_eq!(f.channels, k);
        let m = b.matrix();
        let cols = b.columns();
        for (a, c) in [(0, 1), (5, 77), (30, 119)] {
            let d2: f64 = (0..cols)
                .map(|j| (m[a * cols + j] as f64 - m[c * cols + j] as f64).powi(2))
                .sum();
            let e2: f64 = (0..k)
                .map(|j| (f.data[a * k + j] as f64 - f.data[c * k + j] as f64).powi(2))
                .sum();
            assert!(
                (d2.sqrt() - e2.sqrt()).abs() < 1e-3 * d2.sqrt() + 1e-6,
                "{a}–{c}: {} vs {}",
                d2.sqrt(),
                e2.sqrt()
            );
        }
        // Truncated: the leading axes carry most of the spread, in order.
        let f2 = geometry_features(&b, 2).unwrap();
        let var = |j: usize| {
            f2.data
                .iter()
                .skip(j)
                .step_by(2)
                .map(|v| v * v)
                .sum::<f32>()
        };
        assert!(var(0) >= var(1));
    }

    #[test]
    fn gather_copies_texels_and_crop_cuts_a_window() {
        let b = sample();
        let g = gather(&b, &[[3, 2], [0, 0]], 2, 1).unwrap();
        for (v, l) in [(0, 0), (7, 30)] {
            assert_eq!(g.value(0, v, l), b.value(2 * 12 + 3, v, l));
            assert_eq!(g.value(1, v, l), b.value(0, v, l));
        }
        let c = crop(&b, 4, 3, 5, 6).unwrap();
        assert_eq!((c.width, c.height), (5, 6));
        assert_eq!(c.value(0, 3, 3), b.value(3 * 12 + 4, 3, 3));
        assert!(crop(&b, 8, 0, 5, 2).is_err());
        assert!(gather(&b, &[[12, 0]], 1, 1).is_err());
        let full = analytic(&Dome::coarse(), 2, 2);
        assert!(geometry_features(&full, 4)
            .unwrap_err()
            .contains("compress"));
    }

    #[test]
    fn matched_means_are_the_samples_and_keep_the_differences() {
        let b = sample();
        // Every output texel from the sample's left third: a biased copy.
        let (w, h) = (20, 14);
        let sources: Vec<[i32; 2]> = (0..w * h)
            .map(|i| [(i % 4) as i32, (i / w % b.height) as i32])
            .collect();
        let mut out = gather(&b, &sources, w, h).unwrap();
        let before = out.clone();
        match_means(&b, &mut out).unwrap();
        let (
            BtfData::Factored { maps: m0, .. },
            BtfData::Factored { maps: m1, .. },
            BtfData::Factored { maps: mb, .. },
        ) = (&b.data, &out.data, &before.data)
        else {
            unreachable!()
        };
        let k = 12;
        let (want, got, had) = (map_means(k, m0), map_means(k, m1), map_means(k, mb));
        for j in 0..k {
            assert!(
                (want[j] - got[j]).abs() < 1e-5,
                "map {j}: {} vs {}",
                want[j],
                got[j]
            );
        }
        // The biased copy really was off, and the shift is one constant per map.
        assert!((0..k).any(|j| (want[j] - had[j]).abs() > 1e-3));
        let d = |t: usize, j: usize| m1[t * k + j] - mb[t * k + j];
        for t in [1, 77, w * h - 1] {
            for j in 0..k {
                assert!((d(t, j) - d(0, j)).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn tile_means_average_every_texel() {
        let b = sample();
        let m = tile_means(&b).unwrap();
        for p in [0, 100, 1000] {
            let (v, l) = (p / b.lights.len(), p % b.lights.len());
            let direct =
                (0..b.texels()).fold(Vec3::ZERO, |a, t| a + b.value(t, v, l)) / b.texels() as f32;
            assert!((m[p] - direct).abs().max_element() < 1e-5);
        }
    }
}
