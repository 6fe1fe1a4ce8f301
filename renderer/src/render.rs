//! The render loop: bands of rows in parallel, one sample stream per pixel sample from the
//! film's sampler, each sample drawn from the pixel filter and averaged into its own pixel —
//! so the output is bit-identical whatever the thread count.

use crate::accel::Accel;
use crate::film::{Aovs, PixelStats};
use crate::geometry::RayDifferential;
use crate::integrator::{self, CameraSample, Counters, PathSample, RenderContext};
use crate::progress::{self, Progress};
use crate::sampler::{PixelSampler, SamplerKind};
use crate::scene::Scene;
use glam::Vec2;
use rayon::prelude::*;
use std::time::{Duration, Instant};

/// Rows per parallel work item.
const BAND_ROWS: usize = 4;
/// Bands rendered before their blocks are merged (bounds memory on huge images).
const BANDS_PER_CHUNK: usize = 64;
/// Camera samples handed to the integrator at once (a wavefront's width).
const BATCH: usize = 256;

/// A rectangle of an image's pixels, half-open: columns `x0..x1`, rows `y0..y1`. A render of
/// it gives exactly those pixels of the whole image's render (each pixel's samples are seeded
/// by its position in the whole image), which is what lets a render be split over machines.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Crop {
    /// First column.
    pub x0: usize,
    /// First row.
    pub y0: usize,
    /// One past the last column.
    pub x1: usize,
    /// One past the last row.
    pub y1: usize,
}

impl Crop {
    /// Part `i` of `n` of a `width` × `height` image: bands of whole rows, the first
    /// `height mod n` one row taller. Rows keep parts' memory and work alike for any `n`.
    pub fn tile(i: usize, n: usize, width: usize, height: usize) -> Crop {
        let (base, extra) = (height / n, height % n);
        let y0 = i * base + i.min(extra);
        Crop {
            x0: 0,
            y0,
            x1: width,
            y1: y0 + base + usize::from(i < extra),
        }
    }

    /// Why this rectangle is not a non-empty part of a `width` × `height` image, if it is not.
    pub fn check(&self, width: usize, height: usize) -> Option<String> {
        (self.x0 >= self.x1 || self.y0 >= self.y1 || self.x1 > width || self.y1 > height).then(
            || {
                format!(
                    "crop {},{},{},{} is not a non-empty rectangle of the {width}x{height} image",
                    self.x0, self.y0, self.x1, self.y1
                )
            },
        )
    }
}

/// How to render.
#[derive(Clone, Debug, Default)]
pub struct RenderOptions {
    /// Worker threads (`None`: one per core).
    pub threads: Option<usize>,
    /// Render only these pixels (`None`: the whole image); must pass [`Crop::check`].
    pub crop: Option<Crop>,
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
    /// BTF lookups (hits on BTF materials), evaluations and stored pairs weighed.
    pub btf: [u64; 3],
    /// The geometry-map texture lookups behind the BTF lookups.
    pub btf_maps: crate::texture::FilterStats,
}

