//! Unidirectional path tracing with next-event estimation and BSDF sampling combined by
//! multiple importance sampling (power heuristic), and Russian roulette after depth 3.
//!
//! Depth counts as in Mitsuba 3's `path` plugin: `max_depth` = 1 shows emitters seen
//! directly, 2 adds direct lighting, −1 is unlimited. The `direct` integrator is this one with
//! `max_depth` = 2 and no roulette.
//!
//! A path is a [`PathState`] advanced one hit at a time by [`PathIntegrator::shade`], which
//! leaves the shadow ray it wants traced in a [`ShadowRay`]. [`Integrator::sample`] runs one
//! path to its end; [`super::wavefront`] runs a batch of them stage by stage through the same
//! two functions, so both give the same bits.

use super::footprint::{propagate, surface_offsets, uv_footprint, PathFootprint};
use super::{
    surface_albedo, surface_bsdf, surface_btf, surface_metal_rough, CameraSample, Counters,
    Integrator, PathSample, RenderContext,
};
use crate::accel::SurfaceInteraction;
use crate::bsdf::{Bsdf, Lobes};
use crate::geometry::{offset_origin, Ray};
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
    /// The probability of picking any one light for next-event estimation (zero without
    /// lights).
    pub light_pick_pdf: f32,
}

/// One path between bounces: the ray it traces next and what it has gathered so far.
#[derive(Clone, Debug)]
pub struct PathState {
    /// The ray to trace next.
    pub ray: Ray,
    /// Product of the BSDF sample weights so far (and of 1/q for roulette survivals).
    pub throughput: Vec3,
    /// Product of the relative indices of refraction crossed (for roulette).
    pub eta: f32,
    /// Solid-angle pdf of the direction `ray` was sampled with (MIS at the emitter it finds).
    pub prev_pdf: f32,
    /// Whether `ray` came from a delta lobe (or the camera).
    pub prev_delta: bool,
    /// Bounces so far.
    pub depth: u32,
    /// The footprint of `ray`, for texture lookups at its hit.
    pub footprint: PathFootprint,
    /// Radiance and first-hit AOVs gathered so far.
    pub out: PathSample,
    /// The path's sample stream.
    pub rng: PixelSampler,
}

impl PathState {
    /// A path starting at camera sample `cam`.
    pub fn new(cam: CameraSample) -> Self {
        PathState {
            ray: cam.ray,
            throughput: Vec3::ONE,
            eta: 1.0,
            prev_pdf: 1.0,
            prev_delta: true,
            depth: 0,
            footprint: PathFootprint::Differential(cam.diff),
            out: PathSample::default(),
            rng: cam.rng,
        }
    }
}

/// A shadow ray a hit asks for and what it adds to the path's radiance when nothing blocks it.
#[derive(Clone, Copy, Debug)]
pub struct ShadowRay {
    /// Origin, offset off the surface.
    pub o: Vec3,
    /// Unit direction towards the light.
    pub d: Vec3,
    /// Distance up to which a blocker counts.
    pub tmax: f32,
    /// The next-event estimate, added to the radiance if the light is visible.
    pub radiance: Vec3,
}

/// What [`PathIntegrator::prepare`] works out at a hit before any texture lookup: the
/// surface offsets of the path's footprint, the uv footprint and the lookup dimensions.
#[derive(Clone, Copy, Debug)]
pub struct Prepared {
    offsets: Option<(Vec3, Vec3)>,
    /// The hit's footprint in uv.
    pub fp: UvFootprint,
    /// The lookup dimensions drawn for the hit (zero where the material reads no texture).
    pub lookup_u: Vec4,
}

/// What [`PathIntegrator::shade`] decided at one hit.
#[derive(Clone, Copy, Debug)]
pub struct Shaded {
    /// The next-event estimate's shadow ray, if one is to be traced.
    pub shadow: Option<ShadowRay>,
    /// Whether the path goes on (its state holds the next ray).
    pub alive: bool,
}

