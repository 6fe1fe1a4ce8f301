//! Truncated SVD of a BTF's (texels) × (view·light·colour) matrix: B ≈ Σ_k g_k(x)·p_k(ωi, ωo),
//! the factorization of Liu et al. 2004 and Zhou et al. 2005. Randomized (Halko, Martinsson &
//! Tropp 2011: a Gaussian sketch, power iterations, then an exact SVD of the small projected
//! matrix), with faer for the dense algebra.
//!
//! Deterministic: the sketch comes from the seed, and the two large products are split into row
//! blocks that rayon computes independently (each block's arithmetic is fixed), while faer's
//! own factorizations run sequentially, so the result does not depend on the thread count.

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Extra sketch columns beyond the requested terms.
const OVERSAMPLING: usize = 10;
/// Power iterations (each sharpens the sketch towards the leading singular vectors).
const POWER_ITERATIONS: usize = 2;
/// Rows per block of the parallel products.
const BLOCK: usize = 256;

/// A rank-`terms` factorization A ≈ maps · factors.
#[derive(Clone, Debug, PartialEq)]
pub struct Factorization {
    /// Kept terms K.
    pub terms: usize,
    /// Row-major rows × K: the spatial maps g_k, singular values included.
    pub maps: Vec<f32>,
    /// Row-major K × cols: the orthonormal angular factors p_k.
    pub factors: Vec<f32>,
    /// The leading singular values, largest first.
    pub singular_values: Vec<f32>,
}

/// `out = a · b` for row-major `a` (n × m) and column-major-compatible `b` (m × l), computed
/// in row blocks in parallel; `out` is n × l.
fn product(a: MatRef<'_, f32>, b: MatRef<'_, f32>) -> Mat<f32> {
    let (n, l) = (a.nrows(), b.ncols());
    let blocks: Vec<Mat<f32>> = (0..n.div_ceil(BLOCK))
        .into_par_iter()
        .map(|i| {
            let r0 = i * BLOCK;
            let rows = BLOCK.min(n - r0);
            let mut out = Mat::<f32>::zeros(rows, l);
            matmul(
                out.as_mut(),
                Accum::Replace,
                a.subrows(r0, rows),
                b,
                1.0,
                Par::Seq,
            );
            out
        })
        .collect();
    let mut out = Mat::<f32>::zeros(n, l);
    for (i, blk) in blocks.iter().enumerate() {
        out.as_mut()
            .subrows_mut(i * BLOCK, blk.nrows())
            .copy_from(blk.as_ref());
    }
    out
}

/// An orthonormal basis of the columns of `y` (thin Q of its QR), in f64 for stability.
fn orthonormalize(y: &Mat<f32>) -> Mat<f32> {
    let y64 = Mat::<f64>::from_fn(y.nrows(), y.ncols(), |i, j| y[(i, j)] as f64);
    let q = y64.qr().compute_thin_Q();
    Mat::<f32>::from_fn(q.nrows(), q.ncols(), |i, j| q[(i, j)] as f32)
}

/// A standard normal sample from two uniforms (Box–Muller), for the sketch.
fn gaussian(rng: &mut crate::sampling::Rng) -> f32 {
    let u1 = 1.0 - rng.next_f32();
    let u2 = rng.next_f32();
    (-2.0 * u1.ln()).sqrt() * (std::f32::consts::TAU * u2).cos()
}

