//! A BTF on a mesh atlas (Zhou et al. 2005, §III): surface synthesis stores, per atlas texel,
//! where in the sample BTF it reads — source coordinates and a rotation — rather than texel
//! values, and rendering follows that indirection.
//!
//! The indirection file is an RGB float EXR the size of the atlas (row 0 at v = 1, as atlas
//! images are): R and G are the source's x and y in sample texels (tile rows, pixel centres at
//! integers), B is the azimuth α by which the sample is turned on the surface, in radians,
//! counter-clockwise from the renderer's tangent frame (x along ∂p/∂u, y following ∂p/∂v).
//! `weft btf synth SAMPLE --mesh MESH` writes it.
//!
//! Filtering: looking the sample up through the indirection texel by texel would make every
//! filter footprint a scatter of source points, so the maps are **baked** instead — the
//! sample's K geometry maps read bilinearly at every atlas texel's source make an ordinary
//! factored BTF the size of the atlas, with the sample's angular factors, whose maps get their
//! own pyramids and every texture filter (B is linear in the maps, so filtering them is
//! filtering B). Gutter texels carry the indirection of the surface across their seam, so
//! footprints that reach over a chart's edge read the surface's continuation. Rotation is
//! angular and cannot be filtered that way: a hit turns its directions by the α of the texel
//! nearest the footprint's centre ([`AtlasBtf::azimuth_at`]). Inside a patch α is constant and
//! the lookup is exact; a footprint straddling patches of different rotation blends their maps
//! but evaluates them under one rotation, an error bounded by the BTF's azimuthal variation
//! over the rotations' difference, and confined to seams already hidden by the cut.

use super::{Btf, BtfData};
use glam::Vec2;
use std::path::Path;

/// Per atlas texel, where the sample is read and how it is turned.
#[derive(Clone, Debug, PartialEq)]
pub struct Indirection {
    /// Atlas texels per row.
    pub width: usize,
    /// Atlas rows (row 0 at v = 1).
    pub height: usize,
    /// Source in sample texels, per atlas texel, row-major.
    pub src: Vec<Vec2>,
    /// Azimuth α in radians, per atlas texel.
    pub azimuth: Vec<f32>,
}

impl Indirection {
    /// The indirection as the RGB floats of its file (R, G = source, B = azimuth).
    pub fn to_rgb(&self) -> Vec<f32> {
        self.src
            .iter()
            .zip(&self.azimuth)
            .flat_map(|(s, &a)| [s.x, s.y, a])
            .collect()
    }

    /// Reads an indirection EXR.
    pub fn read(path: &Path) -> crate::error::Result<Indirection> {
        let (width, height, rgb) = crate::io::read_rgb_exr(path)?;
        let texels = rgb.chunks_exact(3);
        let src = texels.clone().map(|t| Vec2::new(t[0], t[1])).collect();
        let azimuth = texels.map(|t| t[2]).collect();
        Ok(Indirection {
            width,
            height,
            src,
            azimuth,
        })
    }

    /// Why this indirection cannot read `sample`: a texel with a non-finite value, a source
    /// outside the sample, or an azimuth beyond ±4π.
    pub fn problem(&self, sample: &Btf) -> Option<String> {
        let (w, h) = (sample.width as f32, sample.height as f32);
        for (i, (s, &a)) in self.src.iter().zip(&self.azimuth).enumerate() {
            let at = format!("atlas texel ({}, {})", i % self.width, i / self.width);
            if !(s.is_finite() && a.is_finite()) {
                return Some(format!("{at} is not finite"));
            }
            if !(-0.5..=w - 0.5).contains(&s.x) || !(-0.5..=h - 0.5).contains(&s.y) {
                return Some(format!(
                    "{at} reads ({}, {}), outside the {}×{} sample",
                    s.x, s.y, sample.width, sample.height
                ));
            }
            if a.abs() > 4.0 * std::f32::consts::PI {
                return Some(format!("{at} has azimuth {a} rad, beyond ±4π"));
            }
        }
        None
    }
}

/// A sample baked through an indirection: an atlas-sized factored BTF and its per-texel azimuth.
#[derive(Clone, Debug, PartialEq)]
pub struct AtlasBtf {
    /// The baked BTF: texel (x, y) is atlas texel (x, height − 1 − y), so that its tile y
    /// follows v as every BTF's does; the sample's domes and angular factors.
    pub btf: Btf,
    /// α per baked texel, in the baked BTF's texel order.
    pub azimuth: Vec<f32>,
}

