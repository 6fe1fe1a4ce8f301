//! The triangle mesh that surface synthesis works on: positions, atlas uvs in [0, 1]², and
//! triangles, single-indexed (a vertex on a chart seam appears once per chart). Positions equal
//! bit for bit are one surface point: [`SurfaceMesh::weld`] finds them, so two faces that share a
//! 3D edge but not its uvs meet across a seam.

use crate::{Error, Result};
use glam::{Vec2, Vec3};
use std::collections::HashMap;

/// A triangle mesh with (possibly absent) atlas uvs; counter-clockwise in uv seen from +w.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceMesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Per-vertex atlas coordinates (empty when the mesh has none), v = 0 at the image's bottom.
    pub uvs: Vec<Vec2>,
    /// Triangles as vertex indices.
    pub faces: Vec<[u32; 3]>,
}

/// The face on the other side of each face edge, across the 3D edge (welded positions).
#[derive(Clone, Debug)]
pub struct Adjacency {
    /// `across[f][e]`: the face sharing edge e = (v_e, v_{e+1}) of face f, and that edge's index
    /// in it; `None` on a boundary or a non-manifold edge.
    pub across: Vec<[Option<(u32, u8)>; 3]>,
}

impl SurfaceMesh {
    /// Vertices of face `f`.
    pub fn triangle(&self, f: usize) -> [Vec3; 3] {
        self.faces[f].map(|i| self.positions[i as usize])
    }

    /// Atlas coordinates of face `f`'s corners.
    pub fn uv_triangle(&self, f: usize) -> [Vec2; 3] {
        self.faces[f].map(|i| self.uvs[i as usize])
    }

    /// Whether corner `e` of face `f` and corner `ge` of face `g` are one surface point (so an
    /// edge shared by the two faces runs the same way in both).
    pub fn same_corner(&self, f: usize, e: usize, g: usize, ge: usize) -> bool {
        self.positions[self.faces[f][e] as usize] == self.positions[self.faces[g][ge] as usize]
    }

    /// Area of face `f`.
    pub fn area(&self, f: usize) -> f32 {
        let [a, b, c] = self.triangle(f);
        0.5 * (b - a).cross(c - a).length()
    }

    /// Total surface area.
    pub fn total_area(&self) -> f64 {
        (0..self.faces.len()).map(|f| self.area(f) as f64).sum()
    }

    /// Refuses a mesh that surface synthesis cannot cover: no faces, indices out of range,
    /// non-finite positions, or no area. `what` names the mesh in the message.
    pub fn check(&self, what: &str) -> Result<()> {
        let bad = |m: String| Error::Param(format!("{what}: {m}"));
        if self.faces.is_empty() {
            return Err(bad("the mesh has no faces".into()));
        }
        let n = self.positions.len();
        if let Some((f, _)) = self
            .faces
            .iter()
            .enumerate()
            .find(|(_, t)| t.iter().any(|&i| i as usize >= n))
        {
            return Err(bad(format!(
                "face {f} names a vertex past the {n} vertices"
            )));
        }
        if !self.uvs.is_empty() && self.uvs.len() != n {
            return Err(bad(format!(
                "{} uvs for {n} vertices (one per vertex, or none)",
                self.uvs.len()
            )));
        }
        if let Some(i) = self.positions.iter().position(|p| !p.is_finite()) {
            return Err(bad(format!("vertex {i} is not finite")));
        }
        if let Some(i) = self.uvs.iter().position(|p| !p.is_finite()) {
            return Err(bad(format!("uv {i} is not finite")));
        }
        let area = self.total_area();
        if !(area > 0.0 && area.is_finite()) {
            return Err(bad(format!("the surface has no area ({area})")));
        }
        Ok(())
    }

    /// One id per distinct position (bit-equal coordinates, −0 and +0 alike), per vertex.
    pub fn weld(&self) -> Vec<u32> {
        let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
        self.positions
            .iter()
            .map(|p| {
                let key = (*p + Vec3::ZERO).to_array().map(|c| (c + 0.0).to_bits());
                let next = ids.len() as u32;
                *ids.entry(key).or_insert(next)
            })
            .collect()
    }

