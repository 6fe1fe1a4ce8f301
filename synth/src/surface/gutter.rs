//! Gutters: the atlas texels outside every chart, filled so that bilinear and mipmapped
//! lookups near a chart's border read the surface's continuation rather than background. A
//! gutter texel takes the value of the surface point its own uv reaches when walked from the
//! nearest chart texel over the surface — across the seam into the neighbouring chart, as
//! Blender's "adjacent faces" bake margin does — and, past `reach` texels or over a mesh
//! boundary, the nearest chart texel's value.

use super::mcgim::{nearest_sample, texel_uv, Mcgim, NONE};
use super::mesh::SurfaceMesh;
use super::walk::Walker;
use crate::Image;
use rayon::prelude::*;
use std::collections::VecDeque;

/// Gutter texels within this many texel steps of a chart are walked across its seams.
pub const REACH: u32 = 8;

/// The atlas image of per-sample `values` (sample-major, `channels` each), gutters filled.
pub fn fill(mesh: &SurfaceMesh, mcgim: &Mcgim, values: &[f32], channels: usize) -> Image {
    let n = mcgim.n;
    let mut img = Image::new(n, n, channels);
    for (s, &t) in mcgim.texel.iter().enumerate() {
        img.data[t as usize * channels..(t as usize + 1) * channels]
            .copy_from_slice(&values[s * channels..(s + 1) * channels]);
    }
    // Nearest chart sample of every gutter texel, by breadth-first search from all charts.
    let mut source = vec![NONE; n * n];
    let mut depth = vec![0u32; n * n];
    let mut queue: VecDeque<usize> = VecDeque::new();
    for (s, &t) in mcgim.texel.iter().enumerate() {
        source[t as usize] = s as u32;
        queue.push_back(t as usize);
    }
    while let Some(t) = queue.pop_front() {
        let (x, y) = (t % n, t / n);
        let around = [
            (x + 1 < n).then(|| t + 1),
            (x > 0).then(|| t - 1),
            (y + 1 < n).then(|| t + n),
            (y > 0).then(|| t - n),
        ];
        for u in around.into_iter().flatten() {
            if source[u] == NONE {
                source[u] = source[t];
                depth[u] = depth[t] + 1;
                queue.push_back(u);
            }
        }
    }
    let walker = Walker::new(mesh, &mcgim.adjacency);
    let filled: Vec<(usize, u32)> = (0..n * n)
        .into_par_iter()
        .filter(|&t| mcgim.index[t] == NONE && source[t] != NONE)
        .map(|t| {
            let s = source[t] as usize;
            if depth[t] > REACH {
                return (t, s as u32);
            }
            let to = texel_uv(t % n, t / n, n);
            let landed = walker
                .walk(mcgim.face[s] as usize, mcgim.uv[s], to)
                .and_then(|(g, at)| {
                    nearest_sample(&mcgim.index, &mcgim.chart, &mcgim.face_chart, n, g, at)
                });
            (t, landed.unwrap_or(s as u32))
        })
        .collect();
    for (t, s) in filled {
        let s = s as usize;
        img.data[t * channels..(t + 1) * channels]
            .copy_from_slice(&values[s * channels..(s + 1) * channels]);
    }
    img
}
