//! The filter-quality evaluator behind `weft filters`: renders a ground truth and every
//! requested filter on the same scene, measures each against the ground truth, and writes
//! images, error maps, `report.json` and `report.html`.
//!
//! Ground truth: the scene at `gt_spp` samples per pixel, box pixel filter, `bilinear` level-0
//! lookups — the integral of the (bilinearly reconstructed) texture over each pixel. Each filter
//! renders under each requested sampler, also with the box pixel filter, so that errors
//! measure texture filtering and not the pixel filter: under `center` (one lookup per pixel at
//! its centre, footprint one pixel) the error is the filter's alone — how well one lookup
//! stands for the pixel's integral; under a jittered sampler at the scene's spp it adds the
//! sampling error of placing lookups at random points of the pixel. With `frames` > 1 the camera
//! moves (a [`Motion`]: dolly, pan, orbit or the scene's path) and each filter gets a temporal
//! flicker figure: the mean over pixels, channels and frame pairs of
//! |Δt(filter) − Δt(ground truth)|, Δt being the change between consecutive frames, with one
//! such figure per frame pair beside it and every frame kept as an animated GIF.

pub mod footprints;
pub mod motion;
pub mod report;
pub mod shard;

pub use motion::{Motion, DOLLY_STEP};

use crate::accel::Accel;
use crate::error::{Error, Result};
use crate::metrics;
use crate::render::{render, Crop, RenderOptions, RenderOutput};
use crate::sampler::SamplerKind;
use crate::scene::description::CameraSpec;
use crate::scene::{Overrides, PixelFilter, Scene};
use crate::texture::FilterKind;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// What to evaluate.
#[derive(Clone, Debug)]
pub struct EvalOptions {
    /// Filters to compare.
    pub filters: Vec<FilterKind>,
    /// Samplers to render each filter under (`None`: `center` and the scene's own).
    pub samplers: Option<Vec<SamplerKind>>,
    /// Samples per pixel of the ground truth.
    pub gt_spp: u32,
    /// Frames of the camera move (1: a single still).
    pub frames: u32,
    /// The camera move (`None`: [`Motion::default_for`] the scene).
    pub motion: Option<Motion>,
    /// Worker threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Told each render's progress (bands done of the render's bands), one render after another.
    pub progress: Option<crate::progress::Progress>,
}

/// One filter's figures against the ground truth (frame 0 for the still metrics).
#[derive(Clone, Debug, Serialize)]
pub struct FilterResult {
    /// Filter name.
    pub filter: String,
    /// Sampler name.
    pub sampler: String,
    /// Samples per pixel of this render (1 under `center`).
    pub spp: u32,
    /// RMSE on linear RGB.
    pub rmse: f64,
    /// PSNR in dB, peak 1.
    pub psnr: f64,
    /// Mean SSIM on tonemapped luminance.
    pub ssim: f64,
    /// Mean FLIP on tonemapped images.
    pub flip_mean: f64,
    /// 95th percentile of FLIP.
    pub flip_p95: f64,
    /// Render time of frame 0, seconds.
    pub render_s: f64,
    /// Texels read per texture lookup (mean over the render).
    pub texels_per_lookup: f64,
    /// Most texels a single lookup read.
    pub max_texels: u64,
    /// Texture lookups made.
    pub lookups: u64,
    /// Temporal flicker against the ground truth, when more than one frame was rendered.
    pub flicker: Option<f64>,
    /// The flicker of each consecutive frame pair (empty for a still); `flicker` is their mean.
    pub flicker_per_frame: Vec<f64>,
}

/// The whole evaluation, as written to `report.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Report {
    /// The scene file.
    pub scene: String,
    /// Image size.
    pub width: usize,
    /// Image size.
    pub height: usize,
    /// The scene's samples per pixel (what jittered samplers render with).
    pub spp: u32,
    /// The scene's own sampler.
    pub scene_sampler: String,
    /// Samples per pixel of the ground truth.
    pub gt_spp: u32,
    /// Frames rendered.
    pub frames: u32,
    /// The camera move the frames follow (`dolly`, `pan`, `orbit`, `path`).
    pub motion: String,
    /// What the move does per frame, in words.
    pub motion_description: String,
    /// Ground truth render time (frame 0), seconds.
    pub gt_render_s: f64,
    /// How SSIM and FLIP saw the images.
    pub tonemap: String,
    /// Per filter.
    pub results: Vec<FilterResult>,
}

