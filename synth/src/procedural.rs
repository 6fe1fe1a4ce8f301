//! Procedural textures: Perlin noise, fBm, turbulence, marble, wood, Worley cells and
//! diamond-square heightmaps, in 2D (images) and 3D (solid textures evaluated at a point).
//!
//! Parameters (all kinds share one struct; each uses what it needs):
//! - `frequency` — lattice cells across the image (2D) or per unit (3D), default 8;
//! - `octaves`, `persistence`, `lacunarity` — fractal sums: octave k has frequency
//!   frequency · lacunarityᵏ and amplitude persistenceᵏ (defaults 5, 0.5, 2);
//! - `stripes` (marble, default 4), `rings` (wood, default 6), `distortion` (how far
//!   turbulence bends marble's stripes and wood's rings, default 4 and 0.5);
//! - `roughness` (diamond-square: each level's displacement scale, default 0.55).
//!
//! Values, all in [0, 1]: `perlin` and `fbm` are 0.5 + 0.5 n (n in [−1, 1], see
//! [`crate::noise`]); `turbulence` is Σ persistenceᵏ |n| normalised by Σ persistenceᵏ;
//! `marble` is 0.5 + 0.5 cos(2π stripes u + distortion · turbulence); `wood` is g − ⌊g⌋ with
//! g = rings · r + distortion · fbm (r the distance from the centre); `worley` is the distance
//! to the nearest feature point (one per cell) in cell units, clamped to 1; `diamond-square`
//! is normalised to its own minimum and maximum.
//!
//! Tileable output needs whole periods: an integer frequency and lacunarity, with every
//! octave's frequency at most 256 (the permutation table). Diamond-square always tiles (it is
//! computed on a torus and resampled with wrap-around).

use crate::noise::Perlin;
use crate::{Error, Image, Result};
use rand::{Rng, SeedableRng};

/// The procedural kinds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// Gradient noise, one octave.
    Perlin,
    /// Fractional Brownian motion: octaves of noise.
    Fbm,
    /// Octaves of |noise|.
    Turbulence,
    /// Stripes bent by turbulence.
    Marble,
    /// Rings bent by fBm.
    Wood,
    /// Distance to the nearest of jittered feature points (cellular).
    Worley,
    /// Midpoint displacement on a square grid (heightmap).
    DiamondSquare,
}

impl Kind {
    /// Command-line names, in declaration order.
    pub const NAMES: [&'static str; 7] = [
        "perlin",
        "fbm",
        "turbulence",
        "marble",
        "wood",
        "worley",
        "diamond-square",
    ];

    /// Parses a command-line name.
    pub fn parse(s: &str) -> Result<Kind> {
        let all = [
            Kind::Perlin,
            Kind::Fbm,
            Kind::Turbulence,
            Kind::Marble,
            Kind::Wood,
            Kind::Worley,
            Kind::DiamondSquare,
        ];
        Kind::NAMES
            .iter()
            .position(|n| *n == s)
            .map(|i| all[i])
            .ok_or_else(|| {
                Error::Param(format!(
                    "unknown procedural kind `{s}`, expected one of {}",
                    Kind::NAMES.join(", ")
                ))
            })
    }
}

/// A procedural texture and its parameters (see the module docs).
#[derive(Clone, Debug)]
pub struct Procedural {
    /// Which texture.
    pub kind: Kind,
    /// Seed of the permutation table and feature points.
    pub seed: u64,
    /// Lattice cells across the image (or per unit in 3D).
    pub frequency: f64,
    /// Octaves of the fractal kinds.
    pub octaves: u32,
    /// Amplitude ratio between octaves.
    pub persistence: f64,
    /// Frequency ratio between octaves.
    pub lacunarity: f64,
    /// Marble's stripes across the image.
    pub stripes: f64,
    /// Wood's rings from the centre to the edge.
    pub rings: f64,
    /// How far turbulence (marble) or fBm (wood) displaces the pattern.
    pub distortion: f64,
    /// Diamond-square's displacement decay per level.
    pub roughness: f64,
    /// Periodic output (see the module docs).
    pub tileable: bool,
}

/// The most cells per unit any pattern parameter may ask for: f32 texture coordinates have 24
/// bits, so finer detail resolves nothing, and larger values overflow the octave sums.
pub const MAX_FREQUENCY: f64 = 1e6;

impl Procedural {
    /// `kind` with the default parameters.
    pub fn new(kind: Kind, seed: u64) -> Self {
        Procedural {
            kind,
            seed,
            frequency: 8.0,
            octaves: 5,
            persistence: 0.5,
            lacunarity: 2.0,
            stripes: 4.0,
            rings: 6.0,
            distortion: if kind == Kind::Wood { 0.5 } else { 4.0 },
            roughness: 0.55,
            tileable: false,
        }
    }

