//! `weft btf paint`: graphcut painting of a BTF sample's imperfection (a stain, a crack) where
//! a target mask says, in the plane or on a mesh (Zhou et al. 2005, §IV) — the colour painting
//! of `weft synth paint` (`weft_synth::surface::paint`) run on the sample's leading principal
//! coordinates, its sources then read from every geometry map.
//!
//! In the plane the output is a BTF the target's size (row y of the target is tile row y, as
//! `weft btf slice` writes them); on a mesh it is the indirection EXR the `btf` material's
//! `atlas` key reads, as `weft btf synth --mesh` writes it.

use crate::atlas::{geometry_image, painted_mesh, parse_vec3, up_field};
use crate::btf_surface::{flipped, to_render, ROTATIONS};
use crate::synth::{output_error, synth_error};
use glam::Vec3;
use std::path::PathBuf;
use weft_render::btf::atlas::{AtlasBtf, Indirection};
use weft_render::btf::{self, synthesis};
use weft_render::error::{Error, Result};
use weft_synth::surface::graphcut::{Surface, SurfaceGraphcut};
use weft_synth::surface::paint::Painting;
use weft_synth::surface::plane::Plane;
use weft_synth::Options;

/// Arguments of `weft btf paint`.
#[derive(clap::Args, Debug)]
pub struct PaintArgs {
    /// The sample BTF (weft EXR or DFMF .btf), factored.
    pub sample: PathBuf,
    /// The sample's feature mask, its size: white (≥ 0.5) on the imperfection, rows as
    /// `weft btf slice` writes the tile.
    #[arg(long)]
    pub feature: PathBuf,
    /// Where the imperfection goes: white (≥ 0.5) on the target. In the plane the output's
    /// size; with --mesh in atlas space (square, the atlas's resolution).
    #[arg(long)]
    pub target: PathBuf,
    /// Output: a BTF (weft EXR) in the plane; with --mesh, the indirection EXR.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Paint on this mesh's surface (OBJ or glTF whose uvs form an atlas, e.g. from
    /// `weft atlas` or `weft btf synth --uv-out`) instead of in the plane.
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Width of the transition zone outside the target, in sample texels: the target mask
    /// falls from 1 to 0 across it.
    #[arg(long, default_value_t = Painting::default().transition)]
    pub transition: f32,
    /// Constraint cost of one texel whose feature mask is fully wrong, in seam-cost units
    /// (default 30: a BTF imperfection such as one pebble fills a third of its patch, where
    /// colour painting's 3 was tuned on stains that fill theirs; on the pebble sample 3 places
    /// it nowhere, 10 covers 64–71% of targets, 30 81–100% with seams still cheaper than a
    /// verbatim paste's).
    #[arg(long, default_value_t = WEIGHT)]
    pub weight: f32,
    /// Copy the sample's imperfection whole (its bounding box and a transition of context),
    /// centred on the target, and merge it by graphcut: the baseline painting is measured
    /// against.
    #[arg(long)]
    pub verbatim: bool,
    /// Principal coordinates matching and seam costs compare.
    #[arg(long, default_value_t = synthesis::MATCH_TERMS as u32, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub terms: u32,
    /// Rotated copies of the sample matched per patch on a mesh (in the plane, 1).
    #[arg(long, requires = "mesh")]
    pub rotations: Option<usize>,
    /// World units per sample texel on the mesh (default: the atlas's mean texel size).
    #[arg(long, requires = "mesh")]
    pub texel_size: Option<f32>,
    /// The orientation field's direction on the mesh as X,Y,Z (the sample's x axis follows
    /// it before any rotation).
    #[arg(long, value_parser = parse_vec3, requires = "mesh")]
    pub up: Option<Vec3>,
    /// Work patch side in sample texels (default: 1.6 × the feature's bounding box, 8 to 32,
    /// so that a patch holds the feature with a margin to cut in).
    #[arg(long)]
    pub patch: Option<usize>,
    /// Smallest patch side before a piece is kept whatever its seam.
    #[arg(long, default_value_t = SurfaceGraphcut::default().min_patch)]
    pub min_patch: usize,
    /// Matching temperature: translations drawn ∝ exp(−C / (k σ²)).
    #[arg(long, default_value_t = SurfaceGraphcut::default().k)]
    pub k: f32,
    /// Mean seam cost per cut pair above which a piece is refused and its patch shrunk by 0.8.
    #[arg(long, default_value_t = SurfaceGraphcut::default().max_seam)]
    pub max_seam: f32,
    /// Seed of every random choice: the same seed gives bit-identical output on any thread count.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the coverage and seam figures as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not draw the progress bar or print the summary.
    #[arg(short, long)]
    pub quiet: bool,
}

/// BTF painting's default constraint weight (see `--weight`).
pub const WEIGHT: f32 = 30.0;

