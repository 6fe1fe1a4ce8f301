//! The wide BVH over triangles: obvhs builds the binary tree (PLOC, reinsertion), which is
//! collapsed here into nodes of four or eight children whose boxes are tested against a ray
//! at once ([`super::wide_node`]), with leaves of [`Triangle4`] packs tested four triangles
//! at a time. Its traversal, one ray at a time or several side by side, is in
//! [`super::wide_traversal`].
//!
//! Why: one N-wide box test replaces the log₂ N levels of a binary tree it collapses, and the
//! packed triangle test does four triangles for the price of about one. Children are visited
//! nearest first, and entries farther than the closest hit so far are skipped when popped.
//! Eight-wide nodes (one AVX2 register of boxes) are used where the CPU has AVX2, four-wide
//! (SSE2, every x86-64) elsewhere. Hand-written: obvhs's own wide layout (CWBVH) is built for
//! GPUs and traced slower here (BENCHMARKS.md), and no crate offers a CPU wide traversal over
//! obvhs's trees.

use super::triangle4::{Ray4, Triangle4};
use super::wide_node::{Node4, Node8, WideNode};
use glam::Vec3A;
use obvhs::bvh2::Bvh2;

/// Set in a child entry that is a leaf: bits 0–27 hold its first pack, bits 28–30 its pack
/// count less one.
pub(super) const LEAF: u32 = 1 << 31;
pub(super) const PACK_BITS: u32 = 28;
pub(super) const PACK_MASK: u32 = (1 << PACK_BITS) - 1;
/// Packs in one leaf at most: leaves of the binary tree are kept to 4 × this many triangles.
pub const MAX_LEAF_PACKS: usize = 8;
/// Child entry of a slot with no child: a leaf of the one empty pack, pack 0. Its box is
/// inverted, so only a ray with a NaN origin enters it, and then finds nothing.
const EMPTY: u32 = LEAF;
/// Stack entries kept on the call stack; deeper trees use a heap stack.
pub(super) const INLINE_STACK: usize = 128;

/// The wide tree of the width this CPU traces fastest.
pub enum WideTree {
    /// Four children per node (SSE2).
    Four(WideBvh<Node4>),
    /// Eight children per node; only built where the CPU has AVX2.
    Eight(WideBvh<Node8>),
}

impl WideTree {
    /// Collapses `bvh` into 8-wide nodes where the CPU has AVX2 and `allow_eight`, into
    /// 4-wide nodes otherwise. Returns the tree and its lanes (see [`WideBvh::build`]).
    pub fn build(bvh: &Bvh2, tris: &[[Vec3A; 3]], allow_eight: bool) -> (WideTree, Vec<u32>) {
        if allow_eight && has_avx2() {
            let (t, lanes) = WideBvh::build(bvh, tris);
            (WideTree::Eight(t), lanes)
        } else {
            let (t, lanes) = WideBvh::build(bvh, tris);
            (WideTree::Four(t), lanes)
        }
    }

    /// Bytes held: nodes and packs.
    pub fn bytes(&self) -> usize {
        match self {
            WideTree::Four(t) => t.bytes(),
            WideTree::Eight(t) => t.bytes(),
        }
    }

    /// The closest hit with distance in [tmin, tmax] as (distance, pack × 4 + lane).
    #[inline]
    pub fn closest(&self, r: &Ray4, tmax: f32) -> Option<(f32, u32)> {
        match self {
            WideTree::Four(t) => t.closest(r, tmax),
            // SAFETY: an 8-wide tree exists only where the CPU has AVX2.
            WideTree::Eight(t) => unsafe { t.closest_avx2(r, tmax) },
        }
    }

    /// The closest hits of `n` rays traced side by side ([`super::wide_traversal`]): `ray(i)`
    /// gives ray i and its tmax, `emit(i, hit)` takes its answer, bit for bit
    /// [`WideTree::closest`]'s.
    pub fn closest_batch(
        &self,
        n: usize,
        ray: impl Fn(usize) -> (Ray4, f32),
        emit: impl FnMut(usize, Option<(f32, u32)>),
    ) {
        match self {
            WideTree::Four(t) => t.closest_batch(n, ray, emit),
            // SAFETY: an 8-wide tree exists only where the CPU has AVX2.
            WideTree::Eight(t) => unsafe { t.closest_batch_avx2(n, ray, emit) },
        }
    }

