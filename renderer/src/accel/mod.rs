//! Ray–scene queries: closest hit and early-exit occlusion, on a BVH that obvhs builds.
//!
//! Triangles are traced in weft's wide tree ([`wide_bvh`]) or in either of obvhs's own layouts;
//! [`BvhLayout::default`] is the one measured fastest on this project's 2-core machine (see
//! BENCHMARKS.md, `cargo bench --bench rays`). Spheres, few in any scene, are in an obvhs
//! binary tree of their own.

pub mod interaction;
pub mod triangle4;
pub mod wide_bvh;
pub mod wide_node;
mod wide_traversal;

pub use interaction::SurfaceInteraction;

use crate::geometry::Ray;
use crate::scene::{Scene, ShapeRef};
use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::Bvh2;
use obvhs::cwbvh::CwBvh;
use obvhs::ray::{Ray as BRay, RayHit};
use obvhs::rt_triangle::RtTriangle;
use obvhs::{Boundable, BvhBuildParams};
use std::time::Duration;
use triangle4::Ray4;
use wide_bvh::WideTree;

/// Which BVH layout traces the triangles.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BvhLayout {
    /// obvhs's binary tree collapsed into weft's wide tree: eight boxes per test where the
    /// CPU has AVX2, four elsewhere, triangles four at a time. Measured fastest here
    /// (BENCHMARKS.md).
    #[default]
    Wide,
    /// The wide tree with four boxes per test even where the CPU has AVX2 (what CPUs without
    /// it trace with; for comparisons and tests).
    Wide4,
    /// obvhs's binary BVH with up to several primitives per leaf, traced by obvhs.
    Bvh2,
    /// Compressed 8-wide BVH (Ylitie et al. 2017).
    CwBvh,
}

/// Scenes with at most this many spheres test each of them instead of traversing their tree:
/// the traversal's set-up cost more than the tests (the Cornell box's two spheres' tree took
/// 8% of its render). Same answers either way (tested).
const FEW_SPHERES: usize = 4;

/// An analytic sphere in its tree's order.
#[derive(Clone, Copy)]
struct SpherePrim {
    center: Vec3A,
    radius: f32,
}

impl BvhLayout {
    /// Every layout, for tests and benchmarks that compare them.
    pub const ALL: [BvhLayout; 4] = [
        BvhLayout::Wide,
        BvhLayout::Wide4,
        BvhLayout::Bvh2,
        BvhLayout::CwBvh,
    ];
}

impl Boundable for SpherePrim {
    fn aabb(&self) -> Aabb {
        Aabb::new(
            self.center - Vec3A::splat(self.radius),
            self.center + Vec3A::splat(self.radius),
        )
    }
}

/// A triangle's vertices, bounded as obvhs bounds its `RtTriangle` (from v0, v0 − e1 and
/// v0 + e2), so the wide tree is built on the same boxes as obvhs's own without the 64 bytes
/// per triangle an `RtTriangle` takes.
#[derive(Clone, Copy)]
struct TriangleBox([Vec3A; 3]);

impl Boundable for TriangleBox {
    fn aabb(&self) -> Aabb {
        let [a, b, c] = self.0;
        let (e1, e2) = (a - b, c - a);
        Aabb::from_points(&[a, a - e1, a + e2])
    }
}

/// obvhs's binary tree over `prims` (empty for no primitives).
fn build_bvh2<T: Boundable>(prims: &[T], params: BvhBuildParams) -> Bvh2 {
    if prims.is_empty() {
        return Bvh2::default();
    }
    obvhs::bvh2::builder::build_bvh2(prims, params, &mut Duration::default())
}

/// Nearest t in [tmin, tmax] where `ray` meets the sphere, or infinity.
#[inline]
fn intersect_sphere(center: Vec3A, radius: f32, ray: &BRay) -> f32 {
    let span = (ray.tmin, ray.tmax);
    intersect_sphere_along(center, radius, ray.origin, ray.direction, span)
}