/// The RGB channels of a render, 3 floats per pixel.
pub fn rgb(out: &RenderOutput) -> Vec<f32> {
    let c = out.channels();
    out.pixels
        .chunks_exact(c)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect()
}

/// How a filter is rendered: the sampler, and its spp (1 for `center`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Sampling {
    /// The sampler.
    pub sampler: SamplerKind,
    /// Samples per pixel.
    pub spp: u32,
}

impl Sampling {
    /// `sampler` at the scene's `spp`, or at 1 spp for `center`.
    pub fn new(sampler: SamplerKind, spp: u32) -> Self {
        let spp = if sampler == SamplerKind::Center {
            1
        } else {
            spp
        };
        Sampling { sampler, spp }
    }
}

/// Renders `crop` of `scene` (already set up; the whole image when `None`) with `filter`
/// forced on every texture.
fn render_with(
    scene: &mut Scene,
    accel: &Accel,
    (filter, sampling): (FilterKind, Sampling),
    crop: Option<Crop>,
    threads: Option<usize>,
    progress: Option<crate::progress::Progress>,
) -> RenderOutput {
    scene.filter_override = Some(filter);
    scene.film.spp = sampling.spp;
    scene.film.sampler = sampling.sampler;
    render(
        scene,
        accel,
        &RenderOptions {
            crop,
            threads,
            aovs: Default::default(),
            progress,
        },
    )
}

/// Loads a scene for evaluation: box pixel filter, pyramids for `filters` (and bilinear).
pub fn load_for_evaluation(scene_path: &Path, filters: &[FilterKind]) -> Result<(Scene, Accel)> {
    let mut scene = Scene::load_with(scene_path, &Overrides::default())?;
    scene.film.pixel_filter = PixelFilter::Box;
    for t in &mut scene.textures {
        for f in filters.iter().copied().chain([FilterKind::Bilinear]) {
            t.prepare(f);
        }
    }
    let accel = Accel::build(&scene);
    Ok((scene, accel))
}

/// Renders `scene` through `camera` (one frame of a [`Motion`]) with `filter` under
/// `sampling`, as the evaluator does.
pub fn render_frame(
    scene: &mut Scene,
    accel: &Accel,
    camera: &crate::scene::description::CameraSpec,
    filter: FilterKind,
    sampling: Sampling,
    threads: Option<usize>,
) -> RenderOutput {
    scene.camera_spec = *camera;
    scene.rebuild_camera();
    render_with(scene, accel, (filter, sampling), None, threads, None)
}

/// Everything one evaluation's renders share: the scene, the (filter, sampler) runs, filters
/// outermost, and the frames' cameras.
struct Plan {
    scene: Scene,
    accel: Accel,
    header: Header,
    runs: Vec<(FilterKind, Sampling)>,
    cameras: Vec<CameraSpec>,
}

/// What an evaluation is, apart from its results: the report's header, and what a shard
/// records so that the shards can be checked to belong together.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// The scene file.
    pub scene: String,
    /// Image size.
    pub width: usize,
    /// Image size.
    pub height: usize,
    /// The scene's samples per pixel.
    pub spp: u32,
    /// The scene's own sampler.
    pub scene_sampler: String,
    /// Samples per pixel of the ground truth.
    pub gt_spp: u32,
    /// Frames rendered.
    pub frames: u32,
    /// The camera move.
    pub motion: String,
    /// The (filter, sampler) runs, in render order.
    pub runs: Vec<[String; 2]>,
}

