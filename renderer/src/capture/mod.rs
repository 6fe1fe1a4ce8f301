//! BTF capture: a tile of microgeometry path traced from every view direction of a dome under
//! every light direction, into a [`Btf`] (the convention is in [`crate::btf`]).
//!
//! For each texel, view and sample, one camera path starts above the tile on the line along
//! −ωo through a stratified point of the texel's footprint on the reference plane z = 0
//! (rectification: what a ray crossing z = 0 there sees, parallax and masking included) and is
//! traced through the periodic tile ([`periodic`]). Light is directional with E⊥ = 1, so every
//! light direction is a delta light that only next-event estimation reaches: at each vertex,
//! one shadow ray per light direction, while the path itself (BSDF sampling, throughput,
//! texture lookups) is shared by all lights. That is what makes a capture one path set per view
//! instead of one per (view, light) pair; [`CaptureOptions::shared_paths`] = false traces the
//! naive way, one path set per pair, for the benchmark that measures the difference.
//!
//! Deterministic: every path draws from its own Sobol stream keyed by (seed, view, texel,
//! sample), and every (view, row) of the output is written by one task.

pub mod periodic;

use crate::accel::Accel;
use crate::bsdf::{Bsdf, Lobes};
use crate::btf::{Btf, BtfData, Dome};
use crate::geometry::offset_origin;
use crate::integrator::{surface_albedo, surface_bsdf, surface_btf, surface_metal_rough, Counters};
use crate::progress::Progress;
use crate::sampler::{PixelSampler, Sampler, SamplerKind};
use crate::scene::tile::Tile;
use crate::texture::UvFootprint;
use glam::{Vec2, Vec3};
use periodic::Periodic;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// Depth from which Russian roulette may end capture paths (as the path tracer's).
const RR_DEPTH: u32 = crate::integrator::path::RR_DEPTH;

/// How to capture.
#[derive(Clone, Debug)]
pub struct CaptureOptions {
    /// Texels per side.
    pub texels: usize,
    /// View directions.
    pub views: Dome,
    /// Light directions.
    pub lights: Dome,
    /// Paths per texel and view.
    pub spp: u32,
    /// Path depth (Mitsuba's counting, −1 unlimited).
    pub max_depth: i32,
    /// Seed of the sample streams.
    pub seed: u64,
    /// One path set per view for all lights (true), or one per (view, light) pair.
    pub shared_paths: bool,
    /// Told (work done, total) as (view, row) tasks finish.
    pub progress: Option<Progress>,
}

/// What a capture counted.
#[derive(Clone, Copy, Debug, Default)]
pub struct CaptureStats {
    /// Camera paths traced.
    pub paths: u64,
    /// BVH queries (camera, bounce and shadow rays, one per column crossed).
    pub rays: u64,
}

/// Bytes the capture's full matrix needs.
pub fn memory_needed(texels: usize, views: usize, lights: usize) -> u64 {
    (texels as u64 * texels as u64)
        .saturating_mul(views as u64 * lights as u64)
        .saturating_mul(12)
}

/// Captures `tile` into a full-form BTF.
pub fn capture(tile: &Tile, o: &CaptureOptions) -> (Btf, CaptureStats) {
    let accel = Accel::build(&tile.scene);
    let periodic = Periodic {
        scene: &tile.scene,
        accel: &accel,
        z_lo: tile.z_range.0,
        z_hi: tile.z_range.1,
    };
    let n = o.texels;
    let (nv, nl) = (o.views.len(), o.lights.len());
    let view_dirs = o.views.vectors();
    let light_dirs = o.lights.vectors();
    let pairs = nv * nl;
    let tasks = nv * n;
    // Shared: one set of paths for all lights; naive: one set per light.
    let light_sets: Vec<std::ops::Range<usize>> = if o.shared_paths {
        std::iter::once(0..nl).collect()
    } else {
        (0..nl).map(|l| l..l + 1).collect()
    };
    let done = AtomicU64::new(0);
    crate::progress::report(&o.progress, 0, tasks as u64);
    // Task (view, row) → the row's texels × lights × RGB.
    let rows: Vec<(Vec<f32>, CaptureStats)> = (0..tasks)
        .into_par_iter()
        .map(|task| {
            let (view, row) = (task / n, task % n);
            let mut out = vec![0.0f32; n * nl * 3];
            let mut stats = CaptureStats::default();
            let mut acc = vec![Vec3::ZERO; nl];
            for col in 0..n {
                let texel = row * n + col;
                acc.iter_mut().for_each(|a| *a = Vec3::ZERO);
                for lights in light_sets.iter().cloned() {
                    let stream = ((view * nl + lights.start) * n * n + texel) as u64;
                    for s in 0..o.spp {
                        let mut sampler =
                            PixelSampler::new(SamplerKind::Sobol, o.seed, stream, s, o.spp);
                        let cell = sampler.pixel_2d();
                        let st = Vec2::new(
                            (col as f32 + cell.x) / n as f32,
                            (row as f32 + cell.y) / n as f32,
                        );
                        trace_path(
                            &periodic,
                            view_dirs[view],
                            st,
                            &light_dirs,
                            lights.clone(),
                            o.max_depth,
                            &mut sampler,
                            &mut acc,
                            &mut stats,
                        );
                        stats.paths += 1;
                    }
                }
                let inv = 1.0 / o.spp as f32;
                for (l, a) in acc.iter().enumerate() {
                    let at = (col * nl + l) * 3;
                    out[at..at + 3].copy_from_slice(&(*a * inv).to_array());
                }
            }
            let k = done.fetch_add(1, Ordering::Relaxed) + 1;
            crate::progress::report(&o.progress, k, tasks as u64);
            (out, stats)
        })
        .collect();
    let mut data = vec![0.0f32; n * n * pairs * 3];
    let mut stats = CaptureStats::default();
    for (task, (row_data, s)) in rows.into_iter().enumerate() {
        let (view, row) = (task / n, task % n);
        for col in 0..n {
            let texel = row * n + col;
            let dst = texel * pairs * 3 + view * nl * 3;
            data[dst..dst + nl * 3].copy_from_slice(&row_data[col * nl * 3..(col + 1) * nl * 3]);
        }
        stats.paths += s.paths;
        stats.rays += s.rays;
    }
    let btf = Btf {
        views: o.views.clone(),
        lights: o.lights.clone(),
        width: n,
        height: n,
        data: BtfData::Full(data),
        error: None,
    };
    (btf, stats)
}