/// [`intersect_sphere`] for a ray given by origin `o`, unit direction `d` and the distances
/// `(tmin, tmax)`: without the obvhs ray's reciprocal direction, which only its tree reads
/// (three divisions per ray for a scene of few spheres, which has no tree to traverse).
#[inline]
fn intersect_sphere_along(center: Vec3A, radius: f32, o: Vec3A, d: Vec3A, span: (f32, f32)) -> f32 {
    let (tmin, tmax) = span;
    // Solve |o + t d − c|² = r² with d unit length, in the numerically stable form
    // (Hearn & Baker via pbrt's / Ray Tracing Gems' "precision improvements").
    let f = o - center;
    let b = -f.dot(d);
    let l = f + b * d;
    let disc = radius * radius - l.length_squared();
    if disc < 0.0 {
        return f32::INFINITY;
    }
    let c = f.length_squared() - radius * radius;
    let q = b + b.signum() * disc.sqrt();
    let (t0, t1) = if q == 0.0 {
        (0.0, 0.0)
    } else {
        let (a, b2) = (c / q, q);
        if a < b2 {
            (a, b2)
        } else {
            (b2, a)
        }
    };
    if t0 >= tmin && t0 <= tmax {
        t0
    } else if t1 >= tmin && t1 <= tmax {
        t1
    } else {
        f32::INFINITY
    }
}

/// Turns −0.0 direction components into +0.0: obvhs picks a slab's near side from the sign
/// test `d < 0` but inverts with the sign bit, and the two disagree on −0.0, which made exactly
/// axis-aligned rays miss everything.
#[inline]
fn positive_zeros(d: Vec3) -> Vec3A {
    Vec3A::from(d) + Vec3A::ZERO
}

/// A closest-hit result: distance and primitive (BVH order).
#[derive(Clone, Copy, Debug)]
pub struct Hit {
    /// Distance along the ray.
    pub t: f32,
    /// Index into [`Accel::owners`]: a triangle slot, or a sphere after the triangle slots.
    pub prim: u32,
}

enum Tree {
    Bvh2(Bvh2),
    CwBvh(CwBvh),
}

impl Tree {
    fn build<T: Boundable>(
        prims: &[T],
        layout: BvhLayout,
        params: BvhBuildParams,
    ) -> (Tree, Vec<u32>) {
        let mut t = Duration::default();
        if prims.is_empty() {
            return (Tree::Bvh2(Bvh2::default()), Vec::new());
        }
        match layout {
            BvhLayout::Bvh2 | BvhLayout::Wide | BvhLayout::Wide4 => {
                let b = build_bvh2(prims, params);
                let order = b.primitive_indices.clone();
                (Tree::Bvh2(b), order)
            }
            BvhLayout::CwBvh => {
                let b = obvhs::cwbvh::builder::build_cwbvh(prims, params, &mut t);
                let order = b.primitive_indices.clone();
                (Tree::CwBvh(b), order)
            }
        }
    }

    fn bytes(&self) -> usize {
        use std::mem::size_of;
        match self {
            Tree::Bvh2(b) => {
                b.nodes.len() * size_of::<obvhs::bvh2::node::Bvh2Node>()
                    + b.primitive_indices.len() * size_of::<u32>()
            }
            Tree::CwBvh(b) => {
                b.nodes.len() * size_of::<obvhs::cwbvh::node::CwBvhNode>()
                    + b.primitive_indices.len() * size_of::<u32>()
            }
        }
    }

    /// Closest hit among `n` primitives, `f(ray, i)` testing primitive i (tree order).
    #[inline(always)]
    fn closest(&self, n: usize, r: BRay, f: impl Fn(&BRay, usize) -> f32) -> Option<(f32, u32)> {
        if n == 0 {
            return None;
        }
        let mut hit = RayHit::none();
        let found = match self {
            Tree::Bvh2(b) => b.ray_traverse(r, &mut hit, f),
            Tree::CwBvh(b) => b.ray_traverse(r, &mut hit, f),
        };
        found.then_some((hit.t, hit.primitive_id))
    }

