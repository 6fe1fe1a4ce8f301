//! What a hit means: position, normals, texture coordinates and their derivatives, material
//! and emission, computed from the BVH's hit and the scene's shapes.

use super::{Accel, Hit};
use crate::geometry::{gamma, Ray, RayDifferential};
use crate::scene::{Scene, ShapeRef};
use crate::texture::UvFootprint;
use glam::{Vec2, Vec3};
use std::f32::consts::PI;

/// A ray's hit on a surface.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceInteraction {
    /// Hit position.
    pub p: Vec3,
    /// Bound of `p`'s absolute rounding error per axis (for [`crate::geometry::offset_origin`]).
    pub p_error: Vec3,
    /// Distance along the ray.
    pub t: f32,
    /// Geometric normal: counter-clockwise side for triangles, outwards for spheres.
    pub ng: Vec3,
    /// Shading normal (interpolated vertex normal, or `ng`), on the same side as `ng`.
    pub ns: Vec3,
    /// Texture coordinates (v = 0 at the image's bottom row). Zero, as are `dpdu` and
    /// `dpdv`, on a sphere whose material reads no texture, where nothing reads them.
    pub uv: Vec2,
    /// ∂p/∂u.
    pub dpdu: Vec3,
    /// ∂p/∂v.
    pub dpdv: Vec3,
    /// Material index.
    pub material: usize,
    /// Index in `scene.lights` of this shape's area light, if emissive.
    pub light: Option<usize>,
    /// The shape hit.
    pub shape: ShapeRef,
}

/// The shading normal `ns` bent by normal map `t` (scene texture, scaled by `scale` in x and
/// y) at `uv`: the map's (2c − 1) in the frame of ∂p/∂u (x), ∂p/∂v (y) and `ns` (z), read
/// bilinearly on level 0. `[ns, ng, wo]`: the shading and geometric normals and the
/// direction back to the viewer. A bent normal that faces away from `ng` or from the viewer
/// is not used (the viewer would be below the surface it shades, which then renders black).
fn normal_mapped(
    scene: &Scene,
    t: usize,
    scale: f32,
    uv: Vec2,
    [ns, ng, wo]: [Vec3; 3],
    dpdu: Vec3,
    dpdv: Vec3,
) -> Vec3 {
    let Some(tex) = scene.textures.get(t) else {
        return ns;
    };
    let (x, y) = tex.image.uv_to_texel(uv);
    let c = crate::texture::bilinear::bilinear_at(&tex.image, tex.wrap, x, y);
    let m = Vec3::new(
        (2.0 * c.x - 1.0) * scale,
        (2.0 * c.y - 1.0) * scale,
        2.0 * c.z - 1.0,
    );
    let tangent = (dpdu - ns * ns.dot(dpdu)).normalize_or_zero();
    if tangent == Vec3::ZERO {
        return ns;
    }
    let mut bitangent = ns.cross(tangent);
    if bitangent.dot(dpdv) < 0.0 {
        bitangent = -bitangent;
    }
    let n = (tangent * m.x + bitangent * m.y + ns * m.z).normalize_or_zero();
    if n.dot(ng) > 0.0 && n.dot(wo) > 0.0 {
        n
    } else {
        ns
    }
}

