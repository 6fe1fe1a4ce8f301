//! The `albedo` integrator: surface albedo at the first hit, black on a miss. Useful as a
//! noise-free check of geometry, uvs and texture filtering.

use super::{surface_albedo, CameraSample, Counters, Integrator, PathSample, RenderContext};
use crate::sampler::Sampler;

/// First-hit albedo.
pub struct AlbedoIntegrator;

impl Integrator for AlbedoIntegrator {
    fn sample(&self, ctx: &RenderContext, cam: CameraSample, c: &mut Counters) -> PathSample {
        let mut rng = cam.rng;
        c.rays += 1;
        let Some(si) = ctx.accel.intersect_surface(ctx.scene, &cam.ray) else {
            return PathSample::default();
        };
        let fp = si.footprint(Some(&cam.diff));
        let albedo = surface_albedo(ctx.scene, &si, &fp, rng.next_4d(), c);
        PathSample {
            radiance: albedo,
            albedo,
            normal: si.ns,
            depth: si.t,
        }
    }
}
