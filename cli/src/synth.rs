//! `weft synth` and `weft synth-eval`: the command line of the weft-synth crate.

use crate::stack::{load_stack, save_stack, stack_output};
use clap::parser::ValueSource;
use clap::{ArgMatches, Args, Subcommand};
use std::path::PathBuf;
use weft_render::error::Error;
use weft_synth::params::{Params, TextSource};
use weft_synth::{metrics, Image, Options};

/// Synthesis methods (`weft synth METHOD`). The fields document and validate each method's
/// options for `--help`; the method itself is built by weft-synth's registry from what was
/// typed (see [`run_synth`]), so most fields are never read here.
#[derive(Subcommand, Debug)]
#[allow(dead_code)]
pub enum Method {
    /// Image quilting (Efros & Freeman 2001): blocks in raster order joined along minimum-error
    /// boundary cuts, each chosen among the candidates within (1 + tolerance) of the best overlap.
    Quilt {
        /// Common options.
        #[command(flatten)]
        common: Common,
        /// Block side in pixels.
        #[arg(long, default_value_t = weft_synth::quilt::Quilt::default().patch)]
        patch: usize,
        /// Overlap between blocks in pixels (default: patch / 6).
        #[arg(long)]
        overlap: Option<usize>,
        /// Candidates within (1 + tolerance) × the best overlap error are chosen uniformly.
        #[arg(long, default_value_t = weft_synth::quilt::Quilt::default().tolerance)]
        tolerance: f32,
    },
    /// Graphcut textures (Kwatra et al. 2003): patches keep the region a max-flow/min-cut of the
    /// gradient-normalised seam cost gives them, old seams can be cut through, and refinement
    /// passes re-place patches over the costliest seams.
    Graphcut {
        /// Common options.
        #[command(flatten)]
        common: Common,
        /// How each patch is chosen: random (a random block), entire (the whole exemplar at the
        /// best-matching output translation) or sub-patch (the block best matching the output
        /// region it covers).
        #[arg(long, default_value_t = weft_synth::graphcut::Graphcut::default().placement)]
        placement: weft_synth::graphcut::Placement,
        /// Block side in pixels for random and sub-patch (default: a third of the exemplar's
        /// smaller side); entire always uses the whole exemplar.
        #[arg(long)]
        patch: Option<usize>,
        /// Matching temperature: translations are drawn with probability ∝ exp(−C / (k σ²)),
        /// C the mean squared overlap difference, σ² the exemplar's variance; smaller is greedier.
        #[arg(long, default_value_t = weft_synth::graphcut::Graphcut::default().k)]
        k: f32,
        /// Refinement passes over the costliest seams (default: as many as patches fit in the
        /// output; 0 turns refinement off).
        #[arg(long)]
        refine: Option<usize>,
    },
    /// Texture transfer (Efros & Freeman 2001): quilting whose blocks also match a target
    /// image's luminance, over passes with blocks a third smaller each time.
    Transfer {
        /// Common options.
        #[command(flatten)]
        common: Common,
        /// The image to render in the exemplar's texture (resampled to --size).
        #[arg(long)]
        target: PathBuf,
        /// Weight of the texture term against the target term on the first pass (0–1); later
        /// passes raise it linearly to alpha + 0.8 (1 − alpha).
        #[arg(long, default_value_t = weft_synth::transfer::ALPHA)]
        alpha: f32,
        /// Passes, each with blocks a third smaller than the last.
        #[arg(long, default_value_t = weft_synth::transfer::ITERATIONS)]
        iterations: usize,
        /// First pass's block side in pixels.
        #[arg(long, default_value_t = weft_synth::transfer::PATCH)]
        patch: usize,
        /// First pass's overlap in pixels (default: patch / 6).
        #[arg(long)]
        overlap: Option<usize>,
        /// Candidates within (1 + tolerance) × the best block error are chosen uniformly.
        #[arg(long, default_value_t = weft_synth::transfer::TOLERANCE)]
        tolerance: f32,
    },
    /// Texture optimization (Kwatra et al. 2005): EM iterations of nearest-neighbourhood search
    /// and robust (IRLS) blending, coarse to fine in resolution and neighbourhood size (32, 16,
    /// 8), with histogram matching.
    Optimize {
        /// Common options.
        #[command(flatten)]
        common: Common,
        /// EM iterations per level and neighbourhood size.
        #[arg(long, default_value_t = weft_synth::optimize::Optimize::default().iterations)]
        iterations: usize,
        /// Pyramid levels, coarse to fine (fewer if the exemplar would drop below 16 pixels).
        #[arg(long, default_value_t = weft_synth::optimize::Optimize::default().levels)]
        levels: usize,
        /// A control map: the exemplar stack's last maps are control channels (as many as this
        /// image has), and the output's are held to this map — re-synthesis of a globally
        /// varying texture (say, a compaction from `weft synth inverse`) under new control.
        #[arg(long)]
        control: Option<PathBuf>,
        /// Final passes at the finest level that copy each pixel from its best-matching
        /// neighbourhood instead of averaging them (sharper; each costs about one iteration).
        #[arg(long, default_value_t = weft_synth::optimize::Optimize::default().copy_passes)]
        copy_passes: usize,
    },
    /// Inverse texture synthesis (Wei et al. 2008): a --size compaction that best summarises a
    /// large input (forward coherence + inverse completeness, texture optimization's EM);
    /// control channels stacked on the input are compacted with it.
    Inverse {
        /// Common options (EXEMPLAR is the large input; --size the compaction's).
        #[command(flatten)]
        common: Common,
        /// EM iterations per level and neighbourhood size.
        #[arg(long, default_value_t = weft_synth::inverse::Inverse::default().iterations)]
        iterations: usize,
        /// Pyramid levels, coarse to fine.
        #[arg(long, default_value_t = weft_synth::inverse::Inverse::default().levels)]
        levels: usize,
        /// Weight of the forward (coherence) term against the inverse (completeness) term.
        #[arg(long, default_value_t = weft_synth::inverse::Inverse::default().alpha)]
        alpha: f32,
        /// Also compact at a quarter, half and three quarters of --size, and write the energy
        /// against size (report.json, energy.svg, report.html) into this folder.
        #[arg(long)]
        report: Option<PathBuf>,
    },
    /// Pixel synthesis: Wei & Levoy 2000 (scan order, causal neighbourhoods, multiresolution,
    /// tree search, Ashikhmin's coherent candidates) or Efros & Leung 1999 (--order grow).
    Pixel {
        /// Common options.
        #[command(flatten)]
        common: Common,
        /// scan (Wei & Levoy) or grow (Efros & Leung: outward from a seed, variable
        /// neighbourhoods, one FFT correlation per pixel — for small outputs).
        #[arg(long, default_value_t = weft_synth::pixel::Pixel::default().order)]
        order: weft_synth::pixel::Order,
        /// Neighbourhood side in pixels (odd).
        #[arg(long, default_value_t = weft_synth::pixel::Pixel::default().window)]
        window: usize,
        /// Pyramid levels (scan).
        #[arg(long, default_value_t = weft_synth::pixel::Pixel::default().levels)]
        levels: usize,
        /// A coherent candidate wins when within (1 + coherence) of the best match's
        /// distance (scan; 0 turns the preference off).
        #[arg(long, default_value_t = weft_synth::pixel::Pixel::default().coherence)]
        coherence: f32,
    },
    /// Solid texture synthesis from 2D exemplars (Kopf et al. 2007): 3D texture optimization
    /// in which each voxel's three axis-aligned slices match the exemplar; writes a .wvol volume.
    Solid(crate::solid::SolidArgs),
    /// Synthesis on a mesh's surface, into its texture atlas (its own uvs when they form one,
    /// else a generated one): graphcut surface quilting (Zhou et al. 2005) or a baked solid texture;
    /// gutters are filled from across the seams.
    Atlas(crate::atlas::SynthAtlasArgs),
    /// Graphcut texture painting (Zhou et al. 2005): the exemplar's feature (dirt, cracks) painted
    /// where a target mask says, in the plane or on a mesh's atlas, over a background.
    Paint(crate::paint::PaintArgs),
    /// Tiling and blending with the histogram-preserving operator (Heitz & Neyret 2018):
    /// random offsets on a triangle lattice, blended in Gaussianized space; for stochastic
    /// textures, O(1) per pixel.
    TileBlend {
        /// Common options.
        #[command(flatten)]
        common: Common,
        /// Lattice cell side in exemplar pixels (default: a quarter of the exemplar's smaller side).
        #[arg(long)]
        tile: Option<usize>,
        /// Exponent on the blend weights (1: the paper's linear weights; larger narrows the
        /// blends, less ghosting of structure for sharper transitions).
        #[arg(long, default_value_t = weft_synth::tile_blend::SHARPNESS)]
        sharpness: f32,
    },
}