    /// Which face lies across each face edge, through welded positions.
    pub fn adjacency(&self) -> Adjacency {
        let id = self.weld();
        let mut edges: HashMap<(u32, u32), Vec<(u32, u8)>> = HashMap::new();
        for (f, t) in self.faces.iter().enumerate() {
            for e in 0..3 {
                let (a, b) = (id[t[e] as usize], id[t[(e + 1) % 3] as usize]);
                if a != b {
                    edges
                        .entry((a.min(b), a.max(b)))
                        .or_default()
                        .push((f as u32, e as u8));
                }
            }
        }
        let mut across = vec![[None; 3]; self.faces.len()];
        for list in edges.values() {
            if let [a, b] = list[..] {
                across[a.0 as usize][a.1 as usize] = Some(b);
                across[b.0 as usize][b.1 as usize] = Some(a);
            }
        }
        Adjacency { across }
    }

    /// The mesh as Wavefront OBJ text (`v`, `vt` when there are uvs, `f` with both indices).
    pub fn to_obj(&self, comment: &str) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        for line in comment.lines() {
            let _ = writeln!(s, "# {line}");
        }
        for p in &self.positions {
            let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
        }
        for t in &self.uvs {
            let _ = writeln!(s, "vt {} {}", t.x, t.y);
        }
        for f in &self.faces {
            let [a, b, c] = f.map(|i| i + 1);
            if self.uvs.is_empty() {
                let _ = writeln!(s, "f {a} {b} {c}");
            } else {
                let _ = writeln!(s, "f {a}/{a} {b}/{b} {c}/{c}");
            }
        }
        s
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A unit cube's six faces, each its own chart in a 3 × 2 grid of the atlas.
    pub(crate) fn cube() -> SurfaceMesh {
        let mut m = SurfaceMesh::default();
        // (normal axis, sign): each face's corners counter-clockwise seen from outside.
        let faces: [(usize, f32); 6] = [
            (0, 1.0),
            (0, -1.0),
            (1, 1.0),
            (1, -1.0),
            (2, 1.0),
            (2, -1.0),
        ];
        for (k, &(axis, s)) in faces.iter().enumerate() {
            let (u, v) = ((axis + 1) % 3, (axis + 2) % 3);
            let corner = |a: f32, b: f32| {
                let mut p = Vec3::ZERO;
                p[axis] = s * 0.5;
                p[u] = a * 0.5 * s;
                p[v] = b * 0.5;
                p
            };
            let (cx, cy) = ((k % 3) as f32, (k / 3) as f32);
            let base = m.positions.len() as u32;
            for (a, b) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                m.positions.push(corner(a, b));
                let uv = Vec2::new(cx + 0.1 + 0.4 * (a + 1.0), cy + 0.1 + 0.4 * (b + 1.0));
                m.uvs.push(uv / Vec2::new(3.0, 2.0));
            }
            m.faces.push([base, base + 1, base + 2]);
            m.faces.push([base, base + 2, base + 3]);
        }
        m
    }

    #[test]
    fn a_cube_is_closed_and_its_faces_meet_across_seams() {
        let m = cube();
        m.check("cube").unwrap();
        assert!((m.total_area() - 6.0).abs() < 1e-5);
        let adj = m.adjacency();
        assert!(adj.across.iter().flatten().all(|a| a.is_some()), "closed");
        // Every position is shared by three squares: 8 corners.
        let ids = m.weld();
        assert_eq!(ids.iter().max().map(|&m| m + 1), Some(8));
        for (f, a) in adj.across.iter().enumerate() {
            for (e, o) in a.iter().enumerate() {
                let (g, ge) = o.unwrap();
                assert_eq!(
                    adj.across[g as usize][ge as usize],
                    Some((f as u32, e as u8))
                );
            }
        }
    }

    #[test]
    fn bad_meshes_are_refused() {
        let mut m = cube();
        m.faces.clear();
        assert!(m.check("x").unwrap_err().to_string().contains("no faces"));
        let mut m = cube();
        m.positions.iter_mut().for_each(|p| p.z = 0.0);
        m.positions.iter_mut().for_each(|p| p.y = 0.0);
        assert!(m.check("x").unwrap_err().to_string().contains("no area"));
        let mut m = cube();
        m.faces[3][1] = 99;
        assert!(m.check("x").unwrap_err().to_string().contains("past the"));
    }
}
