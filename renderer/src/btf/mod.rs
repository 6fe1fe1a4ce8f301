//! Bidirectional texture functions: a texture whose every texel is a 4D reflectance function of
//! light and view direction.
//!
//! # Convention
//! - Tile coordinates: x, y in [0, 1) across one period of the material, z up (the surface
//!   normal). Directions (θ, φ) point away from the surface: x = sinθ cosφ, y = sinθ sinφ,
//!   z = cosθ. Texel (i, j) covers x ∈ [i/W, (i+1)/W), y ∈ [j/H, (j+1)/H); row j = 0 is y = 0.
//! - A texel's value for light direction ωi and view direction ωo is the radiance leaving
//!   towards ωo per unit irradiance perpendicular to the light, **cosine included**:
//!   B = L_o / E_⊥. A flat Lambertian tile of albedo ρ reads ρ·cosθi/π; as a BSDF,
//!   f = B / cosθi.
//! - Texels are rectified to the reference plane z = 0: texel (s, t) holds what a ray along −ωo
//!   crossing z = 0 at (s, t) sees, parallax and masking included, as measured BTFs are.
//! - On a surface, tile x follows the tangent t = normalize(∂p/∂u) projected onto the tangent
//!   plane, tile y follows b = ±n × t with the sign that makes b·∂p/∂v > 0, z follows n.
//! - Storage: `views` and `lights` are two [`Dome`]s; pair index = view · n_lights + light (as
//!   Bonn's files); values are linear RGB. Either the full matrix or the factorization
//!   B(x, ωi, ωo) ≈ Σ_k g_k(x)·p_k(ωi, ωo, colour): K spatial "geometry maps" (a K-channel
//!   image, which texture filters and synthesis treat as any image) and K angular factors.
//!   Filtering the maps filters B exactly, since B is linear in them.

pub mod angular;
pub mod atlas;
pub mod barycentric;
pub mod dfmf;
pub mod dome;
pub mod file;
pub mod idw;
pub mod leave_one_out;
pub mod nearest;
pub mod rotation;
pub mod sampling;
pub mod svd;
pub mod synthesis;
pub mod texture;

pub use angular::{AngularInterpolation, InterpolationKind, PairWeights};
pub use dome::{Direction, Dome};
pub use texture::{BtfSample, BtfTexture, MAX_RENDER_TERMS};

use glam::Vec3;

/// A BTF's values: the full matrix or its factorization.
#[derive(Clone, Debug, PartialEq)]
pub enum BtfData {
    /// Row-major (texels) × (pairs · 3): texel y·W + x, then pair, then R, G, B.
    Full(Vec<f32>),
    /// B ≈ Σ_k g_k(x)·p_k(pair, colour).
    Factored {
        /// Terms K.
        terms: usize,
        /// The geometry maps, texel-major: `maps[texel · K + k]`.
        maps: Vec<f32>,
        /// The angular factors, pair-major: `factors[(pair · K + k) · 3 + colour]`.
        factors: Vec<f32>,
    },
}

/// What a factorization lost, recorded by `weft btf compress` and shown by `weft btf info`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RecordedError {
    /// Relative RMSE over every texel and pair, ‖B − B_K‖ / ‖B‖.
    pub texel_rel_rmse: f64,
    /// Relative RMSE of the tile mean.
    pub mean_rel_rmse: f64,
}

/// A BTF: its domes, texel counts and values.
#[derive(Clone, Debug, PartialEq)]
pub struct Btf {
    /// View directions.
    pub views: Dome,
    /// Light directions.
    pub lights: Dome,
    /// Texels per row (tile x).
    pub width: usize,
    /// Texel rows (tile y).
    pub height: usize,
    /// The values.
    pub data: BtfData,
    /// The error of the factorization, when one was measured.
    pub error: Option<RecordedError>,
}

impl Btf {
    /// Stored (view, light) pairs.
    pub fn pairs(&self) -> usize {
        self.views.len() * self.lights.len()
    }

    /// Texels W · H.
    pub fn texels(&self) -> usize {
        self.width * self.height
    }

    /// Columns of the matrix form: pairs × 3 colours.
    pub fn columns(&self) -> usize {
        self.pairs() * 3
    }

    /// Terms of the factorization (`None` for the full form).
    pub fn terms(&self) -> Option<usize> {
        match &self.data {
            BtfData::Full(_) => None,
            BtfData::Factored { terms, .. } => Some(*terms),
        }
    }

    /// The stored value of `texel` at the pair (`view`, `light`), in linear RGB.
    pub fn value(&self, texel: usize, view: usize, light: usize) -> Vec3 {
        let pair = view * self.lights.len() + light;
        match &self.data {
            BtfData::Full(v) => {
                let o = texel * self.columns() + pair * 3;
                Vec3::new(v[o], v[o + 1], v[o + 2])
            }
            BtfData::Factored {
                terms,
                maps,
                factors,
            } => factored_value(&maps[texel * terms..(texel + 1) * terms], factors, pair),
        }
    }

