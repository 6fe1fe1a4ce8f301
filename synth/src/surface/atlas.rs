//! Texture atlases: checking a mesh's own uvs, and generating an atlas when they do not form
//! one.
//!
//! Generation is written here. The crate the issue suggested, `xatlas-rs` 0.1.3 (the only
//! atlas generator on crates.io, bundling xatlas's C++), does not link on Linux: its
//! pre-generated bindings name the C++ functions by their MSVC-mangled symbols. Segmentation
//! ([`charts`]), least squares conformal maps ([`super::lscm`], faer's sparse QR) and shelf
//! packing ([`pack`]) are each small; the result is checked like a user's own atlas.

use super::mcgim::Raster;
use super::mesh::SurfaceMesh;
use super::{charts, pack};
use crate::{Error, Result};
use glam::{Vec2, Vec3};
use rayon::prelude::*;
use std::collections::HashMap;

/// How to build an atlas.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AtlasOptions {
    /// Texels along each side of the atlas the charts are packed for.
    pub resolution: usize,
    /// Empty texels kept between charts (gutter for filtering).
    pub padding: usize,
}

impl Default for AtlasOptions {
    fn default() -> Self {
        AtlasOptions {
            resolution: 1024,
            padding: 4,
        }
    }
}

/// Why a mesh's own uvs are not an atlas, or `None` when they are one at `resolution`: uvs
/// present, inside [0, 1]², every face of positive uv area, and no texel centre inside two faces.
pub fn atlas_problem(mesh: &SurfaceMesh, resolution: usize) -> Option<String> {
    if mesh.uvs.is_empty() {
        return Some("the mesh has no uvs".into());
    }
    if let Some(i) = mesh
        .uvs
        .iter()
        .position(|t| !(0.0..=1.0).contains(&t.x) || !(0.0..=1.0).contains(&t.y))
    {
        let t = mesh.uvs[i];
        return Some(format!("uv {i} ({}, {}) is outside [0, 1]²", t.x, t.y));
    }
    for f in 0..mesh.faces.len() {
        if uv_flat(mesh.uv_triangle(f)) && !space_flat(mesh.triangle(f)) {
            return Some(format!("face {f} has no area in uv"));
        }
    }
    let raster = Raster::new(mesh, resolution);
    raster
        .overlap
        .map(|(x, y, f, g)| format!("faces {f} and {g} overlap in uv at texel ({x}, {y})"))
}

/// Whether a uv triangle is degenerate, judged by shape (area against the longest edge
/// squared), so that small but well-shaped faces pass at any scale.
fn uv_flat([a, b, c]: [Vec2; 3]) -> bool {
    let long = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    (0.5 * (b - a).perp_dot(c - a)).abs() <= 1e-7 * long
}

/// Whether a triangle in space is degenerate (a sliver or a point), by the same kind of test.
fn space_flat([p, q, r]: [Vec3; 3]) -> bool {
    let long = (q - p)
        .length_squared()
        .max((r - q).length_squared())
        .max((p - r).length_squared());
    0.5 * (q - p).cross(r - p).length() <= 1e-4 * long
}

