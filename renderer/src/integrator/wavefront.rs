//! The path tracer over a batch of paths, stage by stage: the first step of the wavefront
//! renderer (docs/wavefront.md).
//!
//! Each round takes every live path one bounce further:
//! 1. closest hits of all their rays (a miss ends the path with the environment's emission),
//!    traced side by side after the camera rays' round ([`Accel::intersect_batch`]);
//! 2. hit records for the hits;
//! 3. the hits sorted by material, so that each material's paths are shaded together;
//! 4. shading ([`PathIntegrator::shade`]): emission, the next-event shadow ray, the next ray;
//!    where a material's albedo is an image texture, its run's footprints are found first
//!    ([`PathIntegrator::prepare`]) and looked up in one batch (`ImageTexture::lookup_batch`,
//!    bit-identical to one lookup each), then each hit is shaded with its texel;
//! 5. occlusion of all the shadow rays, traced side by side ([`Accel::occluded_batch`]), whose
//!    estimates go to the paths whose lights are seen;
//! 6. the live paths compacted for the next round.
//!
//! A path meets the same operations in the same order as in [`Integrator::sample`], with its
//! own sample stream, so its result is the same bits; only the order in which different paths
//! are worked on changes, and no result depends on it. The stages are scalar for now; they are
//! where SIMD lanes and ray packets go next.

use super::path::{PathIntegrator, PathState, Prepared, ShadowRay};
#[cfg(doc)]
use super::Integrator;
use super::{albedo_texture, CameraSample, Counters, PathSample, RenderContext};
#[cfg(doc)]
use crate::accel::Accel;
use crate::accel::{Hit, SurfaceInteraction};
use glam::Vec4;

