//! The multi-chart geometry image (MCGIM) of Zhou et al. 2005: every atlas texel whose centre
//! lies in a chart is a surface sample with a position, a normal and a tangent frame, and its
//! four neighbours are found on the surface — across a chart seam by walking the texel step
//! through the mesh's shared edges into the other chart ("zipping") — so that neighbourhoods and
//! patches can be grown on the surface rather than in the atlas.
//!
//! Texel (x, y) (row y from the top) has its centre at uv ((x + ½)/n, 1 − (y + ½)/n).

use super::field::Field;
use super::mesh::{Adjacency, SurfaceMesh};
use super::walk::Walker;
use glam::{Vec2, Vec3};
use rayon::prelude::*;

/// Marks "no sample" / "no neighbour".
pub const NONE: u32 = u32::MAX;

/// The atlas rasterised by texel centres: which face covers each texel.
pub struct Raster {
    /// Texels along each side.
    pub n: usize,
    /// Per texel (row-major), the covering face or [`NONE`].
    pub face: Vec<u32>,
    /// Per texel, the barycentric coordinates of its centre in its face.
    pub bary: Vec<[f32; 3]>,
    /// The first texel found strictly inside two faces: (x, y, first face, second face).
    pub overlap: Option<(usize, usize, u32, u32)>,
}

/// The uv of texel (x, y)'s centre in an n × n atlas.
pub fn texel_uv(x: usize, y: usize, n: usize) -> Vec2 {
    Vec2::new(
        (x as f32 + 0.5) / n as f32,
        1.0 - (y as f32 + 0.5) / n as f32,
    )
}

/// Barycentric coordinates of `p` in the uv triangle (either winding); `None` if degenerate.
pub fn barycentric(t: [Vec2; 3], p: Vec2) -> Option<[f32; 3]> {
    let d = (t[1] - t[0]).perp_dot(t[2] - t[0]);
    if d.abs() < 1e-20 {
        return None;
    }
    let b1 = (p - t[0]).perp_dot(t[2] - t[0]) / d;
    let b2 = (t[1] - t[0]).perp_dot(p - t[0]) / d;
    Some([1.0 - b1 - b2, b1, b2])
}

impl Raster {
    /// Rasterises `mesh`'s uvs at `n` × `n`; a texel centre on an edge shared by two faces goes
    /// to the first face.
    pub fn new(mesh: &SurfaceMesh, n: usize) -> Raster {
        let mut face = vec![NONE; n * n];
        let mut bary = vec![[0.0f32; 3]; n * n];
        let mut overlap = None;
        let nf = n as f32;
        for f in 0..mesh.faces.len() {
            let t = mesh.uv_triangle(f);
            let lo = t[0].min(t[1]).min(t[2]);
            let hi = t[0].max(t[1]).max(t[2]);
            let x0 = ((lo.x * nf - 0.5).floor().max(0.0)) as usize;
            let x1 = ((hi.x * nf - 0.5).ceil().min(nf - 1.0)).max(0.0) as usize;
            let y0 = (((1.0 - hi.y) * nf - 0.5).floor().max(0.0)) as usize;
            let y1 = (((1.0 - lo.y) * nf - 0.5).ceil().min(nf - 1.0)).max(0.0) as usize;
            for y in y0..=y1 {
                for x in x0..=x1 {
                    let Some(b) = barycentric(t, texel_uv(x, y, n)) else {
                        continue;
                    };
                    let inside = b.iter().fold(f32::INFINITY, |m, &v| m.min(v));
                    if inside < -1e-6 {
                        continue;
                    }
                    let i = y * n + x;
                    if face[i] == NONE {
                        face[i] = f as u32;
                        bary[i] = b;
                    } else if overlap.is_none() && inside > 1e-3 {
                        let bo = bary[i].iter().fold(f32::INFINITY, |m, &v| m.min(v));
                        if bo > 1e-3 {
                            overlap = Some((x, y, face[i], f as u32));
                        }
                    }
                }
            }
        }
        Raster {
            n,
            face,
            bary,
            overlap,
        }
    }
}