/// The mesh with a new atlas packed for `o.resolution` texels with `o.padding` texels between
/// charts: charts by [`charts::segment`], each flattened by LSCM (or, where that folds or
/// overlaps, projected on its axis; a chart that overlaps even so is halved until it does
/// not), scaled to its surface area, and packed by [`pack::pack`]. Vertices are split where
/// charts meet.
pub fn generate(mesh: &SurfaceMesh, o: &AtlasOptions) -> Result<SurfaceMesh> {
    mesh.check("mesh")?;
    if !(16..=16384).contains(&o.resolution) {
        return Err(Error::Param(format!(
            "atlas resolution {} must be within 16–16384",
            o.resolution
        )));
    }
    if o.padding > o.resolution / 8 {
        return Err(Error::Param(format!(
            "padding {} must be at most an eighth of the resolution {}",
            o.padding, o.resolution
        )));
    }
    let adjacency = mesh.adjacency();
    let weld = mesh.weld();
    let (axis, groups) = charts::segment(mesh, &adjacency);
    // A first density guess, for the overlap checks of single charts.
    let density = (0.6 * (o.resolution * o.resolution) as f64 / mesh.total_area()).sqrt() as f32;
    let flat: Vec<Vec<Chart>> = groups
        .par_iter()
        .map(|faces| {
            flatten_chart(
                mesh,
                &adjacency,
                &weld,
                faces,
                axis[faces[0] as usize],
                density,
                0,
            )
        })
        .collect();
    let flat: Vec<Chart> = flat.into_iter().flatten().collect();
    let sizes: Vec<Vec2> = flat.iter().map(|c| c.hi - c.lo).collect();
    let (density, places) = pack::pack(&sizes, o.resolution, o.padding);
    if density.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Err(Error::Param(format!(
            "{} charts do not fit in a {}² atlas with padding {}",
            flat.len(),
            o.resolution,
            o.padding
        )));
    }
    let n = o.resolution as f32;
    let mut out = SurfaceMesh::default();
    let mut faces = vec![[0u32; 3]; mesh.faces.len()];
    for (c, p) in flat.iter().zip(&places) {
        let base = out.positions.len() as u32;
        for (&v, &uv) in c.vertices.iter().zip(&c.uvs) {
            out.positions.push(mesh.positions[v as usize]);
            let mut t = (uv - c.lo) * density;
            if p.turned {
                // Turned a quarter about the box: x ↦ y, y ↦ (height − x).
                t = Vec2::new(t.y, (c.hi.x - c.lo.x) * density - t.x);
            }
            out.uvs.push((t + p.offset + Vec2::splat(0.5)) / n);
        }
        for (&f, local) in c.faces.iter().zip(&c.local) {
            faces[f as usize] = local.map(|i| i + base);
        }
    }
    out.faces = faces;
    // Faces far smaller than the rest (a texel's millionth) collapse in f32 uvs: say so.
    if let Some(why) = atlas_problem(&out, o.resolution) {
        return Err(Error::Param(format!(
            "no atlas can be built at {}²: {why} (faces too small beside the largest)",
            o.resolution
        )));
    }
    Ok(out)
}

/// One flattened chart: its faces (mesh indices) with corners as chart vertices, each chart
/// vertex's mesh vertex and uv (world units), and the uv bounds.
struct Chart {
    faces: Vec<u32>,
    local: Vec<[u32; 3]>,
    vertices: Vec<u32>,
    uvs: Vec<Vec2>,
    lo: Vec2,
    hi: Vec2,
}

/// Deepest halving of a chart that still overlaps (2^12 pieces).
const MAX_SPLITS: usize = 12;

