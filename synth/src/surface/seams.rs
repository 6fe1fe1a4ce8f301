//! Seam visibility of an atlas texture on its mesh. For every seam (one 3D edge, two uv
//! edges), points along it are sampled bilinearly on both uv edges ("matching": the same
//! surface point seen from both charts) and half a texel inside each chart ("across": two
//! points about one texel apart on the surface, on either side of the seam). Each mean colour
//! difference is divided by the mean difference between bilinear samples one texel apart at
//! quasi-random points and directions inside charts, away from seams. A ratio of 1 means a seam is
//! as visible as no seam; a rectangle mapped through the uvs scores about 2 or more.

use super::exemplar::bilinear;
use super::mcgim::{Mcgim, NONE};
use super::mesh::SurfaceMesh;
use super::walk::shares_uv_edge;
use crate::graphcut::seam::dist;
use crate::Image;
use glam::Vec2;
use serde::Serialize;

/// How visible an atlas texture's seams are.
#[derive(Clone, Copy, Debug, Serialize, PartialEq)]
pub struct SeamVisibility {
    /// Mean difference across seams (half a texel into each chart) over the interior mean.
    pub across: f64,
    /// Mean difference between the two charts' samples of one seam point over the interior mean.
    pub matching: f64,
    /// Mean difference between bilinear samples one texel apart inside charts.
    pub interior: f64,
    /// Seam edges measured.
    pub seam_edges: usize,
    /// Points sampled along them.
    pub seam_points: usize,
}

/// The radical inverse of `i` in base `b` (Halton's sequence), in [0, 1).
fn halton(mut i: usize, b: usize) -> f32 {
    let (mut f, mut r) = (1.0f64, 0.0f64);
    i += 1;
    while i > 0 {
        f /= b as f64;
        r += f * (i % b) as f64;
        i /= b;
    }
    r as f32
}

/// Bilinear value of the n × n atlas at uv.
fn at(img: &Image, uv: Vec2, out: &mut [f32]) {
    let n = img.width as f32;
    bilinear(img, Vec2::new(uv.x * n - 0.5, (1.0 - uv.y) * n - 0.5), out);
}

/// Seam visibility of `img` (the atlas texture, square) on `mesh` sampled as `mcgim`.
pub fn visibility(mesh: &SurfaceMesh, mcgim: &Mcgim, img: &Image) -> SeamVisibility {
    let ch = img.channels;
    let n = mcgim.n;
    // Interior: bilinear samples one texel apart at quasi-random points and directions, both
    // points (and the texels around them) in the sample's chart.
    let (mut inner, mut inner_n) = (0.0f64, 0usize);
    let (mut va, mut vb) = (vec![0.0f32; ch], vec![0.0f32; ch]);
    let in_chart = |uv: Vec2, chart: u32| -> bool {
        let (fx, fy) = (uv.x * n as f32 - 0.5, (1.0 - uv.y) * n as f32 - 0.5);
        let (x0, y0) = (fx.floor() as i64, fy.floor() as i64);
        (0..4).all(|k| {
            let (x, y) = (x0 + (k & 1), y0 + (k >> 1));
            (0..n as i64).contains(&x)
                && (0..n as i64).contains(&y)
                && mcgim.index[y as usize * n + x as usize] != NONE
                && mcgim.chart[mcgim.index[y as usize * n + x as usize] as usize] == chart
        })
    };
    for (s, &uv) in mcgim.uv.iter().enumerate() {
        let (h2, h3, h5) = (halton(s, 2), halton(s, 3), halton(s, 5));
        let a = uv + (Vec2::new(h2, h3) - 0.5) / n as f32;
        let turn = std::f32::consts::TAU * h5;
        let b = a + Vec2::new(turn.cos(), turn.sin()) / n as f32;
        if in_chart(a, mcgim.chart[s]) && in_chart(b, mcgim.chart[s]) {
            at(img, a, &mut va);
            at(img, b, &mut vb);
            inner += dist(&va, &vb);
            inner_n += 1;
        }
    }
    let (mut across, mut matching, mut points, mut edges) = (0.0f64, 0.0f64, 0usize, 0usize);
    for f in 0..mesh.faces.len() {
        for e in 0..3 {
            let Some((g, ge)) = mcgim.adjacency.across[f][e] else {
                continue;
            };
            let (g, ge) = (g as usize, ge as usize);
            if g < f || shares_uv_edge(mesh, f, e, g, ge) {
                continue;
            }
            let uvf = mesh.uv_triangle(f);
            let uvg = mesh.uv_triangle(g);
            let (a0, a1, a2) = (uvf[e], uvf[(e + 1) % 3], uvf[(e + 2) % 3]);
            let same = mesh.same_corner(f, e, g, ge);
            let (b0, b1) = if same {
                (uvg[ge], uvg[(ge + 1) % 3])
            } else {
                (uvg[(ge + 1) % 3], uvg[ge])
            };
            let b2 = uvg[(ge + 2) % 3];
            let inward = |p0: Vec2, p1: Vec2, opp: Vec2| {
                let d = (p1 - p0).normalize_or_zero();
                let perp = Vec2::new(-d.y, d.x);
                if perp.dot(opp - p0) >= 0.0 {
                    perp
                } else {
                    -perp
                }
            };
            let (ia, ib) = (inward(a0, a1, a2), inward(b0, b1, b2));
            let half = 0.5 / n as f32;
            let k = (((a1 - a0).length() * n as f32).ceil() as usize).max(2);
            edges += 1;
            for i in 0..k {
                let t = (i as f32 + 0.5) / k as f32;
                let (pa, pb) = (a0.lerp(a1, t), b0.lerp(b1, t));
                at(img, pa, &mut va);
                at(img, pb, &mut vb);
                matching += dist(&va, &vb);
                at(img, pa + ia * half, &mut va);
                at(img, pb + ib * half, &mut vb);
                across += dist(&va, &vb);
                points += 1;
            }
        }
    }
    let interior = inner / inner_n.max(1) as f64;
    let norm = |s: f64| {
        if points == 0 || interior == 0.0 {
            0.0
        } else {
            s / points as f64 / interior
        }
    };
    SeamVisibility {
        across: norm(across),
        matching: norm(matching),
        interior,
        seam_edges: edges,
        seam_points: points,
    }
}
