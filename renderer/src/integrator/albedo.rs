//! The `albedo` integrator: surface albedo at the first hit, black on a miss. Useful as a
//! noise-free check of geometry, uvs and texture filtering.

use super::{surface_albedo, CameraSample, Counters, Integrator, PathSample, RenderContext};
use crate::sampler::Sampler;
use crate::scene::Scene;
use crate::texture::UvFootprint;

/// First-hit albedo.
pub struct AlbedoIntegrator {
    /// Whether any material reads a texture through its footprint. Without one, the camera
    /// rays need no differentials and no hit needs a footprint.
    pub footprints: bool,
}

impl AlbedoIntegrator {
    /// The integrator for `scene`.
    pub fn new(scene: &Scene) -> Self {
        AlbedoIntegrator {
            footprints: scene.reads_footprints(),
        }
    }
}

impl Integrator for AlbedoIntegrator {
    fn sample(&self, ctx: &RenderContext, cam: CameraSample, c: &mut Counters) -> PathSample {
        let mut rng = cam.rng;
        c.rays += 1;
        let Some(si) = ctx.accel.intersect_surface(ctx.scene, &cam.ray) else {
            return PathSample::default();
        };
        // An untextured hit's albedo reads neither its footprint nor the lookup dimensions
        // (and nothing is drawn after them), so both are skipped: the same albedo, without
        // the tangent-plane intersections of the differentials and the sampler's hashes.
        let (fp, u) = if ctx.scene.materials[si.material].reads_footprint() {
            (si.footprint(Some(&cam.diff)), rng.next_4d())
        } else {
            (UvFootprint::at(si.uv), glam::Vec4::ZERO)
        };
        let albedo = surface_albedo(ctx.scene, &si, &fp, u, c);
        PathSample {
            radiance: albedo,
            albedo,
            normal: si.ns,
            depth: si.t,
        }
    }

    fn reads_differentials(&self) -> bool {
        self.footprints
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Accel;
    use crate::render::camera_sample;

    /// Without a textured material the camera rays carry no differentials, and a hit still
    /// returns its material's albedo; with one, they do.
    #[test]
    fn footprints_only_where_a_texture_reads_them() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
        let scene = Scene::load(&dir.join("cornell.toml")).unwrap();
        let integ = AlbedoIntegrator::new(&scene);
        assert!(!integ.reads_differentials());
        let accel = Accel::build(&scene);
        let ctx = RenderContext {
            scene: &scene,
            accel: &accel,
            camera_spread: 0.0,
        };
        // The centre pixel sees the back wall, white.
        let (w, h) = (scene.film.width as usize, scene.film.height as usize);
        let cam = camera_sample(&scene, w / 2, h / 2, 0, None);
        let got = integ.sample(&ctx, cam, &mut Counters::default()).albedo;
        assert_eq!(got, glam::Vec3::new(0.725, 0.71, 0.68));
        let textured = Scene::load(&dir.join("mirror_texture.toml")).unwrap();
        assert!(AlbedoIntegrator::new(&textured).reads_differentials());
    }
}