fn flatten_chart(
    mesh: &SurfaceMesh,
    adjacency: &super::mesh::Adjacency,
    weld: &[u32],
    faces: &[u32],
    axis: u8,
    density: f32,
    depth: usize,
) -> Vec<Chart> {
    // Chart vertices: one per welded position.
    let mut index: HashMap<u32, u32> = HashMap::new();
    let mut vertices: Vec<u32> = Vec::new();
    let local: Vec<[u32; 3]> = faces
        .iter()
        .map(|&f| {
            mesh.faces[f as usize].map(|v| {
                let next = vertices.len() as u32;
                *index.entry(weld[v as usize]).or_insert_with(|| {
                    vertices.push(v);
                    next
                })
            })
        })
        .collect();
    let positions: Vec<Vec3> = vertices
        .iter()
        .map(|&v| mesh.positions[v as usize])
        .collect();
    let area3: f64 = local
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| positions[i as usize]);
            0.5 * (b - a).cross(c - a).length() as f64
        })
        .sum();
    let try_uvs = |uvs: Vec<Vec2>| -> Option<Chart> {
        let uv_area: f64 = local
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| uvs[i as usize]);
                0.5 * (b - a).perp_dot(c - a) as f64
            })
            .sum();
        if uv_area.is_nan() || uv_area <= 0.0 {
            return None;
        }
        let scale = if area3 > 0.0 {
            (area3 / uv_area).sqrt() as f32
        } else {
            1.0
        };
        let uvs: Vec<Vec2> = uvs.iter().map(|&t| t * scale).collect();
        // Every face keeps its orientation and its area (none folds over or collapses)...
        for t in &local {
            let [a, b, c] = t.map(|i| uvs[i as usize]);
            let [p, q, r] = t.map(|i| positions[i as usize]);
            if !space_flat([p, q, r]) && ((b - a).perp_dot(c - a) < 0.0 || uv_flat([a, b, c])) {
                return None;
            }
        }
        let (lo, hi) = uvs.iter().fold(
            (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
            |(l, h), &t| (l.min(t), h.max(t)),
        );
        // ...and no two faces cover one texel at the atlas's density.
        let side = ((hi - lo).max_element() * density)
            .ceil()
            .clamp(4.0, 2048.0) as usize;
        let span = (hi - lo).max_element().max(1e-30);
        let check = SurfaceMesh {
            positions: positions.clone(),
            uvs: uvs
                .iter()
                .map(|&t| (t - lo) / span * 0.999 + Vec2::splat(0.0005))
                .collect(),
            faces: local.clone(),
        };
        if Raster::new(&check, side).overlap.is_some() {
            return None;
        }
        Some(Chart {
            faces: faces.to_vec(),
            local: local.clone(),
            vertices: vertices.clone(),
            uvs,
            lo,
            hi,
        })
    };
    let conformal = super::lscm::flatten(&positions, &local);
    if let Some(c) = conformal.and_then(try_uvs) {
        return vec![c];
    }
    let a = charts::AXES[axis as usize];
    let (u, v) = (
        a.any_orthonormal_vector(),
        a.cross(a.any_orthonormal_vector()),
    );
    let projected: Vec<Vec2> = positions
        .iter()
        .map(|p| Vec2::new(p.dot(u), p.dot(v)))
        .collect();
    if let Some(c) = try_uvs(projected) {
        return vec![c];
    }
    if faces.len() == 1
        && local[0]
            .iter()
            .collect::<std::collections::BTreeSet<_>>()
            .len()
            == 3
    {
        // A single face laid out in its own plane, exactly.
        if let Some(c) = try_uvs(own_plane(&positions, local[0])) {
            return vec![c];
        }
    }
    if depth >= MAX_SPLITS || faces.len() < 2 {
        // Reaching here means degenerate faces: project anyway.
        let uvs: Vec<Vec2> = positions
            .iter()
            .map(|p| Vec2::new(p.dot(u), p.dot(v)))
            .collect();
        let (lo, hi) = uvs.iter().fold(
            (Vec2::splat(f32::INFINITY), Vec2::splat(f32::NEG_INFINITY)),
            |(l, h), &t| (l.min(t), h.max(t)),
        );
        return vec![Chart {
            faces: faces.to_vec(),
            local,
            vertices,
            uvs,
            lo,
            hi: hi.max(lo + Vec2::splat(1e-6)),
        }];
    }
    // Halve: the first half of the faces in breadth-first order from the first face.
    let (first, second) = halves(adjacency, faces);
    let mut out = flatten_chart(mesh, adjacency, weld, &first, axis, density, depth + 1);
    out.extend(flatten_chart(
        mesh,
        adjacency,
        weld,
        &second,
        axis,
        density,
        depth + 1,
    ));
    out
}

/// Uvs of one triangle's three vertices in its own plane (a at 0, b along +x), counter-clockwise.
fn own_plane(positions: &[Vec3], t: [u32; 3]) -> Vec<Vec2> {
    let [a, b, c] = t.map(|i| positions[i as usize]);
    let x = (b - a).normalize_or_zero();
    let n = (b - a).cross(c - a);
    let y = n.cross(x).normalize_or_zero();
    let mut uvs = vec![Vec2::ZERO; positions.len()];
    for (&i, p) in t.iter().zip([a, b, c]) {
        uvs[i as usize] = Vec2::new((p - a).dot(x), (p - a).dot(y));
    }
    uvs
}

/// The chart's faces split in two connected-ish halves: breadth-first from its first face.
fn halves(adjacency: &super::mesh::Adjacency, faces: &[u32]) -> (Vec<u32>, Vec<u32>) {
    let set: HashMap<u32, ()> = faces.iter().map(|&f| (f, ())).collect();
    let mut seen: HashMap<u32, ()> = HashMap::new();
    let mut order = vec![faces[0]];
    seen.insert(faces[0], ());
    let mut head = 0;
    while order.len() < faces.len() {
        if head == order.len() {
            // Disconnected remainder: continue from its first face.
            let next = *faces
                .iter()
                .find(|f| !seen.contains_key(f))
                .unwrap_or(&faces[0]);
            seen.insert(next, ());
            order.push(next);
        }
        let f = order[head] as usize;
        head += 1;
        for &(g, _) in adjacency.across[f].iter().flatten() {
            if set.contains_key(&g) && seen.insert(g, ()).is_none() {
                order.push(g);
            }
        }
    }
    let half = order.len() / 2;
    (order[..half].to_vec(), order[half..].to_vec())
}