impl SurfaceInteraction {
    /// Builds the interaction for `hit` of `ray`.
    pub fn new(scene: &Scene, accel: &Accel, ray: &Ray, hit: Hit) -> Self {
        let (shape, local) = accel.owners[hit.prim as usize];
        let p = ray.at(hit.t);
        match shape {
            ShapeRef::Mesh(mi) => {
                let m = &scene.meshes[mi];
                let [ia, ib, ic] = m.indices[local as usize].map(|i| i as usize);
                let (a, b, c) = (m.positions[ia], m.positions[ib], m.positions[ic]);
                let (e1, e2) = (b - a, c - a);
                let n = e1.cross(e2);
                let ng = n.normalize_or_zero();
                let (b0, b1, b2) = barycentrics(ray, a, e1, e2, n, p);
                // The hit point from its barycentrics, which lie on the triangle whatever the
                // ray's length (o + t·d drifts off it far from the origin), with pbrt-v4's
                // bound of its error.
                let p = a * b0 + b * b1 + c * b2;
                let p_error = gamma(7) * ((a * b0).abs() + (b * b1).abs() + (c * b2).abs());
                let ns = if m.normals.is_empty() {
                    ng
                } else {
                    let s = (m.normals[ia] * b0 + m.normals[ib] * b1 + m.normals[ic] * b2)
                        .normalize_or_zero();
                    if s == Vec3::ZERO {
                        ng
                    } else if s.dot(ng) < 0.0 {
                        -s
                    } else {
                        s
                    }
                };
                let (uv, dpdu, dpdv) = if m.uvs.is_empty() {
                    (Vec2::new(b1, b2), e1, e2)
                } else {
                    let (ta, tb, tc) = (m.uvs[ia], m.uvs[ib], m.uvs[ic]);
                    let uv = ta * b0 + tb * b1 + tc * b2;
                    let (d1, d2) = (tb - ta, tc - ta);
                    let det = d1.x * d2.y - d1.y * d2.x;
                    if det.abs() < 1e-12 {
                        let f = crate::geometry::Frame::from_normal(ng);
                        (uv, f.s, f.t)
                    } else {
                        let r = 1.0 / det;
                        (
                            (uv),
                            (e1 * d2.y - e2 * d1.y) * r,
                            (e2 * d1.x - e1 * d2.x) * r,
                        )
                    }
                };
                let ns = match m.normal_map {
                    Some((t, scale)) => {
                        normal_mapped(scene, t, scale, uv, [ns, ng, -ray.d], dpdu, dpdv)
                    }
                    None => ns,
                };
                SurfaceInteraction {
                    p,
                    p_error,
                    t: hit.t,
                    ng,
                    ns,
                    uv,
                    dpdu,
                    dpdv,
                    material: m.material,
                    light: scene.mesh_lights[mi],
                    shape,
                }
            }
            ShapeRef::Sphere(si) => {
                let s = &scene.spheres[si];
                let ng = (p - s.center).normalize_or_zero();
                let p = s.center + ng * s.radius;
                // The uv and its derivatives, which only a material that reads a texture
                // reads: every other material's frame comes from the normal alone, and a
                // sphere carries no normal map or emission texture. They cost an arc
                // tangent, an arc cosine and two normalisations per hit.
                let (uv, dpdu, dpdv) = if scene.materials[s.material].reads_footprint() {
                    sphere_parametrisation(ng, s.radius)
                } else {
                    (Vec2::ZERO, Vec3::ZERO, Vec3::ZERO)
                };
                SurfaceInteraction {
                    p,
                    // The point re-projected onto the sphere: its error is that of
                    // center + r·n, rounded at the magnitude of each term (pbrt-v4's bound).
                    p_error: gamma(5) * (s.center.abs() + (ng * s.radius).abs()),
                    t: hit.t,
                    ng,
                    ns: ng,
                    uv,
                    dpdu,
                    dpdv,
                    material: s.material,
                    light: scene.sphere_lights[si],
                    shape,
                }
            }
        }
    }

    /// Where a ray's offset rays meet the tangent plane here: (∂p/∂x, ∂p/∂y), pbrt's
    /// tangent-plane method.
    pub fn dp_from_differential(&self, diff: &RayDifferential) -> Option<(Vec3, Vec3)> {
        let n = self.ng;
        let d = n.dot(self.p);
        let hit_plane = |o: Vec3, dir: Vec3| -> Option<Vec3> {
            let den = n.dot(dir);
            if den.abs() < 1e-12 {
                return None;
            }
            Some(o + dir * ((d - n.dot(o)) / den))
        };
        let px = hit_plane(diff.rx_o, diff.rx_d)?;
        let py = hit_plane(diff.ry_o, diff.ry_d)?;
        let (dx, dy) = (px - self.p, py - self.p);
        (dx.is_finite() && dy.is_finite()).then_some((dx, dy))
    }

