//! The render loop: bands of rows in parallel, one independent random stream per pixel
//! sample, splatting into band-private film blocks merged in order — so the output is
//! bit-identical whatever the thread count.

use crate::accel::Accel;
use crate::film::{Aovs, FilmBlock};
use crate::integrator::{self, Counters, RenderContext};
use crate::progress::{self, Progress};
use crate::sampling::Rng;
use crate::scene::Scene;
use glam::Vec2;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Rows per parallel work item.
const BAND_ROWS: usize = 4;
/// Bands rendered before their blocks are merged (bounds memory on huge images).
const BANDS_PER_CHUNK: usize = 64;

/// How to render.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// Extra layers to record.
    pub aovs: Aovs,
    /// Told the bands of rows finished, out of all bands, as the render proceeds.
    pub progress: Option<Progress>,
}

/// Figures for the end-of-render summary line.
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderStats {
    /// Wall-clock time of the render loop.
    pub wall: Duration,
    /// Camera samples taken.
    pub samples: u64,
    /// Rays traced, all kinds.
    pub rays: u64,
    /// Samples whose radiance was NaN or infinite and was dropped.
    pub invalid_samples: u64,
    /// Texture lookup statistics per filter, indexed by `FilterKind as usize`.
    pub filters: [crate::texture::FilterStats; crate::texture::FilterKind::COUNT],
}

/// A rendered image: `channels` interleaved floats per pixel (RGB, then AOVs in the order
/// albedo, normal, depth), rows top to bottom.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// The AOVs present after RGB.
    pub aovs: Aovs,
    /// Pixel data.
    pub pixels: Vec<f32>,
    /// Summary figures.
    pub stats: RenderStats,
}

impl RenderOutput {
    /// Values per pixel.
    pub fn channels(&self) -> usize {
        self.aovs.channels()
    }

    /// RGB of pixel (x, y).
    pub fn rgb(&self, x: usize, y: usize) -> [f32; 3] {
        let i = (y * self.width + x) * self.channels();
        [self.pixels[i], self.pixels[i + 1], self.pixels[i + 2]]
    }
}

/// Bytes a render of `scene` with `aovs` needs beyond the scene itself: the f64 film with its
/// weights, the resolved f64 and f32 images, the EXR writer's per-channel copies, and the
/// acceleration structure (about 128 bytes per triangle, build scratch included).
pub fn memory_needed(scene: &Scene, aovs: Aovs) -> u64 {
    let px = u64::from(scene.film.width) * u64::from(scene.film.height);
    let c = aovs.channels() as u64;
    let per_pixel = (c + 1) * 8 + c * 8 + c * 4 + c * 4;
    px.saturating_mul(per_pixel)
        .saturating_add(scene.triangle_count() as u64 * 128)
}

/// Refuses a render whose [`memory_needed`] exceeds the memory limit
/// ([`weft_synth::memory`]), naming the film size and layers.
pub fn check_memory(scene: &Scene, aovs: Aovs) -> crate::error::Result<()> {
    let what = format!(
        "rendering {}×{} with {} channels ({} triangles)",
        scene.film.width,
        scene.film.height,
        aovs.channels(),
        scene.triangle_count()
    );
    weft_synth::memory::check(&what, memory_needed(scene, aovs)).map_err(crate::error::Error::Usage)
}

/// Renders `scene` with `accel`.
pub fn render(scene: &Scene, accel: &Accel, opts: &RenderOptions) -> RenderOutput {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = opts.threads {
        builder = builder.num_threads(n.max(1));
    }
    match builder.build() {
        Ok(pool) => pool.install(|| render_in_pool(scene, accel, opts)),
        Err(_) => render_in_pool(scene, accel, opts),
    }
}

