//! Ray–scene queries on an obvhs BVH: closest hit and early-exit occlusion.
//!
//! Both of obvhs's layouts are supported; [`BvhLayout::default`] is the one measured faster
//! on this project's 2-core machine (see BENCHMARKS.md, `cargo bench --bench rays`).

pub mod interaction;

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

/// Which of obvhs's BVH layouts to build.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BvhLayout {
    /// Binary BVH with up to several primitives per leaf: measured faster here (BENCHMARKS.md).
    #[default]
    Bvh2,
    /// Compressed 8-wide BVH (Ylitie et al. 2017).
    CwBvh,
}

/// An analytic sphere in its tree's order.
#[derive(Clone, Copy)]
struct SpherePrim {
    center: Vec3A,
    radius: f32,
}

impl Boundable for SpherePrim {
    fn aabb(&self) -> Aabb {
        Aabb::new(
            self.center - Vec3A::splat(self.radius),
            self.center + Vec3A::splat(self.radius),
        )
    }
}

/// Nearest t in [tmin, tmax] where `ray` meets the sphere, or infinity.
#[inline]
fn intersect_sphere(center: Vec3A, radius: f32, ray: &BRay) -> f32 {
    // Solve |o + t d − c|² = r² with d unit length, in the numerically stable form
    // (Hearn & Baker via pbrt's / Ray Tracing Gems' "precision improvements").
    let f = ray.origin - center;
    let b = -f.dot(ray.direction);
    let l = f + b * ray.direction;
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
    if t0 >= ray.tmin && t0 <= ray.tmax {
        t0
    } else if t1 >= ray.tmin && t1 <= ray.tmax {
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
    /// Index into [`Accel::prims`].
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
            BvhLayout::Bvh2 => {
                let b = obvhs::bvh2::builder::build_bvh2(prims, params, &mut t);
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

/// The acceleration structure over all of a scene's shapes: one tree over the triangles and
/// one over the spheres, so that the triangle loop — nearly all of the work — tests obvhs's
/// triangles (64 bytes each) with no per-primitive branch on the kind of shape.
pub struct Accel {
    tris: Vec<RtTriangle>,
    tri_tree: Tree,
    spheres: Vec<SpherePrim>,
    sphere_tree: Tree,
    /// For each primitive, triangles in tree order then spheres in tree order (what
    /// [`Hit::prim`] indexes): its shape and its index within the shape.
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
        let mut tris = Vec::with_capacity(scene.triangle_count());
        let mut tri_owners = Vec::with_capacity(tris.capacity());
        for (mi, m) in scene.meshes.iter().enumerate() {
            for ti in 0..m.indices.len() {
                let [a, b, c] = m.triangle(ti);
                tris.push(RtTriangle::new(a.into(), b.into(), c.into()));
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
        let (tri_tree, tri_order) = Tree::build(&tris, layout, params);
        let (sphere_tree, sphere_order) = Tree::build(&spheres, layout, params);
        let owners = tri_order
            .iter()
            .map(|&i| tri_owners[i as usize])
            .chain(
                sphere_order
                    .iter()
                    .map(|&i| (ShapeRef::Sphere(i as usize), 0)),
            )
            .collect();
        Accel {
            tris: tri_order.iter().map(|&i| tris[i as usize]).collect(),
            tri_tree,
            spheres: sphere_order.iter().map(|&i| spheres[i as usize]).collect(),
            sphere_tree,
            owners,
        }
    }

    /// Bytes the structure holds: both trees' nodes, obvhs's precomputed triangles and the
    /// spheres in tree order, and each primitive's owner — what BENCHMARKS.md reports per
    /// triangle. Excludes the scene's own meshes.
    pub fn memory_bytes(&self) -> usize {
        use std::mem::size_of;
        self.tri_tree.bytes()
            + self.sphere_tree.bytes()
            + self.tris.len() * size_of::<RtTriangle>()
            + self.spheres.len() * size_of::<SpherePrim>()
            + self.owners.len() * size_of::<(ShapeRef, u32)>()
    }

    /// The closest intersection of `ray` with t in (0, ray.tmax), if any.
    #[inline]
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let r = BRay::new(ray.o.into(), positive_zeros(ray.d), 0.0, ray.tmax);
        let tri = self
            .tri_tree
            .closest(self.tris.len(), r, |r, i| self.tris[i].intersect(r));
        // The spheres only need to be nearer than the triangle hit.
        let tmax = tri.map_or(ray.tmax, |(t, _)| t);
        let r = BRay::new(ray.o.into(), positive_zeros(ray.d), 0.0, tmax);
        let sphere = self.sphere_tree.closest(self.spheres.len(), r, |r, i| {
            let s = &self.spheres[i];
            intersect_sphere(s.center, s.radius, r)
        });
        match (tri, sphere) {
            (_, Some((t, i))) if tri.is_none_or(|(tt, _)| t < tt) => Some(Hit {
                t,
                prim: self.tris.len() as u32 + i,
            }),
            (Some((t, i)), _) => Some(Hit { t, prim: i }),
            _ => None,
        }
    }

    /// True when something blocks the segment from `o` along unit `d` before distance `tmax`.
    #[inline]
    pub fn occluded(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
        let r = BRay::new(o.into(), positive_zeros(d), 0.0, tmax);
        self.tri_tree
            .any(self.tris.len(), r, |r, i| self.tris[i].intersect(r))
            || self.sphere_tree.any(self.spheres.len(), r, |r, i| {
                let s = &self.spheres[i];
                intersect_sphere(s.center, s.radius, r)
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::description::Description;
    use crate::scene::Sphere;

    fn scene_with_sphere() -> Scene {
        let mut d = Description::new("t".into());
        d.spheres.push(Sphere {
            center: Vec3::new(0.0, 0.0, -5.0),
            radius: 1.0,
            material: 0,
            emission: None,
            world_to_object: glam::Mat4::from_translation(-(Vec3::new(0.0, 0.0, -5.0))),
        });
        d.spheres.push(Sphere {
            center: Vec3::new(50.0, 0.0, -5.0),
            radius: 1.0,
            material: 0,
            emission: None,
            world_to_object: glam::Mat4::from_translation(-(Vec3::new(50.0, 0.0, -5.0))),
        });
        d.build().unwrap()
    }

    #[test]
    fn both_layouts_find_hits_and_occlusion() {
        let s = scene_with_sphere();
        for layout in [BvhLayout::CwBvh, BvhLayout::Bvh2] {
            let a = Accel::build_with(&s, layout);
            let h = a
                .intersect(&Ray::new(Vec3::ZERO, -Vec3::Z))
                .expect("axis-aligned ray hits");
            assert!((h.t - 4.0).abs() < 1e-5);
            assert!(
                a.occluded(Vec3::ZERO, -Vec3::Z, f32::INFINITY),
                "{layout:?}"
            );
            assert!(a.occluded(Vec3::ZERO, -Vec3::Z, 10.0));
            assert!(!a.occluded(Vec3::ZERO, -Vec3::Z, 3.5));
            assert!(!a.occluded(Vec3::ZERO, Vec3::Z, f32::INFINITY));
        }
    }

    /// Mitsuba's sphere uv: u = φ/2π from +x towards +y; the image's top row at the +z pole.
    /// weft's lookups put v = 0 on the bottom row, so the +z pole is v = 1 here.
    #[test]
    fn sphere_uv_is_mitsubas() {
        let s = scene_with_sphere();
        let a = Accel::build(&s);
        let centre = Vec3::new(0.0, 0.0, -5.0);
        let hit = |from: Vec3| {
            let d = (centre - from).normalize();
            a.intersect_surface(&s, &Ray::new(from, d)).unwrap().uv
        };
        // Seen from +z (the ray runs down −z, hitting the +z pole): top row.
        assert!((hit(Vec3::new(0.0, 1e-3, 0.0)).y - 1.0).abs() < 1e-3);
        // From +y: φ = π/2, on the equator.
        let uv = hit(centre + Vec3::new(0.0, 5.0, 0.0));
        assert!(
            (uv.x - 0.25).abs() < 1e-4 && (uv.y - 0.5).abs() < 1e-4,
            "{uv:?}"
        );
        // From +x: φ = 0 (u wraps to 0 or 1).
        let uv = hit(centre + Vec3::new(5.0, 0.0, 1e-4));
        assert!(uv.x.min(1.0 - uv.x) < 1e-3, "{uv:?}");
    }
}
