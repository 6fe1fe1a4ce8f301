//! Solid textures baked into an atlas: every sample reads the volume at its surface position,
//! so the result has no seams by construction — the reference for the seam metric.

use super::mcgim::Mcgim;
use crate::volume::Volume;

/// Per-sample values of `v` at the samples' positions, `texel_size` world units per voxel,
/// trilinear and wrapping (a solid texture from `weft synth solid` tiles in space).
pub fn bake(mcgim: &Mcgim, v: &Volume, texel_size: f32) -> Vec<f32> {
    let ch = v.channels;
    let mut out = vec![0.0; mcgim.len() * ch];
    let dims = [v.width, v.height, v.depth];
    for (o, p) in out.chunks_exact_mut(ch).zip(&mcgim.position) {
        let g = *p / texel_size - 0.5;
        let base = [g.x.floor(), g.y.floor(), g.z.floor()];
        let f = [g.x - base[0], g.y - base[1], g.z - base[2]];
        let wrap = |a: usize, k: f32| (k as i64).rem_euclid(dims[a] as i64) as usize;
        o.iter_mut().for_each(|x| *x = 0.0);
        for corner in 0..8 {
            let d = [corner & 1, (corner >> 1) & 1, (corner >> 2) & 1];
            let w: f32 = (0..3)
                .map(|a| if d[a] == 1 { f[a] } else { 1.0 - f[a] })
                .product();
            let (x, y, z) = (
                wrap(0, base[0] + d[0] as f32),
                wrap(1, base[1] + d[1] as f32),
                wrap(2, base[2] + d[2] as f32),
            );
            for (o, s) in o.iter_mut().zip(v.voxel(x, y, z)) {
                *o += w * s;
            }
        }
    }
    out
}