/// A rendered image: `channels` interleaved floats per pixel (RGB, then AOVs in the order
/// albedo, normal, depth), rows top to bottom.
#[derive(Clone, Debug)]
pub struct RenderOutput {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Where these pixels sit in the whole image: (column, row) of the first, and the whole
    /// image's width and height — `(0, 0)` and (`width`, `height`) unless cropped.
    pub window: ((usize, usize), (usize, usize)),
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

/// Bytes a render of `scene` with `aovs` needs beyond the scene itself (an over-estimate): the
/// f64 bands being merged, the resolved f64 and f32 images, the EXR writer's per-channel copies, and the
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

/// How much camera ray differentials are scaled: pbrt-v4's max(1/8, 1/√spp) — footprints
/// shrink as more samples share a pixel — except with the `center` sampler, whose samples all
/// sit at the pixel centre and so each stand for the whole pixel (scale 1).
pub fn differential_scale(sampler: SamplerKind, spp: u32) -> f32 {
    if sampler == SamplerKind::Center {
        1.0
    } else {
        (1.0 / (spp as f32).sqrt()).max(0.125)
    }
}

/// Sample `s` of pixel (`fx`, `fy`) of the whole image: its stream, its position drawn from
/// the pixel filter, and the camera ray there, with differentials scaled by `diff_scale`
/// ([`differential_scale`]) when the integrator reads them, [`RayDifferential::none`] when
/// `diff_scale` is `None`.
pub fn camera_sample(
    scene: &Scene,
    fx: usize,
    fy: usize,
    s: u32,
    diff_scale: Option<f32>,
) -> CameraSample {
    let film = &scene.film;
    let pixel = (fy * film.width as usize + fx) as u64;
    let mut rng = PixelSampler::new(film.sampler, film.seed, pixel, s, film.spp);
    let centre = Vec2::new(fx as f32 + 0.5, fy as f32 + 0.5);
    let p = centre + film.pixel_filter.sample(rng.pixel_2d());
    let (ray, diff) = match diff_scale {
        Some(scale) => {
            let (ray, diff) = scene.camera.generate_ray(p);
            (ray, diff.scaled(&ray, scale))
        }
        None => {
            let ray = scene.camera.generate_ray_only(p);
            (ray, RayDifferential::none(&ray))
        }
    };
    CameraSample { ray, diff, rng }
}

/// Writes sample `r`'s mean channels into `values` (RGB, then the AOVs `aovs` asks for), so
/// that every written image is finite: a radiance with a non-finite channel as black, and a
/// non-finite AOV value (a degenerate texture lookup's NaN) as zero. Returns whether anything
/// was dropped.
fn film_values(r: PathSample, aovs: Aovs, values: &mut [f32]) -> bool {
    let mut dropped = !r.radiance.is_finite();
    let radiance = if dropped {
        glam::Vec3::ZERO
    } else {
        r.radiance
    };
    values[..3].copy_from_slice(&radiance.to_array());
    let mut m = 3;
    if aovs.albedo {
        values[m..m + 3].copy_from_slice(&r.albedo.to_array());
        m += 3;
    }
    if aovs.normal {
        values[m..m + 3].copy_from_slice(&r.normal.to_array());
        m += 3;
    }
    if aovs.depth {
        values[m] = r.depth;
    }
    for v in values.iter_mut().filter(|v| !v.is_finite()) {
        *v = 0.0;
        dropped = true;
    }
    dropped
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
    let (full_w, full_h) = (scene.film.width as usize, scene.film.height as usize);
    let crop = opts.crop.unwrap_or(Crop {
        x0: 0,
        y0: 0,
        x1: full_w,
        y1: full_h,
    });
    let (w, h) = (crop.x1 - crop.x0, crop.y1 - crop.y0);
    let spp = scene.film.spp;
    let sampler = scene.film.sampler;
    let aovs = opts.aovs;
    let channels = aovs.channels();
    let integ = integrator::from_scene(scene);
    let diff_scale = differential_scale(sampler, spp);
    // The camera rays' differential scale, if the integrator reads differentials at all.
    let ray_diff_scale = integ.reads_differentials().then_some(diff_scale);
    let ctx = RenderContext {
        scene,
        accel,
        camera_spread: scene.camera.pixel_spread() * diff_scale,
    };
    let n_bands = h.div_ceil(BAND_ROWS);
    let done = std::sync::atomic::AtomicU64::new(0);
    progress::report(&opts.progress, 0, n_bands as u64);
    let mut pixels: Vec<f64> = Vec::with_capacity(w * h * channels);
    let mut totals = Counters::default();
    let mut invalid = 0u64;
    for chunk_start in (0..n_bands).step_by(BANDS_PER_CHUNK) {
        let chunk_end = (chunk_start + BANDS_PER_CHUNK).min(n_bands);
        let bands: Vec<(Vec<f64>, Counters, u64)> = (chunk_start..chunk_end)
            .into_par_iter()
            .map(|band| {
                let y_start = band * BAND_ROWS;
                let y_end = (y_start + BAND_ROWS).min(h);
                let mut out = vec![0.0f64; (y_end - y_start) * w * channels];
                let mut c = Counters::default();
                let mut bad = 0u64;
                let mut values = [0.0f32; crate::film::MAX_CHANNELS];
                let k_mean = aovs.mean_channels();
                let camera_sample = |k: usize| {
                    let (px, s) = (k / spp as usize, (k % spp as usize) as u32);
                    let (fx, fy) = (px % w + crop.x0, y_start + px / w + crop.y0);
                    camera_sample(scene, fx, fy, s, ray_diff_scale)
                };
                // The band's samples in (pixel, sample) order, a batch at a time; each result
                // is added to its pixel in that order, so batches change no bit.
                let total = (y_end - y_start) * w * spp as usize;
                let mut stats = PixelStats::default();
                let mut results = Vec::with_capacity(BATCH);
                for first in (0..total).step_by(BATCH) {
                    let last = (first + BATCH).min(total);
                    results.clear();
                    integ.sample_batch(
                        &ctx,
                        (first..last).map(camera_sample).collect(),
                        &mut results,
                        &mut c,
                    );
                    for (k, r) in (first..last).zip(results.drain(..)) {
                        bad += u64::from(film_values(r, aovs, &mut values[..k_mean]));
                        stats.add(&values[..k_mean], aovs);
                        if (k + 1) % spp as usize == 0 {
                            let i = k / spp as usize * channels;
                            stats.resolve(aovs, &mut out[i..i + channels]);
                            stats = PixelStats::default();
                        }
                    }
                }
                let d = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
                progress::report(&opts.progress, d, n_bands as u64);
                (out, c, bad)
            })
            .collect();
        for (b, c, bad) in bands {
            pixels.extend_from_slice(&b);
            totals += c;
            invalid += bad;
        }
    }
    let pixels: Vec<f32> = pixels.into_iter().map(|v| v as f32).collect();
    RenderOutput {
        width: w,
        height: h,
        window: ((crop.x0, crop.y0), (full_w, full_h)),
        aovs: opts.aovs,
        pixels,
        stats: RenderStats {
            wall: start.elapsed(),
            samples: (w * h) as u64 * spp as u64,
            rays: totals.rays,
            invalid_samples: invalid,
            filters: totals.filters,
            btf: [totals.btf_lookups, totals.btf_evals, totals.btf_pairs],
            btf_maps: totals.btf_maps,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tiles_are_bands_of_rows_that_cover_the_image_once() {
        for (h, n) in [(37, 5), (10, 10), (1080, 7), (5, 1)] {
            let tiles: Vec<Crop> = (0..n).map(|i| Crop::tile(i, n, 64, h)).collect();
            assert_eq!(tiles[0].y0, 0);
            assert_eq!(tiles[n - 1].y1, h);
            for t in tiles.windows(2) {
                assert_eq!(t[0].y1, t[1].y0);
            }
            let rows: Vec<usize> = tiles.iter().map(|t| t.y1 - t.y0).collect();
            let (lo, hi) = (*rows.iter().min().unwrap(), *rows.iter().max().unwrap());
            assert!(hi - lo <= 1 && lo >= 1, "{h} rows in {n}: {rows:?}");
            assert!(tiles
                .iter()
                .all(|t| t.x0 == 0 && t.x1 == 64 && t.check(64, h).is_none()));
        }
        assert_eq!(
            Crop::tile(1, 5, 8, 37),
            Crop {
                x0: 0,
                y0: 8,
                x1: 8,
                y1: 16
            }
        );
        assert!(Crop {
            x0: 2,
            y0: 0,
            x1: 2,
            y1: 4
        }
        .check(8, 8)
        .is_some());
        assert!(Crop {
            x0: 0,
            y0: 0,
            x1: 9,
            y1: 4
        }
        .check(8, 8)
        .is_some());
    }
}