/// One camera path from view direction `view` through reference-plane point `st`; adds
/// throughput × BSDF × cos for every unshadowed light of `lights` at every vertex to `acc`.
#[allow(clippy::too_many_arguments)]
fn trace_path(
    tile: &Periodic,
    view: Vec3,
    st: Vec2,
    light_dirs: &[Vec3],
    lights: std::ops::Range<usize>,
    max_depth: i32,
    sampler: &mut PixelSampler,
    acc: &mut [Vec3],
    stats: &mut CaptureStats,
) {
    let scene = tile.scene;
    let max_depth = if max_depth < 0 {
        u32::MAX
    } else {
        max_depth as u32
    };
    let mut counters = Counters::default();
    // Start above the geometry on the line through (s, t, 0) along ωo.
    let top = tile.top();
    let mut o = Vec3::new(st.x, st.y, 0.0) + view * (top / view.z);
    let mut d = -view;
    let mut throughput = Vec3::ONE;
    let mut depth = 0u32;
    while let Some(si) = tile.intersect(o, d, &mut stats.rays) {
        if depth + 1 >= max_depth {
            break;
        }
        let wi = -d;
        let fp = UvFootprint::at(si.uv);
        let u = sampler.next_4d();
        let albedo = surface_albedo(scene, &si, &fp, u, &mut counters);
        let mr = surface_metal_rough(scene, &si, &fp, u, &mut counters);
        let btf = surface_btf(scene, &si, wi, &fp, u, &mut counters);
        let (bsdf, frame) = surface_bsdf(scene, &si, wi, albedo, mr, btf.as_ref());
        let wi_l = frame.to_local(wi);
        if bsdf.lobes().has_smooth() && bsdf.lobes().contains(Lobes::REFLECTION) {
            let wi_side = wi.dot(si.ng);
            for l in lights.clone() {
                let wl = light_dirs[l];
                if wl.dot(si.ng) * wi_side <= 0.0 {
                    continue;
                }
                let wo_l = frame.to_local(wl);
                if wo_l.z * wi_l.z <= 0.0 {
                    continue;
                }
                let f = bsdf.eval(wi_l, wo_l);
                if f == Vec3::ZERO {
                    continue;
                }
                let so = offset_origin(si.p, si.p_error, si.ng, wl);
                if !tile.occluded(so, wl, &mut stats.rays) {
                    acc[l] += throughput * f;
                }
            }
        }
        if depth + 2 >= max_depth {
            break;
        }
        let u1 = sampler.next_f32();
        let u2 = sampler.next_2d();
        let Some(bs) = bsdf.sample(wi_l, u1, u2) else {
            break;
        };
        let wo = frame.to_world(bs.wo);
        let reflect = bs.wo.z * wi_l.z > 0.0;
        if (wo.dot(si.ng) * wi.dot(si.ng) > 0.0) != reflect {
            break;
        }
        throughput *= bs.weight;
        depth += 1;
        if throughput == Vec3::ZERO {
            break;
        }
        if depth >= RR_DEPTH {
            let q = throughput.max_element().min(0.95);
            if sampler.next_f32() >= q {
                break;
            }
            throughput /= q;
        }
        o = offset_origin(si.p, si.p_error, si.ng, wo);
        d = wo;
    }
}
