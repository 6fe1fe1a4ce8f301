//! Area lights: emissive triangle meshes and spheres, emitting from the front side only,
//! sampled uniformly by area.

use super::{Emitter, EmitterHit, EmitterSample};
use crate::sampling::{square_to_triangle, square_to_uniform_sphere, Distribution1D};
use crate::shape::{Mesh, Sphere};
use crate::texture::{Image, Wrap};
use glam::{Vec2, Vec3};
use std::sync::Arc;

/// An emission texture: radiance is the light's times the image's RGB at the surface's uv,
/// read bilinearly on level 0 alike by light sampling and by rays that hit the light (so both
/// estimate the same emitted radiance and combine by MIS).
#[derive(Clone, Debug)]
pub struct EmissionTexture {
    /// Linear texels.
    pub image: Arc<Image>,
    /// Wrap mode per axis.
    pub wrap: Wrap,
    /// The uvs of each triangle's corners (zero for a mesh without uvs).
    pub uvs: Vec<[Vec2; 3]>,
}

impl EmissionTexture {
    /// The image's RGB at `uv`.
    fn at(&self, uv: Vec2) -> Vec3 {
        let (x, y) = self.image.uv_to_texel(uv);
        crate::texture::bilinear::bilinear_at(&self.image, self.wrap, x, y).truncate()
    }
}

