//! Texture footprints along a path.
//!
//! Camera rays carry exact ray differentials. Through mirror reflection and dielectric
//! refraction they are propagated as Igehy (1999) derives (the normal's change is that of the
//! true surface for spheres; triangles count as flat). After the first diffuse bounce the
//! differentials lose meaning, so the path switches to a ray cone (Amanatides 1984; Akenine-
//! Möller et al. 2019): its width at the diffuse hit is the mean of |∂p/∂x| and |∂p/∂y| there,
//! and it then grows with distance at the camera's smallest per-pixel spread, never by the
//! BSDF's lobe — pbrt-v4's choice of reusing the camera's smallest differential, conservative
//! in that it errs towards sharp (aliasing-prone) rather than blurred lookups.

use crate::accel::SurfaceInteraction;
use crate::geometry::{Ray, RayDifferential};
use crate::scene::Scene;
use crate::texture::UvFootprint;
use glam::Vec3;

/// How the current path segment's footprint is tracked.
#[derive(Clone, Copy, Debug)]
pub enum PathFootprint {
    /// Exact differentials (camera ray, or after specular events only).
    Differential(RayDifferential),
    /// A cone of width `width` at the segment's origin growing by `spread` per unit length.
    Cone {
        /// Width at the ray origin.
        width: f32,
        /// Growth of the width per unit distance.
        spread: f32,
    },
}

/// Offsets (∂p/∂x, ∂p/∂y) on the surface for this footprint at hit `si` of `ray`.
pub fn surface_offsets(
    fp: &PathFootprint,
    si: &SurfaceInteraction,
    ray: &Ray,
) -> Option<(Vec3, Vec3)> {
    match fp {
        PathFootprint::Differential(d) => si.dp_from_differential(d),
        PathFootprint::Cone { width, spread } => {
            let w = width + spread * si.t;
            if w <= 0.0 {
                return None;
            }
            let n = si.ng;
            let cos = n.dot(ray.d).abs().max(1e-3);
            let across = n.cross(ray.d);
            let across = if across.length_squared() > 1e-12 {
                across.normalize()
            } else {
                crate::geometry::Frame::from_normal(n).s
            };
            let along = n.cross(across).normalize();
            Some((across * w, along * (w / cos)))
        }
    }
}

/// The texture footprint at `si` from its [`surface_offsets`] (a point lookup when they are
/// unavailable).
pub fn uv_footprint(offsets: Option<(Vec3, Vec3)>, si: &SurfaceInteraction) -> UvFootprint {
    match offsets {
        Some((dx, dy)) => si.footprint_from_dp(dx, dy),
        None => UvFootprint::at(si.uv),
    }
}

/// The footprint of the path's next segment, leaving `si` in direction `wo`, given the
/// [`surface_offsets`] of `fp` at `si` (computed once per hit, for its lookups and for this).
///
/// `n` is the shading normal on the side of the incoming direction, `eta` the relative
/// index crossed (η_t/η_i; 1 for reflection), `specular` whether the event was a delta one.
#[allow(clippy::too_many_arguments)]
pub fn propagate(
    fp: &PathFootprint,
    offsets: Option<(Vec3, Vec3)>,
    scene: &Scene,
    si: &SurfaceInteraction,
    ray: &Ray,
    wo: Vec3,
    n: Vec3,
    eta: f32,
    specular: bool,
    camera_spread: f32,
) -> PathFootprint {
    match (fp, offsets, specular) {
        (PathFootprint::Differential(d), Some((dpdx, dpdy)), true) => {
            let w = -ray.d;
            let step = |dp: Vec3, ddir: Vec3| -> (Vec3, Vec3) {
                let dn = scene_dn(scene, si, dp, n);
                let dw = -(ddir - ray.d);
                let ddn = dw.dot(n) + w.dot(dn);
                let new_dir = if wo.dot(n) > 0.0 {
                    // Reflection r = 2(w·n)n − w.
                    wo + 2.0 * (ddn * n + w.dot(n) * dn) - dw
                } else {
                    // Refraction t = −μ_r w + (μ_r (w·n) − cos θt) n with μ_r = η_i/η_t.
                    let mu_r = 1.0 / eta;
                    let cos_t = (-wo).dot(n).abs().max(1e-6);
                    let mu = mu_r * w.dot(n) - cos_t;
                    let dmu = (mu_r - mu_r * mu_r * w.dot(n) / cos_t) * ddn;
                    wo - mu_r * dw + mu * dn + dmu * n
                };
                (si.p + dp, new_dir)
            };
            let (rx_o, rx_d) = step(dpdx, d.rx_d);
            let (ry_o, ry_d) = step(dpdy, d.ry_d);
            PathFootprint::Differential(RayDifferential {
                rx_o,
                rx_d,
                ry_o,
                ry_d,
            })
        }
        (PathFootprint::Cone { width, spread }, _, _) => PathFootprint::Cone {
            width: width + spread * si.t,
            spread: *spread,
        },
        (_, Some((dpdx, dpdy)), _) => PathFootprint::Cone {
            width: 0.5 * (dpdx.length() + dpdy.length()),
            spread: camera_spread,
        },
        (_, None, _) => PathFootprint::Cone {
            width: 0.0,
            spread: camera_spread,
        },
    }
}