    /// The full (texels) × (pairs · 3) matrix, reconstructed from the factors if need be.
    pub fn matrix(&self) -> Vec<f32> {
        match &self.data {
            BtfData::Full(v) => v.clone(),
            BtfData::Factored { .. } => {
                let (n, cols, pairs) = (self.texels(), self.columns(), self.pairs());
                let mut out = vec![0.0f32; n * cols];
                use rayon::prelude::*;
                out.par_chunks_mut(cols).enumerate().for_each(|(t, row)| {
                    for p in 0..pairs {
                        let v = self.value(t, p / self.lights.len(), p % self.lights.len());
                        row[p * 3..p * 3 + 3].copy_from_slice(&v.to_array());
                    }
                });
                out
            }
        }
    }

    /// The tile seen from `view` under `light` (unit vectors, tile frame): W × H RGB, row-major,
    /// interpolated between stored directions by `interp`.
    pub fn slice(&self, view: Vec3, light: Vec3, interp: &dyn AngularInterpolation) -> Vec<f32> {
        let cos: Vec<f32> = self.lights.vectors().iter().map(|l| l.z).collect();
        let w = interp.weights(view, light).per_cosine(light.z, &cos);
        let mut out = vec![0.0f32; self.texels() * 3];
        for (t, px) in out.chunks_exact_mut(3).enumerate() {
            let v = w.as_slice().iter().fold(Vec3::ZERO, |a, &(v, l, wt)| {
                a + wt * self.value(t, v as usize, l as usize)
            });
            px.copy_from_slice(&v.to_array());
        }
        out
    }

    /// One texel's 4D function packed as an image: row = light, column = view (n_lights ×
    /// n_views RGB, row-major), as measured BTF tools show it.
    pub fn paf(&self, texel: usize) -> Vec<f32> {
        let (nv, nl) = (self.views.len(), self.lights.len());
        let mut out = vec![0.0f32; nv * nl * 3];
        for l in 0..nl {
            for v in 0..nv {
                let o = (l * nv + v) * 3;
                out[o..o + 3].copy_from_slice(&self.value(texel, v, l).to_array());
            }
        }
        out
    }

    /// Bytes of the stored values (f32 each).
    pub fn value_bytes(&self) -> usize {
        4 * match &self.data {
            BtfData::Full(v) => v.len(),
            BtfData::Factored { maps, factors, .. } => maps.len() + factors.len(),
        }
    }

    /// Uncompressed size over stored size (1 for the full form).
    pub fn compression_ratio(&self) -> f64 {
        (4 * self.texels() * self.columns()) as f64 / self.value_bytes().max(1) as f64
    }

    /// The factorization of this BTF's matrix into `terms` terms (see [`svd::factorize`]), with
    /// its error curve; fails where [`svd::factorize`] does.
    pub fn compress(&self, terms: usize, seed: u64) -> Result<(Btf, svd::ErrorCurve), String> {
        let a = self.matrix();
        let (rows, cols) = (self.texels(), self.columns());
        let f = svd::factorize(&a, rows, cols, terms, seed)?;
        let curve = svd::error_curve(&a, rows, cols, &f);
        let k = f.terms;
        let pairs = self.pairs();
        let mut factors = vec![0.0f32; pairs * k * 3];
        for kk in 0..k {
            for p in 0..pairs {
                for c in 0..3 {
                    factors[(p * k + kk) * 3 + c] = f.factors[kk * cols + p * 3 + c];
                }
            }
        }
        let btf = Btf {
            data: BtfData::Factored {
                terms: k,
                maps: f.maps,
                factors,
            },
            error: Some(RecordedError {
                texel_rel_rmse: *curve.texel_rel_rmse.last().unwrap_or(&0.0),
                mean_rel_rmse: *curve.mean_rel_rmse.last().unwrap_or(&0.0),
            }),
            ..self.clone()
        };
        Ok((btf, curve))
    }

    /// Checks sizes and values: every array has the length its dimensions say, and every
    /// value is finite. Readers call it, so nothing downstream indexes out of bounds.
    pub fn validate(&self) -> Result<(), String> {
        self.views
            .validate()
            .map_err(|e| format!("view dome: {e}"))?;
        self.lights
            .validate()
            .map_err(|e| format!("light dome: {e}"))?;
        if self.width == 0 || self.height == 0 {
            return Err(format!("{}×{} texels", self.width, self.height));
        }
        let finite = |v: &[f32]| v.iter().all(|x| x.is_finite());
        match &self.data {
            BtfData::Full(v) => {
                if v.len() != self.texels() * self.columns() {
                    return Err(format!(
                        "{} values for {} texels × {} pairs × 3",
                        v.len(),
                        self.texels(),
                        self.pairs()
                    ));
                }
                if !finite(v) {
                    return Err("a value is not finite".into());
                }
            }
            BtfData::Factored {
                terms,
                maps,
                factors,
            } => {
                if *terms == 0
                    || maps.len() != self.texels() * terms
                    || factors.len() != self.pairs() * terms * 3
                {
                    return Err(format!(
                        "{terms} terms: {} map values and {} factor values do not fit {} texels and {} pairs",
                        maps.len(),
                        factors.len(),
                        self.texels(),
                        self.pairs()
                    ));
                }
                if !finite(maps) || !finite(factors) {
                    return Err("a map or factor value is not finite".into());
                }
            }
        }
        Ok(())
    }
}