    /// The texture footprint for surface offsets ∂p/∂x and ∂p/∂y: ∂uv/∂x, ∂uv/∂y by least
    /// squares against ∂p/∂u, ∂p/∂v.
    pub fn footprint_from_dp(&self, dpdx: Vec3, dpdy: Vec3) -> UvFootprint {
        let ata00 = self.dpdu.dot(self.dpdu);
        let ata01 = self.dpdu.dot(self.dpdv);
        let ata11 = self.dpdv.dot(self.dpdv);
        let det = ata00 * ata11 - ata01 * ata01;
        if det.abs() <= 1e-20 || !det.is_finite() {
            return UvFootprint::at(self.uv);
        }
        let inv = 1.0 / det;
        let solve = |dp: Vec3| -> Vec2 {
            let (b0, b1) = (self.dpdu.dot(dp), self.dpdv.dot(dp));
            let v = Vec2::new(ata11 * b0 - ata01 * b1, ata00 * b1 - ata01 * b0) * inv;
            if v.is_finite() {
                v
            } else {
                Vec2::ZERO
            }
        };
        UvFootprint {
            uv: self.uv,
            duv_dx: solve(dpdx),
            duv_dy: solve(dpdy),
        }
    }

    /// The texture footprint here for a ray with differentials (none: a point lookup).
    pub fn footprint(&self, diff: Option<&RayDifferential>) -> UvFootprint {
        match diff.and_then(|d| self.dp_from_differential(d)) {
            Some((dx, dy)) => self.footprint_from_dp(dx, dy),
            None => UvFootprint::at(self.uv),
        }
    }

    /// ∂n/∂p applied to a surface offset: the change of the shading normal along `dp`
    /// (spheres: dp / r; flat and interpolated triangles are treated as flat).
    pub fn dn(&self, scene: &Scene, dp: Vec3) -> Vec3 {
        match self.shape {
            ShapeRef::Sphere(i) => dp / scene.spheres[i].radius,
            ShapeRef::Mesh(_) => Vec3::ZERO,
        }
    }
}

/// Barycentrics (b0, b1, b2) of `ray`'s hit on the triangle a, a + e1, a + e2 (normal `n`
/// = e1 × e2), computed from the ray (Möller–Trumbore) and clamped onto the triangle; for a
/// ray nearly parallel to it, from the hit point `p` projected onto its plane.
fn barycentrics(ray: &Ray, a: Vec3, e1: Vec3, e2: Vec3, n: Vec3, p: Vec3) -> (f32, f32, f32) {
    let pvec = ray.d.cross(e2);
    let det = e1.dot(pvec);
    let (b1, b2) = if det.abs() > 1e-12 * e1.length() * e2.length() {
        let inv = 1.0 / det;
        let tvec = ray.o - a;
        (tvec.dot(pvec) * inv, ray.d.dot(tvec.cross(e1)) * inv)
    } else {
        let inv = 1.0 / n.length_squared().max(f32::MIN_POSITIVE);
        let w = p - a;
        (w.cross(e2).dot(n) * inv, e1.cross(w).dot(n) * inv)
    };
    let (b1, b2) = (b1.clamp(0.0, 1.0), b2.clamp(0.0, 1.0));
    let s = b1 + b2;
    let (b1, b2) = if s > 1.0 { (b1 / s, b2 / s) } else { (b1, b2) };
    (1.0 - b1 - b2, b1, b2)
}

impl Accel {
    /// Closest hit of `ray` turned into a [`SurfaceInteraction`].
    pub fn intersect_surface(&self, scene: &Scene, ray: &Ray) -> Option<SurfaceInteraction> {
        self.intersect(ray)
            .map(|h| SurfaceInteraction::new(scene, self, ray, h))
    }
}