    /// Whether anything meets `r` at a distance in [tmin, tmax]; stops at the first hit.
    #[inline]
    pub fn any(&self, r: &Ray4, tmax: f32) -> bool {
        match self {
            WideTree::Four(t) => t.any(r, tmax),
            // SAFETY: an 8-wide tree exists only where the CPU has AVX2.
            WideTree::Eight(t) => unsafe { t.any_avx2(r, tmax) },
        }
    }

    /// Whether each of `n` rays meets anything, traced side by side
    /// ([`super::wide_traversal`]): `ray(i)` gives ray i and its tmax, `emit(i, blocked)` takes
    /// its answer, [`WideTree::any`]'s.
    pub fn any_batch(
        &self,
        n: usize,
        ray: impl Fn(usize) -> (Ray4, f32),
        emit: impl FnMut(usize, bool),
    ) {
        match self {
            WideTree::Four(t) => t.any_batch(n, ray, emit),
            // SAFETY: an 8-wide tree exists only where the CPU has AVX2.
            WideTree::Eight(t) => unsafe { t.any_batch_avx2(n, ray, emit) },
        }
    }
}

/// Whether this CPU has AVX2 (the 8-wide nodes' box test).
fn has_avx2() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    false
}

/// A wide tree of nodes `N` and its triangle packs.
pub struct WideBvh<N> {
    pub(super) nodes: Vec<N>,
    pub(super) packs: Vec<Triangle4>,
    /// The root's entry (a node or a leaf); `None` with no triangles.
    pub(super) root: Option<u32>,
    /// Stack entries the deepest path can need.
    pub(super) stack_need: usize,
}

impl<N: WideNode> WideBvh<N> {
    /// Collapses obvhs's binary tree over `tris` (each leaf at most 4 × [`MAX_LEAF_PACKS`]
    /// triangles). Returns the tree and, for each pack lane (pack × 4 + lane), the index into
    /// `tris` it holds, or `u32::MAX` for an empty lane. Private, so that outside this module
    /// a tree of [`Node8`] comes only from [`WideTree::build`], which checks for AVX2.
    fn build(bvh: &Bvh2, tris: &[[Vec3A; 3]]) -> (WideBvh<N>, Vec<u32>) {
        let mut out = WideBvh {
            nodes: Vec::new(),
            packs: Vec::new(),
            root: None,
            stack_need: 1,
        };
        let mut lanes = Vec::new();
        if tris.is_empty() || bvh.nodes.is_empty() {
            return (out, lanes);
        }
        // Pack 0 is the empty leaf that empty slots point to.
        out.packs.push(Triangle4::new(&[]));
        lanes.resize(4, u32::MAX);
        // (binary node, parent node and slot or None for the root, depth)
        let mut work = vec![(0usize, None::<(usize, usize)>, 0usize)];
        let mut depth = 0;
        while let Some((k, parent, d)) = work.pop() {
            depth = depth.max(d);
            let n = &bvh.nodes[k];
            let entry = if n.prim_count > 0 {
                let first = n.first_index as usize;
                let prims = &bvh.primitive_indices[first..first + n.prim_count as usize];
                out.leaf(prims, tris, &mut lanes)
            } else {
                let (kids, count) = wide_children(bvh, k, N::WIDTH);
                let index = out.nodes.len();
                assert!(index < LEAF as usize, "the tree has too many nodes");
                let mut boxes = [(Vec3A::ZERO, Vec3A::ZERO); 8];
                for (slot, &c) in kids[..count].iter().enumerate() {
                    let a = bvh.nodes[c].aabb;
                    boxes[slot] = (a.min, a.max);
                    work.push((c, Some((index, slot)), d + 1));
                }
                out.nodes.push(N::new(&boxes[..count], EMPTY));
                index as u32
            };
            match parent {
                Some((p, slot)) => out.nodes[p].set_child(slot, entry),
                None => out.root = Some(entry),
            }
        }
        // Each level pushes at most WIDTH − 1 entries.
        out.stack_need = (N::WIDTH - 1) * depth + 1;
        (out, lanes)
    }

