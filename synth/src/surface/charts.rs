//! Chart segmentation for generated atlases: faces are grouped by the axis their normal is
//! closest to (±x, ±y, ±z), the grouping is smoothed so that lone faces join their neighbours,
//! and each connected group is a chart. Every chart's normals then lie within about 55° of
//! one axis, so a chart flattens with little distortion and, projected on its axis, without
//! flips — the fallback when its conformal map folds or overlaps.

use super::mesh::{Adjacency, SurfaceMesh};
use glam::Vec3;

/// The six chart axes.
pub const AXES: [Vec3; 6] = [
    Vec3::X,
    Vec3::NEG_X,
    Vec3::Y,
    Vec3::NEG_Y,
    Vec3::Z,
    Vec3::NEG_Z,
];

/// Passes of the smoothing that moves a face to the axis of two or more of its neighbours.
const SMOOTHING_PASSES: usize = 3;

/// A face may join a neighbour's axis only while its normal stays this close to it (cosine).
const JOIN_COSINE: f32 = 0.2;

/// Per face, its axis index into [`AXES`].
pub fn axes(mesh: &SurfaceMesh, adjacency: &Adjacency) -> Vec<u8> {
    let normals: Vec<Vec3> = (0..mesh.faces.len())
        .map(|f| {
            let [a, b, c] = mesh.triangle(f);
            (b - a).cross(c - a).normalize_or_zero()
        })
        .collect();
    let mut axis: Vec<u8> = normals
        .iter()
        .map(|n| {
            (0..6)
                .max_by(|&a, &b| n.dot(AXES[a]).total_cmp(&n.dot(AXES[b])))
                .unwrap_or(0) as u8
        })
        .collect();
    for _ in 0..SMOOTHING_PASSES {
        let before = axis.clone();
        for f in 0..mesh.faces.len() {
            let around: Vec<u8> = adjacency.across[f]
                .iter()
                .flatten()
                .map(|&(g, _)| before[g as usize])
                .collect();
            for &b in &around {
                if b != before[f]
                    && around.iter().filter(|&&x| x == b).count() >= 2
                    && normals[f].dot(AXES[b as usize]) > JOIN_COSINE
                {
                    axis[f] = b;
                    break;
                }
            }
        }
    }
    axis
}

/// Per face, its chart: connected faces of one axis. Returns the charts' faces, in order of
/// their first face.
pub fn segment(mesh: &SurfaceMesh, adjacency: &Adjacency) -> (Vec<u8>, Vec<Vec<u32>>) {
    let axis = axes(mesh, adjacency);
    let nf = mesh.faces.len();
    let mut chart = vec![u32::MAX; nf];
    let mut charts: Vec<Vec<u32>> = Vec::new();
    for start in 0..nf {
        if chart[start] != u32::MAX {
            continue;
        }
        let id = charts.len() as u32;
        let mut faces = vec![start as u32];
        chart[start] = id;
        let mut head = 0;
        while head < faces.len() {
            let f = faces[head] as usize;
            head += 1;
            for &(g, _) in adjacency.across[f].iter().flatten() {
                let g = g as usize;
                if chart[g] == u32::MAX && axis[g] == axis[f] {
                    chart[g] = id;
                    faces.push(g as u32);
                }
            }
        }
        charts.push(faces);
    }
    (axis, charts)
}
