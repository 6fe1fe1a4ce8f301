//! Area lights: emissive triangle meshes and spheres, emitting from the front side only,
//! sampled uniformly by area.

use super::{Emitter, EmitterHit, EmitterSample};
use crate::sampling::{square_to_triangle, square_to_uniform_sphere, Distribution1D};
use crate::shape::{Mesh, Sphere};
use glam::{Vec2, Vec3};

/// The geometry an area light samples.
#[derive(Clone, Debug)]
pub enum AreaGeometry {
    /// Triangles (world space) with an area-proportional distribution.
    Triangles {
        /// Triangle vertices.
        tris: Vec<[Vec3; 3]>,
        /// Picks a triangle proportionally to its area.
        dist: Distribution1D,
    },
    /// A sphere, sampled uniformly over its surface.
    Sphere {
        /// Centre.
        center: Vec3,
        /// Radius.
        radius: f32,
    },
}

/// An emissive shape with constant radiance on its front side.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Emitted radiance.
    pub radiance: Vec3,
    /// Total surface area.
    pub area: f32,
    /// What is sampled.
    pub geometry: AreaGeometry,
}

impl AreaLight {
    /// The light of an emissive mesh.
    pub fn from_mesh(mesh: &Mesh, radiance: Vec3) -> Self {
        let tris: Vec<[Vec3; 3]> = (0..mesh.indices.len()).map(|i| mesh.triangle(i)).collect();
        let areas: Vec<f32> = (0..tris.len()).map(|i| mesh.triangle_area(i)).collect();
        let area = areas.iter().map(|&a| a as f64).sum::<f64>() as f32;
        AreaLight {
            radiance,
            area,
            geometry: AreaGeometry::Triangles {
                tris,
                dist: Distribution1D::new(&areas),
            },
        }
    }

    /// The light of an emissive sphere.
    pub fn from_sphere(s: &Sphere, radiance: Vec3) -> Self {
        AreaLight {
            radiance,
            area: 4.0 * std::f32::consts::PI * s.radius * s.radius,
            geometry: AreaGeometry::Sphere {
                center: s.center,
                radius: s.radius,
            },
        }
    }

    /// Solid-angle density of sampling a point at distance `dist` whose normal makes cosine
    /// `cos_light` with the direction back to the reference point.
    pub fn pdf(&self, dist: f32, cos_light: f32) -> f32 {
        if cos_light <= 0.0 || self.area <= 0.0 {
            return 0.0;
        }
        dist * dist / (cos_light * self.area)
    }
}

impl Emitter for AreaLight {
    fn sample(&self, p: Vec3, u: Vec2) -> Option<EmitterSample> {
        let (q, n) = match &self.geometry {
            AreaGeometry::Triangles { tris, dist } => {
                let (i, pos, _) = dist.sample(u.x);
                // Reuse the remainder of u.x within the chosen bin as a fresh uniform.
                let n_bins = dist.len() as f32;
                let ux = (pos * n_bins - i as f32).clamp(0.0, 1.0 - f32::EPSILON);
                let [a, b, c] = tris[i];
                let bary = square_to_triangle(Vec2::new(ux, u.y));
                let q = a * (1.0 - bary.x - bary.y) + b * bary.x + c * bary.y;
                (q, (b - a).cross(c - a).normalize_or_zero())
            }
            AreaGeometry::Sphere { center, radius } => {
                let n = square_to_uniform_sphere(u);
                (*center + n * *radius, n)
            }
        };
        let to = q - p;
        let d2 = to.length_squared();
        if d2 <= 0.0 {
            return None;
        }
        let dist = d2.sqrt();
        let wi = to / dist;
        let cos_light = -n.dot(wi);
        let pdf = self.pdf(dist, cos_light);
        if pdf <= 0.0 || !pdf.is_finite() {
            return None;
        }
        Some(EmitterSample {
            wi,
            dist,
            weight: self.radiance / pdf,
            pdf,
            delta: false,
        })
    }
    fn eval(&self, hit: &EmitterHit) -> Vec3 {
        if hit.n.dot(hit.d) < 0.0 {
            self.radiance
        } else {
            Vec3::ZERO
        }
    }
    fn pdf(&self, hit: &EmitterHit) -> f32 {
        self.pdf(hit.dist, -hit.n.dot(hit.d))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chi2::{sidak, test_sphere, SphereGrid};

    /// Distance along unit `d` from the origin to triangle `t` (Möller–Trumbore), if hit.
    fn hit_triangle(d: Vec3, [a, b, c]: [Vec3; 3]) -> Option<f32> {
        let (e1, e2) = (b - a, c - a);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det.abs() < 1e-12 {
            return None;
        }
        let s = -a;
        let u = s.dot(p) / det;
        let q = s.cross(e1);
        let v = d.dot(q) / det;
        let t = e2.dot(q) / det;
        (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0).then_some(t)
    }

    /// The density of sampling `light` from the origin in direction `d`, found as the path
    /// tracer finds it: intersect, then ask the emitter.
    fn pdf_towards(light: &AreaLight, d: Vec3) -> f64 {
        let hit = match &light.geometry {
            AreaGeometry::Triangles { tris, .. } => tris
                .iter()
                .filter_map(|&t| hit_triangle(d, t).map(|dist| (dist, t)))
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|(dist, [a, b, c])| (dist, (b - a).cross(c - a).normalize())),
            AreaGeometry::Sphere { center, radius } => {
                let b = d.dot(*center);
                let disc = b * b - center.length_squared() + radius * radius;
                (disc > 0.0 && b - disc.sqrt() > 0.0).then(|| {
                    let dist = b - disc.sqrt();
                    (dist, (d * dist - *center).normalize())
                })
            }
        };
        hit.map_or(0.0, |(dist, n)| {
            Emitter::pdf(light, &EmitterHit { d, dist, n }) as f64
        })
    }