/// The uv of unit normal `ng` on a sphere of radius `radius`, with ∂p/∂u and ∂p/∂v.
/// Spherical uv as Mitsuba's `sphere` shows an image: u = φ / 2π around +z and the image's
/// top row at the +z pole. weft's lookups put v = 0 on the bottom row (OBJ's convention;
/// Mitsuba's is the top row), so v = 1 − θ / π.
fn sphere_parametrisation(ng: Vec3, radius: f32) -> (Vec2, Vec3, Vec3) {
    let phi = ng.y.atan2(ng.x);
    let phi = if phi < 0.0 { phi + 2.0 * PI } else { phi };
    let theta = ng.z.clamp(-1.0, 1.0).acos();
    let uv = Vec2::new(phi / (2.0 * PI), 1.0 - theta / PI);
    let r_xy = (ng.x * ng.x + ng.y * ng.y).sqrt() * radius;
    let dpdu = Vec3::new(-ng.y, ng.x, 0.0).normalize_or(Vec3::X) * (2.0 * PI * r_xy);
    // ∂p/∂v = −π ∂p/∂θ, and ng × (∂p/∂u direction) is −∂p/∂θ's direction.
    let dpdv = ng.cross(dpdu).normalize_or(Vec3::Y) * (PI * radius);
    (uv, dpdu, dpdv)
}

#[cfg(test)]
mod tests {
    use crate::accel::Accel;
    use crate::render::{render, RenderOptions};
    use crate::scene::Scene;
    use std::path::Path;

    /// A 4 × 4 grey plane under a directional light, seen from `distance` units away through a
    /// lens narrow enough that it fills the image: with direct lighting every pixel is exactly
    /// albedo / π · E · cos θ — a shadow ray that hits the plane it left shows as a dark pixel.
    fn lit_plane_worst_error(distance: f32) -> (f32, usize) {
        let (d, h) = (distance * 0.8, distance * 0.6);
        let fov = 2.0 * (1.2 / distance).atan().to_degrees();
        let src = format!(
            r#"
            [film]
            width = 64
            height = 48
            spp = 2
            [camera]
            eye = [0.0, {h}, {d}]
            target = [0.0, 0.0, 0.0]
            fov = {fov}
            [integrator]
            type = "direct"
            [materials.grey]
            type = "diffuse"
            albedo = 0.5
            [[shapes]]
            type = "quad"
            material = "grey"
            transform = {{ rotate = {{ axis = [1, 0, 0], angle = -90 }}, scale = {s} }}
            [[lights]]
            type = "directional"
            direction = [0.3, -1.0, -0.2]
            irradiance = [1.0, 1.0, 1.0]
            "#,
            s = 2.0
        );
        let desc = crate::scene::toml::parse(Path::new("far.toml"), &src).unwrap();
        let mut scene: Scene = desc.build().unwrap();
        scene.prepare_textures();
        let accel = Accel::build(&scene);
        let out = render(&scene, &accel, &RenderOptions::default());
        let cos = 1.0 / glam::Vec3::new(0.3, -1.0, -0.2).length();
        let expected = 0.5 / std::f32::consts::PI * cos;
        let mut worst = 0.0f32;
        let mut dark = 0;
        for px in out.pixels.chunks_exact(3) {
            let e = (px[0] - expected).abs() / expected;
            worst = worst.max(e);
            dark += usize::from(px[0] < 0.99 * expected);
        }
        (worst, dark)
    }

    #[test]
    fn a_lit_plane_is_exact_from_near_and_far() {
        for distance in [10.0, 100.0, 1000.0, 1e4] {
            let (worst, dark) = lit_plane_worst_error(distance);
            assert_eq!(dark, 0, "{dark} dark pixels at distance {distance}");
            assert!(
                worst < 1e-4,
                "relative error {worst} at distance {distance}"
            );
        }
    }
}
