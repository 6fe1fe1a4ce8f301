//! `weft synth paint`: graphcut texture painting (Zhou et al. 2005, §IV) of an exemplar's
//! feature where a target mask says, on a flat image or on a mesh's atlas, over weft-synth's
//! `surface::paint`.

use crate::atlas::{geometry_image, painted_mesh, parse_vec3, up_field, GraphcutArgs};
use crate::stack::load_stack;
use crate::synth::{output_error, synth_error};
use clap::Args;
use glam::Vec3;
use std::path::{Path, PathBuf};
use weft_render::error::Error;
use weft_synth::surface::graphcut::Surface;
use weft_synth::surface::paint::Painting;
use weft_synth::surface::plane::Plane;
use weft_synth::{Image, Options};

/// `weft synth paint`'s arguments.
#[derive(Args, Debug)]
pub struct PaintArgs {
    /// The exemplar (PNG, JPEG or EXR), or comma-separated maps painted jointly (written as OUT,
    /// then OUT's stem + `_1`, `_2`, …).
    #[arg(value_delimiter = ',', required = true)]
    pub exemplar: Vec<PathBuf>,
    /// The exemplar's feature mask, its size: white (≥ 0.5) on the feature. A mask image is read
    /// as its one channel, or the mean of its R, G, B (alpha is ignored).
    #[arg(long)]
    pub feature: PathBuf,
    /// Where the feature goes: white (≥ 0.5) on the target. Flat: the output's size; with
    /// `--mesh`, in atlas space (square, the atlas's resolution).
    #[arg(long)]
    pub target: PathBuf,
    /// What to paint over (the output's size and channels; comma-separated for map stacks).
    /// Default: a quilt of the exemplar's feature-free parts.
    #[arg(long, value_delimiter = ',')]
    pub background: Vec<PathBuf>,
    /// Output image: .png or .exr.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Paint on this mesh's surface (OBJ or glTF whose uvs form an atlas, e.g. from `weft atlas`)
    /// instead of in the plane.
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Width of the transition zone outside the target, in exemplar pixels: the target mask
    /// falls from 1 to 0 across it.
    #[arg(long, default_value_t = Painting::default().transition)]
    pub transition: f32,
    /// Constraint cost of one sample whose feature mask is fully wrong, in seam-cost units.
    #[arg(long, default_value_t = Painting::default().weight)]
    pub weight: f32,
    /// Copy the exemplar's feature whole (its bounding box and a transition of context),
    /// centred on the target, and merge it by graphcut: the baseline painting is measured against.
    #[arg(long)]
    pub verbatim: bool,
    /// Write, instead of colours, each texel's source in the exemplar: EXR channels R = x and
    /// G = y in exemplar pixels, B = rotation in radians (not with --background).
    #[arg(long, conflicts_with = "background")]
    pub coords: bool,
    /// World units per exemplar texel on the mesh (default: the mesh's mean atlas texel size).
    #[arg(long, requires = "mesh")]
    pub texel_size: Option<f32>,
    /// The direction the exemplar's up follows on the mesh, as X,Y,Z (default: +y).
    #[arg(long, value_parser = parse_vec3, requires = "mesh")]
    pub up: Option<Vec3>,
    #[command(flatten)]
    pub graphcut: GraphcutArgs,
    /// Seed of every random choice: the same seed gives bit-identical output on any thread count.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print the coverage and seam figures as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Write 16-bit PNG instead of 8-bit.
    #[arg(long = "16bit")]
    pub sixteen_bit: bool,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not draw the progress bar or print the summary.
    #[arg(short, long)]
    pub quiet: bool,
}

/// A mask: its one channel, or the mean of its colour channels.
pub(crate) fn load_mask(path: &Path) -> Result<Image, Error> {
    let img = Image::load(path).map_err(synth_error)?;
    let colours = match img.channels {
        1 | 2 => 1,
        _ => 3,
    };
    let data = img
        .data
        .chunks_exact(img.channels)
        .map(|px| px[..colours].iter().sum::<f32>() / colours as f32)
        .collect();
    Ok(Image {
        width: img.width,
        height: img.height,
        channels: 1,
        data,
    })
}

/// Runs `weft synth paint`.
pub fn run(a: &PaintArgs) -> Result<(), Error> {
    crate::atlas::check_image_output(&a.output, a.coords)?;
    crate::check_output(&a.output)?;
    let (ex, widths) = load_stack(&a.exemplar)?;
    let feature = load_mask(&a.feature)?;
    if (feature.width, feature.height) != (ex.width, ex.height) {
        return Err(Error::file(
            &a.feature,
            format!(
                "the feature mask is {}x{}, the exemplar {}x{}",
                feature.width, feature.height, ex.width, ex.height
            ),
        ));
    }
    let target = load_mask(&a.target)?;
    let background = if a.background.is_empty() {
        None
    } else {
        let (b, _) = load_stack(&a.background)?;
        if (b.width, b.height, b.channels) != (target.width, target.height, ex.channels) {
            return Err(Error::file(
                &a.background[0],
                format!(
                    "the background is {}x{} with {} channels; the target is {}x{} and the \
                     exemplar has {} channels",
                    b.width, b.height, b.channels, target.width, target.height, ex.channels
                ),
            ));
        }
        Some(b)
    };
    let gc = a.graphcut.options(1);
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
    // The samples, as a plane or as the mesh's geometry image; values → an image.
    let (painted, img) = match &a.mesh {
        None => {
            let plane = Plane::new(target.width, target.height).map_err(synth_error)?;
            let surface = plane.surface();
            let t = plane.samples(&target);
            let b = background.as_ref().map(|b| plane.samples(b));
            let p = pool
                .install(|| painting.paint(&gc, &surface, &ex, &feature, &t, b.as_deref(), &opts))
                .map_err(|e| output_error(e, &a.output))?;
            let img = match (&p.indirection, a.coords) {
                (Some(ind), true) => plane.image(&crate::atlas::coords(ind), 3),
                _ => plane.image(&p.values, ex.channels),
            };
            (p, img)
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
            let at = |img: &Image| -> Vec<f32> {
                g.texel
                    .iter()
                    .flat_map(|&t| {
                        let (x, y) = (t as usize % g.n, t as usize / g.n);
                        img.pixel(x, y).to_vec()
                    })
                    .collect()
            };
            let t = at(&target);
            let b = background.as_ref().map(at);
            let p = pool
                .install(|| painting.paint(&gc, &surface, &ex, &feature, &t, b.as_deref(), &opts))
                .map_err(|e| output_error(e, &a.output))?;
            let (values, ch) = match (&p.indirection, a.coords) {
                (Some(ind), true) => (crate::atlas::coords(ind), 3),
                _ => (p.values.clone(), ex.channels),
            };
            let img = pool.install(|| weft_synth::surface::gutter::fill(&mesh, &g, &values, ch));
            (p, img)
        }
    };
    bar.finish_and_clear();
    let widths = if a.coords { vec![3] } else { widths };
    let written = crate::stack::save_stack(&img, &widths, &a.output, a.sixteen_bit)?;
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
            "{}: {} {}: target covered {:.1}%, spill {:.1}%, seam energy {:.3} over {} pairs \
             near the target's edge, in {:.2} s",
            written,
            if a.verbatim {
                "verbatim paste"
            } else {
                "painted"
            },
            if a.mesh.is_some() {
                "on the surface"
            } else {
                "in the plane"
            },
            100.0 * painted.coverage,
            100.0 * painted.spill,
            painted.seam_energy,
            painted.band_pairs,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}
