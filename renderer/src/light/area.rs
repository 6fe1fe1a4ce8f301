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