    #[test]
    fn sphere_and_mesh_lights_sample_their_solid_angle_density() {
        let sphere = AreaLight::from_sphere(
            &Sphere {
                center: Vec3::new(0.3, -0.2, 2.5),
                radius: 1.0,
                material: 0,
                emission: None,
                world_to_object: glam::Mat4::IDENTITY,
            },
            Vec3::ONE,
        );
        // Two triangles of different areas facing the origin.
        let mesh = Mesh {
            positions: vec![
                Vec3::new(-1.0, -1.0, 1.5),
                Vec3::new(2.0, -1.0, 1.5),
                Vec3::new(-1.0, 0.5, 1.5),
                Vec3::new(-0.5, 0.6, 1.0),
                Vec3::new(-1.5, 1.5, 1.0),
                Vec3::new(0.5, 1.2, 1.0),
            ],
            indices: vec![[0, 2, 1], [3, 4, 5]],
            ..Default::default()
        };
        let quad = AreaLight::from_mesh(&mesh, Vec3::ONE);
        let grid = SphereGrid {
            z_bins: 40,
            phi_bins: 40,
        };
        for (name, light) in [("sphere", &sphere), ("mesh", &quad)] {
            let o = test_sphere(
                grid,
                200_000,
                11,
                |_, u| light.sample(Vec3::ZERO, u).map(|s| s.wi),
                |d| pdf_towards(light, d),
            );
            assert!(
                o.p_value > sidak(2),
                "{name}: p = {}, ∫pdf {} sampled {}",
                o.p_value,
                o.pdf_integral,
                o.sampled
            );
            // The density covers exactly the samples that succeed (back faces are refused).
            assert!(
                (o.pdf_integral - o.sampled).abs() < 0.02,
                "{name}: ∫pdf {} vs sampled {}",
                o.pdf_integral,
                o.sampled
            );
        }
    }

    #[test]
    fn emission_is_one_sided() {
        let l = AreaLight::from_sphere(
            &Sphere {
                center: Vec3::ZERO,
                radius: 1.0,
                material: 0,
                emission: None,
                world_to_object: glam::Mat4::IDENTITY,
            },
            Vec3::splat(2.0),
        );
        let front = EmitterHit {
            d: -Vec3::Z,
            dist: 1.0,
            n: Vec3::Z,
        };
        assert_eq!(Emitter::eval(&l, &front), Vec3::splat(2.0));
        let back = EmitterHit {
            n: -Vec3::Z,
            ..front
        };
        assert_eq!(Emitter::eval(&l, &back), Vec3::ZERO);
        assert_eq!(Emitter::pdf(&l, &back), 0.0);
    }
}