    /// `kind` from parameters `seed`, `tileable`, `frequency`, `octaves`, `persistence`,
    /// `lacunarity`, `stripes`, `rings`, `distortion` and `roughness` (defaults:
    /// [`Procedural::new`]); checked.
    pub fn from_params(kind: Kind, p: &mut crate::params::Params) -> Result<Self> {
        let seed = p.opt_usize("seed")?.map_or(0, |s| s as u64);
        let d = Procedural::new(kind, seed);
        let v = Procedural {
            tileable: p.bool("tileable", d.tileable)?,
            frequency: p.f64("frequency", d.frequency)?,
            octaves: p.u32("octaves", d.octaves)?,
            persistence: p.f64("persistence", d.persistence)?,
            lacunarity: p.f64("lacunarity", d.lacunarity)?,
            stripes: p.f64("stripes", d.stripes)?,
            rings: p.f64("rings", d.rings)?,
            distortion: p.f64("distortion", d.distortion)?,
            roughness: p.f64("roughness", d.roughness)?,
            ..d
        };
        v.check()?;
        Ok(v)
    }

    /// Checks the parameters — each finite and small enough that the pattern stays finite —
    /// (and, for tileable output, that every octave has whole periods).
    pub fn check(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Param(m));
        if !(self.frequency > 0.0 && self.frequency.is_finite()) {
            return bad(format!("frequency {} must be positive", self.frequency));
        }
        if self.octaves == 0 || self.octaves > 16 {
            return bad(format!("octaves {} must be in 1..=16", self.octaves));
        }
        if !(self.lacunarity >= 1.0 && self.lacunarity.is_finite()) {
            return bad(format!("lacunarity {} must be at least 1", self.lacunarity));
        }
        if !(self.persistence > 0.0 && self.persistence.is_finite()) {
            return bad(format!("persistence {} must be positive", self.persistence));
        }
        if !(self.roughness > 0.0 && self.roughness < 1.0) {
            return bad(format!("roughness {} must be in (0, 1)", self.roughness));
        }
        // The finest octave's cells per unit: beyond this, f32 texture coordinates resolve
        // nothing and the sums overflow (1e30 gives NaN everywhere).
        let top = self.frequency * self.lacunarity.powi(self.octaves as i32 - 1);
        if top.is_nan() || top > MAX_FREQUENCY {
            return bad(format!(
                "`frequency` {} × `lacunarity` {}^{} = {top:e} cells in the finest octave: at most {MAX_FREQUENCY:e}",
                self.frequency, self.lacunarity, self.octaves - 1
            ));
        }
        for (name, v) in [
            ("stripes", self.stripes),
            ("rings", self.rings),
            ("distortion", self.distortion),
        ] {
            if v.is_nan() || v.abs() > MAX_FREQUENCY {
                return bad(format!(
                    "`{name}` {v} must be at most {MAX_FREQUENCY:e} in size"
                ));
            }
        }
        if self.tileable && self.kind != Kind::DiamondSquare {
            let top = self.frequency * self.lacunarity.powi(self.octaves as i32 - 1);
            if self.frequency.fract() != 0.0 || self.lacunarity.fract() != 0.0 || top > 256.0 {
                return bad(format!(
                    "tileable output needs an integer frequency and lacunarity and at most 256 cells in the last octave (frequency {} × lacunarity {}^{} = {top})",
                    self.frequency, self.lacunarity, self.octaves - 1
                ));
            }
        }
        Ok(())
    }

    fn period(&self, freq: f64) -> u32 {
        if self.tileable {
            freq.round() as u32
        } else {
            0
        }
    }

    /// Octaves to sum so that none is finer than a footprint `width` wide (in the texture's
    /// units) can resolve — frequency · lacunarityᵏ · width ≤ ½ — fractional, for a smooth
    /// fade; at least 1, at most `octaves`.
    pub fn octaves_for_footprint(&self, width: f64) -> f64 {
        if width.is_nan() || width <= 0.0 {
            return self.octaves as f64;
        }
        let k = (0.5 / (self.frequency * width)).ln() / self.lacunarity.max(1.0 + 1e-9).ln();
        (k + 1.0).clamp(1.0, self.octaves as f64)
    }

    /// Σ persistenceᵏ f(octave k) over `octaves` (the last weighted by its fraction), normalised.
    fn fractal(&self, octaves: f64, mut f: impl FnMut(f64, u32) -> f64) -> f64 {
        let (mut sum, mut norm, mut amp, mut freq) = (0.0, 0.0, 1.0, self.frequency);
        let n = octaves.ceil() as u32;
        for k in 0..n.min(self.octaves) {
            let w = if k + 1 == n { octaves - k as f64 } else { 1.0 }.clamp(0.0, 1.0);
            sum += w * amp * f(freq, self.period(freq));
            norm += w * amp;
            amp *= self.persistence;
            freq *= self.lacunarity;
        }
        if norm > 0.0 {
            sum / norm
        } else {
            0.0
        }
    }

    /// The 3D value at `p`, summing at most `octaves` octaves (fractional; see
    /// [`Procedural::octaves_for_footprint`]). Diamond-square has no 3D form.
    pub fn eval3(&self, perlin: &Perlin, p: [f64; 3], octaves: f64) -> f64 {
        let n = |freq: f64, per: u32| perlin.noise3(p[0] * freq, p[1] * freq, p[2] * freq, per);
        match self.kind {
            Kind::Perlin => 0.5 + 0.5 * n(self.frequency, self.period(self.frequency)),
            Kind::Fbm => 0.5 + 0.5 * self.fractal(octaves, n),
            Kind::Turbulence => self.fractal(octaves, |f, per| n(f, per).abs()),
            Kind::Marble => {
                let t = self.fractal(octaves, |f, per| n(f, per).abs());
                0.5 + 0.5
                    * (std::f64::consts::TAU * self.stripes * p[0] + self.distortion * t).cos()
            }
            Kind::Wood => {
                let r = (p[0] * p[0] + p[1] * p[1]).sqrt();
                let g = self.rings * r + self.distortion * self.fractal(octaves, n);
                g - g.floor()
            }
            Kind::Worley => worley3(
                self.seed,
                p.map(|v| v * self.frequency),
                self.period(self.frequency),
            ),
            Kind::DiamondSquare => 0.5,
        }
    }

    /// A `width` × `height` single-channel image of the texture, u across and v down in [0, 1).
    pub fn image(&self, width: usize, height: usize) -> Result<Image> {
        self.check()?;
        if width == 0 || height == 0 {
            return Err(Error::Param(format!(
                "output size {width}x{height}: each side must be at least 1"
            )));
        }
        if self.kind == Kind::DiamondSquare {
            return Ok(diamond_square(self.seed, width, height, self.roughness));
        }
        let perlin = Perlin::new(self.seed);
        let mut img = Image::new(width, height, 1);
        let aspect = height as f64 / width as f64;
        for y in 0..height {
            for x in 0..width {
                let (u, v) = (
                    (x as f64 + 0.5) / width as f64,
                    (y as f64 + 0.5) / height as f64,
                );
                // 2D: the z = 0 slice; for wood, the centre of the image is the pith.
                let p = match self.kind {
                    Kind::Wood => [u - 0.5, (v - 0.5) * aspect, 0.0],
                    _ => [u, v * aspect, 0.0],
                };
                img.data[y * width + x] = self.eval3(&perlin, p, self.octaves as f64) as f32;
            }
        }
        Ok(img)
    }
}