/// Σ_k g_k p_k(pair) for one texel's map values `g` (length K).
pub fn factored_value(g: &[f32], factors: &[f32], pair: usize) -> Vec3 {
    let k = g.len();
    let p = &factors[pair * k * 3..(pair + 1) * k * 3];
    let mut out = Vec3::ZERO;
    for (gk, pk) in g.iter().zip(p.chunks_exact(3)) {
        out += *gk * Vec3::new(pk[0], pk[1], pk[2]);
    }
    out
}

#[cfg(test)]
pub(crate) mod test_btf {
    use super::*;

    /// A small analytic BTF on `dome`: per-texel albedo times a light-cosine lobe plus a
    /// view-dependent sheen, so interpolation and compression have structure to find.
    pub fn analytic(dome: &Dome, w: usize, h: usize) -> Btf {
        let v = dome.vectors();
        let (nv, nl) = (v.len(), v.len());
        let mut data = vec![0.0f32; w * h * nv * nl * 3];
        for t in 0..w * h {
            let (x, y) = ((t % w) as f32 / w as f32, (t / w) as f32 / h as f32);
            let alb = Vec3::new(
                0.3 + 0.2 * (std::f32::consts::TAU * x).sin(),
                0.5,
                0.4 + 0.3 * (std::f32::consts::TAU * y).cos(),
            );
            for a in 0..nv {
                for b in 0..nl {
                    let h = (v[a] + v[b]).normalize();
                    let val = alb * v[b].z / std::f32::consts::PI
                        + Vec3::splat(0.2 * x * h.z.powi(8) * v[b].z);
                    let o = t * nv * nl * 3 + (a * nl + b) * 3;
                    data[o..o + 3].copy_from_slice(&val.to_array());
                }
            }
        }
        Btf {
            views: dome.clone(),
            lights: dome.clone(),
            width: w,
            height: h,
            data: BtfData::Full(data),
            error: None,
        }
    }

    #[test]
    fn compression_keeps_values_and_ratio_is_right() {
        let b = analytic(&Dome::coarse(), 8, 8);
        b.validate().unwrap();
        let (c, curve) = b.compress(64, 1).unwrap();
        c.validate().unwrap();
        assert!(*curve.texel_rel_rmse.last().unwrap() < 1e-5);
        for t in [0, 17, 63] {
            for (a, l) in [(0, 0), (5, 40), (40, 12)] {
                let (x, y) = (b.value(t, a, l), c.value(t, a, l));
                assert!((x - y).abs().max_element() < 1e-5 + 1e-4 * x.abs().max_element());
            }
        }
        let (c4, _) = b.compress(4, 1).unwrap();
        let expect = (64.0 * 41.0 * 41.0 * 3.0) / (64.0 * 4.0 + 41.0 * 41.0 * 4.0 * 3.0);
        assert!((c4.compression_ratio() - expect).abs() < 1e-9);
    }

    /// A BTF that is neither symmetric in space under a quarter turn nor isotropic: its
    /// reflectance grows towards light azimuth 0 (grooves along tile y), its albedo varies
    /// along x and y differently.
    pub fn anisotropic(dome: &Dome, w: usize, h: usize) -> Btf {
        let v = dome.vectors();
        let n = v.len();
        let mut data = vec![0.0f32; w * h * n * n * 3];
        for t in 0..w * h {
            let (x, y) = ((t % w) as f32 / w as f32, (t / w) as f32 / h as f32);
            let alb = Vec3::new(0.2 + 0.5 * x, 0.4 + 0.3 * y * y, 0.3);
            for a in 0..n {
                for l in 0..n {
                    let groove = 1.0 + 0.8 * v[l].x / (v[l].x.hypot(v[l].y) + 1e-3);
                    let val = alb * groove * v[l].z * (1.0 + 0.3 * v[a].y);
                    let o = t * n * n * 3 + (a * n + l) * 3;
                    data[o..o + 3].copy_from_slice(&val.to_array());
                }
            }
        }
        Btf {
            views: dome.clone(),
            lights: dome.clone(),
            width: w,
            height: h,
            data: BtfData::Full(data),
            error: None,
        }
    }
}
