//! Walking a straight uv step over the surface: inside a chart the step is a segment in uv;
//! where it leaves a face over a chart seam, the rest of it is carried into the other chart by
//! the map that takes the shared edge's uvs on one side to its uvs on the other (a similarity,
//! or a reflection when the two charts have opposite uv orientation). This is how the MCGIM
//! zips its charts and how gutters are filled from across their seams.

use super::mcgim::barycentric;
use super::mesh::{Adjacency, SurfaceMesh};
use glam::Vec2;

/// Walks steps over one mesh.
pub struct Walker<'a> {
    mesh: &'a SurfaceMesh,
    adjacency: &'a Adjacency,
    /// Per face, +1 when counter-clockwise in uv, −1 otherwise.
    orientation: Vec<f32>,
}

/// Whether edge `e` of face `f` and edge `ge` of face `g` (one 3D edge) have the same uvs.
pub fn shares_uv_edge(mesh: &SurfaceMesh, f: usize, e: usize, g: usize, ge: usize) -> bool {
    let (a0, a1) = edge_uvs(mesh, f, e);
    let (b0, b1) = edge_uvs(mesh, g, ge);
    // The shared edge runs the other way in g for consistently wound faces; either way counts.
    (a0 == b1 && a1 == b0) || (a0 == b0 && a1 == b1)
}

fn edge_uvs(mesh: &SurfaceMesh, f: usize, e: usize) -> (Vec2, Vec2) {
    let t = mesh.faces[f];
    (mesh.uvs[t[e] as usize], mesh.uvs[t[(e + 1) % 3] as usize])
}

fn complex_mul(a: Vec2, b: Vec2) -> Vec2 {
    Vec2::new(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x)
}

fn complex_div(a: Vec2, b: Vec2) -> Vec2 {
    let d = b.length_squared();
    Vec2::new(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y) / d
}

impl<'a> Walker<'a> {
    /// A walker over `mesh` with its adjacency.
    pub fn new(mesh: &'a SurfaceMesh, adjacency: &'a Adjacency) -> Self {
        let orientation = (0..mesh.faces.len())
            .map(|f| {
                let [a, b, c] = mesh.uv_triangle(f);
                if (b - a).perp_dot(c - a) >= 0.0 {
                    1.0
                } else {
                    -1.0
                }
            })
            .collect();
        Walker {
            mesh,
            adjacency,
            orientation,
        }
    }

    /// From uv `from` in face `f` towards `to` (in `f`'s chart's uv): the face the walk ends in
    /// and the end point in that face's uv; `None` when it leaves the mesh over a boundary.
    pub fn walk(&self, f: usize, from: Vec2, to: Vec2) -> Option<(usize, Vec2)> {
        let (mut f, mut a, mut t) = (f, from, to);
        let mut entry: Option<usize> = None;
        for _ in 0..256 {
            let tri = self.mesh.uv_triangle(f);
            let (Some(ba), Some(bt)) = (barycentric(tri, a), barycentric(tri, t)) else {
                return None;
            };
            if bt.iter().all(|&b| b >= -1e-6) {
                return Some((f, t));
            }
            // The segment leaves through the edge opposite the corner whose coordinate first
            // reaches 0 (edge e joins corners e and e + 1, opposite corner e + 2).
            let mut exit: Option<(f32, usize)> = None;
            for k in 0..3 {
                let e = (k + 1) % 3;
                if bt[k] >= 0.0 || Some(e) == entry {
                    continue;
                }
                let s = (ba[k] / (ba[k] - bt[k])).clamp(0.0, 1.0);
                if exit.is_none_or(|x| s < x.0) {
                    exit = Some((s, e));
                }
            }
            let Some((s, e)) = exit else {
                return Some((f, t));
            };
            let p = a + (t - a) * s;
            let (g, ge) = self.adjacency.across[f][e]?;
            let (g, ge) = (g as usize, ge as usize);
            if !shares_uv_edge(self.mesh, f, e, g, ge) {
                // Carry p and t into g's uv by the map fixing the shared edge.
                let (a0, a1) = edge_uvs(self.mesh, f, e);
                let (g0, g1) = edge_uvs(self.mesh, g, ge);
                let id = self.mesh.same_corner(f, e, g, ge);
                let (b0, b1) = if id { (g0, g1) } else { (g1, g0) };
                let flip = self.orientation[f] != self.orientation[g];
                let map = |z: Vec2| {
                    let mut w = complex_div(z - a0, a1 - a0);
                    if flip {
                        w.y = -w.y;
                    }
                    b0 + complex_mul(w, b1 - b0)
                };
                if !(a1 - a0).length_squared().is_normal() {
                    return None;
                }
                let (np, nt) = (map(p), map(t));
                a = np;
                t = nt;
            } else {
                a = p;
            }
            f = g;
            entry = Some(ge);
        }
        None
    }
}