/// The surface samples of an atlas and their neighbourhoods on the surface.
pub struct Mcgim {
    /// Texels along each side of the atlas.
    pub n: usize,
    /// Per atlas texel (row-major), its sample index or [`NONE`] (gutter).
    pub index: Vec<u32>,
    /// Per sample, its atlas texel.
    pub texel: Vec<u32>,
    /// Per sample, its face.
    pub face: Vec<u32>,
    /// Per sample, its chart (faces joined by shared uv edges).
    pub chart: Vec<u32>,
    /// Per sample, its centre's atlas uv.
    pub uv: Vec<Vec2>,
    /// Per sample, its position on the surface.
    pub position: Vec<Vec3>,
    /// Per sample, the unit normal (the face's).
    pub normal: Vec<Vec3>,
    /// Per sample, the unit tangent along the orientation field.
    pub tangent: Vec<Vec3>,
    /// Per sample, normal × tangent.
    pub bitangent: Vec<Vec3>,
    /// Per sample, the samples one texel step away along +x, −x, +y (down a row), −y on the
    /// surface, across seams where needed; [`NONE`] past a mesh boundary.
    pub neighbours: Vec<[u32; 4]>,
    /// Mean surface length of an atlas texel's side: √(area / samples).
    pub texel_world: f32,
    /// Number of charts.
    pub charts: usize,
    /// Per face, its chart.
    pub face_chart: Vec<u32>,
    /// The mesh's face adjacency, for walks over it (gutters, seams).
    pub adjacency: Adjacency,
}

impl Mcgim {
    /// Samples `mesh`'s atlas at `n` × `n` with tangents along `field`.
    pub fn new(mesh: &SurfaceMesh, n: usize, field: &Field) -> Mcgim {
        let raster = Raster::new(mesh, n);
        let adjacency = mesh.adjacency();
        let (face_chart, charts) = charts(mesh, &adjacency);
        let walker = Walker::new(mesh, &adjacency);
        let mut index = vec![NONE; n * n];
        let mut texel = Vec::new();
        for (i, &f) in raster.face.iter().enumerate() {
            if f != NONE {
                index[i] = texel.len() as u32;
                texel.push(i as u32);
            }
        }
        let face: Vec<u32> = texel.iter().map(|&i| raster.face[i as usize]).collect();
        let chart: Vec<u32> = face.iter().map(|&f| face_chart[f as usize]).collect();
        let uv: Vec<Vec2> = texel
            .iter()
            .map(|&i| texel_uv(i as usize % n, i as usize / n, n))
            .collect();
        let position: Vec<Vec3> = texel
            .iter()
            .zip(&face)
            .map(|(&i, &f)| {
                let b = raster.bary[i as usize];
                let p = mesh.triangle(f as usize);
                p[0] * b[0] + p[1] * b[1] + p[2] * b[2]
            })
            .collect();
        let normal: Vec<Vec3> = face
            .iter()
            .map(|&f| {
                let [a, b, c] = mesh.triangle(f as usize);
                (b - a).cross(c - a).normalize_or(Vec3::Z)
            })
            .collect();
        let (tangent, bitangent): (Vec<Vec3>, Vec<Vec3>) = position
            .par_iter()
            .zip(&normal)
            .map(|(&p, &nrm)| {
                let t = field.tangent(p, nrm);
                (t, nrm.cross(t))
            })
            .unzip();
        let step = 1.0 / n as f32;
        let steps = [
            ([1i64, 0], Vec2::new(step, 0.0)),
            ([-1, 0], Vec2::new(-step, 0.0)),
            ([0, 1], Vec2::new(0.0, -step)),
            ([0, -1], Vec2::new(0.0, step)),
        ];
        let neighbours: Vec<[u32; 4]> = (0..texel.len())
            .into_par_iter()
            .map(|s| {
                let t = texel[s] as usize;
                let (x, y) = ((t % n) as i64, (t / n) as i64);
                steps.map(|(d, duv)| {
                    let (qx, qy) = (x + d[0], y + d[1]);
                    if (0..n as i64).contains(&qx) && (0..n as i64).contains(&qy) {
                        let q = index[qy as usize * n + qx as usize];
                        if q != NONE && chart[q as usize] == chart[s] {
                            return q;
                        }
                    }
                    // Off the chart: walk the step over the surface.
                    match walker.walk(face[s] as usize, uv[s], uv[s] + duv) {
                        Some((g, at)) => nearest_sample(&index, &chart, &face_chart, n, g, at)
                            .filter(|&q| q != s as u32)
                            .unwrap_or(NONE),
                        None => NONE,
                    }
                })
            })
            .collect();
        let texel_world = (mesh.total_area() / texel.len().max(1) as f64).sqrt() as f32;
        Mcgim {
            n,
            index,
            texel,
            face,
            chart,
            uv,
            position,
            normal,
            tangent,
            bitangent,
            neighbours,
            texel_world,
            charts,
            face_chart,
            adjacency,
        }
    }