/// Runs the camera samples `cams` through `integ` as one batch, appending each one's result to
/// `out` in order.
pub fn trace(
    integ: &PathIntegrator,
    ctx: &RenderContext,
    cams: Vec<CameraSample>,
    out: &mut Vec<PathSample>,
    c: &mut Counters,
) {
    let (scene, accel) = (ctx.scene, ctx.accel);
    let mut paths: Vec<PathState> = cams.into_iter().map(PathState::new).collect();
    let n = paths.len();
    let mut live: Vec<u32> = (0..n as u32).collect();
    let mut next: Vec<u32> = Vec::with_capacity(n);
    let mut hits: Vec<(u32, Hit)> = Vec::with_capacity(n);
    let mut records: Vec<(u32, SurfaceInteraction)> = Vec::with_capacity(n);
    let mut order: Vec<u64> = Vec::with_capacity(n);
    let mut shadows: Vec<(u32, ShadowRay)> = Vec::with_capacity(n);
    let mut found: Vec<Option<Hit>> = vec![None; n];
    let mut blocked: Vec<bool> = Vec::with_capacity(n);
    let mut camera_rays = true;
    let mut prepared: Vec<Prepared> = Vec::with_capacity(n);
    let (mut fps, mut us, mut texels) = (Vec::new(), Vec::new(), Vec::new());
    while !live.is_empty() {
        // Camera rays are coherent and trace fastest one at a time; the incoherent rays of
        // later rounds trace faster side by side (Accel::intersect_batch). Same hits either
        // way, bit for bit.
        if camera_rays {
            for (f, &i) in found.iter_mut().zip(&live) {
                *f = accel.intersect(&paths[i as usize].ray);
            }
            camera_rays = false;
        } else {
            let ray = |k: usize| paths[live[k] as usize].ray;
            accel.intersect_batch(live.len(), ray, |k, h| found[k] = h);
        }
        hits.clear();
        for (&h, &i) in found.iter().zip(&live) {
            c.rays += 1;
            match h {
                Some(h) => hits.push((i, h)),
                None => integ.miss(scene, &mut paths[i as usize]),
            }
        }
        records.clear();
        records.extend(hits.iter().map(|&(i, h)| {
            (
                i,
                SurfaceInteraction::new(scene, accel, &paths[i as usize].ray, h),
            )
        }));
        // Material in the high half, record in the low: sorted, each material's hits are
        // together and in path order.
        order.clear();
        order.extend(
            records
                .iter()
                .enumerate()
                .map(|(k, (_, si))| ((si.material as u64) << 32) | k as u64),
        );
        order.sort_unstable();
        shadows.clear();
        next.clear();
        // Each material's run of hits in turn. Where its albedo is an image texture, the
        // run's lookups go in one batch between the two halves of the shading.
        let mut start = 0;
        while start < order.len() {
            let material = (order[start] >> 32) as usize;
            let len = order[start..]
                .iter()
                .take_while(|&&key| (key >> 32) as usize == material)
                .count();
            let run = &order[start..start + len];
            start += len;
            let texture = albedo_texture(&scene.materials[material]);
            prepared.clear();
            texels.clear();
            if let Some(t) = texture {
                for &key in run {
                    let (i, si) = &records[key as u32 as usize];
                    prepared.push(integ.prepare(scene, &mut paths[*i as usize], si));
                }
                fps.clear();
                fps.extend(prepared.iter().map(|p| p.fp));
                us.clear();
                us.extend(prepared.iter().map(|p| p.lookup_u));
                texels.resize(run.len(), Vec4::ZERO);
                let tex = &scene.textures[t];
                let kind = scene.filter_override.unwrap_or(tex.filter);
                tex.lookup_batch(&fps, kind, &us, &mut texels, &mut c.filters[kind as usize]);
            }
            for (j, &key) in run.iter().enumerate() {
                let (i, si) = &records[key as u32 as usize];
                let path = &mut paths[*i as usize];
                let shaded = match texture {
                    Some(_) => {
                        let albedo = Some(texels[j].truncate());
                        integ.shade_prepared(ctx, path, si, &prepared[j], albedo, c)
                    }
                    None => integ.shade(ctx, path, si, c),
                };
                if let Some(sh) = shaded.shadow {
                    shadows.push((*i, sh));
                }
                if shaded.alive {
                    next.push(*i);
                }
            }
        }
        blocked.clear();
        blocked.resize(shadows.len(), false);
        let seg = |k: usize| {
            let sh = &shadows[k].1;
            (sh.o, sh.d, sh.tmax)
        };
        accel.occluded_batch(shadows.len(), seg, |k, b| blocked[k] = b);
        for ((i, sh), &b) in shadows.iter().zip(&blocked) {
            c.rays += 1;
            if !b {
                paths[*i as usize].out.radiance += sh.radiance;
            }
        }
        std::mem::swap(&mut live, &mut next);
    }
    out.extend(paths.into_iter().map(|p| p.out));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::accel::Accel;
    use crate::integrator::from_scene;
    use crate::render::camera_sample;
    use crate::scene::Scene;

    fn bits(r: &PathSample) -> [u32; 10] {
        let [a, b, c] = r.radiance.to_array();
        let [d, e, f] = r.albedo.to_array();
        let [g, h, i] = r.normal.to_array();
        [a, b, c, d, e, f, g, h, i, r.depth].map(f32::to_bits)
    }

    /// On scenes with area lights, an environment, glass, mirrors, textures through ray
    /// differentials and a BTF, batches of any size give each camera sample the bits that
    /// tracing it alone gives, and count the same rays and lookups.
    #[test]
    fn batches_give_the_bits_of_paths_traced_one_at_a_time() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../scenes");
        for name in [
            "cornell.toml",
            "envmap.toml",
            "glass_sphere.toml",
            "mirror_texture.toml",
            "btf.toml",
            "roughplastic.toml",
        ] {
            let scene = Scene::load(&dir.join(name)).unwrap();
            let accel = Accel::build(&scene);
            let integ = from_scene(&scene);
            let scale = crate::render::differential_scale(scene.film.sampler, scene.film.spp);
            let diff_scale = integ.reads_differentials().then_some(scale);
            let ctx = RenderContext {
                scene: &scene,
                accel: &accel,
                camera_spread: scene.camera.pixel_spread() * scale,
            };
            let (w, h) = (scene.film.width as usize, scene.film.height as usize);
            // A scatter of pixels over the whole image, two samples each.
            let cams: Vec<CameraSample> = (0..w * h)
                .step_by(97)
                .flat_map(|p| (0..2).map(move |s| (p, s)))
                .map(|(p, s)| camera_sample(&scene, p % w, p / w, s, diff_scale))
                .collect();
            let mut alone = Counters::default();
            let want: Vec<[u32; 10]> = cams
                .iter()
                .map(|cam| bits(&integ.sample(&ctx, cam.clone(), &mut alone)))
                .collect();
            assert!(
                want.iter().any(|b| b[..3].iter().any(|&v| v != 0)),
                "{name}: some sample must see light"
            );
            for batch in [1, 7, 256, cams.len()] {
                let mut c = Counters::default();
                let mut got = Vec::new();
                for part in cams.chunks(batch) {
                    integ.sample_batch(&ctx, part.to_vec(), &mut got, &mut c);
                }
                let got: Vec<[u32; 10]> = got.iter().map(bits).collect();
                assert_eq!(got, want, "{name}, batches of {batch}");
                assert_eq!(c.rays, alone.rays, "{name}: rays");
                assert_eq!(
                    [c.btf_lookups, c.btf_evals, c.btf_pairs],
                    [alone.btf_lookups, alone.btf_evals, alone.btf_pairs],
                    "{name}: BTF counts"
                );
                let lookups = |c: &Counters| c.filters.map(|f| (f.lookups, f.texels, f.probes));
                assert_eq!(lookups(&c), lookups(&alone), "{name}: texture lookups");
            }
        }
    }
}
