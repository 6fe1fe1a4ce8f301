//! Unidirectional path tracing with next-event estimation and BSDF sampling combined by
//! multiple importance sampling (power heuristic), and Russian roulette after depth 3.
//!
//! Depth counts as in Mitsuba 3's `path` plugin: `max_depth` = 1 shows emitters seen
//! directly, 2 adds direct lighting, −1 is unlimited. The `direct` integrator is this one with
//! `max_depth` = 2 and no roulette.

use super::footprint::{propagate, surface_offsets, uv_footprint, PathFootprint};
use super::{
    surface_albedo, surface_bsdf, surface_btf, surface_metal_rough, Counters, Integrator,
    PathSample, RenderContext,
};
use crate::bsdf::{Bsdf, Lobes};
use crate::geometry::{offset_origin, Ray, RayDifferential};
use crate::light::{Emitter, EmitterHit};
use crate::sampler::{PixelSampler, Sampler};
use crate::sampling::mis_power;
use crate::scene::Scene;
use crate::texture::UvFootprint;
use glam::{Vec3, Vec4};

/// Depth from which Russian roulette may end paths.
pub const RR_DEPTH: u32 = 5;

/// Path tracer settings.
pub struct PathIntegrator {
    /// Longest path (Mitsuba's counting); −1 for unlimited.
    pub max_depth: i32,
    /// Depth at which Russian roulette starts.
    pub rr_depth: u32,
    /// Whether a ray can find emission by hitting something (an area light or an
    /// environment). Without, the last bounce, which could only collect emission, is skipped.
    pub hittable_emitters: bool,
    /// Whether any material reads a texture through its footprint. Without, no path tracks
    /// footprints: their ray differentials and cones would never be read.
    pub footprints: bool,
}

impl PathIntegrator {
    /// The path tracer for `scene` with the given depth limits.
    pub fn new(scene: &Scene, max_depth: i32, rr_depth: u32) -> Self {
        let hittable_emitters = scene.lights.iter().any(|l| !l.emitter().is_delta());
        PathIntegrator {
            max_depth,
            rr_depth,
            hittable_emitters,
            footprints: scene.materials.iter().any(|m| m.reads_footprint()),
        }
    }
}

impl Integrator for PathIntegrator {
    fn reads_differentials(&self) -> bool {
        self.footprints
    }

