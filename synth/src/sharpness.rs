//! The sharpness measures: how much of an exemplar's fine detail a result keeps. Detail is
//! the energy of the finest bands of an undecimated Laplacian pyramid of the channel-mean
//! plane; [`sharpness`] compares it over the whole image, [`local_sharpness`] over its least
//! detailed tiles. Averaging overlapping neighbourhoods, as optimization-based methods do,
//! shows as values well below 1 in the finest band.

use crate::Image;

/// Detail bands the sharpness measure reports, finest first.
pub const SHARPNESS_BANDS: usize = 3;

/// Mean square of each of the finest detail bands of `img`'s channel-mean plane: band k is
/// G_k − G_{k+1} with G_0 the plane and G_{k+1} = G_k blurred by the binomial [1 4 6 4 1] / 16
/// with taps 2^k apart along each axis (an undecimated Laplacian pyramid, edges clamped).
pub(crate) fn band_energies(img: &Image) -> [f64; SHARPNESS_BANDS] {
    band_maps(img).map(|b| b.iter().map(|v| v * v).sum::<f64>() / b.len().max(1) as f64)
}

/// The finest detail bands themselves (see [`band_energies`]), each a `w × h` plane.
pub(crate) fn band_maps(img: &Image) -> [Vec<f64>; SHARPNESS_BANDS] {
    let (w, h, ch) = (img.width, img.height, img.channels);
    let mut g: Vec<f64> = img
        .data
        .chunks_exact(ch)
        .map(|p| p.iter().map(|&v| v as f64).sum::<f64>() / ch as f64)
        .collect();
    let taps = [1.0, 4.0, 6.0, 4.0, 1.0].map(|t| t / 16.0);
    let mut out: [Vec<f64>; SHARPNESS_BANDS] = std::array::from_fn(|_| Vec::new());
    for (k, e) in out.iter_mut().enumerate() {
        let step = 1i64 << k;
        let blur = |src: &[f64], horizontal: bool| -> Vec<f64> {
            let mut dst = vec![0.0; w * h];
            for y in 0..h {
                for x in 0..w {
                    let mut acc = 0.0;
                    for (t, &wt) in taps.iter().enumerate() {
                        let o = (t as i64 - 2) * step;
                        let (sx, sy) = if horizontal {
                            ((x as i64 + o).clamp(0, w as i64 - 1) as usize, y)
                        } else {
                            (x, (y as i64 + o).clamp(0, h as i64 - 1) as usize)
                        };
                        acc += wt * src[sy * w + sx];
                    }
                    dst[y * w + x] = acc;
                }
            }
            dst
        };
        let next = blur(&blur(&g, true), false);
        *e = g.iter().zip(&next).map(|(a, b)| a - b).collect();
        g = next;
    }
    out
}

/// Side of the tiles over which [`local_sharpness`] measures detail.
pub const SHARPNESS_TILE: usize = 16;

/// The 10th percentile over `SHARPNESS_TILE`² tiles of the finest band's energy (0 for an
/// image smaller than one tile).
fn low_tail(img: &Image) -> f64 {
    let band = &band_maps(img)[0];
    let (w, h, t) = (img.width, img.height, SHARPNESS_TILE);
    let mut e: Vec<f64> = Vec::new();
    for ty in 0..h / t {
        for tx in 0..w / t {
            let mut acc = 0.0;
            for y in ty * t..(ty + 1) * t {
                for x in tx * t..(tx + 1) * t {
                    acc += band[y * w + x] * band[y * w + x];
                }
            }
            e.push(acc / (t * t) as f64);
        }
    }
    if e.is_empty() {
        return 0.0;
    }
    e.sort_by(f64::total_cmp);
    e[e.len() / 10]
}

/// An exemplar's detail, measured once for comparing many results with it (a solid's
/// slices).
pub struct Detail {
    bands: [f64; SHARPNESS_BANDS],
    low_tail: f64,
}

impl Detail {
    /// The exemplar's band energies and the low tail of its local detail.
    pub fn of(exemplar: &Image) -> Self {
        Detail {
            bands: band_energies(exemplar),
            low_tail: low_tail(exemplar),
        }
    }

    /// [`sharpness`] of `result` against this exemplar.
    pub fn sharpness(&self, result: &Image) -> [f64; SHARPNESS_BANDS] {
        let b = band_energies(result);
        std::array::from_fn(|k| b[k] / self.bands[k].max(1e-12))
    }

    /// [`local_sharpness`] of `result` against this exemplar.
    pub fn local_sharpness(&self, result: &Image) -> f64 {
        low_tail(result) / self.low_tail.max(1e-12)
    }
}

/// The low tail of local detail: the 10th percentile over `SHARPNESS_TILE`² tiles of the
/// finest band's energy, the result's over the exemplar's. Blotches — regions where
/// overlapping neighbourhoods were averaged instead of matched — pull it down while the image
/// as a whole can stay as sharp as the exemplar.
pub fn local_sharpness(exemplar: &Image, result: &Image) -> f64 {
    Detail::of(exemplar).local_sharpness(result)
}

/// The result's detail energy per band over the exemplar's, finest first (1 = as sharp).
pub fn sharpness(exemplar: &Image, result: &Image) -> [f64; SHARPNESS_BANDS] {
    Detail::of(exemplar).sharpness(result)
}