/// Factorizes the row-major `rows` × `cols` matrix `a` into `terms` terms (capped at the
/// smaller dimension), with the sketch drawn from `seed`. Fails on a non-finite value, or
/// when values so large that products overflow keep the SVD from converging.
pub fn factorize(
    a: &[f32],
    rows: usize,
    cols: usize,
    terms: usize,
    seed: u64,
) -> Result<Factorization, String> {
    assert_eq!(a.len(), rows * cols);
    if a.iter().any(|v| !v.is_finite()) {
        return Err("the BTF holds a non-finite value".into());
    }
    faer::set_global_parallelism(Par::Seq);
    let rank = rows.min(cols);
    let terms = terms.clamp(1, rank);
    let l = (terms + OVERSAMPLING).min(rank);
    let am = MatRef::from_row_major_slice(a, rows, cols);
    let at = am.transpose();
    let mut rng = crate::sampling::Rng::new(seed, 0x5bd1_e995);
    let omega = Mat::<f32>::from_fn(cols, l, |_, _| gaussian(&mut rng));
    // Y = A Ω, then (A Aᵀ)^q Y with re-orthonormalization between products.
    let mut q = orthonormalize(&product(am, omega.as_ref()));
    for _ in 0..POWER_ITERATIONS {
        let z = orthonormalize(&product(at, q.as_ref()));
        q = orthonormalize(&product(am, z.as_ref()));
    }
    // Bᵀ = Aᵀ Q (cols × l); its thin SVD U_b S V_bᵀ gives A ≈ (Q V_b S) U_bᵀ.
    let bt = product(at, q.as_ref());
    let bt64 = Mat::<f64>::from_fn(bt.nrows(), bt.ncols(), |i, j| bt[(i, j)] as f64);
    if bt64
        .as_ref()
        .col_iter()
        .any(|c| c.iter().any(|v| !v.is_finite()))
    {
        return Err("the BTF's values are too large to factorize (they overflow)".into());
    }
    let svd = bt64
        .thin_svd()
        .map_err(|e| format!("the SVD did not converge ({e:?})"))?;
    let (ub, s, vb) = (svd.U(), svd.S().column_vector(), svd.V());
    let q64 = Mat::<f64>::from_fn(q.nrows(), q.ncols(), |i, j| q[(i, j)] as f64);
    let qv = &q64 * vb;
    let mut maps = vec![0.0f32; rows * terms];
    for r in 0..rows {
        for k in 0..terms {
            maps[r * terms + k] = (qv[(r, k)] * s[k]) as f32;
        }
    }
    let mut factors = vec![0.0f32; terms * cols];
    for k in 0..terms {
        for c in 0..cols {
            factors[k * cols + c] = ub[(c, k)] as f32;
        }
    }
    let f = Factorization {
        terms,
        maps,
        factors,
        singular_values: (0..terms).map(|k| s[k] as f32).collect(),
    };
    if f.maps.iter().chain(&f.factors).any(|v| !v.is_finite()) {
        return Err("the BTF's values are too large to factorize (they overflow)".into());
    }
    Ok(f)
}

/// Errors of a factorization truncated to 1, 2, … K terms against the matrix it came from.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct ErrorCurve {
    /// Term counts, 1 ‥ K.
    pub terms: Vec<usize>,
    /// ‖A − A_k‖_F / ‖A‖_F: the relative RMSE over every texel and pair.
    pub texel_rel_rmse: Vec<f64>,
    /// The same for the tile mean (the mean over texels of each column).
    pub mean_rel_rmse: Vec<f64>,
}