    /// Whether any of `n` primitives blocks `r`.
    #[inline(always)]
    fn any(&self, n: usize, r: BRay, f: impl Fn(&BRay, usize) -> f32) -> bool {
        n > 0
            && !match self {
                Tree::Bvh2(b) => b.ray_traverse_miss(r, f),
                Tree::CwBvh(b) => b.ray_traverse_miss(r, f),
            }
    }
}

/// The triangles and the tree that traces them.
enum Triangles {
    /// weft's wide tree, which holds its triangle packs.
    Wide(WideTree),
    /// One of obvhs's trees, with obvhs's precomputed triangles in tree order.
    Obvhs(Tree, Vec<RtTriangle>),
}

/// The acceleration structure over all of a scene's shapes: one tree over the triangles and
/// one over the spheres, so that the triangle loop — nearly all of the work — has no
/// per-primitive branch on the kind of shape.
pub struct Accel {
    tris: Triangles,
    spheres: Vec<SpherePrim>,
    sphere_tree: Tree,
    /// [`Hit::prim`] of the first sphere: triangle slots come first.
    sphere_base: u32,
    /// For each primitive slot, triangles in tree order (with a placeholder for each empty
    /// lane of the 4-wide tree's packs) then spheres in tree order (what [`Hit::prim`]
    /// indexes): its shape and its index within the shape.
    pub owners: Vec<(ShapeRef, u32)>,
}

impl Accel {
    /// Builds the BVH over `scene`'s meshes and spheres with the default layout.
    pub fn build(scene: &Scene) -> Accel {
        Self::build_with(scene, BvhLayout::default())
    }

    /// Builds the BVH with a chosen layout.
    pub fn build_with(scene: &Scene, layout: BvhLayout) -> Accel {
        Self::build_with_params(scene, layout, BvhBuildParams::medium_build())
    }

    /// Builds the BVH with a chosen layout and obvhs build settings (PLOC search distance,
    /// reinsertion, splits): the trade between build time and traversal cost that
    /// `examples/trace_rays.rs --build` measures. Renders use `medium_build`.
    pub fn build_with_params(scene: &Scene, layout: BvhLayout, params: BvhBuildParams) -> Accel {
        let mut verts = Vec::with_capacity(scene.triangle_count());
        let mut tri_owners = Vec::with_capacity(verts.capacity());
        for (mi, m) in scene.meshes.iter().enumerate() {
            for ti in 0..m.indices.len() {
                verts.push(m.triangle(ti).map(Vec3A::from));
                tri_owners.push((ShapeRef::Mesh(mi), ti as u32));
            }
        }
        let spheres: Vec<SpherePrim> = scene
            .spheres
            .iter()
            .map(|s| SpherePrim {
                center: s.center.into(),
                radius: s.radius,
            })
            .collect();
        let (tris, tri_order) = match layout {
            BvhLayout::Wide | BvhLayout::Wide4 => {
                // Leaves must fit the wide tree's packs.
                let cap = (4 * wide_bvh::MAX_LEAF_PACKS) as u32;
                let params = BvhBuildParams {
                    max_prims_per_leaf: params.max_prims_per_leaf.min(cap),
                    ..params
                };
                let boxes: Vec<TriangleBox> = verts.iter().map(|&v| TriangleBox(v)).collect();
                let bvh = build_bvh2(&boxes, params);
                let (wide, lanes) = WideTree::build(&bvh, &verts, layout == BvhLayout::Wide);
                (Triangles::Wide(wide), lanes)
            }
            _ => {
                let rt: Vec<RtTriangle> = verts
                    .iter()
                    .map(|&[a, b, c]| RtTriangle::new(a, b, c))
                    .collect();
                let (tree, order) = Tree::build(&rt, layout, params);
                let tris = order.iter().map(|&i| rt[i as usize]).collect();
                (Triangles::Obvhs(tree, tris), order)
            }
        };
        // The wide layouts keep the spheres in obvhs's binary tree (Tree::build).
        let (sphere_tree, sphere_order) = Tree::build(&spheres, layout, params);
        // Empty lanes are never hit; their placeholder owner is never read.
        let empty_lane = (ShapeRef::Mesh(0), u32::MAX);
        let owners: Vec<(ShapeRef, u32)> = tri_order
            .iter()
            .map(|&i| tri_owners.get(i as usize).copied().unwrap_or(empty_lane))
            .chain(
                sphere_order
                    .iter()
                    .map(|&i| (ShapeRef::Sphere(i as usize), 0)),
            )
            .collect();
        Accel {
            tris,
            spheres: sphere_order.iter().map(|&i| spheres[i as usize]).collect(),
            sphere_tree,
            sphere_base: tri_order.len() as u32,
            owners,
        }
    }