fn render_in_pool(scene: &Scene, accel: &Accel, opts: &RenderOptions) -> RenderOutput {
    let start = Instant::now();
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let spp = scene.film.spp;
    let filter = scene.film.pixel_filter;
    let channels = opts.aovs.channels();
    let margin = (filter.radius() - 0.5).ceil() as usize;
    let integ = integrator::from_scene(scene);
    // pbrt-v4's scale: footprints shrink with more samples per pixel, down to 1/8.
    let diff_scale = (1.0 / (spp as f32).sqrt()).max(0.125);
    let ctx = RenderContext {
        scene,
        accel,
        camera_spread: scene.camera.pixel_spread() * diff_scale,
    };
    let n_bands = h.div_ceil(BAND_ROWS);
    let done = std::sync::atomic::AtomicU64::new(0);
    progress::report(&opts.progress, 0, n_bands as u64);
    let mut film = FilmBlock::new(0, h, w, channels);
    let mut totals = Counters::default();
    let mut invalid = 0u64;
    for chunk_start in (0..n_bands).step_by(BANDS_PER_CHUNK) {
        let chunk_end = (chunk_start + BANDS_PER_CHUNK).min(n_bands);
        let blocks: Vec<(FilmBlock, Counters, u64)> = (chunk_start..chunk_end)
            .into_par_iter()
            .map(|band| {
                let y_start = band * BAND_ROWS;
                let y_end = (y_start + BAND_ROWS).min(h);
                let mut block = FilmBlock::new(
                    y_start as i64 - margin as i64,
                    y_end - y_start + 2 * margin,
                    w,
                    channels,
                );
                let mut c = Counters::default();
                let mut bad = 0u64;
                let mut values = vec![0.0f32; channels];
                for y in y_start..y_end {
                    for x in 0..w {
                        let pixel = (y * w + x) as u64;
                        for s in 0..spp {
                            let mut rng = Rng::for_sample(scene.film.seed, pixel, s as u64);
                            let p = Vec2::new(x as f32, y as f32) + rng.next_2d();
                            let (ray, diff) = scene.camera.generate_ray(p);
                            let diff = diff.scaled(&ray, diff_scale);
                            let mut r = integ.sample(&ctx, ray, &diff, &mut rng, &mut c);
                            let mut dropped = !r.radiance.is_finite();
                            if dropped {
                                r.radiance = glam::Vec3::ZERO;
                            }
                            values[..3].copy_from_slice(&r.radiance.to_array());
                            let mut k = 3;
                            if opts.aovs.albedo {
                                values[k..k + 3].copy_from_slice(&r.albedo.to_array());
                                k += 3;
                            }
                            if opts.aovs.normal {
                                values[k..k + 3].copy_from_slice(&r.normal.to_array());
                                k += 3;
                            }
                            if opts.aovs.depth {
                                values[k] = r.depth;
                                k += 1;
                            }
                            if opts.aovs.variance {
                                // Second moments; turned into the variance of the mean below.
                                let m2 = r.radiance * r.radiance;
                                values[k..k + 3].copy_from_slice(&m2.to_array());
                                k += 3;
                            }
                            if opts.aovs.variance_xyz {
                                let xyz = crate::color::srgb_to_xyz(r.radiance);
                                values[k..k + 3].copy_from_slice(&(xyz * xyz).to_array());
                            }
                            // A NaN in an AOV (a degenerate texture lookup) is dropped like a
                            // NaN radiance: every written image is finite.
                            for v in values.iter_mut().filter(|v| !v.is_finite()) {
                                *v = 0.0;
                                dropped = true;
                            }
                            bad += u64::from(dropped);
                            block.splat(filter, p, &values);
                        }
                    }
                }
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress::report(&opts.progress, d, n_bands as u64);
                (block, c, bad)
            })
            .collect();
        for (b, c, bad) in &blocks {
            film.merge(b);
            totals += *c;
            invalid += bad;
        }
    }
    let mut pixels = film.resolve();
    // var(mean) = (E[x²] − E[x]²) / (n − 1) for n samples per pixel (box filter), in f64.
    let n = spp as f64;
    let to_var = |m2: f64, m1: f64| {
        if spp > 1 {
            (m2 - m1 * m1).max(0.0) / (n - 1.0)
        } else {
            0.0
        }
    };
    let xyz_off = channels - 3;
    let rgb_off = xyz_off - 3 * opts.aovs.variance_xyz as usize;
    for px in pixels.chunks_exact_mut(channels) {
        if opts.aovs.variance_xyz {
            // The XYZ mean is the matrix applied to the RGB mean (linear), in f64.
            let (r, g, b) = (px[0], px[1], px[2]);
            let m1 = crate::color::SRGB_TO_XYZ.map(|row| row[0] * r + row[1] * g + row[2] * b);
            for c in 0..3 {
                px[xyz_off + c] = to_var(px[xyz_off + c], m1[c]);
            }
        }
        if opts.aovs.variance {
            for c in 0..3 {
                px[rgb_off + c] = to_var(px[rgb_off + c], px[c]);
            }
        }
    }
    let pixels: Vec<f32> = pixels.into_iter().map(|v| v as f32).collect();
    RenderOutput {
        width: w,
        height: h,
        aovs: opts.aovs,
        pixels,
        stats: RenderStats {
            wall: start.elapsed(),
            samples: (w * h) as u64 * spp as u64,
            rays: totals.rays,
            invalid_samples: invalid,
            filters: totals.filters,
        },
    }
}