fn cell_point(seed: u64, c: [i64; 3]) -> [f64; 3] {
    let h = c.iter().fold(seed ^ 0x9e37_79b9_7f4a_7c15, |a, &v| {
        (a ^ v as u64)
            .wrapping_mul(0xff51_afd7_ed55_8ccd)
            .rotate_left(29)
    });
    let mut r = rand_pcg::Pcg64Mcg::seed_from_u64(h);
    [r.gen::<f64>(), r.gen::<f64>(), r.gen::<f64>()]
}

/// Distance from `p` (cell units) to the nearest feature point, one per cell; the cells
/// wrap every `period` (0: never). The z = 0 plane sees points of the z = −1, 0, 1 layers.
fn worley3(seed: u64, p: [f64; 3], period: u32) -> f64 {
    let base = p.map(|v| v.floor() as i64);
    let mut best = f64::INFINITY;
    for dz in -1..=1 {
        for dy in -1..=1 {
            for dx in -1..=1 {
                let c = [base[0] + dx, base[1] + dy, base[2] + dz];
                let key = if period > 0 {
                    [
                        c[0].rem_euclid(period as i64),
                        c[1].rem_euclid(period as i64),
                        c[2],
                    ]
                } else {
                    c
                };
                let f = cell_point(seed, key);
                let d: f64 = (0..3).map(|k| (c[k] as f64 + f[k] - p[k]).powi(2)).sum();
                best = best.min(d);
            }
        }
    }
    best.sqrt().min(1.0)
}