impl PathIntegrator {
    /// The path tracer for `scene` with the given depth limits.
    pub fn new(scene: &Scene, max_depth: i32, rr_depth: u32) -> Self {
        let hittable_emitters = scene.lights.iter().any(|l| !l.emitter().is_delta());
        PathIntegrator {
            max_depth,
            rr_depth,
            hittable_emitters,
            footprints: scene.reads_footprints(),
            light_pick_pdf: match scene.lights.len() {
                0 => 0.0,
                n => 1.0 / n as f32,
            },
        }
    }

    /// The longest path in bounces, as an unsigned bound.
    fn depth_limit(&self) -> u32 {
        if self.max_depth < 0 {
            u32::MAX
        } else {
            self.max_depth as u32
        }
    }

    /// Ends path `st`, whose ray escaped: the environment's emission, if there is one.
    pub fn miss(&self, scene: &Scene, st: &mut PathState) {
        if let Some(ei) = scene.environment {
            let hit = EmitterHit {
                d: st.ray.d,
                dist: f32::INFINITY,
                n: Vec3::ZERO,
                uv: glam::Vec2::ZERO,
            };
            let (le, w) = found(
                scene.lights[ei].emitter(),
                &hit,
                st.prev_delta,
                st.prev_pdf,
                self.light_pick_pdf,
            );
            st.out.radiance += st.throughput * le * w;
        }
    }

    /// Shades path `st` at `si`, the hit of its ray: emission found there, the next-event
    /// estimate's shadow ray, and the BSDF-sampled next ray (left in `st`) unless the path
    /// ends here.
    pub fn shade(
        &self,
        ctx: &RenderContext,
        st: &mut PathState,
        si: &SurfaceInteraction,
        c: &mut Counters,
    ) -> Shaded {
        let prepared = self.prepare(ctx.scene, st, si);
        self.shade_prepared(ctx, st, si, &prepared, None, c)
    }

    /// The first part of [`PathIntegrator::shade`]: the hit's footprint and its lookup
    /// dimensions, drawn from the path's sampler. The wavefront runs this for a material's
    /// whole run of hits, looks their textures up in one batch, then shades each.
    pub fn prepare(&self, scene: &Scene, st: &mut PathState, si: &SurfaceInteraction) -> Prepared {
        let offsets = if self.footprints {
            surface_offsets(&st.footprint, si, &st.ray)
        } else {
            None
        };
        // An untextured hit draws no lookup dimensions (they stay reserved, so the path's
        // later dimensions are the same either way) and needs no footprint.
        let (fp, lookup_u) = if scene.materials[si.material].reads_footprint() {
            (uv_footprint(offsets, si), st.rng.next_4d())
        } else {
            st.rng.skip_4d();
            (UvFootprint::at(si.uv), Vec4::ZERO)
        };
        Prepared {
            offsets,
            fp,
            lookup_u,
        }
    }