    /// Packs a leaf's triangles and returns its entry.
    fn leaf(&mut self, prims: &[u32], tris: &[[Vec3A; 3]], lanes: &mut Vec<u32>) -> u32 {
        let first = self.packs.len();
        assert!(
            prims.len() <= 4 * MAX_LEAF_PACKS && first + MAX_LEAF_PACKS <= PACK_MASK as usize,
            "a leaf of {} triangles, or too many triangles",
            prims.len()
        );
        for chunk in prims.chunks(4) {
            let mut verts = [[Vec3A::ZERO; 3]; 4];
            for (v, &p) in verts.iter_mut().zip(chunk) {
                *v = tris[p as usize];
            }
            self.packs.push(Triangle4::new(&verts[..chunk.len()]));
            lanes.extend(chunk.iter().copied());
            lanes.resize(self.packs.len() * 4, u32::MAX);
        }
        let count = self.packs.len() - first;
        LEAF | ((count as u32 - 1) << PACK_BITS) | first as u32
    }

    /// Bytes held: nodes and packs.
    pub fn bytes(&self) -> usize {
        use std::mem::size_of;
        self.nodes.len() * size_of::<N>() + self.packs.len() * size_of::<Triangle4>()
    }
}

#[cfg(target_arch = "x86_64")]
impl WideBvh<Node8> {
    /// [`WideBvh::closest`] compiled for AVX2, so that [`Node8`]'s test inlines.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn closest_avx2(&self, r: &Ray4, tmax: f32) -> Option<(f32, u32)> {
        self.closest(r, tmax)
    }

    /// [`WideBvh::any`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn any_avx2(&self, r: &Ray4, tmax: f32) -> bool {
        self.any(r, tmax)
    }

    /// [`WideBvh::closest_batch`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn closest_batch_avx2(
        &self,
        n: usize,
        ray: impl Fn(usize) -> (Ray4, f32),
        emit: impl FnMut(usize, Option<(f32, u32)>),
    ) {
        self.closest_batch(n, ray, emit)
    }

    /// [`WideBvh::any_batch`] compiled for AVX2.
    ///
    /// # Safety
    /// The CPU must have AVX2.
    #[target_feature(enable = "avx2")]
    unsafe fn any_batch_avx2(
        &self,
        n: usize,
        ray: impl Fn(usize) -> (Ray4, f32),
        emit: impl FnMut(usize, bool),
    ) {
        self.any_batch(n, ray, emit)
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl WideBvh<Node8> {
    unsafe fn closest_avx2(&self, _: &Ray4, _: f32) -> Option<(f32, u32)> {
        unreachable!("8-wide trees are built only on x86-64 with AVX2")
    }
    unsafe fn any_avx2(&self, _: &Ray4, _: f32) -> bool {
        unreachable!("8-wide trees are built only on x86-64 with AVX2")
    }
    unsafe fn closest_batch_avx2(
        &self,
        _: usize,
        _: impl Fn(usize) -> (Ray4, f32),
        _: impl FnMut(usize, Option<(f32, u32)>),
    ) {
        unreachable!("8-wide trees are built only on x86-64 with AVX2")
    }
    unsafe fn any_batch_avx2(
        &self,
        _: usize,
        _: impl Fn(usize) -> (Ray4, f32),
        _: impl FnMut(usize, bool),
    ) {
        unreachable!("8-wide trees are built only on x86-64 with AVX2")
    }
}

/// Up to `width` (≤ 8) descendants of binary inner node `k` covering it, and how many: its
/// children, with the inner one of largest surface area replaced by its own two children
/// while there is room.
fn wide_children(bvh: &Bvh2, k: usize, width: usize) -> ([usize; 8], usize) {
    let first = bvh.nodes[k].first_index as usize;
    let mut kids = [first, first + 1, 0, 0, 0, 0, 0, 0];
    let mut n = 2;
    while n < width {
        let widest = kids[..n]
            .iter()
            .enumerate()
            .filter(|&(_, &c)| bvh.nodes[c].prim_count == 0)
            .max_by(|a, b| {
                let area = |c: usize| bvh.nodes[c].aabb.half_area();
                area(*a.1).total_cmp(&area(*b.1))
            })
            .map(|(i, _)| i);
        let Some(i) = widest else { break };
        let c = bvh.nodes[kids[i]].first_index as usize;
        kids[i] = c;
        kids[n] = c + 1;
        n += 1;
    }
    (kids, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampling::Rng;
    use obvhs::ray::Ray as BRay;
    use obvhs::rt_triangle::RtTriangle;
    use obvhs::BvhBuildParams;

    fn point(rng: &mut Rng, scale: f32) -> Vec3A {
        let [a, b] = rng.next_2d().to_array();
        Vec3A::new(a - 0.5, b - 0.5, rng.next_f32() - 0.5) * scale
    }

    /// A soup of small triangles, traced against brute force: the same nearest distance (bit
    /// for bit, but where a rounded hit distance falls short of its own box's rounded entry
    /// distance: then within 10⁻⁶ of it), a lane holding a triangle at that distance, the same
    /// occlusion answers.
    fn matches_brute_force(tris: &[[Vec3A; 3]], params: BvhBuildParams, rng: &mut Rng) {
        matches_brute_force_at::<Node4>(tris, params, rng);
        // The 8-wide tree is only traced where the CPU has AVX2 (this project's machines do).
        if has_avx2() {
            matches_brute_force_at::<Node8>(tris, params, rng);
        }
    }

    fn matches_brute_force_at<N: WideNode>(
        tris: &[[Vec3A; 3]],
        params: BvhBuildParams,
        rng: &mut Rng,
    ) {
        let rt: Vec<RtTriangle> = tris
            .iter()
            .map(|&[a, b, c]| RtTriangle::new(a, b, c))
            .collect();
        let bvh = obvhs::bvh2::builder::build_bvh2(&rt, params, &mut Default::default());
        let (_, lanes) = WideBvh::<N>::build(&bvh, tris);
        let wide = if N::WIDTH == 8 {
            // Through WideTree, so that the AVX2 path is the one tested.
            WideTree::Eight(WideBvh::build(&bvh, tris).0)
        } else {
            WideTree::Four(WideBvh::build(&bvh, tris).0)
        };
        assert_eq!(lanes.len() % 4, 0);
        let mut seen: Vec<u32> = lanes.iter().copied().filter(|&l| l != u32::MAX).collect();
        seen.sort_unstable();
        assert_eq!(
            seen,
            (0..tris.len() as u32).collect::<Vec<_>>(),
            "every triangle once"
        );
        let (mut hits, mut exact) = (0, 0);
        let mut rays = Vec::new();
        for _ in 0..2000 {
            let o = point(rng, 3.0);
            // Half the rays aim at a triangle's centroid, the rest anywhere near the soup.
            let k = (rng.next_f32() * tris.len() as f32) as usize % tris.len();
            let aim = if rng.next_f32() < 0.5 {
                (tris[k][0] + tris[k][1] + tris[k][2]) / 3.0
            } else {
                point(rng, 1.0)
            };
            let d = (aim - o).normalize() + Vec3A::ZERO;
            let tmax = if rng.next_f32() < 0.5 {
                f32::INFINITY
            } else {
                1.5
            };
            let brute = rt
                .iter()
                .map(|t| t.intersect(&BRay::new(o, d, 0.0, tmax)))
                .filter(|t| *t < tmax)
                .fold(f32::INFINITY, f32::min);
            let r = Ray4::new(o, d, 0.0);
            match wide.closest(&r, tmax) {
                Some((t, lane)) => {
                    assert!((t - brute).abs() <= 1e-6 * brute, "{t} against {brute}");
                    exact += usize::from(t.to_bits() == brute.to_bits());
                    let [a, b, c] = tris[lanes[lane as usize] as usize];
                    let again = RtTriangle::new(a, b, c).intersect(&BRay::new(o, d, 0.0, tmax));
                    assert_eq!(again.to_bits(), t.to_bits(), "the lane holds the hit");
                    hits += 1;
                }
                None => assert!(brute.is_infinite(), "missed a hit at {brute}"),
            }
            assert_eq!(wide.any(&r, tmax), brute.is_finite());
            rays.push((r, tmax));
        }
        assert!(hits > 200, "{hits} hits");
        assert!(exact * 100 >= hits * 99, "{exact} of {hits} hits exact");
        batches_match_single_rays(&wide, &rays);
    }

    /// Rays traced side by side get, bit for bit, the answers they get alone, in batches
    /// smaller than, equal to and larger than the lanes in flight.
    fn batches_match_single_rays(wide: &WideTree, rays: &[(Ray4, f32)]) {
        let lanes = crate::accel::wide_traversal::LANES;
        for n in [0, 1, lanes - 1, lanes, lanes + 1, rays.len()] {
            let rays = &rays[..n];
            let bits = |h: Option<(f32, u32)>| h.map(|(t, lane)| (t.to_bits(), lane));
            let mut closest = vec![None; n];
            let mut any = vec![None; n];
            let mut calls = 0;
            wide.closest_batch(
                n,
                |i| rays[i],
                |i, h| {
                    calls += 1;
                    closest[i] = Some(bits(h));
                },
            );
            wide.any_batch(n, |i| rays[i], |i, b| any[i] = Some(b));
            assert_eq!(calls, n, "one answer per ray");
            for (i, (r, tmax)) in rays.iter().enumerate() {
                assert_eq!(
                    closest[i],
                    Some(bits(wide.closest(r, *tmax))),
                    "ray {i} of {n}"
                );
                assert_eq!(any[i], Some(wide.any(r, *tmax)), "ray {i} of {n}");
            }
        }
    }

    #[test]
    fn closest_and_any_match_brute_force() {
        let mut rng = Rng::new(3, 5);
        let tris: Vec<[Vec3A; 3]> = (0..3000)
            .map(|_| {
                let c = point(&mut rng, 2.0);
                [
                    c + point(&mut rng, 0.2),
                    c + point(&mut rng, 0.2),
                    c + point(&mut rng, 0.2),
                ]
            })
            .collect();
        matches_brute_force(&tris, BvhBuildParams::medium_build(), &mut rng);
        // One triangle per binary leaf, and leaves as large as the packs allow.
        let one = BvhBuildParams {
            max_prims_per_leaf: 1,
            ..BvhBuildParams::fast_build()
        };
        matches_brute_force(&tris, one, &mut rng);
        let big = BvhBuildParams {
            max_prims_per_leaf: 32,
            collapse_traversal_cost: 100.0,
            ..BvhBuildParams::medium_build()
        };
        matches_brute_force(&tris, big, &mut rng);
    }

    /// Triangles strung along a line at doubling distances build a deep tree, which traces
    /// through the heap stack.
    #[test]
    fn deep_trees_use_a_heap_stack() {
        let mut rng = Rng::new(9, 1);
        let tris: Vec<[Vec3A; 3]> = (0..330)
            .map(|i| {
                let x = 1e-30 * 1.3f32.powi(i);
                let c = Vec3A::new(x, 0.0, 0.0);
                [
                    c,
                    c + Vec3A::new(0.0, x * 0.1, 0.0),
                    c + Vec3A::new(0.0, 0.0, x * 0.1),
                ]
            })
            .collect();
        let rt: Vec<RtTriangle> = tris
            .iter()
            .map(|&[a, b, c]| RtTriangle::new(a, b, c))
            .collect();
        let one = BvhBuildParams {
            max_prims_per_leaf: 1,
            ..BvhBuildParams::fast_build()
        };
        let bvh = obvhs::bvh2::builder::build_bvh2(&rt, one, &mut Default::default());
        let (wide, _) = WideBvh::<Node4>::build(&bvh, &tris);
        assert!(
            wide.stack_need > INLINE_STACK,
            "depth gives {}",
            wide.stack_need
        );
        matches_brute_force(&tris, one, &mut rng);
    }

    /// Rays with NaN or infinite components enter boxes the slab test cannot rule out, empty
    /// slots among them: they find nothing and do not panic, in both widths.
    #[test]
    fn degenerate_rays_find_nothing() {
        let mut rng = Rng::new(4, 4);
        let tris: Vec<[Vec3A; 3]> = (0..40)
            .map(|_| {
                [
                    point(&mut rng, 1.0),
                    point(&mut rng, 1.0),
                    point(&mut rng, 1.0),
                ]
            })
            .collect();
        let rt: Vec<RtTriangle> = tris
            .iter()
            .map(|&[a, b, c]| RtTriangle::new(a, b, c))
            .collect();
        let bvh = obvhs::bvh2::builder::build_bvh2(
            &rt,
            BvhBuildParams::medium_build(),
            &mut Default::default(),
        );
        let mut trees = vec![WideTree::Four(WideBvh::build(&bvh, &tris).0)];
        if has_avx2() {
            trees.push(WideTree::Eight(WideBvh::build(&bvh, &tris).0));
        }
        let nan = Vec3A::splat(f32::NAN);
        for tree in &trees {
            for (o, d) in [
                (nan, Vec3A::X),
                (Vec3A::ZERO, nan),
                (Vec3A::INFINITY, Vec3A::X),
            ] {
                let r = Ray4::new(o, d, 0.0);
                assert_eq!(tree.closest(&r, f32::INFINITY), None, "{o} {d}");
                assert!(!tree.any(&r, f32::INFINITY), "{o} {d}");
            }
        }
    }
}