/// Diamond-square on a torus of side 2ⁿ ≥ max(width, height), normalised to [0, 1] and
/// resampled bilinearly (wrapping) to width × height, so the result tiles.
fn diamond_square(seed: u64, width: usize, height: usize, roughness: f64) -> Image {
    let n = width.max(height).max(2).next_power_of_two();
    let mut g = vec![0.0f64; n * n];
    let mut r = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let at = |x: usize, y: usize| (y % n) * n + (x % n);
    let mut step = n;
    let mut scale = 1.0;
    g[0] = r.gen_range(-1.0..1.0);
    while step > 1 {
        let half = step / 2;
        // Diamond step: square centres from their four corners.
        for y in (0..n).step_by(step) {
            for x in (0..n).step_by(step) {
                let avg = (g[at(x, y)]
                    + g[at(x + step, y)]
                    + g[at(x, y + step)]
                    + g[at(x + step, y + step)])
                    / 4.0;
                g[at(x + half, y + half)] = avg + scale * r.gen_range(-1.0..1.0);
            }
        }
        // Square step: edge midpoints from their four diamond neighbours (wrapping).
        for y in (0..n).step_by(half) {
            let x0 = if (y / half).is_multiple_of(2) {
                half
            } else {
                0
            };
            for x in (x0..n).step_by(step) {
                let avg = (g[at(x + n - half, y)]
                    + g[at(x + half, y)]
                    + g[at(x, y + n - half)]
                    + g[at(x, y + half)])
                    / 4.0;
                g[at(x, y)] = avg + scale * r.gen_range(-1.0..1.0);
            }
        }
        step = half;
        scale *= roughness;
    }
    let (lo, hi) = g
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = (hi - lo).max(1e-12);
    let mut img = Image::new(width, height, 1);
    for y in 0..height {
        for x in 0..width {
            let (fx, fy) = (
                x as f64 * n as f64 / width as f64,
                y as f64 * n as f64 / height as f64,
            );
            let (x0, y0) = (fx.floor() as usize, fy.floor() as usize);
            let (tx, ty) = (fx - x0 as f64, fy - y0 as f64);
            let v = (1.0 - ty) * ((1.0 - tx) * g[at(x0, y0)] + tx * g[at(x0 + 1, y0)])
                + ty * ((1.0 - tx) * g[at(x0, y0 + 1)] + tx * g[at(x0 + 1, y0 + 1)]);
            img.data[y * width + x] = ((v - lo) / span) as f32;
        }
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    fn edge_jump(img: &Image) -> (f64, f64) {
        // Mean |difference| across the wrap, and between neighbours elsewhere.
        let (w, h) = (img.width, img.height);
        let v = |x: usize, y: usize| img.data[y * w + x] as f64;
        let wrap: f64 = (0..h).map(|y| (v(w - 1, y) - v(0, y)).abs()).sum::<f64>() / h as f64;
        let inner: f64 = (0..h)
            .map(|y| (v(w / 2, y) - v(w / 2 + 1, y)).abs())
            .sum::<f64>()
            / h as f64;
        (wrap, inner)
    }

    #[test]
    fn every_kind_stays_in_range_and_tiles_on_request() {
        for name in Kind::NAMES {
            let mut p = Procedural::new(Kind::parse(name).unwrap(), 9);
            p.tileable = true;
            let img = p.image(128, 128).unwrap();
            assert!(img.data.iter().all(|&v| (0.0..=1.0).contains(&v)), "{name}");
            let spread = img.data.iter().fold(0.0f32, |a, &v| a.max(v))
                - img.data.iter().fold(1.0f32, |a, &v| a.min(v));
            assert!(spread > 0.3, "{name}: nearly constant ({spread})");
            if p.kind != Kind::Wood && p.kind != Kind::Marble {
                let (wrap, inner) = edge_jump(&img);
                assert!(
                    wrap < 3.0 * inner + 0.02,
                    "{name}: wrap {wrap} inner {inner}"
                );
            }
        }
        let mut p = Procedural::new(Kind::Fbm, 1);
        p.tileable = true;
        p.frequency = 7.5;
        assert!(p.image(8, 8).is_err());
    }

    #[test]
    fn footprints_drop_octaves() {
        let p = Procedural::new(Kind::Fbm, 1);
        assert_eq!(p.octaves_for_footprint(0.0), 5.0);
        // Octave k has 8·2ᵏ cells per unit: a footprint of 1/64 resolves octaves 0 to 2
        // (8·2² · 1/64 = ½), so 3.
        assert!((p.octaves_for_footprint(1.0 / 64.0) - 3.0).abs() < 1e-9);
        assert_eq!(p.octaves_for_footprint(1.0), 1.0);
    }
}
