//! A factored BTF ready for rendering: its geometry maps packed four to an [`ImageTexture`]
//! (so every texture filter and its pyramids apply unchanged), its angular factors, and an
//! angular interpolator. A lookup filters the maps over the footprint (exact, since B is
//! linear in them) and evaluates Σ_k g_k·p_k at the interpolated (view, light) pairs.

use super::{AngularInterpolation, Btf, BtfData, InterpolationKind};
use crate::texture::{FilterKind, FilterStats, Image, ImageTexture, UvFootprint, Wrap, WrapMode};
use glam::{Vec2, Vec3, Vec4};

/// Most terms a rendered BTF may have (the filtered map values of a hit live on the stack).
pub const MAX_RENDER_TERMS: usize = 128;

/// A factored BTF with its filterable maps.
pub struct BtfTexture {
    /// Terms K.
    pub terms: usize,
    /// Angular factors, pair-major: `factors[(pair · K + k) · 3 + c]`.
    pub factors: Vec<f32>,
    /// Light directions per view (the pair index is view · n_lights + light).
    pub n_lights: usize,
    /// cosθ of every stored light direction.
    pub light_cos: Vec<f32>,
    /// The geometry maps, four per texture (the last one padded with zeros).
    pub maps: Vec<ImageTexture>,
    /// Angular interpolation between stored directions.
    pub interp: Box<dyn AngularInterpolation>,
    /// Which interpolation that is.
    pub interpolation: InterpolationKind,
    /// The tile's texels per side (x, y).
    pub size: (usize, usize),
    /// Light-direction sampling tables from the tile-mean BTF.
    pub light_table: super::sampling::LightTable,
    /// On a mesh atlas ([`super::atlas`]): the azimuth α of every texel (row-major, tile y
    /// down the rows), by which a hit turns its directions (−α) before evaluating.
    pub azimuth: Option<Vec<f32>>,
    /// π × the tile-mean B seen and lit along the normal: the reflectance a Lambertian tile
    /// with the same response there would have (what the albedo AOV reports).
    pub mean_albedo: Vec3,
}

impl std::fmt::Debug for BtfTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "BtfTexture({}×{}, {} terms, {})",
            self.size.0,
            self.size.1,
            self.terms,
            self.interpolation.name()
        )
    }
}

/// The filtered map values at one hit, and counters its evaluations update.
#[derive(Clone, Debug)]
pub struct BtfSample {
    /// g_k filtered over the footprint, k < K.
    pub g: [f32; MAX_RENDER_TERMS],
    /// Evaluations of B made from this sample.
    pub evals: std::cell::Cell<u64>,
    /// Stored pairs weighed over those evaluations.
    pub pairs: std::cell::Cell<u64>,
}

impl BtfTexture {
    /// Packs `btf`'s maps into textures filtered with `filter`, repeating as a tile; `btf` must
    /// be factored with at most [`MAX_RENDER_TERMS`] terms.
    pub fn new(
        btf: &Btf,
        filter: FilterKind,
        max_anisotropy: f32,
        interpolation: InterpolationKind,
    ) -> Result<Self, String> {
        Self::with_wrap(btf, WrapMode::Repeat, filter, max_anisotropy, interpolation)
    }

    /// A baked atlas BTF ([`super::atlas::AtlasBtf`]): its maps clamped at the atlas's border
    /// (gutters hold the surface's continuation, nothing lies beyond) and its azimuths.
    pub fn atlas(
        atlas: &super::atlas::AtlasBtf,
        filter: FilterKind,
        max_anisotropy: f32,
        interpolation: InterpolationKind,
    ) -> Result<Self, String> {
        let mut t = Self::with_wrap(
            &atlas.btf,
            WrapMode::Clamp,
            filter,
            max_anisotropy,
            interpolation,
        )?;
        t.azimuth = Some(atlas.azimuth.clone());
        Ok(t)
    }