    /// Bytes the structure holds: both trees' nodes, the precomputed triangles (packed or
    /// obvhs's) and the spheres in tree order, and each primitive slot's owner — what
    /// BENCHMARKS.md reports per triangle. Excludes the scene's own meshes.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        let tris = match &self.tris {
            Triangles::Wide(w) => w.bytes(),
            Triangles::Obvhs(tree, tris) => tree.bytes() + tris.len() * size_of::<RtTriangle>(),
        };
        tris + self.sphere_tree.bytes()
            + self.spheres.len() * size_of::<SpherePrim>()
            + self.owners.len() * size_of::<(ShapeRef, u32)>()
    }

    /// The closest intersection of `ray` with t in (0, ray.tmax), if any.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let tri = self.closest_triangle(ray.o.into(), positive_zeros(ray.d), ray.tmax);
        self.nearer_sphere(ray, tri.map(|(t, prim)| Hit { t, prim }))
    }

    /// `tri` (the closest triangle hit of `ray`), or the closest sphere hit where one is
    /// nearer.
    #[inline]
    fn nearer_sphere(&self, ray: &Ray, tri: Option<Hit>) -> Option<Hit> {
        if self.spheres.is_empty() {
            return tri;
        }
        // The spheres only need to be nearer than the triangle hit.
        let tmax = tri.map_or(ray.tmax, |h| h.t);
        let (o, d) = (Vec3A::from(ray.o), positive_zeros(ray.d));
        let sphere = if self.spheres.len() <= FEW_SPHERES {
            // Every sphere in tree order, the distance limit shrinking with each hit, as the
            // tree's leaf loop does.
            let (mut found, mut tmax) = (None, tmax);
            for (i, s) in self.spheres.iter().enumerate() {
                let t = intersect_sphere_along(s.center, s.radius, o, d, (0.0, tmax));
                if t < tmax {
                    tmax = t;
                    found = Some((t, i as u32));
                }
            }
            found
        } else {
            let r = BRay::new(o, d, 0.0, tmax);
            self.sphere_tree.closest(self.spheres.len(), r, |r, i| {
                let s = &self.spheres[i];
                intersect_sphere(s.center, s.radius, r)
            })
        };
        match (tri, sphere) {
            (_, Some((t, i))) if tri.is_none_or(|h| t < h.t) => Some(Hit {
                t,
                prim: self.sphere_base + i,
            }),
            _ => tri,
        }
    }

    /// The closest intersection of each of `n` rays, `ray(i)` giving ray i; `emit(i, hit)`
    /// takes each answer (in no fixed order), bit for bit [`Accel::intersect`]'s. In the wide
    /// layouts several rays are traced side by side (`wide_traversal.rs`), which is faster on
    /// meshes larger than the caches; the wavefront integrator traces its rounds this way.
    pub fn intersect_batch(
        &self,
        n: usize,
        ray: impl Fn(usize) -> Ray,
        mut emit: impl FnMut(usize, Option<Hit>),
    ) {
        let Triangles::Wide(w) = &self.tris else {
            return (0..n).for_each(|i| emit(i, self.intersect(&ray(i))));
        };
        let ray4 = |i: usize| {
            let r = ray(i);
            (Ray4::new(r.o.into(), positive_zeros(r.d), 0.0), r.tmax)
        };
        w.closest_batch(n, ray4, |i, hit| {
            let tri = hit.map(|(t, prim)| Hit { t, prim });
            emit(i, self.nearer_sphere(&ray(i), tri))
        });
    }

    /// Whether something blocks each of `n` segments, `seg(i)` giving segment i as
    /// (origin, unit direction, length); `emit(i, blocked)` takes each answer (in no fixed
    /// order), [`Accel::occluded`]'s. Traced side by side in the wide layouts, as
    /// [`Accel::intersect_batch`].
    pub fn occluded_batch(
        &self,
        n: usize,
        seg: impl Fn(usize) -> (Vec3, Vec3, f32),
        mut emit: impl FnMut(usize, bool),
    ) {
        let Triangles::Wide(w) = &self.tris else {
            return (0..n).for_each(|i| {
                let (o, d, tmax) = seg(i);
                emit(i, self.occluded(o, d, tmax))
            });
        };
        let ray4 = |i: usize| {
            let (o, d, tmax) = seg(i);
            (Ray4::new(o.into(), positive_zeros(d), 0.0), tmax)
        };
        w.any_batch(n, ray4, |i, blocked| {
            let (o, d, tmax) = seg(i);
            emit(
                i,
                blocked || self.sphere_blocks(o.into(), positive_zeros(d), tmax),
            )
        });
    }

    /// The closest triangle hit from `o` along `d` (no −0.0 components) before `tmax`.
    #[inline(always)]
    fn closest_triangle(&self, o: Vec3A, d: Vec3A, tmax: f32) -> Option<(f32, u32)> {
        match &self.tris {
            Triangles::Wide(w) => w.closest(&Ray4::new(o, d, 0.0), tmax),
            Triangles::Obvhs(tree, tris) => {
                tree.closest(tris.len(), BRay::new(o, d, 0.0, tmax), |r, i| {
                    tris[i].intersect(r)
                })
            }
        }
    }

    /// True when something blocks the segment from `o` along unit `d` before distance `tmax`.
    #[inline]
    pub fn occluded(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
        let (o, d) = (Vec3A::from(o), positive_zeros(d));
        let tri = match &self.tris {
            Triangles::Wide(w) => w.any(&Ray4::new(o, d, 0.0), tmax),
            Triangles::Obvhs(tree, tris) => {
                tree.any(tris.len(), BRay::new(o, d, 0.0, tmax), |r, i| {
                    tris[i].intersect(r)
                })
            }
        };
        tri || self.sphere_blocks(o, d, tmax)
    }

    /// Whether a sphere blocks the segment from `o` along `d` (no −0.0 components) before
    /// `tmax`; false at once in a scene without spheres.
    #[inline]
    fn sphere_blocks(&self, o: Vec3A, d: Vec3A, tmax: f32) -> bool {
        if self.spheres.is_empty() {
            return false;
        }
        if self.spheres.len() <= FEW_SPHERES {
            return self
                .spheres
                .iter()
                .any(|s| intersect_sphere_along(s.center, s.radius, o, d, (0.0, tmax)) < tmax);
        }
        let r = BRay::new(o, d, 0.0, tmax);
        self.sphere_tree.any(self.spheres.len(), r, |r, i| {
            let s = &self.spheres[i];
            intersect_sphere(s.center, s.radius, r)
        })
    }
}

#[cfg(test)]
mod tests;