fn plan(scene_path: &Path, out_dir: &Path, opts: &EvalOptions) -> Result<Plan> {
    if opts.filters.is_empty() {
        return Err(Error::Usage("no filters to evaluate".into()));
    }
    std::fs::create_dir_all(out_dir)
        .map_err(|e| Error::file(out_dir, format!("cannot create the report folder: {e}")))?;
    let (scene, accel) = load_for_evaluation(scene_path, &opts.filters)?;
    let spp = scene.film.spp;
    let scene_sampler = scene.film.sampler;
    let samplers = opts.samplers.clone().unwrap_or_else(|| {
        let mut v = vec![SamplerKind::Center];
        if scene_sampler != SamplerKind::Center {
            v.push(scene_sampler);
        }
        v
    });
    let runs: Vec<(FilterKind, Sampling)> = opts
        .filters
        .iter()
        .flat_map(|&f| samplers.iter().map(move |&k| (f, Sampling::new(k, spp))))
        .collect();
    let frames = opts.frames.max(1);
    let motion = opts.motion.unwrap_or_else(|| Motion::default_for(&scene));
    let cameras = motion
        .cameras(&scene, frames)
        .map_err(|e| Error::file(scene_path, e.to_string()))?;
    let header = Header {
        scene: scene_path.display().to_string(),
        width: scene.film.width as usize,
        height: scene.film.height as usize,
        spp,
        scene_sampler: scene_sampler.name().into(),
        gt_spp: opts.gt_spp,
        frames,
        motion: motion.name().into(),
        runs: runs
            .iter()
            .map(|&(f, s)| [f.name().into(), s.sampler.name().into()])
            .collect(),
    };
    Ok(Plan {
        scene,
        accel,
        header,
        runs,
        cameras,
    })
}

/// Renders every frame — the ground truth, then each run — of `crop` (the whole image when
/// `None`), handing each render to `sink(frame, run, output)`, `run` `None` for the ground truth.
fn render_all(
    plan: &mut Plan,
    opts: &EvalOptions,
    crop: Option<Crop>,
    mut sink: impl FnMut(usize, Option<usize>, RenderOutput) -> Result<()>,
) -> Result<()> {
    // The ground truth converges fastest with the stratified Sobol points.
    let gt = (
        FilterKind::Bilinear,
        Sampling::new(SamplerKind::Sobol, opts.gt_spp),
    );
    for k in 0..plan.cameras.len() {
        plan.scene.camera_spec = plan.cameras[k];
        plan.scene.rebuild_camera();
        let runs = std::iter::once((None, gt)).chain(
            plan.runs
                .iter()
                .copied()
                .enumerate()
                .map(|(i, r)| (Some(i), r)),
        );
        for (run, how) in runs {
            let out = render_with(
                &mut plan.scene,
                &plan.accel,
                how,
                crop,
                opts.threads,
                opts.progress.clone(),
            );
            sink(k, run, out)?;
        }
    }
    Ok(())
}

/// The renders of an evaluation, gathered for scoring: every frame's RGB, and frame 0's whole
/// output (its stats give the time and the texels read).
struct Gathered {
    gt_frames: Vec<Vec<f32>>,
    gt_first: Option<RenderOutput>,
    run_frames: Vec<Vec<Vec<f32>>>,
    first: Vec<Option<RenderOutput>>,
}

impl Gathered {
    fn new(runs: usize) -> Self {
        Gathered {
            gt_frames: Vec::new(),
            gt_first: None,
            run_frames: vec![Vec::new(); runs],
            first: vec![None; runs],
        }
    }

    fn add(&mut self, frame: usize, run: Option<usize>, out: RenderOutput) {
        let (frames, first) = match run {
            None => (&mut self.gt_frames, &mut self.gt_first),
            Some(i) => (&mut self.run_frames[i], &mut self.first[i]),
        };
        frames.push(rgb(&out));
        if frame == 0 {
            *first = Some(out);
        }
    }
}

/// Runs the evaluation of `scene_path` into `out_dir` and returns the report.
pub fn evaluate(scene_path: &Path, out_dir: &Path, opts: &EvalOptions) -> Result<Report> {
    let mut plan = plan(scene_path, out_dir, opts)?;
    let mut got = Gathered::new(plan.runs.len());
    let frames = plan.header.frames;
    render_all(&mut plan, opts, None, |k, run, out| {
        if run.is_none() && frames > 1 {
            crate::io::output::write(&out, &out_dir.join(format!("ground_truth_f{k}.exr")))?;
        }
        got.add(k, run, out);
        Ok(())
    })?;
    score(&plan.header, &plan.runs, got, out_dir)
}