/// The normal's change along `dp`, on the side of `n`.
fn scene_dn(scene: &Scene, si: &SurfaceInteraction, dp: Vec3, n: Vec3) -> Vec3 {
    let dn = si.dn(scene, dp);
    if n.dot(si.ns) < 0.0 {
        -dn
    } else {
        dn
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::description::Description;
    use crate::scene::{ShapeRef, Sphere};
    use glam::Vec2;

    fn plane_hit(p: Vec3, t: f32) -> SurfaceInteraction {
        SurfaceInteraction {
            p,
            p_error: Vec3::ZERO,
            t,
            ng: Vec3::Z,
            ns: Vec3::Z,
            uv: Vec2::ZERO,
            dpdu: Vec3::X,
            dpdv: Vec3::Y,
            material: 0,
            light: None,
            shape: ShapeRef::Mesh(0),
        }
    }

    fn scene() -> Scene {
        let mut d = Description::new("t".into());
        d.spheres.push(Sphere {
            center: Vec3::ZERO,
            radius: 1.0,
            material: 0,
            emission: None,
            world_to_object: glam::Mat4::from_translation(-(Vec3::ZERO)),
        });
        d.build().unwrap()
    }

    #[test]
    fn a_flat_mirror_reflects_differentials_like_a_mirrored_camera() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
        let d = RayDifferential {
            rx_o: ray.o,
            rx_d: Vec3::new(0.01, 0.0, -1.0).normalize(),
            ry_o: ray.o,
            ry_d: Vec3::new(0.0, 0.01, -1.0).normalize(),
        };
        let si = plane_hit(Vec3::ZERO, 1.0);
        let pf = PathFootprint::Differential(d);
        let out = propagate(
            &pf,
            surface_offsets(&pf, &si, &ray),
            &scene(),
            &si,
            &ray,
            Vec3::Z,
            Vec3::Z,
            1.0,
            true,
            0.001,
        );
        let PathFootprint::Differential(r) = out else {
            panic!("still a differential")
        };
        assert!(
            (r.rx_o - Vec3::new(0.01, 0.0, 0.0)).length() < 1e-4,
            "{:?}",
            r.rx_o
        );
        assert!(
            (r.rx_d - Vec3::new(0.01, 0.0, 1.0).normalize()).length() < 1e-4,
            "{:?}",
            r.rx_d
        );
        // A second plane at z = 1 sees the same footprint as a camera at z = −1 would: 0.02.
        let ray2 = Ray::new(Vec3::ZERO, Vec3::Z);
        let si2 = SurfaceInteraction {
            ng: -Vec3::Z,
            ns: -Vec3::Z,
            ..plane_hit(Vec3::new(0.0, 0.0, 1.0), 1.0)
        };
        let (dx, _) = surface_offsets(&PathFootprint::Differential(r), &si2, &ray2).unwrap();
        assert!((dx.length() - 0.02).abs() < 1e-3, "{dx}");
    }

    #[test]
    fn refraction_into_glass_narrows_the_spread_by_eta() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
        let d = RayDifferential {
            rx_o: ray.o,
            rx_d: Vec3::new(0.01, 0.0, -1.0).normalize(),
            ry_o: ray.o,
            ry_d: Vec3::new(0.0, 0.01, -1.0).normalize(),
        };
        let si = plane_hit(Vec3::ZERO, 1.0);
        let pf = PathFootprint::Differential(d);
        let out = propagate(
            &pf,
            surface_offsets(&pf, &si, &ray),
            &scene(),
            &si,
            &ray,
            -Vec3::Z,
            Vec3::Z,
            1.5,
            true,
            0.001,
        );
        let PathFootprint::Differential(r) = out else {
            panic!()
        };
        // Snell at small angles: the direction offset shrinks by 1/1.5.
        assert!((r.rx_d.x - 0.01 / 1.5).abs() < 2e-4, "{:?}", r.rx_d);
    }

    #[test]
    fn a_diffuse_bounce_switches_to_a_cone() {
        let ray = Ray::new(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
        let d = RayDifferential {
            rx_o: ray.o,
            rx_d: Vec3::new(0.01, 0.0, -1.0).normalize(),
            ry_o: ray.o,
            ry_d: Vec3::new(0.0, 0.01, -1.0).normalize(),
        };
        let (pf, si) = (PathFootprint::Differential(d), plane_hit(Vec3::ZERO, 1.0));
        let out = propagate(
            &pf,
            surface_offsets(&pf, &si, &ray),
            &scene(),
            &si,
            &ray,
            Vec3::Z,
            Vec3::Z,
            1.0,
            false,
            0.002,
        );
        let PathFootprint::Cone { width, spread } = out else {
            panic!()
        };
        assert!((width - 0.01).abs() < 1e-4 && spread == 0.002);
    }
}
