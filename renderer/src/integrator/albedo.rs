//! The `albedo` integrator: surface albedo at the first hit, black on a miss. Useful as a
//! noise-free check of geometry, uvs and texture filtering.

use super::{surface_albedo, Counters, Integrator, PathSample, RenderContext};
use crate::geometry::{Ray, RayDifferential};
use crate::sampler::{PixelSampler, Sampler};

/// First-hit albedo.
pub struct AlbedoIntegrator;

impl Integrator for AlbedoIntegrator {
    fn sample(
        &self,
        ctx: &RenderContext,
        ray: Ray,
        diff: &RayDifferential,
        rng: &mut PixelSampler,
        c: &mut Counters,
    ) -> PathSample {
        c.rays += 1;
        let Some(si) = ctx.accel.intersect_surface(ctx.scene, &ray) else {
            return PathSample::default();
        };
        let fp = si.footprint(Some(diff));
        let albedo = surface_albedo(ctx.scene, &si, &fp, rng.next_4d(), c);
        PathSample {
            radiance: albedo,
            albedo,
            normal: si.ns,
            depth: si.t,
        }
    }
}