/// Measures every run against the ground truth and writes the report's files.
fn score(
    header: &Header,
    runs: &[(FilterKind, Sampling)],
    got: Gathered,
    out_dir: &Path,
) -> Result<Report> {
    let (w, h, frames) = (header.width, header.height, header.frames);
    let gt_out = got.gt_first.expect("frame 0 rendered");
    let gt = &got.gt_frames[0];
    if frames > 1 {
        crate::io::animation::write_gif(
            &got.gt_frames,
            w,
            h,
            &out_dir.join("ground_truth_frames.gif"),
        )?;
    }
    crate::io::output::write(&gt_out, &out_dir.join("ground_truth.exr"))?;
    crate::io::output::write(&gt_out, &out_dir.join("ground_truth.png"))?;
    let mut results = Vec::new();
    for (i, &(f, sampling)) in runs.iter().enumerate() {
        let out = got.first[i].as_ref().expect("frame 0 rendered");
        let img = &got.run_frames[i][0];
        let fl = metrics::flip(gt, img, w, h);
        let st = out.stats.filters[f as usize];
        let per_frame = flicker_per_frame(&got.gt_frames, &got.run_frames[i]);
        let flicker = (frames > 1).then(|| flicker(&got.gt_frames, &got.run_frames[i]));
        let stem = image_stem(f, sampling.sampler);
        if frames > 1 {
            crate::io::animation::write_gif(
                &got.run_frames[i],
                w,
                h,
                &out_dir.join(format!("{stem}_frames.gif")),
            )?;
        }
        crate::io::output::write(out, &out_dir.join(format!("{stem}.exr")))?;
        crate::io::output::write(out, &out_dir.join(format!("{stem}.png")))?;
        report::write_error_map(&fl.map, w, h, &out_dir.join(format!("{stem}_flip.png")))?;
        results.push(FilterResult {
            filter: f.name().into(),
            sampler: sampling.sampler.name().into(),
            spp: sampling.spp,
            rmse: metrics::rmse(gt, img),
            psnr: metrics::psnr(gt, img),
            ssim: metrics::ssim(gt, img, w, h),
            flip_mean: fl.mean,
            flip_p95: fl.p95,
            render_s: out.stats.wall.as_secs_f64(),
            texels_per_lookup: st.texels_per_lookup(),
            max_texels: st.max_texels,
            lookups: st.lookups,
            flicker,
            flicker_per_frame: per_frame,
        });
    }
    let motion: Motion = header.motion.parse().map_err(Error::Usage)?;
    let rep = Report {
        scene: header.scene.clone(),
        width: w,
        height: h,
        spp: header.spp,
        scene_sampler: header.scene_sampler.clone(),
        gt_spp: header.gt_spp,
        frames,
        motion: header.motion.clone(),
        motion_description: motion.describe(),
        gt_render_s: gt_out.stats.wall.as_secs_f64(),
        tonemap: "clamp to [0, 1], then sRGB encoding (8-bit for FLIP)".into(),
        results,
    };
    report::write_json(&rep, &out_dir.join("report.json"))?;
    Ok(rep)
}

/// The file name (without extension) of a filter's render under a sampler, e.g. `ewa_center`.
pub fn image_stem(f: FilterKind, sampler: SamplerKind) -> String {
    format!("{}_{}", f.name(), sampler.name())
}

/// Mean over pixels, channels and frame pairs of |Δt(filter) − Δt(ground truth)|.
pub fn flicker(gt: &[Vec<f32>], test: &[Vec<f32>]) -> f64 {
    let mut acc = 0.0f64;
    let mut n = 0usize;
    for k in 1..gt.len().min(test.len()) {
        for i in 0..gt[k].len() {
            let dg = gt[k][i] - gt[k - 1][i];
            let dt = test[k][i] - test[k - 1][i];
            acc += (dt - dg).abs() as f64;
            n += 1;
        }
    }
    acc / n.max(1) as f64
}

/// [`flicker`] of each consecutive pair of frames alone: entry k − 1 is pair (k − 1, k).
pub fn flicker_per_frame(gt: &[Vec<f32>], test: &[Vec<f32>]) -> Vec<f64> {
    (1..gt.len().min(test.len()))
        .map(|k| flicker(&gt[k - 1..=k], &test[k - 1..=k]))
        .collect()
}