impl AtlasBtf {
    /// Bakes `sample` (factored) through `ind`: each texel's maps bilinear at its source,
    /// clamped at the sample's border.
    pub fn bake(sample: &Btf, ind: &Indirection) -> Result<AtlasBtf, String> {
        let BtfData::Factored {
            terms,
            maps,
            factors,
        } = &sample.data
        else {
            return Err("the sample is stored uncompressed; compress it first, e.g. `weft btf compress IN -o OUT --terms 40`".into());
        };
        if let Some(why) = ind.problem(sample) {
            return Err(why);
        }
        let k = *terms;
        let (w, h) = (ind.width, ind.height);
        let mut out = vec![0.0f32; w * h * k];
        let mut azimuth = vec![0.0f32; w * h];
        let at = |x: usize, y: usize| &maps[(y * sample.width + x) * k..][..k];
        for y in 0..h {
            for x in 0..w {
                let i = (h - 1 - y) * w + x;
                let s = ind.src[i];
                let px = s.x.clamp(0.0, (sample.width - 1) as f32);
                let py = s.y.clamp(0.0, (sample.height - 1) as f32);
                let (x0, y0) = (px.floor() as usize, py.floor() as usize);
                let (x1, y1) = (
                    (x0 + 1).min(sample.width - 1),
                    (y0 + 1).min(sample.height - 1),
                );
                let (fx, fy) = (px - x0 as f32, py - y0 as f32);
                let (a, b, c, d) = (at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1));
                let o = &mut out[(y * w + x) * k..][..k];
                for j in 0..k {
                    let top = a[j] + (b[j] - a[j]) * fx;
                    let bottom = c[j] + (d[j] - c[j]) * fx;
                    o[j] = top + (bottom - top) * fy;
                }
                azimuth[y * w + x] = ind.azimuth[i];
            }
        }
        Ok(AtlasBtf {
            btf: Btf {
                views: sample.views.clone(),
                lights: sample.lights.clone(),
                width: w,
                height: h,
                data: BtfData::Factored {
                    terms: k,
                    maps: out,
                    factors: factors.clone(),
                },
                error: None,
            },
            azimuth,
        })
    }

    /// α of the baked texel nearest `tile` (tile coordinates: x, y in [0, 1) over the atlas),
    /// clamped at the atlas's border.
    pub fn azimuth_at(&self, tile: Vec2) -> f32 {
        azimuth_at(&self.azimuth, self.btf.width, self.btf.height, tile)
    }

    /// The atlas seen from `view` under `light` (each in every texel's own renderer frame, so
    /// turned by −α into the sample's), as [`Btf::slice`] reads a tile: W × H RGB in atlas row order (row 0 at v = 1), as
    /// atlas images are stored — a slice that seam and atlas metrics read like any atlas image.
    pub fn slice(
        &self,
        view: glam::Vec3,
        light: glam::Vec3,
        interp: &dyn super::AngularInterpolation,
    ) -> Vec<f32> {
        let (w, h) = (self.btf.width, self.btf.height);
        let BtfData::Factored {
            terms,
            maps,
            factors,
        } = &self.btf.data
        else {
            unreachable!("a baked atlas BTF is factored")
        };
        let nl = self.btf.lights.len();
        let cos: Vec<f32> = self.btf.lights.vectors().iter().map(|l| l.z).collect();
        let mut out = vec![0.0f32; w * h * 3];
        for y in 0..h {
            for x in 0..w {
                let t = y * w + x;
                let a = self.azimuth[t];
                let (v, l) = (
                    super::rotation::turn(view, -a),
                    super::rotation::turn(light, -a),
                );
                let g = &maps[t * terms..][..*terms];
                let b = interp
                    .weights(v, l)
                    .per_cosine(l.z, &cos)
                    .as_slice()
                    .iter()
                    .fold(glam::Vec3::ZERO, |acc, &(vi, li, wt)| {
                        acc + wt * super::factored_value(g, factors, vi as usize * nl + li as usize)
                    });
                let row = h - 1 - y;
                out[(row * w + x) * 3..][..3].copy_from_slice(&b.to_array());
            }
        }
        out
    }
}

