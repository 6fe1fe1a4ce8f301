//! Least squares conformal maps (Lévy et al. 2002): the flattening of a disc-like piece of
//! surface that is as close to conformal (angle-preserving) as least squares allows. Per
//! triangle, with corners z_j in an orthonormal frame of its plane and complex unknowns U_j,
//! the residual Σ_j (z_{j+2} − z_{j+1}) U_j / √(2A) vanishes exactly for a similarity; two
//! pinned vertices fix the similarity left free. The sparse least-squares problem is solved by
//! faer's sparse QR.

use faer::linalg::solvers::SolveLstsq;
use faer::sparse::{SparseColMat, Triplet};
use glam::{Vec2, Vec3};

/// The LSCM flattening of the triangles `faces` (indices into `positions`), with the two
/// vertices farthest apart along the piece's longest extent pinned; `None` when the piece has
/// fewer than two distinct vertices, no area, or the solve fails. Unused vertices get (0, 0).
pub fn flatten(positions: &[Vec3], faces: &[[u32; 3]]) -> Option<Vec<Vec2>> {
    let nv = positions.len();
    let mut used = vec![false; nv];
    for f in faces {
        for &i in f {
            used[i as usize] = true;
        }
    }
    // Pins: the extreme vertices along the bounding box's longest axis.
    let (lo, hi) = positions.iter().zip(&used).filter(|(_, &u)| u).fold(
        (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
        |(l, h), (p, _)| (l.min(*p), h.max(*p)),
    );
    let ext = hi - lo;
    let axis = if ext.x >= ext.y && ext.x >= ext.z {
        0
    } else if ext.y >= ext.z {
        1
    } else {
        2
    };
    let candidates = || (0..nv).filter(|&i| used[i]);
    let p0 = candidates().min_by(|&a, &b| positions[a][axis].total_cmp(&positions[b][axis]))?;
    let p1 = candidates().max_by(|&a, &b| positions[a][axis].total_cmp(&positions[b][axis]))?;
    if p0 == p1 || positions[p0] == positions[p1] {
        return None;
    }
    // Unknown columns: (u, v) of every used vertex but the pins.
    let mut col = vec![usize::MAX; nv];
    let mut free = 0;
    for i in candidates() {
        if i != p0 && i != p1 {
            col[i] = free;
            free += 1;
        }
    }
    let pin = |i: usize| -> Option<Vec2> {
        if i == p0 {
            Some(Vec2::ZERO)
        } else if i == p1 {
            Some(Vec2::new((positions[p1] - positions[p0]).length(), 0.0))
        } else {
            None
        }
    };
    let mut triplets: Vec<Triplet<usize, usize, f64>> = Vec::with_capacity(faces.len() * 12);
    let mut rhs: Vec<f64> = Vec::with_capacity(faces.len() * 2);
    let mut rows = 0;
    for f in faces {
        let [a, b, c] = f.map(|i| positions[i as usize]);
        let n = (b - a).cross(c - a);
        let area2 = n.length();
        if area2.is_nan() || area2 <= 1e-30 {
            continue;
        }
        let ex = (b - a).normalize();
        let ey = n.normalize().cross(ex);
        let z = [a, b, c].map(|p| Vec2::new((p - a).dot(ex), (p - a).dot(ey)));
        let s = 1.0 / (area2 as f64).sqrt();
        let (mut r_re, mut r_im) = (0.0f64, 0.0f64);
        for j in 0..3 {
            let w = z[(j + 2) % 3] - z[(j + 1) % 3];
            let (wa, wb) = (w.x as f64 * s, w.y as f64 * s);
            let i = f[j] as usize;
            // (wa + i wb)(u + i v) = (wa u − wb v) + i (wb u + wa v)
            match pin(i) {
                Some(p) => {
                    let (u, v) = (p.x as f64, p.y as f64);
                    r_re -= wa * u - wb * v;
                    r_im -= wb * u + wa * v;
                }
                None => {
                    let (cu, cv) = (2 * col[i], 2 * col[i] + 1);
                    triplets.push(Triplet::new(rows, cu, wa));
                    triplets.push(Triplet::new(rows, cv, -wb));
                    triplets.push(Triplet::new(rows + 1, cu, wb));
                    triplets.push(Triplet::new(rows + 1, cv, wa));
                }
            }
        }
        rhs.push(r_re);
        rhs.push(r_im);
        rows += 2;
    }
    let unknowns = 2 * free;
    let mut out = vec![Vec2::ZERO; nv];
    out[p0] = pin(p0)?;
    out[p1] = pin(p1)?;
    if unknowns == 0 {
        return Some(out);
    }
    if rows < unknowns {
        return None;
    }
    let a = SparseColMat::<usize, f64>::try_new_from_triplets(rows, unknowns, &triplets).ok()?;
    let qr = a.sp_qr().ok()?;
    let mut b = faer::Mat::<f64>::from_fn(rows, 1, |i, _| rhs[i]);
    qr.solve_lstsq_in_place(b.as_mut());
    for i in candidates() {
        if col[i] != usize::MAX {
            let (u, v) = (b[(2 * col[i], 0)], b[(2 * col[i] + 1, 0)]);
            if !(u.is_finite() && v.is_finite()) {
                return None;
            }
            out[i] = Vec2::new(u as f32, v as f32);
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_planar_piece_is_flattened_by_a_similarity() {
        // A bent-free 5 × 5 grid in a tilted plane: LSCM must reproduce it up to a similarity,
        // so every triangle keeps its shape (angles) and all scale by one factor.
        let (e1, e2) = (
            Vec3::new(1.0, 0.5, 0.2).normalize(),
            Vec3::new(-0.3, 0.4, 1.0),
        );
        let e2 = (e2 - e1 * e2.dot(e1)).normalize();
        let mut pos = Vec::new();
        for j in 0..5 {
            for i in 0..5 {
                let (x, y) = (i as f32 + 0.3 * (j % 2) as f32, j as f32 * 0.8);
                pos.push(e1 * x + e2 * y);
            }
        }
        let mut faces = Vec::new();
        for j in 0..4u32 {
            for i in 0..4u32 {
                let a = j * 5 + i;
                faces.push([a, a + 1, a + 6]);
                faces.push([a, a + 6, a + 5]);
            }
        }
        let uv = flatten(&pos, &faces).unwrap();
        let scale = (uv[1] - uv[0]).length() / (pos[1] - pos[0]).length();
        for f in &faces {
            for k in 0..3 {
                let (a, b) = (f[k] as usize, f[(k + 1) % 3] as usize);
                let l3 = (pos[b] - pos[a]).length();
                let l2 = (uv[b] - uv[a]).length();
                assert!(
                    (l2 - scale * l3).abs() < 1e-3 * l3,
                    "edge {a}-{b}: {l2} vs {}",
                    scale * l3
                );
            }
        }
    }

    #[test]
    fn a_cone_is_flattened_without_flips() {
        // A cone's side (a fan around the apex), a developable surface: no triangle flips.
        let mut pos = vec![Vec3::new(0.0, 0.0, 1.0)];
        let k = 12;
        for i in 0..=k {
            let t = i as f32 / k as f32 * 4.0;
            pos.push(Vec3::new(t.cos(), t.sin(), 0.0));
        }
        let faces: Vec<[u32; 3]> = (1..=k as u32).map(|i| [0, i, i + 1]).collect();
        let uv = flatten(&pos, &faces).unwrap();
        let signs: Vec<bool> = faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| uv[i as usize]);
                (b - a).perp_dot(c - a) > 0.0
            })
            .collect();
        assert!(signs.iter().all(|&s| s == signs[0]), "{signs:?}");
    }
}