/// The geometry an area light samples.
#[derive(Clone, Debug)]
pub enum AreaGeometry {
    /// Triangles (world space) with an area-proportional distribution.
    Triangles {
        /// Triangle vertices.
        tris: Vec<[Vec3; 3]>,
        /// Each triangle's unit normal, (b − a) × (c − a) normalised (zero if degenerate):
        /// found once here instead of for every light sample.
        normals: Vec<Vec3>,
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

/// An emissive shape emitting from its front side: constant radiance, or radiance times an
/// emission texture.
#[derive(Clone, Debug)]
pub struct AreaLight {
    /// Emitted radiance (times the texture's RGB, if any).
    pub radiance: Vec3,
    /// The emission texture, if any (meshes only).
    pub texture: Option<EmissionTexture>,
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
        let normals = tris
            .iter()
            .map(|&[a, b, c]| (b - a).cross(c - a).normalize_or_zero())
            .collect();
        AreaLight {
            radiance,
            texture: None,
            area,
            geometry: AreaGeometry::Triangles {
                tris,
                normals,
                dist: Distribution1D::new(&areas),
            },
        }
    }

    /// The light of an emissive sphere.
    pub fn from_sphere(s: &Sphere, radiance: Vec3) -> Self {
        AreaLight {
            radiance,
            texture: None,
            area: 4.0 * std::f32::consts::PI * s.radius * s.radius,
            geometry: AreaGeometry::Sphere {
                center: s.center,
                radius: s.radius,
            },
        }
    }

    /// This light with its radiance multiplied by `image` (wrapped by `wrap`) at the uvs of
    /// `mesh`, the mesh it was made from.
    pub fn with_texture(mut self, image: Arc<Image>, wrap: Wrap, mesh: &Mesh) -> Self {
        let uvs = mesh
            .indices
            .iter()
            .map(|t| t.map(|i| mesh.uvs.get(i as usize).copied().unwrap_or(Vec2::ZERO)))
            .collect();
        self.texture = Some(EmissionTexture { image, wrap, uvs });
        self
    }

    /// The radiance at surface uv `uv`.
    fn radiance_at(&self, uv: Vec2) -> Vec3 {
        match &self.texture {
            Some(t) => self.radiance * t.at(uv),
            None => self.radiance,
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
        let (q, n, uv) = match &self.geometry {
            AreaGeometry::Triangles {
                tris,
                normals,
                dist,
            } => {
                let (i, pos, _) = dist.sample(u.x);
                // Reuse the remainder of u.x within the chosen bin as a fresh uniform.
                let n_bins = dist.len() as f32;
                let ux = (pos * n_bins - i as f32).clamp(0.0, 1.0 - f32::EPSILON);
                let [a, b, c] = tris[i];
                let bary = square_to_triangle(Vec2::new(ux, u.y));
                let q = a * (1.0 - bary.x - bary.y) + b * bary.x + c * bary.y;
                let uv = self.texture.as_ref().map_or(Vec2::ZERO, |t| {
                    let [ua, ub, uc] = t.uvs[i];
                    ua * (1.0 - bary.x - bary.y) + ub * bary.x + uc * bary.y
                });
                (q, normals[i], uv)
            }
            AreaGeometry::Sphere { center, radius } => {
                let n = square_to_uniform_sphere(u);
                (*center + n * *radius, n, Vec2::ZERO)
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
            weight: self.radiance_at(uv) / pdf,
            pdf,
            delta: false,
        })
    }
    fn eval(&self, hit: &EmitterHit) -> Vec3 {
        if hit.n.dot(hit.d) < 0.0 {
            self.radiance_at(hit.uv)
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
            Emitter::pdf(
                light,
                &EmitterHit {
                    d,
                    dist,
                    n,
                    uv: Vec2::ZERO,
                },
            ) as f64
        })
    }

    /// A light on the unit sphere around `center` with radiance `radiance`.
    fn unit_sphere_light(center: Vec3, radiance: Vec3) -> AreaLight {
        let sphere = Sphere {
            center,
            radius: 1.0,
            material: 0,
            emission: None,
            world_to_object: glam::Mat4::IDENTITY,
        };
        AreaLight::from_sphere(&sphere, radiance)
    }

    #[test]
    fn sphere_and_mesh_lights_sample_their_solid_angle_density() {
        let sphere = unit_sphere_light(Vec3::new(0.3, -0.2, 2.5), Vec3::ONE);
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
    fn a_textured_light_samples_and_evaluates_the_same_radiance() {
        // The unit quad at z = 2 facing the origin (−z), a 2 × 2 texture of four colours.
        let mut quad = crate::shape::unit_quad(0, Some(Vec3::splat(3.0)), "q".into());
        for p in &mut quad.positions {
            *p = Vec3::new(p.x, -p.y, 2.0); // flipped in y: the front faces −z
        }
        let texels = [
            (1.0, 0.0, 0.0),
            (0.0, 1.0, 0.0),
            (0.0, 0.0, 1.0),
            (1.0, 1.0, 1.0),
        ]
        .map(|(r, g, b)| glam::Vec4::new(r, g, b, 1.0))
        .to_vec();
        let image = Arc::new(Image {
            width: 2,
            height: 2,
            channels: 3,
            texels,
        });
        let light = AreaLight::from_mesh(&quad, Vec3::splat(3.0)).with_texture(
            image.clone(),
            Wrap::default(),
            &quad,
        );
        let mut seen = [false; 4];
        for k in 0..200 {
            let u = Vec2::new(
                (k as f32 * 0.618_034) % 1.0,
                (k as f32 * 0.414_214 + 0.1) % 1.0,
            );
            let Some(s) = light.sample(Vec3::ZERO, u) else {
                continue;
            };
            // Where the sample lies, found independently: the ray meets z = 2 at q; the quad
            // maps x to u = (x + 1)/2 and (flipped) y to v = (1 − y)/2.
            let q = s.wi * (2.0 / s.wi.z);
            let uv = Vec2::new(0.5 * (q.x + 1.0), 0.5 * (1.0 - q.y));
            let hit = EmitterHit {
                d: s.wi,
                dist: s.dist,
                n: -Vec3::Z,
                uv,
            };
            let le = Emitter::eval(&light, &hit);
            let sampled = s.weight * s.pdf;
            assert!(
                (le - sampled).abs().max_element() < 1e-3,
                "{le} vs {sampled} at {uv}"
            );
            // The texel the point is nearest (bilinear blends towards its neighbours).
            let (x, y) = image.uv_to_texel(uv);
            let t = (y.clamp(0.0, 1.0).round() as usize) * 2 + x.clamp(0.0, 1.0).round() as usize;
            seen[t] = true;
            assert!(le.max_element() <= 3.0 + 1e-4 && le.min_element() >= 0.0);
        }
        assert!(seen.iter().all(|&s| s), "samples missed a texel: {seen:?}");
    }

    #[test]
    fn samples_at_the_edges_of_the_unit_square_are_finite() {
        let sphere = unit_sphere_light(Vec3::new(0.0, 0.0, 3.0), Vec3::ONE);
        let mesh = Mesh {
            positions: vec![
                Vec3::new(-1.0, -1.0, 1.5),
                Vec3::new(2.0, -1.0, 1.5),
                Vec3::new(-1.0, 0.5, 1.5),
            ],
            indices: vec![[0, 2, 1]],
            ..Default::default()
        };
        let triangle = AreaLight::from_mesh(&mesh, Vec3::ONE);
        // From outside, from the sphere's surface and from the triangle's plane.
        let points = [
            Vec3::ZERO,
            Vec3::new(0.0, 0.0, 2.0),
            Vec3::new(0.0, -0.5, 1.5),
        ];
        for light in [&sphere, &triangle] {
            for p in points {
                crate::light::assert_finite_at_unit_edges(light, p);
            }
        }
    }

    #[test]
    fn emission_is_one_sided() {
        let l = unit_sphere_light(Vec3::ZERO, Vec3::splat(2.0));
        let front = EmitterHit {
            d: -Vec3::Z,
            dist: 1.0,
            n: Vec3::Z,
            uv: Vec2::ZERO,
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