/// The exact error curve of `f` against `a` (row-major rows × cols): the residual is updated
/// one term at a time, so every K costs one rank-1 pass.
pub fn error_curve(a: &[f32], rows: usize, cols: usize, f: &Factorization) -> ErrorCurve {
    // Row sums in parallel, added in row order: the same total whatever the thread count.
    let norm2: f64 = a
        .par_chunks(cols)
        .map(|row| row.iter().map(|&x| (x as f64) * (x as f64)).sum::<f64>())
        .collect::<Vec<f64>>()
        .iter()
        .sum();
    let mean: Vec<f64> = (0..cols)
        .map(|c| (0..rows).map(|r| a[r * cols + c] as f64).sum::<f64>() / rows as f64)
        .collect();
    let mean_norm2: f64 = mean.iter().map(|m| m * m).sum();
    let mut residual = a.to_vec();
    let mut mean_fit = vec![0.0f64; cols];
    let mut curve = ErrorCurve::default();
    for k in 0..f.terms {
        let p = &f.factors[k * cols..(k + 1) * cols];
        let res2: f64 = residual
            .par_chunks_mut(cols)
            .enumerate()
            .map(|(r, row)| {
                let g = f.maps[r * f.terms + k];
                let mut s = 0.0f64;
                for (x, &pc) in row.iter_mut().zip(p) {
                    *x -= g * pc;
                    s += (*x as f64) * (*x as f64);
                }
                s
            })
            .collect::<Vec<f64>>()
            .into_iter()
            .sum();
        let gmean = (0..rows)
            .map(|r| f.maps[r * f.terms + k] as f64)
            .sum::<f64>()
            / rows as f64;
        for (m, &pc) in mean_fit.iter_mut().zip(p) {
            *m += gmean * pc as f64;
        }
        let mean_err2: f64 = mean
            .iter()
            .zip(&mean_fit)
            .map(|(a, b)| (a - b) * (a - b))
            .sum();
        curve.terms.push(k + 1);
        curve
            .texel_rel_rmse
            .push((res2 / norm2.max(f64::MIN_POSITIVE)).sqrt());
        curve
            .mean_rel_rmse
            .push((mean_err2 / mean_norm2.max(f64::MIN_POSITIVE)).sqrt());
    }
    curve
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A rows × cols matrix of rank `rank` with decaying singular values, plus `noise`.
    fn test_matrix(rows: usize, cols: usize, rank: usize, noise: f32) -> Vec<f32> {
        let mut rng = crate::sampling::Rng::new(9, 1);
        let u: Vec<f32> = (0..rows * rank).map(|_| gaussian(&mut rng)).collect();
        let v: Vec<f32> = (0..rank * cols).map(|_| gaussian(&mut rng)).collect();
        (0..rows * cols)
            .map(|i| {
                let (r, c) = (i / cols, i % cols);
                (0..rank)
                    .map(|k| u[r * rank + k] * v[k * cols + c] * 0.5f32.powi(k as i32))
                    .sum::<f32>()
                    + noise * gaussian(&mut rng)
            })
            .collect()
    }

    #[test]
    fn full_rank_reproduces_the_matrix_and_error_falls_with_k() {
        let (rows, cols) = (40, 300);
        let a = test_matrix(rows, cols, 12, 0.01);
        let f = factorize(&a, rows, cols, rows, 3).unwrap();
        assert_eq!(f.terms, rows);
        let curve = error_curve(&a, rows, cols, &f);
        assert!(
            *curve.texel_rel_rmse.last().unwrap() < 1e-5,
            "full rank: {:?}",
            curve.texel_rel_rmse.last()
        );
        for w in curve.texel_rel_rmse.windows(2) {
            assert!(w[1] <= w[0] + 1e-7, "error rose: {w:?}");
        }
        // Truncation: rank 12 plus noise — 12 terms leave about the noise.
        let f12 = factorize(&a, rows, cols, 12, 3).unwrap();
        let c12 = error_curve(&a, rows, cols, &f12);
        let e = *c12.texel_rel_rmse.last().unwrap();
        assert!(e < 0.02 && e > 1e-4, "12 terms: {e}");
        // The optimal rank-12 error (Eckart–Young) from the full factorization.
        assert!((e - curve.texel_rel_rmse[11]).abs() < 0.1 * curve.texel_rel_rmse[11]);
    }

    #[test]
    fn factorization_is_deterministic_across_thread_counts() {
        let (rows, cols) = (600, 200);
        let a = test_matrix(rows, cols, 20, 0.05);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap()
            .install(|| factorize(&a, rows, cols, 16, 5).unwrap());
        let two = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap()
            .install(|| factorize(&a, rows, cols, 16, 5).unwrap());
        assert_eq!(one, two);
    }
}
