//! The film: pixel reconstruction filters and the weighted accumulation of samples and AOVs.
//!
//! Samples are splatted Mitsuba-style: a sample at film position p adds w(p − centre) × value
//! to every pixel whose centre lies within the filter radius, and a pixel's value is the
//! weighted sum divided by the sum of weights. Splatting is done per band of rows into a
//! private buffer, and bands are merged in order, so results never depend on thread count.

use glam::Vec2;

/// How samples are weighted into pixels.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum PixelFilter {
    /// One pixel wide: each sample counts only in the pixel it falls in.
    #[default]
    Box,
    /// Mitsuba's Gaussian: standard deviation 0.5 pixel, radius 2 pixels.
    Gaussian,
}

impl PixelFilter {
    /// Support radius in pixels.
    pub fn radius(self) -> f32 {
        match self {
            PixelFilter::Box => 0.5,
            PixelFilter::Gaussian => 2.0,
        }
    }

    /// 1D weight at offset `x` from a pixel centre.
    #[inline]
    pub fn eval_1d(self, x: f32) -> f32 {
        match self {
            PixelFilter::Box => {
                if x.abs() <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            PixelFilter::Gaussian => {
                // Mitsuba 3's windowed Gaussian: stddev 0.5, cut at 4 stddev, minus its value there.
                const ALPHA: f32 = -1.0 / (2.0 * 0.5 * 0.5);
                let bias = (ALPHA * 4.0).exp();
                ((ALPHA * x * x).exp() - bias).max(0.0)
            }
        }
    }
}

/// Which extra layers (AOVs) the film records besides RGB.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Aovs {
    /// First-hit albedo (3 channels).
    pub albedo: bool,
    /// First-hit shading normal (3 channels).
    pub normal: bool,
    /// First-hit distance (1 channel).
    pub depth: bool,
    /// Per-pixel variance of the RGB mean, from the sample moments (3 channels; box pixel
    /// filter only, where every sample counts once in one pixel).
    pub variance: bool,
    /// Per-pixel variance of the CIE XYZ mean (3 channels, after `variance`; box filter
    /// only): Mitsuba 3's `moment` integrator records moments in XYZ, and an RGB variance
    /// cannot be converted without the channels' covariances.
    pub variance_xyz: bool,
}

impl Aovs {
    /// Parses a comma-separated list such as `albedo,normal,depth`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let mut a = Aovs::default();
        for name in s.split(',').map(str::trim).filter(|n| !n.is_empty()) {
            match name {
                "albedo" => a.albedo = true,
                "normal" => a.normal = true,
                "depth" => a.depth = true,
                "variance" => a.variance = true,
                "variance_xyz" => a.variance_xyz = true,
                other => {
                    return Err(format!(
                        "unknown AOV `{other}`, expected albedo, normal, depth, variance or variance_xyz"
                    ))
                }
            }
        }
        Ok(a)
    }

    /// Channels per pixel: RGB plus the AOVs.
    pub fn channels(self) -> usize {
        3 + 3 * self.albedo as usize
            + 3 * self.normal as usize
            + self.depth as usize
            + 3 * self.variance as usize
            + 3 * self.variance_xyz as usize
    }
}

/// Weighted sums for a block of rows `[y0, y0 + rows)`, `channels` values plus a weight each.
#[derive(Clone, Debug)]
pub struct FilmBlock {
    /// First row (may be negative for the filter's margin).
    pub y0: i64,
    /// Rows held.
    pub rows: usize,
    /// Image width.
    pub width: usize,
    /// Values per pixel excluding the weight.
    pub channels: usize,
    /// (channels + 1) sums per pixel, in f64: an f32 sum of a million samples loses four
    /// digits, and the variance layer's E[x²] − E[x]² cancels the rest.
    pub data: Vec<f64>,
}