/// Options every method takes.
#[derive(Args, Debug)]
pub struct Common {
    /// The exemplar (PNG 8/16-bit, JPEG or EXR); more than one (comma-separated, same size)
    /// makes a stack synthesized jointly, written as OUT's stem plus `_1`, `_2`, … for the rest.
    #[arg(value_delimiter = ',', required = true)]
    pub exemplar: Vec<PathBuf>,
    /// Output image: .png (8-bit, or 16-bit with --16bit) or .exr (32-bit float).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output size as WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_size)]
    pub size: (usize, usize),
    /// Seed of every random choice: the same seed gives bit-identical output on any thread count.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Make the output wrap without a seam.
    #[arg(long)]
    pub tileable: bool,
    /// Write 16-bit PNG instead of 8-bit.
    #[arg(long = "16bit")]
    pub sixteen_bit: bool,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not draw the progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

/// `weft synth-eval`'s arguments.
#[derive(Args, Debug)]
pub struct EvalArgs {
    /// The exemplar; for a volume, one for all axes or three comma-separated (x, y, z slices).
    #[arg(value_delimiter = ',', required = true)]
    pub exemplar: Vec<PathBuf>,
    /// The synthesized image (same channel count), or a .wvol volume: then the metrics of its
    /// slices along each axis.
    pub result: PathBuf,
    /// Block step of a patch-based result, for the seam energy across its block boundaries.
    #[arg(long)]
    pub grid: Option<usize>,
    /// The mesh whose atlas the result is (an OBJ with its uvs, such as `weft synth atlas
    /// --uv-out` writes): then the surface metrics — seam visibility across its chart seams.
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

pub(crate) fn parse_size(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("size `{s}` is not WIDTHxHEIGHT with sides 1 to 16384");
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let p = |v: &str| {
        v.trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (1..=16384).contains(n))
    };
    Ok((p(w).ok_or_else(bad)?, p(h).ok_or_else(bad)?))
}

/// A weft-synth error as weft's own (file errors keep their file; the rest are usage errors).
pub(crate) fn synth_error(e: weft_synth::Error) -> Error {
    match e {
        weft_synth::Error::File { file, msg } => Error::File { file, msg },
        weft_synth::Error::Param(m) => Error::Usage(m),
    }
}

/// A synthesis error as one line naming the file being made (parameter errors have no file
/// of their own).
pub(crate) fn output_error(e: weft_synth::Error, output: &std::path::Path) -> Error {
    match e {
        weft_synth::Error::File { file, msg } => Error::File { file, msg },
        weft_synth::Error::Param(m) => Error::file(output, m),
    }
}

/// Argument ids of a method subcommand that are not the method's parameters.
const NOT_PARAMS: &[&str] = &[
    "exemplar",
    "output",
    "size",
    "seed",
    "tileable",
    "sixteen_bit",
    "threads",
    "quiet",
    "report",
];

/// The method parameters typed on the command line, as text for weft-synth's registry. Values
/// left at their defaults are not passed: the registry reads the same defaults, from each
/// method's `Default`.
fn given(m: &ArgMatches, cmd: &clap::Command, not_params: &[&str]) -> TextSource {
    let mut s = TextSource::default();
    for id in cmd.get_arguments().map(|a| a.get_id().as_str()) {
        if not_params.contains(&id) || m.value_source(id) != Some(ValueSource::CommandLine) {
            continue;
        }
        if let Some(v) = m.try_get_raw(id).ok().flatten().and_then(|mut r| r.next()) {
            s.values
                .push((id.to_string(), v.to_string_lossy().into_owned()));
        }
    }
    s
}

/// The definition of `weft PATH…` (to list a subcommand's arguments).
fn command(path: &[&str]) -> Option<clap::Command> {
    let mut c = <crate::Cli as clap::CommandFactory>::command();
    for p in path {
        c = c.find_subcommand(p)?.clone();
    }
    Some(c)
}

impl Method {
    /// The options every method shares.
    fn common(&self) -> Option<&Common> {
        match self {
            Method::Solid(_) | Method::Atlas(_) | Method::Paint(_) => None,
            Method::Quilt { common, .. }
            | Method::Graphcut { common, .. }
            | Method::Transfer { common, .. }
            | Method::Optimize { common, .. }
            | Method::Pixel { common, .. }
            | Method::Inverse { common, .. }
            | Method::TileBlend { common, .. } => Some(common),
        }
    }
}

/// Runs `weft synth METHOD …`; `matches` are the `synth` subcommand's, from which the method
/// is built through weft-synth's registry (as scene files build theirs).
pub fn run_synth(m: &Method, matches: &ArgMatches) -> Result<(), Error> {
    let Some(common) = m.common() else {
        return match m {
            Method::Solid(a) => crate::solid::run(a),
            Method::Atlas(a) => crate::atlas::run_synth_atlas(a),
            Method::Paint(a) => crate::paint::run(a),
            _ => unreachable!("methods without common options"),
        };
    };
    let (name, sub) = matches
        .subcommand()
        .ok_or_else(|| Error::Usage("no synthesis method given".into()))?;
    let cmd = command(&["synth", name])
        .ok_or_else(|| Error::Usage(format!("unknown synthesis method `{name}`")))?;
    let mut src = given(sub, &cmd, NOT_PARAMS);
    let method =
        weft_synth::registry::build(name, &mut Params::new(&mut src)).map_err(synth_error)?;
    if let Some(k) = src.unread().first() {
        return Err(Error::Usage(format!("--{k} does not apply to {name}")));
    }
    // Refuse a bad output path before the work, not after.
    let ext = common
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png") | Some("exr")) {
        return Err(Error::file(
            &common.output,
            "unknown output type: expected .png or .exr",
        ));
    }
    crate::check_output(&common.output)?;
    let (ex, widths) = load_stack(&common.exemplar)?;
    for k in 1..widths.len() {
        crate::check_output(&stack_output(&common.output, k))?;
    }
    let bar = crate::progress::bar(!common.quiet, 1000);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let opts = Options {
        seed: common.seed,
        tileable: common.tileable,
        progress: Some(&progress),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(common.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start threads: {e}")))?;
    let start = std::time::Instant::now();
    let out = weft_synth::method::check_memory(common.size.0, common.size.1, ex.channels)
        .and_then(|()| pool.install(|| method.synthesize(&ex, common.size.0, common.size.1, &opts)))
        .map_err(|e| output_error(e, &common.output))?;
    bar.finish_and_clear();
    let written = save_stack(&out, &widths, &common.output, common.sixteen_bit)?;
    if let Method::Inverse {
        iterations,
        levels,
        alpha,
        report: Some(dir),
        ..
    } = m
    {
        let inv = weft_synth::inverse::Inverse {
            iterations: *iterations,
            levels: *levels,
            alpha: *alpha,
        };
        let full = (&out, start.elapsed().as_secs_f64());
        pool.install(|| crate::inverse::report(&inv, &ex, common.size, &opts, dir, full))?;
    }
    if !common.quiet {
        eprintln!(
            "{written}: {}x{} by {} in {:.3} s",
            out.width,
            out.height,
            method.name(),
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// `img` with only `channels` channels when the others carry nothing: an opaque alpha, or grey
/// written as RGB(A). Other tools write RGBA for RGB (or grey) input.
fn conform(img: Image, channels: usize) -> Image {
    let c = img.channels;
    if c <= channels {
        return img;
    }
    let px = |p: usize| &img.data[p * c..(p + 1) * c];
    let n = img.width * img.height;
    let opaque = (c == 2 || c == 4) && (0..n).all(|p| px(p)[c - 1] >= 0.999);
    let grey = c >= 3 && (0..n).all(|p| px(p)[0] == px(p)[1] && px(p)[1] == px(p)[2]);
    match (channels, opaque, grey) {
        (3, true, _) if c == 4 => img.channels_range(0, 3),
        (1, _, true) if c == 3 || opaque => img.channels_range(0, 1),
        (1, true, _) if c == 2 => img.channels_range(0, 1),
        _ => img,
    }
}

/// Runs `weft synth-eval`.
pub fn run_eval(a: &EvalArgs) -> Result<(), Error> {
    if a.result.extension().and_then(|e| e.to_str()) == Some("wvol") {
        return crate::solid::eval(&a.exemplar, &a.result, a.json);
    }
    let [exemplar] = &a.exemplar[..] else {
        return Err(Error::Usage(
            "an image result is compared with one exemplar".into(),
        ));
    };
    let ex = Image::load(exemplar).map_err(synth_error)?;
    let res = conform(Image::load(&a.result).map_err(synth_error)?, ex.channels);
    if let Some(mesh) = &a.mesh {
        return crate::atlas::eval(&ex, &res, &a.result, mesh, a.json);
    }
    if ex.channels != res.channels {
        return Err(Error::Usage(format!(
            "{} has {} channels but {} has {}",
            exemplar.display(),
            ex.channels,
            a.result.display(),
            res.channels
        )));
    }
    if ex.width < metrics::PATCH
        || ex.height < metrics::PATCH
        || res.width < metrics::PATCH
        || res.height < metrics::PATCH
    {
        return Err(Error::Usage(format!(
            "both images must be at least {0}x{0}",
            metrics::PATCH
        )));
    }
    let m = metrics::evaluate(&ex, &res, a.grid);
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&m).unwrap_or_default());
        return Ok(());
    }
    let s = |x: &metrics::Spread| format!("mean {:.4}  p95 {:.4}  p99 {:.4}", x.mean, x.p95, x.p99);
    outln!("coherence     {}", s(&m.coherence));
    outln!("completeness  {}", s(&m.completeness));
    outln!(
        "exact copies  {:.2}% of output patches",
        100.0 * m.exact_copy_fraction
    );
    outln!(
        "histogram W1  {}",
        m.histogram_w1
            .iter()
            .map(|v| format!("{v:.4}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    outln!(
        "spectrum      {:.4} (RMS log10 power difference)",
        m.spectrum_distance
    );
    outln!(
        "sharpness     {} (detail energy per band, finest first, over the exemplar's; 1 = as sharp)",
        m.sharpness
            .iter()
            .map(|v| format!("{v:.3}"))
            .collect::<Vec<_>>()
            .join(" ")
    );
    outln!(
        "local sharp.  {:.3} (the least detailed tenth of 16² tiles, finest band, over the exemplar's)",
        m.local_sharpness
    );
    if let Some(e) = m.seam_energy {
        outln!("seam energy   {e:.3} (block boundaries / elsewhere; 1 = invisible)");
    }
    outln!(
        "wrap seam     {:.3} gradient, {:.3} coherence (across the wrap / interior; 1 = seamless)",
        m.wrap_seam_energy,
        m.wrap_coherence_ratio
    );
    Ok(())
}

/// `weft procedural`'s arguments (for `--help` and validation: the pattern reads the values
/// typed through [`Procedural::from_params`](weft_synth::procedural::Procedural::from_params)).
#[derive(Args, Debug)]
#[allow(dead_code)]
pub struct ProceduralArgs {
    /// perlin, fbm, turbulence, marble, wood, worley or diamond-square.
    #[arg(value_parser = weft_synth::procedural::Kind::NAMES)]
    pub kind: String,
    /// Output image: .png (one grey channel, 8-bit, or 16-bit with --16bit) or .exr (the grey
    /// in R, G and B); values in 0–1.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output size as WIDTHxHEIGHT.
    #[arg(long, value_parser = parse_size)]
    pub size: (usize, usize),
    /// Seed of the permutation table and feature points.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Make the output wrap without a seam (needs an integer frequency and lacunarity).
    #[arg(long)]
    pub tileable: bool,
    /// Lattice cells across the image.
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).frequency)]
    pub frequency: f64,
    /// Octaves of fbm, turbulence, marble and wood.
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).octaves)]
    pub octaves: u32,
    /// Amplitude ratio between octaves.
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).persistence)]
    pub persistence: f64,
    /// Frequency ratio between octaves.
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).lacunarity)]
    pub lacunarity: f64,
    /// Marble: stripes across the image.
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).stripes)]
    pub stripes: f64,
    /// Wood: rings from the centre to the edge.
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).rings)]
    pub rings: f64,
    /// Marble / wood: how far turbulence / fBm bends the pattern (default 4 for marble, 0.5 for wood).
    #[arg(long)]
    pub distortion: Option<f64>,
    /// Diamond-square: displacement decay per level, in (0, 1).
    #[arg(long, default_value_t = weft_synth::procedural::Procedural::new(weft_synth::procedural::Kind::Perlin, 0).roughness)]
    pub roughness: f64,
    /// Write 16-bit PNG instead of 8-bit.
    #[arg(long = "16bit")]
    pub sixteen_bit: bool,
}

/// Runs `weft procedural`; the pattern reads its parameters from what was typed, through
/// the same constructor scene files use.
pub fn run_procedural(a: &ProceduralArgs, matches: &ArgMatches) -> Result<(), Error> {
    use weft_synth::procedural::{Kind, Procedural};
    let kind = Kind::parse(&a.kind).map_err(synth_error)?;
    crate::check_output(&a.output)?;
    let cmd =
        command(&["procedural"]).ok_or_else(|| Error::Usage("no procedural command".into()))?;
    let mut src = given(matches, &cmd, &["kind", "output", "size", "sixteen_bit"]);
    let p = Procedural::from_params(kind, &mut Params::new(&mut src)).map_err(synth_error)?;
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png") | Some("exr")) {
        return Err(Error::file(
            &a.output,
            "unknown output type: expected .png or .exr",
        ));
    }
    let img = p.image(a.size.0, a.size.1).map_err(synth_error)?;
    img.save(&a.output, a.sixteen_bit).map_err(synth_error)
}