/// The nearest texel's value of a `w` × `h` map at tile coordinates (clamped).
pub fn azimuth_at(map: &[f32], w: usize, h: usize, tile: Vec2) -> f32 {
    let x = ((tile.x * w as f32).floor().max(0.0) as usize).min(w - 1);
    let y = ((tile.y * h as f32).floor().max(0.0) as usize).min(h - 1);
    map[y * w + x]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::btf::test_btf::{analytic, anisotropic};
    use crate::btf::{Dome, InterpolationKind};

    fn sample() -> Btf {
        analytic(&Dome::coarse(), 8, 6).compress(8, 1).unwrap().0
    }

    /// Integer sources copy the sample's texels exactly, rows flipped into tile order; the
    /// azimuth follows its texel.
    #[test]
    fn bake_copies_texels_and_flips_rows() {
        let s = sample();
        let (w, h) = (5, 4);
        let ind = Indirection {
            width: w,
            height: h,
            src: (0..w * h)
                .map(|i| Vec2::new((i % w) as f32 + 1.0, (i / w % 6) as f32))
                .collect(),
            azimuth: (0..w * h).map(|i| i as f32 * 0.1).collect(),
        };
        let a = AtlasBtf::bake(&s, &ind).unwrap();
        for y in 0..h {
            for x in 0..w {
                let atlas = (h - 1 - y) * w + x;
                let src = ind.src[atlas];
                let st = src.y as usize * s.width + src.x as usize;
                for p in [0, 200, 900] {
                    let (v, l) = (p / s.lights.len(), p % s.lights.len());
                    assert!((a.btf.value(y * w + x, v, l) - s.value(st, v, l)).length() < 1e-6);
                }
                assert_eq!(a.azimuth[y * w + x], ind.azimuth[atlas]);
            }
        }
        // Half a texel between two sources is their mean.
        let mut half = ind.clone();
        half.src[0] = Vec2::new(2.5, 1.0);
        let b = AtlasBtf::bake(&s, &half).unwrap();
        let t = (h - 1) * w;
        let want = 0.5 * (s.value(s.width + 2, 3, 4) + s.value(s.width + 3, 3, 4));
        assert!((b.btf.value(t, 3, 4) - want).length() < 1e-6);
    }

    /// The slice turns each texel's directions by its azimuth: an atlas of one texel turned by
    /// α, lit from ω, reads the sample lit from ω turned by −α.
    #[test]
    fn slice_turns_directions_by_the_texel_azimuth() {
        let s = anisotropic(&Dome::coarse(), 8, 6)
            .compress(12, 1)
            .unwrap()
            .0;
        let interp = InterpolationKind::Barycentric.build(&s.views, &s.lights);
        let alpha = 1.1f32;
        let ind = Indirection {
            width: 1,
            height: 1,
            src: vec![Vec2::new(3.0, 2.0)],
            azimuth: vec![alpha],
        };
        let a = AtlasBtf::bake(&s, &ind).unwrap();
        let (view, light) = (
            crate::btf::Direction::degrees(20.0, 10.0).vector(),
            crate::btf::Direction::degrees(50.0, 70.0).vector(),
        );
        let got = a.slice(view, light, interp.as_ref());
        let (tv, tl) = (
            crate::btf::rotation::turn(view, -alpha),
            crate::btf::rotation::turn(light, -alpha),
        );
        let full = s.slice(tv, tl, interp.as_ref());
        let t = 2 * s.width + 3;
        for c in 0..3 {
            assert!((got[c] - full[t * 3 + c]).abs() < 1e-6, "{got:?}");
        }
        // Unturned it differs (the analytic BTF has azimuthal structure).
        let plain = s.slice(view, light, interp.as_ref());
        assert!((0..3).any(|c| (plain[t * 3 + c] - got[c]).abs() > 1e-3));
    }

    #[test]
    fn bad_indirections_are_refused() {
        let s = sample();
        let mut ind = Indirection {
            width: 1,
            height: 1,
            src: vec![Vec2::new(9.0, 0.0)],
            azimuth: vec![0.0],
        };
        assert!(AtlasBtf::bake(&s, &ind).unwrap_err().contains("outside"));
        ind.src[0] = Vec2::new(f32::NAN, 0.0);
        assert!(AtlasBtf::bake(&s, &ind).unwrap_err().contains("finite"));
        ind.src[0] = Vec2::ZERO;
        ind.azimuth[0] = 100.0;
        assert!(AtlasBtf::bake(&s, &ind).unwrap_err().contains("azimuth"));
    }
}