/// The default work patch: 1.6 × the side of the feature's bounding box, within 8–32.
fn default_patch(feature: &weft_synth::Image) -> usize {
    let on = |i: usize| feature.data[i] >= 0.5;
    let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
    for i in (0..feature.data.len()).filter(|&i| on(i)) {
        let (x, y) = (i % feature.width, i / feature.width);
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let side = if x0 > x1 {
        0
    } else {
        (x1 - x0).max(y1 - y0) + 1
    };
    ((1.6 * side as f32).round() as usize).clamp(8, 32)
}

/// Surface graphcut with these options and `rotations` copies.
fn graphcut(a: &PaintArgs, feature: &weft_synth::Image, rotations: usize) -> SurfaceGraphcut {
    SurfaceGraphcut {
        patch: a.patch.unwrap_or_else(|| default_patch(feature)),
        min_patch: a.min_patch,
        k: a.k,
        max_seam: a.max_seam,
        rotations,
    }
}

/// Runs `weft btf paint`.
pub fn run(a: &PaintArgs) -> Result<()> {
    if a.output.extension().and_then(|e| e.to_str()) != Some("exr") {
        return Err(Error::file(
            &a.output,
            "the output is written as EXR: name it .exr",
        ));
    }
    crate::check_output(&a.output)?;
    let sample = btf::file::read_any(&a.sample)?;
    let features = synthesis::geometry_features(&sample, a.terms as usize)
        .map_err(|e| Error::file(&a.sample, e))?;
    let feature = crate::paint::load_mask(&a.feature)?;
    if (feature.width, feature.height) != (sample.width, sample.height) {
        return Err(Error::file(
            &a.feature,
            format!(
                "the feature mask is {}x{}, the sample {}x{}",
                feature.width, feature.height, sample.width, sample.height
            ),
        ));
    }
    let target = crate::paint::load_mask(&a.target)?;
    let painting = Painting {
        transition: a.transition,
        weight: a.weight,
        verbatim: a.verbatim,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start threads: {e}")))?;
    let start = std::time::Instant::now();
    let bar = crate::progress::bar(!a.quiet, 1000);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let opts = Options {
        seed: a.seed,
        tileable: false,
        progress: Some(&progress),
    };
    let missing = || Error::file(&a.output, "the painting kept no sources");
    let painted = match &a.mesh {
        None => {
            let gc = graphcut(a, &feature, 1);
            let plane = Plane::new(target.width, target.height).map_err(synth_error)?;
            let surface = plane.surface();
            let t = plane.samples(&target);
            let p = pool
                .install(|| painting.paint(&gc, &surface, &features, &feature, &t, None, &opts))
                .map_err(|e| output_error(e, &a.output))?;
            bar.finish_and_clear();
            let ind = p.indirection.as_ref().ok_or_else(missing)?;
            // Plane rows are tile rows; the atlas order the bake reads has them reversed.
            let (w, h) = (target.width, target.height);
            let at = |i: usize| (h - 1 - i / w) * w + i % w;
            let rows = Indirection {
                width: w,
                height: h,
                src: (0..w * h).map(|i| ind.src[at(i)]).collect(),
                azimuth: vec![0.0; w * h],
            };
            let baked = AtlasBtf::bake(&sample, &rows).map_err(|e| Error::file(&a.sample, e))?;
            btf::file::write(&baked.btf, &a.output)?;
            p
        }
        Some(mesh_path) => {
            if target.width != target.height {
                return Err(Error::file(
                    &a.target,
                    format!(
                        "an atlas-space target is square; this one is {}x{}",
                        target.width, target.height
                    ),
                ));
            }
            let mesh = painted_mesh(mesh_path, target.width)?;
            let field = up_field(a.up)?;
            let (g, texel_size) =
                geometry_image(&pool, &mesh, mesh_path, target.width, &field, a.texel_size)?;
            let surface = Surface::new(&g, texel_size);
            let t: Vec<f32> = g.texel.iter().map(|&i| target.data[i as usize]).collect();
            let gc = graphcut(a, &feature, a.rotations.unwrap_or(ROTATIONS));
            // The synthesis reads image rows; the sample's rows are tile rows (see btf_surface).
            let (ex, fm) = (flipped(&features), flipped(&feature));
            let p = pool
                .install(|| painting.paint(&gc, &surface, &ex, &fm, &t, None, &opts))
                .map_err(|e| output_error(e, &a.output))?;
            bar.finish_and_clear();
            let ind = p.indirection.as_ref().ok_or_else(missing)?;
            let (out, _) = pool.install(|| to_render(&mesh, &g, &sample, ind));
            weft_render::io::output::write_rgb(out.width, out.height, out.to_rgb(), &a.output)?;
            p
        }
    };
    if a.json {
        let j = serde_json::json!({
            "coverage": painted.coverage,
            "spill": painted.spill,
            "seam_energy": painted.seam_energy,
            "band_energy": painted.band_energy,
            "seam_pairs": painted.seam_pairs,
            "band_pairs": painted.band_pairs,
            "verbatim": a.verbatim,
        });
        outln!("{}", serde_json::to_string_pretty(&j).unwrap_or_default());
    }
    if !a.quiet {
        eprintln!(
            "{}: {} {}: target covered {:.1}%, spill {:.1}%, seam energy {:.3} over {} pairs near the target's edge, in {:.2} s",
            a.output.display(),
            if a.verbatim { "verbatim paste" } else { "painted" },
            if a.mesh.is_some() { "on the surface" } else { "in the plane" },
            100.0 * painted.coverage,
            100.0 * painted.spill,
            painted.seam_energy,
            painted.band_pairs,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
