//! Packing charts into a square atlas: each chart's uv bounding box, at a common texel density
//! and turned upright when taller than wide, goes on shelves (rows filled left to right, the
//! tallest boxes first) with `padding` texels between boxes; the density is the largest at
//! which every box fits, found by bisection. Shelf packing is simple and deterministic, and
//! fills 60–80% of an atlas with charts of similar sizes.

use glam::Vec2;

/// Where one chart goes: its offset in texels, and whether it turns a quarter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Placement {
    /// Texel position of the chart box's lower-left corner (inside the padding).
    pub offset: Vec2,
    /// The chart's uvs are turned by 90° (x ↦ y, y ↦ −x) before the offset.
    pub turned: bool,
}

/// Places boxes of `sizes` (world units) in an `n`-texel square with `padding` texels between
/// them: the texels per world unit and each box's placement.
pub fn pack(sizes: &[Vec2], n: usize, padding: usize) -> (f32, Vec<Placement>) {
    let area: f32 = sizes.iter().map(|s| s.x * s.y).sum::<f32>().max(1e-30);
    // Bounds: boxes cannot cover more than the atlas, nor be longer than its side.
    let longest = sizes.iter().map(|s| s.x.max(s.y)).fold(1e-30f32, f32::max);
    let (mut lo, mut hi) = (
        0.0f32,
        ((n * n) as f32 / area).sqrt().min(n as f32 / longest),
    );
    let mut best = place(sizes, n, padding, lo).unwrap_or_default();
    for _ in 0..30 {
        let mid = 0.5 * (lo + hi);
        match place(sizes, n, padding, mid) {
            Some(p) => {
                lo = mid;
                best = p;
            }
            None => hi = mid,
        }
    }
    (lo, best)
}

fn place(sizes: &[Vec2], n: usize, padding: usize, density: f32) -> Option<Vec<Placement>> {
    let pad = padding as f32;
    let boxes: Vec<(f32, f32, bool)> = sizes
        .iter()
        .map(|s| {
            let (w, h) = ((s.x * density).ceil() + 1.0, (s.y * density).ceil() + 1.0);
            if h > w {
                (h, w, true)
            } else {
                (w, h, false)
            }
        })
        .collect();
    let mut order: Vec<usize> = (0..sizes.len()).collect();
    order.sort_by(|&a, &b| boxes[b].1.total_cmp(&boxes[a].1).then(a.cmp(&b)));
    let side = n as f32;
    let mut out = vec![
        Placement {
            offset: Vec2::ZERO,
            turned: false
        };
        sizes.len()
    ];
    let (mut x, mut y, mut row) = (pad * 0.5, pad * 0.5, 0.0f32);
    for i in order {
        let (w, h, turned) = boxes[i];
        if x + w + pad * 0.5 > side {
            x = pad * 0.5;
            y += row + pad;
            row = 0.0;
        }
        if x + w + pad * 0.5 > side || y + h + pad * 0.5 > side {
            return None;
        }
        out[i] = Placement {
            offset: Vec2::new(x, y),
            turned,
        };
        x += w + pad;
        row = row.max(h);
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn boxes_fit_without_touching() {
        let sizes: Vec<Vec2> = (0..40)
            .map(|i| Vec2::new(1.0 + (i % 7) as f32 * 0.3, 0.5 + (i % 5) as f32 * 0.4))
            .collect();
        let (d, p) = pack(&sizes, 256, 4);
        assert!(d > 0.0);
        let rect = |i: usize| {
            let s = sizes[i] * d;
            let (w, h) = if p[i].turned { (s.y, s.x) } else { (s.x, s.y) };
            (
                p[i].offset,
                p[i].offset + Vec2::new(w.ceil() + 1.0, h.ceil() + 1.0),
            )
        };
        let mut used = 0.0;
        for i in 0..sizes.len() {
            let (a0, a1) = rect(i);
            assert!(a0.x >= 2.0 && a0.y >= 2.0 && a1.x <= 254.0 && a1.y <= 254.0);
            used += (a1.x - a0.x) * (a1.y - a0.y);
            for j in 0..i {
                let (b0, b1) = rect(j);
                let apart = a1.x + 4.0 <= b0.x + 1e-3
                    || b1.x + 4.0 <= a0.x + 1e-3
                    || a1.y + 4.0 <= b0.y + 1e-3
                    || b1.y + 4.0 <= a0.y + 1e-3;
                assert!(apart, "boxes {i} and {j} are closer than the padding");
            }
        }
        // The densest packing found leaves little room: boxes cover most of the atlas.
        assert!(used > 0.5 * 256.0 * 256.0, "{used}");
    }
}
