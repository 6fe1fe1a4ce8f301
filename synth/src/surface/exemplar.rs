//! An exemplar as surface synthesis reads it: bilinear values at continuous pixel coordinates
//! (x right, y down, pixel (x, y)'s centre at (x, y)), clamped at its border,
//! and its copies rotated about the centre for matching against work images.

use crate::Image;
use glam::Vec2;

/// Bilinear values of `ex` at pixel coordinates `p` (pixel (x, y)'s centre at (x, y)), clamped
/// to the exemplar, written to `out` (one value per channel).
pub fn bilinear(ex: &Image, p: Vec2, out: &mut [f32]) {
    let (w, h) = (ex.width as f32, ex.height as f32);
    let x = p.x.clamp(0.0, w - 1.0);
    let y = p.y.clamp(0.0, h - 1.0);
    let (x0, y0) = (x.floor() as usize, y.floor() as usize);
    let (x1, y1) = ((x0 + 1).min(ex.width - 1), (y0 + 1).min(ex.height - 1));
    let (fx, fy) = (x - x0 as f32, y - y0 as f32);
    let (a, b, c, d) = (
        ex.pixel(x0, y0),
        ex.pixel(x1, y0),
        ex.pixel(x0, y1),
        ex.pixel(x1, y1),
    );
    for (k, o) in out.iter_mut().enumerate() {
        let top = a[k] + (b[k] - a[k]) * fx;
        let bottom = c[k] + (d[k] - c[k]) * fx;
        *o = top + (bottom - top) * fy;
    }
}

/// Rotates the vector `v` by `angle` radians (counter-clockwise with y up, so clockwise on
/// screen with y down).
pub fn rotate(v: Vec2, angle: f32) -> Vec2 {
    let (s, c) = angle.sin_cos();
    Vec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The exemplar rotated by `angle` about its centre, cropped to the largest square whose
/// pixels all come from inside it: pixel u shows `ex` at `centre + rotate(u − copy centre)`.
pub fn rotated(ex: &Image, angle: f32) -> Image {
    let (s, c) = angle.sin_cos();
    let side = ((ex.width.min(ex.height) as f32) / (s.abs() + c.abs())).floor() as usize;
    let side = side.max(1);
    let mut out = Image::new(side, side, ex.channels);
    let centre = Vec2::new(ex.width as f32 - 1.0, ex.height as f32 - 1.0) * 0.5;
    let own = Vec2::splat(side as f32 - 1.0) * 0.5;
    let mut v = vec![0.0; ex.channels];
    for y in 0..side {
        for x in 0..side {
            let p = centre + rotate(Vec2::new(x as f32, y as f32) - own, angle);
            bilinear(ex, p, &mut v);
            out.pixel_mut(x, y).copy_from_slice(&v);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bilinear_interpolates_and_clamps() {
        let mut ex = Image::new(2, 2, 1);
        ex.data = vec![0.0, 1.0, 2.0, 3.0];
        let mut v = [0.0];
        bilinear(&ex, Vec2::new(0.5, 0.5), &mut v);
        assert_eq!(v[0], 1.5);
        bilinear(&ex, Vec2::new(-3.0, 9.0), &mut v);
        assert_eq!(v[0], 2.0);
    }

    #[test]
    fn a_quarter_turn_moves_pixels_exactly() {
        let mut ex = Image::new(5, 5, 1);
        for (i, v) in ex.data.iter_mut().enumerate() {
            *v = i as f32;
        }
        let r = rotated(&ex, std::f32::consts::FRAC_PI_2);
        assert_eq!((r.width, r.height), (5, 5));
        // Copy pixel (x, y) shows ex at centre + (−(y − 2), x − 2).
        for y in 0..5 {
            for x in 0..5 {
                let (sx, sy) = (2 - (y as i32 - 2), 2 + (x as i32 - 2));
                let want = ex.pixel(sx as usize, sy as usize)[0];
                assert!((r.pixel(x, y)[0] - want).abs() < 1e-4);
            }
        }
    }
}