    /// [`BtfTexture::new`] with the maps' wrap mode given.
    fn with_wrap(
        btf: &Btf,
        wrap: WrapMode,
        filter: FilterKind,
        max_anisotropy: f32,
        interpolation: InterpolationKind,
    ) -> Result<Self, String> {
        let BtfData::Factored {
            terms,
            maps,
            factors,
        } = &btf.data
        else {
            return Err(format!(
                "the BTF is stored uncompressed ({} texels × {} pairs); compress it first, e.g. `weft btf compress IN -o OUT --terms 40`",
                btf.texels(),
                btf.pairs()
            ));
        };
        let k = *terms;
        if k > MAX_RENDER_TERMS {
            return Err(format!(
                "the BTF has {k} terms; rendering reads at most {MAX_RENDER_TERMS} (weft btf compress --terms {MAX_RENDER_TERMS})"
            ));
        }
        let (w, h) = (btf.width, btf.height);
        let wrap = Wrap { u: wrap, v: wrap };
        let packs = (0..k.div_ceil(4))
            .map(|p| {
                let texels = (0..w * h)
                    .map(|t| {
                        let c = |i: usize| {
                            let kk = 4 * p + i;
                            if kk < k {
                                maps[t * k + kk]
                            } else {
                                0.0
                            }
                        };
                        Vec4::new(c(0), c(1), c(2), c(3))
                    })
                    .collect();
                let image = Image {
                    width: w,
                    height: h,
                    channels: 4,
                    texels,
                };
                let mut tex = ImageTexture::new(image, wrap, filter, max_anisotropy);
                tex.prepare(filter);
                tex
            })
            .collect();
        let interp = interpolation.build(&btf.views, &btf.lights);
        // The tile mean of each map, then the mean BTF's luminance at a weighted pair.
        let mean_g: Vec<f32> = (0..k)
            .map(|kk| {
                (0..w * h).map(|t| maps[t * k + kk] as f64).sum::<f64>() as f32 / (w * h) as f32
            })
            .collect();
        let nl = btf.lights.len();
        let light_table = super::sampling::LightTable::new(
            btf.views.vectors(),
            |v, l, wt| {
                let b = super::factored_value(&mean_g, factors, v as usize * nl + l as usize);
                wt * (0.2126 * b.x + 0.7152 * b.y + 0.0722 * b.z)
            },
            interp.as_ref(),
        );
        let top = interp.weights(Vec3::Z, Vec3::Z);
        let mean_albedo = std::f32::consts::PI
            * top.as_slice().iter().fold(Vec3::ZERO, |a, &(v, l, wt)| {
                a + wt * super::factored_value(&mean_g, factors, v as usize * nl + l as usize)
            });
        Ok(BtfTexture {
            mean_albedo: mean_albedo.max(Vec3::ZERO),
            terms: k,
            factors: factors.clone(),
            n_lights: nl,
            light_cos: btf.lights.vectors().iter().map(|l| l.z).collect(),
            maps: packs,
            interp,
            interpolation,
            size: (w, h),
            light_table,
            azimuth: None,
        })
    }

    /// The azimuth α at tile coordinates (the nearest texel's; 0 off an atlas).
    pub fn azimuth_at(&self, tile: Vec2) -> f32 {
        match &self.azimuth {
            Some(a) => super::atlas::azimuth_at(a, self.size.0, self.size.1, tile),
            None => 0.0,
        }
    }

    /// Sets every map's `lod_bias` and `ewa_alpha` (the image-texture keys of the same names).
    pub fn tuned(mut self, lod_bias: f32, ewa_alpha: f32) -> Self {
        for m in &mut self.maps {
            m.lod_bias = lod_bias;
            m.ewa_alpha = ewa_alpha;
        }
        self
    }

    /// The maps filtered over a footprint in tile coordinates (x, y in periods, y along the
    /// tile's rows); `u` feeds stochastic filtering, the same for every pack so that all maps
    /// are read at the same texels.
    pub fn lookup(
        &self,
        tile: Vec2,
        dx: Vec2,
        dy: Vec2,
        filter: FilterKind,
        u: Vec4,
        stats: &mut FilterStats,
    ) -> BtfSample {
        // Image v runs up from the bottom row; tile y runs down the rows.
        let fp = UvFootprint {
            uv: Vec2::new(tile.x, 1.0 - tile.y),
            duv_dx: Vec2::new(dx.x, -dx.y),
            duv_dy: Vec2::new(dy.x, -dy.y),
        };
        let mut g = [0.0f32; MAX_RENDER_TERMS];
        for (p, tex) in self.maps.iter().enumerate() {
            let v = tex.lookup(&fp, filter, u, stats);
            for (i, x) in v.to_array().into_iter().enumerate() {
                if 4 * p + i < self.terms {
                    g[4 * p + i] = x;
                }
            }
        }
        BtfSample {
            g,
            evals: Default::default(),
            pairs: Default::default(),
        }
    }

    /// B(ωi = `light`, ωo = `view`) for filtered maps `s` (tile-frame unit vectors), clamped
    /// at zero (truncated factorizations can dip below it); zero below the horizon.
    pub fn eval(&self, s: &BtfSample, view: Vec3, light: Vec3) -> Vec3 {
        let w = self
            .interp
            .weights(view, light)
            .per_cosine(light.z, &self.light_cos);
        s.evals.set(s.evals.get() + 1);
        s.pairs.set(s.pairs.get() + w.len as u64);
        let k = self.terms;
        let mut out = Vec3::ZERO;
        for &(v, l, wt) in w.as_slice() {
            let pair = v as usize * self.n_lights + l as usize;
            out += wt * super::factored_value(&s.g[..k], &self.factors, pair);
        }
        out.max(Vec3::ZERO)
    }
}