    fn sample(
        &self,
        ctx: &RenderContext,
        ray: Ray,
        diff: &RayDifferential,
        rng: &mut PixelSampler,
        c: &mut Counters,
    ) -> PathSample {
        let scene = ctx.scene;
        let n_lights = scene.lights.len();
        let sel_pdf = if n_lights > 0 {
            1.0 / n_lights as f32
        } else {
            0.0
        };
        let max_depth = if self.max_depth < 0 {
            u32::MAX
        } else {
            self.max_depth as u32
        };
        let mut out = PathSample::default();
        let mut ray = ray;
        let mut throughput = Vec3::ONE;
        let mut eta = 1.0f32;
        let mut prev_pdf = 1.0f32;
        let mut prev_delta = true;
        let mut depth: u32 = 0;
        let mut pfp = PathFootprint::Differential(*diff);
        loop {
            c.rays += 1;
            let Some(si) = ctx.accel.intersect_surface(scene, &ray) else {
                if let Some(ei) = scene.environment {
                    let hit = EmitterHit {
                        d: ray.d,
                        dist: f32::INFINITY,
                        n: Vec3::ZERO,
                        uv: glam::Vec2::ZERO,
                    };
                    let (le, w) = found(
                        scene.lights[ei].emitter(),
                        &hit,
                        prev_delta,
                        prev_pdf,
                        sel_pdf,
                    );
                    out.radiance += throughput * le * w;
                }
                break;
            };
            let wi = -ray.d;
            let offsets = if self.footprints {
                surface_offsets(&pfp, &si, &ray)
            } else {
                None
            };
            // An untextured hit draws no lookup dimensions (they stay reserved, so the path's
            // later dimensions are the same either way) and needs no footprint.
            let (fp, lookup_u) = if scene.materials[si.material].reads_footprint() {
                (uv_footprint(offsets, &si), rng.next_4d())
            } else {
                rng.skip_4d();
                (UvFootprint::at(si.uv), Vec4::ZERO)
            };
            let albedo = surface_albedo(scene, &si, &fp, lookup_u, c);
            if depth == 0 {
                out.albedo = albedo;
                out.normal = si.ns;
                out.depth = si.t;
            }
            // Emission (one-sided, front = counter-clockwise normal).
            if let Some(li) = si.light {
                let hit = EmitterHit {
                    d: ray.d,
                    dist: si.t,
                    n: si.ng,
                    uv: si.uv,
                };
                let (le, w) = found(
                    scene.lights[li].emitter(),
                    &hit,
                    prev_delta,
                    prev_pdf,
                    sel_pdf,
                );
                out.radiance += throughput * le * w;
            }
            if depth + 1 >= max_depth {
                break;
            }
            let mr = surface_metal_rough(scene, &si, &fp, lookup_u, c);
            let btf = surface_btf(scene, &si, wi, &fp, lookup_u, c);
            let (bsdf, frame) = surface_bsdf(scene, &si, wi, albedo, mr, btf.as_ref());
            let wi_l = frame.to_local(wi);
            // Next-event estimation.
            if bsdf.lobes().has_smooth() && n_lights > 0 {
                let u = rng.next_f32();
                let ul = rng.next_2d();
                let li = ((u * n_lights as f32) as usize).min(n_lights - 1);
                if let Some(es) = scene.lights[li].emitter().sample(si.p, ul) {
                    let wo_l = frame.to_local(es.wi);
                    let f = bsdf.eval(wi_l, wo_l);
                    // The light's side of the geometric surface must agree with the shading
                    // frame's: reflection on wi's side, transmission through (as for BSDF samples).
                    let reflect = wo_l.z * wi_l.z > 0.0;
                    let same_side = es.wi.dot(si.ng) * wi.dot(si.ng) > 0.0;
                    let allowed = if reflect {
                        bsdf.lobes().contains(Lobes::REFLECTION)
                    } else {
                        bsdf.lobes().contains(Lobes::TRANSMISSION)
                    };
                    if f != Vec3::ZERO && same_side == reflect && allowed {
                        let o = offset_origin(si.p, si.p_error, si.ng, es.wi);
                        let tmax = if es.dist.is_finite() {
                            es.dist * (1.0 - 2e-4)
                        } else {
                            f32::INFINITY
                        };
                        c.rays += 1;
                        if !ctx.accel.occluded(o, es.wi, tmax) {
                            let w = if es.delta {
                                1.0
                            } else {
                                mis_power(es.pdf * sel_pdf, bsdf.pdf(wi_l, wo_l))
                            };
                            out.radiance += throughput * f * es.weight * (w / sel_pdf);
                        }
                    }
                }
            } else if n_lights > 0 {
                // Keep the random stream aligned whatever the BSDF.
                rng.next_f32();
                rng.next_2d();
            }
            c.count_btf(&btf);
            if !self.hittable_emitters && depth + 2 >= max_depth {
                break;
            }
            // BSDF sampling.
            let u1 = rng.next_f32();
            let u2 = rng.next_2d();
            let sampled = bsdf.sample(wi_l, u1, u2);
            c.count_btf(&btf);
            let Some(bs) = sampled else {
                break;
            };
            let wo = frame.to_world(bs.wo);
            // Reject directions that cross the geometric surface the wrong way (shading normals).
            let reflect = bs.wo.z * wi_l.z > 0.0;
            if (wo.dot(si.ng) * wi.dot(si.ng) > 0.0) != reflect {
                break;
            }
            let n_w = if frame.n.dot(wi) < 0.0 {
                -frame.n
            } else {
                frame.n
            };
            if self.footprints {
                pfp = propagate(
                    &pfp,
                    offsets,
                    scene,
                    &si,
                    &ray,
                    wo,
                    n_w,
                    bs.eta,
                    bs.delta,
                    ctx.camera_spread,
                );
            }
            throughput *= bs.weight;
            eta *= bs.eta;
            prev_pdf = bs.pdf;
            prev_delta = bs.delta;
            depth += 1;
            if throughput == Vec3::ZERO {
                break;
            }
            if depth >= self.rr_depth {
                let q = (throughput.max_element() * eta * eta).min(0.95);
                if rng.next_f32() >= q {
                    break;
                }
                throughput /= q;
            }
            ray = Ray::new(offset_origin(si.p, si.p_error, si.ng, wo), wo);
        }
        out
    }
}

/// Emission a BSDF-sampled ray found on `light` (`hit`), weighed against next-event estimation
/// by the power heuristic (in full after a delta bounce, which next-event estimation cannot
/// produce): the radiance and its MIS weight.
fn found(
    light: &dyn Emitter,
    hit: &EmitterHit,
    prev_delta: bool,
    prev_pdf: f32,
    sel_pdf: f32,
) -> (Vec3, f32) {
    let le = light.eval(hit);
    if le == Vec3::ZERO {
        return (Vec3::ZERO, 0.0);
    }
    let w = if prev_delta {
        1.0
    } else {
        mis_power(prev_pdf, sel_pdf * light.pdf(hit))
    };
    (le, w)
}