    /// Number of surface samples.
    pub fn len(&self) -> usize {
        self.texel.len()
    }

    /// Whether the atlas has no samples.
    pub fn is_empty(&self) -> bool {
        self.texel.is_empty()
    }

    /// The step from sample `p` to sample `q` in `p`'s tangent frame, in surface units.
    pub fn offset(&self, p: usize, q: usize) -> Vec2 {
        let d = self.position[q] - self.position[p];
        Vec2::new(d.dot(self.tangent[p]), d.dot(self.bitangent[p]))
    }
}

/// The sample of `g`'s chart nearest uv `at`: the texel under it, or the nearest of the chart's
/// texels around it (a landing point between texel centres near the chart's edge).
pub(crate) fn nearest_sample(
    index: &[u32],
    chart: &[u32],
    face_chart: &[u32],
    n: usize,
    g: usize,
    at: Vec2,
) -> Option<u32> {
    let want = face_chart[g];
    let (fx, fy) = (at.x * n as f32 - 0.5, (1.0 - at.y) * n as f32 - 0.5);
    let (cx, cy) = (fx.round() as i64, fy.round() as i64);
    let mut best: Option<(f32, u32)> = None;
    for dy in -1..=1 {
        for dx in -1..=1 {
            let (x, y) = (cx + dx, cy + dy);
            if !(0..n as i64).contains(&x) || !(0..n as i64).contains(&y) {
                continue;
            }
            let q = index[y as usize * n + x as usize];
            if q == NONE || chart[q as usize] != want {
                continue;
            }
            let d = (x as f32 - fx).powi(2) + (y as f32 - fy).powi(2);
            if best.is_none_or(|b| d < b.0) {
                best = Some((d, q));
            }
        }
    }
    best.map(|b| b.1)
}

/// Charts: faces joined across edges whose two uv ends agree on both sides.
pub fn charts(mesh: &SurfaceMesh, adjacency: &Adjacency) -> (Vec<u32>, usize) {
    let nf = mesh.faces.len();
    let mut parent: Vec<u32> = (0..nf as u32).collect();
    fn root(p: &mut [u32], mut i: u32) -> u32 {
        while p[i as usize] != i {
            p[i as usize] = p[p[i as usize] as usize];
            i = p[i as usize];
        }
        i
    }
    for f in 0..nf {
        for e in 0..3 {
            let Some((g, ge)) = adjacency.across[f][e] else {
                continue;
            };
            if super::walk::shares_uv_edge(mesh, f, e, g as usize, ge as usize) {
                let (a, b) = (root(&mut parent, f as u32), root(&mut parent, g));
                if a != b {
                    parent[a.max(b) as usize] = a.min(b);
                }
            }
        }
    }
    let mut id = vec![NONE; nf];
    let mut count = 0u32;
    let mut out = vec![0u32; nf];
    for (f, o) in out.iter_mut().enumerate() {
        let r = root(&mut parent, f as u32) as usize;
        if id[r] == NONE {
            id[r] = count;
            count += 1;
        }
        *o = id[r];
    }
    (out, count as usize)
}