impl FilmBlock {
    /// A zeroed block.
    pub fn new(y0: i64, rows: usize, width: usize, channels: usize) -> Self {
        FilmBlock {
            y0,
            rows,
            width,
            channels,
            data: vec![0.0; rows * width * (channels + 1)],
        }
    }

    /// Splats `values` taken at film position `p` with `filter`.
    pub fn splat(&mut self, filter: PixelFilter, p: Vec2, values: &[f32]) {
        let stride = self.channels + 1;
        if filter == PixelFilter::Box {
            let (x, y) = (p.x.floor() as i64, p.y.floor() as i64 - self.y0);
            if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.rows {
                return;
            }
            let i = (y as usize * self.width + x as usize) * stride;
            for (d, v) in self.data[i..i + self.channels].iter_mut().zip(values) {
                *d += *v as f64;
            }
            self.data[i + self.channels] += 1.0;
            return;
        }
        let r = filter.radius();
        let x_lo = (p.x - 0.5 - r).ceil() as i64;
        let x_hi = (p.x - 0.5 + r).floor() as i64;
        let y_lo = (p.y - 0.5 - r).ceil() as i64;
        let y_hi = (p.y - 0.5 + r).floor() as i64;
        for y in y_lo.max(self.y0)..=y_hi.min(self.y0 + self.rows as i64 - 1) {
            let wy = filter.eval_1d(y as f32 + 0.5 - p.y);
            if wy == 0.0 {
                continue;
            }
            for x in x_lo.max(0)..=x_hi.min(self.width as i64 - 1) {
                let w = wy * filter.eval_1d(x as f32 + 0.5 - p.x);
                if w == 0.0 {
                    continue;
                }
                let i = (((y - self.y0) as usize) * self.width + x as usize) * stride;
                for (d, v) in self.data[i..i + self.channels].iter_mut().zip(values) {
                    *d += (w * v) as f64;
                }
                self.data[i + self.channels] += w as f64;
            }
        }
    }

    /// Adds `other` (any rows overlapping this block) into `self`.
    pub fn merge(&mut self, other: &FilmBlock) {
        let stride = self.channels + 1;
        for oy in 0..other.rows {
            let y = other.y0 + oy as i64 - self.y0;
            if y < 0 || y as usize >= self.rows {
                continue;
            }
            let dst = &mut self.data
                [y as usize * self.width * stride..(y as usize + 1) * self.width * stride];
            let src = &other.data[oy * other.width * stride..(oy + 1) * other.width * stride];
            for (d, s) in dst.iter_mut().zip(src) {
                *d += s;
            }
        }
    }

    /// Normalised channel values per pixel (zero where no weight landed).
    pub fn resolve(&self) -> Vec<f64> {
        let stride = self.channels + 1;
        let mut out = Vec::with_capacity(self.rows * self.width * self.channels);
        for px in self.data.chunks_exact(stride) {
            let w = px[self.channels];
            let inv = if w > 0.0 { 1.0 / w } else { 0.0 };
            out.extend(px[..self.channels].iter().map(|v| v * inv));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_matches_mitsuba_window() {
        let f = PixelFilter::Gaussian;
        assert!((f.eval_1d(0.0) - (1.0 - (-8.0f32).exp())).abs() < 1e-6);
        assert_eq!(f.eval_1d(2.0), 0.0);
        assert!(f.eval_1d(1.0) > 0.0);
    }

    #[test]
    fn box_splat_averages_within_pixel() {
        let mut b = FilmBlock::new(0, 2, 2, 3);
        b.splat(PixelFilter::Box, Vec2::new(1.2, 0.7), &[1.0, 2.0, 3.0]);
        b.splat(PixelFilter::Box, Vec2::new(1.9, 0.1), &[3.0, 2.0, 1.0]);
        let r = b.resolve();
        assert_eq!(&r[3..6], &[2.0, 2.0, 2.0]);
        assert_eq!(&r[0..3], &[0.0, 0.0, 0.0]);
    }
}
