//! Inner nodes of the wide BVH: four or eight children's boxes, lane by lane, and the slab
//! test of one ray against all of them at once.
//!
//! [`Node4`] tests four boxes in a glam `Vec4` (SSE2 on every x86-64). [`Node8`] tests eight
//! in an AVX2 register; a tree of them is only built where the CPU has AVX2 (checked at run
//! time by [`super::wide_bvh::WideTree::build`]), so the binary runs on any x86-64.

use super::triangle4::Ray4;
use glam::{Vec3A, Vec4};

/// Far distances are scaled up by 1 + 2γ₃ (pbrt's bound on the slab test's rounding) so a
/// box is never missed by rounding.
pub const FAR_SCALE: f32 =
    1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// An inner node of some width: built from its children's boxes, entered by a ray.
pub trait WideNode: Copy {
    /// Children per node.
    const WIDTH: usize;
    /// Entry distances, one per lane.
    type Distances: Copy + std::ops::Index<usize, Output = f32>;
    /// A node over children with boxes `boxes` (min, max), every entry `empty` until set;
    /// slots past `boxes.len()` get an empty box.
    fn new(boxes: &[(Vec3A, Vec3A)], empty: u32) -> Self;
    /// Which children `r` enters before `tmax` (a bit per lane) and where it enters them.
    fn enter(&self, r: &Ray4, tmax: f32) -> (u32, Self::Distances);
    /// Child `i`'s entry.
    fn child(&self, i: usize) -> u32;
    /// Sets child `i`'s entry.
    fn set_child(&mut self, i: usize, entry: u32);
}

/// The six bound rows (min x, max x, min y, max y, min z, max z) of up to `W` boxes, empty
/// slots holding the inverted box (+∞, −∞), which no ray with a finite origin enters.
fn rows<const W: usize>(boxes: &[(Vec3A, Vec3A)]) -> [[f32; W]; 6] {
    assert!(boxes.len() <= W, "{} boxes in a node of {W}", boxes.len());
    let mut rows = [[0.0; W]; 6];
    for (i, row) in rows.iter_mut().enumerate() {
        let inf = if i % 2 == 0 {
            f32::INFINITY
        } else {
            -f32::INFINITY
        };
        for (slot, v) in row.iter_mut().enumerate() {
            *v = boxes.get(slot).map_or(
                inf,
                |(lo, hi)| if i % 2 == 0 { lo[i / 2] } else { hi[i / 2] },
            );
        }
    }
    rows
}

/// Four children, tested in the four lanes of a `Vec4`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Node4 {
    bounds: [Vec4; 6],
    child: [u32; 4],
}

impl WideNode for Node4 {
    const WIDTH: usize = 4;
    type Distances = [f32; 4];

    fn new(boxes: &[(Vec3A, Vec3A)], empty: u32) -> Node4 {
        Node4 {
            bounds: rows::<4>(boxes).map(Vec4::from_array),
            child: [empty; 4],
        }
    }

    #[inline(always)]
    fn enter(&self, r: &Ray4, tmax: f32) -> (u32, [f32; 4]) {
        let b = &self.bounds;
        let slab = |axis: usize| {
            let near = (b[r.near[axis]] - r.o[axis]) * r.inv_d[axis];
            let far = (b[r.near[axis] ^ 1] - r.o[axis]) * r.inv_d[axis];
            (near, far)
        };
        let (nx, fx) = slab(0);
        let (ny, fy) = slab(1);
        let (nz, fz) = slab(2);
        // A NaN slab (0 × ∞ for a ray in a box's plane) gives way to the other operand: the
        // test stays conservative.
        let tnear = nx.max(ny.max(nz.max(Vec4::splat(r.tmin))));
        let tfar = fx.min(fy.min(fz.min(Vec4::splat(tmax)))) * FAR_SCALE;
        (tnear.cmple(tfar).bitmask(), tnear.to_array())
    }

    #[inline(always)]
    fn child(&self, i: usize) -> u32 {
        self.child[i]
    }

    fn set_child(&mut self, i: usize, entry: u32) {
        self.child[i] = entry;
    }
}

/// Eight children, tested in one AVX2 register. Only ever built on CPUs with AVX2.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Node8 {
    bounds: [[f32; 8]; 6],
    child: [u32; 8],
}

impl WideNode for Node8 {
    const WIDTH: usize = 8;
    type Distances = [f32; 8];

    fn new(boxes: &[(Vec3A, Vec3A)], empty: u32) -> Node8 {
        Node8 {
            bounds: rows::<8>(boxes),
            child: [empty; 8],
        }
    }

    /// The AVX2 slab test (in `enter8`, compiled for AVX2).
    #[inline(always)]
    fn enter(&self, r: &Ray4, tmax: f32) -> (u32, [f32; 8]) {
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a tree of Node8 is only built after `is_x86_feature_detected!("avx2")`
        // (WideTree::build).
        unsafe {
            enter8(self, r, tmax)
        }
        #[cfg(not(target_arch = "x86_64"))]
        unreachable!("8-wide nodes are built only on x86-64 with AVX2")
    }

    #[inline(always)]
    fn child(&self, i: usize) -> u32 {
        self.child[i]
    }

    fn set_child(&mut self, i: usize, entry: u32) {
        self.child[i] = entry;
    }
}

/// [`Node8::enter`] in AVX2, with no closures, so that it inlines into the AVX2-compiled
/// traversal (`wide_bvh`'s `*_avx2`).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn enter8(node: &Node8, r: &Ray4, tmax: f32) -> (u32, [f32; 8]) {
    use std::arch::x86_64::*;
    let b = &node.bounds;
    // SAFETY (loads): each bounds row is 32 bytes inside a 64-aligned node, so 32-aligned.
    let row = |i: usize| unsafe { _mm256_load_ps(b[i].as_ptr()) };
    let [ox, oy, oz] = [r.o[0].x, r.o[1].x, r.o[2].x].map(|v| _mm256_set1_ps(v));
    let [ix, iy, iz] = [r.inv_d[0].x, r.inv_d[1].x, r.inv_d[2].x].map(|v| _mm256_set1_ps(v));
    let [nx, ny, nz] = r.near;
    let tnx = _mm256_mul_ps(_mm256_sub_ps(row(nx), ox), ix);
    let tfx = _mm256_mul_ps(_mm256_sub_ps(row(nx ^ 1), ox), ix);
    let tny = _mm256_mul_ps(_mm256_sub_ps(row(ny), oy), iy);
    let tfy = _mm256_mul_ps(_mm256_sub_ps(row(ny ^ 1), oy), iy);
    let tnz = _mm256_mul_ps(_mm256_sub_ps(row(nz), oz), iz);
    let tfz = _mm256_mul_ps(_mm256_sub_ps(row(nz ^ 1), oz), iz);
    // max/min return the second operand when either is NaN: conservative.
    let tnear = _mm256_max_ps(
        tnx,
        _mm256_max_ps(tny, _mm256_max_ps(tnz, _mm256_set1_ps(r.tmin))),
    );
    let tfar = _mm256_mul_ps(
        _mm256_min_ps(
            tfx,
            _mm256_min_ps(tfy, _mm256_min_ps(tfz, _mm256_set1_ps(tmax))),
        ),
        _mm256_set1_ps(FAR_SCALE),
    );
    let mask = _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(tnear, tfar)) as u32;
    let mut t = [0.0f32; 8];
    // SAFETY: t has room for eight floats.
    unsafe { _mm256_storeu_ps(t.as_mut_ptr(), tnear) };
    (mask, t)
}