    /// The rest of [`PathIntegrator::shade`] after [`PathIntegrator::prepare`]. `albedo`, when
    /// given, is the material's albedo texture already looked up at `prepared`'s footprint
    /// with its lookup dimensions (what the shading would look up itself).
    pub fn shade_prepared(
        &self,
        ctx: &RenderContext,
        st: &mut PathState,
        si: &SurfaceInteraction,
        prepared: &Prepared,
        albedo: Option<Vec3>,
        c: &mut Counters,
    ) -> Shaded {
        let scene = ctx.scene;
        let n_lights = scene.lights.len();
        let sel_pdf = self.light_pick_pdf;
        let max_depth = self.depth_limit();
        let mut shaded = Shaded {
            shadow: None,
            alive: false,
        };
        let ray = st.ray;
        let wi = -ray.d;
        let Prepared {
            offsets,
            fp,
            lookup_u,
        } = *prepared;
        let rng = &mut st.rng;
        let albedo = albedo.unwrap_or_else(|| surface_albedo(scene, si, &fp, lookup_u, c));
        if st.depth == 0 {
            st.out.albedo = albedo;
            st.out.normal = si.ns;
            st.out.depth = si.t;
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
                st.prev_delta,
                st.prev_pdf,
                sel_pdf,
            );
            st.out.radiance += st.throughput * le * w;
        }
        if st.depth + 1 >= max_depth {
            return shaded;
        }
        let mr = surface_metal_rough(scene, si, &fp, lookup_u, c);
        let btf = surface_btf(scene, si, wi, &fp, lookup_u, c);
        let (bsdf, frame) = surface_bsdf(scene, si, wi, albedo, mr, btf.as_ref());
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
                    let tmax = if es.dist.is_finite() {
                        es.dist * (1.0 - 2e-4)
                    } else {
                        f32::INFINITY
                    };
                    let w = if es.delta {
                        1.0
                    } else {
                        mis_power(es.pdf * sel_pdf, bsdf.pdf(wi_l, wo_l))
                    };
                    shaded.shadow = Some(ShadowRay {
                        o: offset_origin(si.p, si.p_error, si.ng, es.wi),
                        d: es.wi,
                        tmax,
                        radiance: st.throughput * f * es.weight * (w / sel_pdf),
                    });
                }
            }
        } else if n_lights > 0 {
            // Keep the random stream aligned whatever the BSDF.
            rng.next_f32();
            rng.next_2d();
        }
        c.count_btf(&btf);
        if !self.hittable_emitters && st.depth + 2 >= max_depth {
            return shaded;
        }
        // BSDF sampling.
        let u1 = rng.next_f32();
        let u2 = rng.next_2d();
        let sampled = bsdf.sample(wi_l, u1, u2);
        c.count_btf(&btf);
        let Some(bs) = sampled else {
            return shaded;
        };
        let wo = frame.to_world(bs.wo);
        // Reject directions that cross the geometric surface the wrong way (shading normals).
        let reflect = bs.wo.z * wi_l.z > 0.0;
        if (wo.dot(si.ng) * wi.dot(si.ng) > 0.0) != reflect {
            return shaded;
        }
        let n_w = if frame.n.dot(wi) < 0.0 {
            -frame.n
        } else {
            frame.n
        };
        if self.footprints {
            st.footprint = propagate(
                &st.footprint,
                offsets,
                scene,
                si,
                &ray,
                wo,
                n_w,
                bs.eta,
                bs.delta,
                ctx.camera_spread,
            );
        }
        st.throughput *= bs.weight;
        st.eta *= bs.eta;
        st.prev_pdf = bs.pdf;
        st.prev_delta = bs.delta;
        st.depth += 1;
        if st.throughput == Vec3::ZERO {
            return shaded;
        }
        if st.depth >= self.rr_depth {
            let q = (st.throughput.max_element() * st.eta * st.eta).min(0.95);
            if st.rng.next_f32() >= q {
                return shaded;
            }
            st.throughput /= q;
        }
        st.ray = Ray::new(offset_origin(si.p, si.p_error, si.ng, wo), wo);
        shaded.alive = true;
        shaded
    }
}

impl Integrator for PathIntegrator {
    fn reads_differentials(&self) -> bool {
        self.footprints
    }

    fn sample(&self, ctx: &RenderContext, cam: CameraSample, c: &mut Counters) -> PathSample {
        let mut st = PathState::new(cam);
        loop {
            c.rays += 1;
            let Some(si) = ctx.accel.intersect_surface(ctx.scene, &st.ray) else {
                self.miss(ctx.scene, &mut st);
                break;
            };
            let shaded = self.shade(ctx, &mut st, &si, c);
            if let Some(sh) = shaded.shadow {
                c.rays += 1;
                if !ctx.accel.occluded(sh.o, sh.d, sh.tmax) {
                    st.out.radiance += sh.radiance;
                }
            }
            if !shaded.alive {
                break;
            }
        }
        st.out
    }

    fn sample_batch(
        &self,
        ctx: &RenderContext,
        cams: Vec<CameraSample>,
        out: &mut Vec<PathSample>,
        c: &mut Counters,
    ) {
        super::wavefront::trace(self, ctx, cams, out, c);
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
