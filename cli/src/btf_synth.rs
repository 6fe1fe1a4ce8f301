//! `weft btf synth`: a larger BTF synthesized from a small sample in the plane, by quilting,
//! graphcut or pixel synthesis matched on the sample's leading principal coordinates
//! (`weft_render::btf::synthesis`), with a report measuring it against tiling the sample and
//! laying its blocks at random; with `--mesh`, on a surface ([`crate::btf_surface`]).

use crate::check_output;
use crate::synth::synth_error;
use std::path::{Path, PathBuf};
use weft_render::btf::{self, synthesis, Btf, InterpolationKind};
use weft_render::error::{Error, Result};
use weft_synth::params::{Params, TextSource};
use weft_synth::{metrics, source_map, Image, Options};

/// Pixel-copying methods a BTF can be synthesized with.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlaneMethod {
    /// Image quilting (Efros & Freeman 2001): blocks in raster order joined along minimum-error
    /// cuts.
    Quilt,
    /// Graphcut textures (Kwatra et al. 2003): patches cut in by max-flow over seam costs, old
    /// seams included, then refined.
    Graphcut,
    /// Pixel-based synthesis (Wei & Levoy 2000): texel by texel, coarse to fine.
    Pixel,
}

impl PlaneMethod {
    pub(crate) fn name(self) -> &'static str {
        match self {
            PlaneMethod::Quilt => "quilt",
            PlaneMethod::Graphcut => "graphcut",
            PlaneMethod::Pixel => "pixel",
        }
    }
}

/// Arguments of `weft btf synth`.
#[derive(clap::Args, Debug)]
pub struct SynthArgs {
    /// The sample BTF (weft EXR or DFMF .btf), factored (`weft btf compress` first if not).
    pub sample: PathBuf,
    /// Output BTF (weft EXR): the synthesized geometry maps with the sample's angular factors.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output texels: WIDTHxHEIGHT in the plane (required); with --mesh, the atlas's side N
    /// (default 512).
    #[arg(long)]
    pub size: Option<String>,
    /// The synthesis method (default: quilt in the plane; on a mesh only graphcut applies).
    #[arg(long, value_enum)]
    pub method: Option<PlaneMethod>,
    #[command(flatten)]
    pub surface: crate::btf_surface::SurfaceArgs,
    /// Make the output wrap without a seam (its right edge continues into its left, its bottom
    /// into its top).
    #[arg(long)]
    pub tileable: bool,
    /// Seed of every random choice: the same seed gives a bit-identical BTF on any thread count.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Principal coordinates of the texels' values that matching and seam costs compare
    /// (Zhou et al. 2005 use 40; at least the sample's terms loses nothing).
    #[arg(long, default_value_t = synthesis::MATCH_TERMS as u32, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub terms: u32,
    /// Block side in texels (quilt, graphcut; default: quilt 32, graphcut a third of the
    /// sample's smaller side, both at most half of it; on a mesh, the work patch side, 32).
    #[arg(long)]
    pub patch: Option<usize>,
    /// Overlap between quilting blocks in texels (quilt; default: patch / 6).
    #[arg(long)]
    pub overlap: Option<usize>,
    /// Candidates within (1 + tolerance) × the best overlap error are chosen uniformly (quilt).
    #[arg(long)]
    pub tolerance: Option<f32>,
    /// Matching temperature: translations drawn ∝ exp(−C / (k σ²)) (graphcut).
    #[arg(long)]
    pub k: Option<f32>,
    /// Refinement passes over the costliest seams (graphcut; default: as many as patches fit).
    #[arg(long)]
    pub refine: Option<usize>,
    /// Neighbourhood side in texels, odd (pixel).
    #[arg(long)]
    pub window: Option<usize>,
    /// Keep the copied texels' values as they are: without it every geometry map is shifted by
    /// a constant so that the result's mean appearance at every (view, light) pair is the
    /// sample's (synthesis copies some texels more often than others, which biases the far
    /// field, most at grazing pairs where a few texels carry the light).
    #[arg(long)]
    pub no_mean_match: bool,
    /// Folder for report.json and report.html with front-lit slices of the sample, the result
    /// and a random tiling, and their coherence, seam energy and tile means (created if missing).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not draw the progress bar or print the summary.
    #[arg(short, long)]
    pub quiet: bool,
}

/// The method's parameters as typed, with quilting's block clipped to the sample.
fn method_params(a: &SynthArgs, sample: &Btf) -> Result<TextSource> {
    let mut src = TextSource::default();
    let mut put = |k: &str, v: Option<String>| {
        if let Some(v) = v {
            src.values.push((k.into(), v));
        }
    };
    let side = sample.width.min(sample.height);
    let method = a.method.unwrap_or(PlaneMethod::Quilt);
    let patch = match (a.patch, method) {
        (None, PlaneMethod::Quilt) => Some(weft_synth::quilt::Quilt::default().patch.min(side / 2)),
        (p, _) => p,
    };
    let (quilt, graphcut, pixel) = (
        method == PlaneMethod::Quilt,
        method == PlaneMethod::Graphcut,
        method == PlaneMethod::Pixel,
    );
    for (flag, given, applies) in [
        ("patch", a.patch.is_some(), !pixel),
        ("overlap", a.overlap.is_some(), quilt),
        ("tolerance", a.tolerance.is_some(), quilt),
        ("k", a.k.is_some(), graphcut),
        ("refine", a.refine.is_some(), graphcut),
        ("window", a.window.is_some(), pixel),
    ] {
        if given && !applies {
            return Err(Error::Usage(format!(
                "--{flag} does not apply to --method {}",
                method.name()
            )));
        }
    }
    put("patch", patch.filter(|_| !pixel).map(|p| p.to_string()));
    put("overlap", a.overlap.map(|v| v.to_string()));
    put("tolerance", a.tolerance.map(|v| v.to_string()));
    put("k", a.k.map(|v| v.to_string()));
    put("refine", a.refine.map(|v| v.to_string()));
    put("window", a.window.map(|v| v.to_string()));
    Ok(src)
}

/// Runs `weft btf synth`.
pub fn run(a: &SynthArgs) -> Result<()> {
    if a.surface.mesh.is_some() {
        return crate::btf_surface::run(a);
    }
    if let Some(flag) = a.surface.given() {
        return Err(Error::Usage(format!("--{flag} applies only with --mesh")));
    }
    let size = a
        .size
        .as_deref()
        .ok_or_else(|| Error::Usage("--size WIDTHxHEIGHT is required in the plane".into()))?;
    let (w, h) =
        crate::synth::parse_size(size).map_err(|e| Error::Usage(format!("--size: {e}")))?;
    check_output(&a.output)?;
    let sample = btf::file::read_any(&a.sample)?;
    let mut src = method_params(a, &sample)?;
    let method_kind = a.method.unwrap_or(PlaneMethod::Quilt);
    let method = weft_synth::registry::build(method_kind.name(), &mut Params::new(&mut src))
        .map_err(synth_error)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start threads: {e}")))?;
    let bar = crate::progress::bar(!a.quiet, 1000);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let o = Options {
        seed: a.seed,
        tileable: a.tileable,
        progress: Some(&progress),
    };
    let start = std::time::Instant::now();
    let made = pool
        .install(|| {
            synthesis::synthesize(
                &sample,
                method.as_ref(),
                w,
                h,
                a.terms as usize,
                !a.no_mean_match,
                &o,
            )
        })
        .map_err(|e| Error::file(&a.sample, e))?;
    let seconds = start.elapsed().as_secs_f64();
    bar.finish_and_clear();
    btf::file::write(&made.btf, &a.output)?;
    if !a.quiet {
        outln!(
            "{}: {w}×{h} texels from the {}×{} sample by {} on {} terms in {seconds:.1} s",
            a.output.display(),
            sample.width,
            sample.height,
            method_kind.name(),
            made.features.channels,
        );
    }
    if let Some(dir) = &a.report {
        let m = pool.install(|| measure(&sample, &made, a.seed, block_side(a, &sample)))?;
        if !a.quiet {
            outln!(
            "coherence {:.4} (random tiling {:.4}), seam energy {:.3} (sample tiled {:.3}), worst tile-mean difference {:.2}% ({:.2}% as copied)",
            m.coherence,
            m.random_coherence,
            m.seam_energy,
            m.tiled_seam_energy,
            100.0 * m.worst_mean_error,
            100.0 * m.copied_worst_mean_error,
        );
        }
        write_report(dir, a, &sample, &made, &m, seconds)?;
    }
    Ok(())
}

/// The block side the random-tiling baseline uses: the method's patch.
fn block_side(a: &SynthArgs, sample: &Btf) -> usize {
    let side = sample.width.min(sample.height);
    a.patch
        .unwrap_or(match a.method.unwrap_or(PlaneMethod::Quilt) {
            PlaneMethod::Quilt => weft_synth::quilt::Quilt::default().patch.min(side / 2),
            _ => (side / 3).max(2),
        })
}

/// How a synthesized BTF compares with its baselines.
#[derive(serde::Serialize)]
struct Measures {
    /// Mean distance of the result's 7 × 7 patches of the leading features to their nearest in
    /// the sample.
    coherence: f64,
    /// The same for blocks of the sample laid at random.
    random_coherence: f64,
    /// Seam energy of the result ([`metrics::seam_energy_of_sources`] on the features).
    seam_energy: f64,
    /// Seam energy of the sample tiled edge to edge over the same size.
    tiled_seam_energy: f64,
    /// Seam energy of the random tiling.
    random_seam_energy: f64,
    /// Largest relative difference of the tile mean from the sample's over every dome pair.
    worst_mean_error: f64,
    /// The same before the maps' means were matched (the texels as copied).
    copied_worst_mean_error: f64,
}

/// Principal coordinates the coherence measure compares.
const COHERENCE_TERMS: usize = 8;

/// The first `n` channels of `img`.
fn leading(img: &Image, n: usize) -> Image {
    let n = n.min(img.channels);
    let mut out = Image::new(img.width, img.height, n);
    for (o, i) in out
        .data
        .chunks_exact_mut(n)
        .zip(img.data.chunks_exact(img.channels))
    {
        o.copy_from_slice(&i[..n]);
    }
    out
}

fn measure(
    sample: &Btf,
    made: &synthesis::Synthesized,
    seed: u64,
    block: usize,
) -> Result<Measures> {
    let (w, h) = (made.btf.width, made.btf.height);
    let ex = &made.features;
    let gather = |s: &[[i32; 2]]| source_map::gather(ex, s, w, h).map_err(synth_error);
    let result = gather(&made.sources)?;
    let tiled = source_map::tiled(ex.width, ex.height, w, h);
    let random = source_map::random_blocks(ex.width, ex.height, w, h, block, seed);
    let (tiled_img, random_img) = (gather(&tiled)?, gather(&random)?);
    // Coherence on the leading principal coordinates only: they carry most of the variance,
    // and the nearest-patch search over 7 × 7 × 40 values would take minutes.
    let lead = |img: &Image| leading(img, COHERENCE_TERMS);
    let ex_lead = lead(ex);
    let coherence = |img: &Image| metrics::coherence(&ex_lead, &[lead(img)]).mean;
    let means = |b: &Btf| synthesis::tile_means(b).map_err(Error::Usage);
    let (m0, m1) = (means(sample)?, means(&made.btf)?);
    let worst = |m1: &[glam::Vec3]| {
        m0.iter()
            .zip(m1)
            .map(|(a, b)| ((*b - *a).length() / a.length().max(1e-12)) as f64)
            .fold(0.0, f64::max)
    };
    let copied = synthesis::gather(sample, &made.sources, w, h).map_err(Error::Usage)?;
    Ok(Measures {
        coherence: coherence(&result),
        random_coherence: coherence(&random_img),
        seam_energy: metrics::seam_energy_of_sources(ex, &result, &made.sources),
        tiled_seam_energy: metrics::seam_energy_of_sources(ex, &tiled_img, &tiled),
        random_seam_energy: metrics::seam_energy_of_sources(ex, &random_img, &random),
        worst_mean_error: worst(&m1),
        copied_worst_mean_error: worst(&means(&copied)?),
    })
}

fn write_report(
    dir: &Path,
    a: &SynthArgs,
    sample: &Btf,
    made: &synthesis::Synthesized,
    m: &Measures,
    seconds: f64,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    // Front-lit slices, light 30° off the normal so that relief shows.
    let view = btf::Direction::degrees(0.0, 0.0).vector();
    let light = btf::Direction::degrees(30.0, 45.0).vector();
    let interp = InterpolationKind::Barycentric.build(&sample.views, &sample.lights);
    let random = source_map::random_blocks(
        sample.width,
        sample.height,
        made.btf.width,
        made.btf.height,
        block_side(a, sample),
        a.seed,
    );
    let random_btf = synthesis::gather(sample, &random, made.btf.width, made.btf.height)
        .map_err(Error::Usage)?;
    for (name, b) in [
        ("sample", sample),
        ("result", &made.btf),
        ("random", &random_btf),
    ] {
        let rgb = b.slice(view, light, interp.as_ref());
        weft_render::io::output::write_rgb(
            b.width,
            b.height,
            rgb,
            &dir.join(format!("{name}.png")),
        )?;
    }
    let json = serde_json::json!({
        "sample": a.sample.display().to_string(),
        "output": a.output.display().to_string(),
        "method": a.method.unwrap_or(PlaneMethod::Quilt).name(),
        "size": [made.btf.width, made.btf.height],
        "sample_size": [sample.width, sample.height],
        "matching_terms": made.features.channels,
        "seed": a.seed,
        "tileable": a.tileable,
        "seconds": seconds,
        "measures": m,
    });
    let esc = |s: String| s.replace('&', "&amp;").replace('<', "&lt;");
    let html = format!(
        "<!doctype html><meta charset=utf-8><title>BTF synthesis</title>\
         <style>body{{font-family:sans-serif;margin:2em}}td,th{{padding:2px 10px;text-align:right}}\
         img{{image-rendering:pixelated;height:256px;margin-right:1em}}figure{{display:inline-block}}</style>\
         <h1>BTF synthesis: {}</h1><p>{}×{} texels from the {}×{} sample {} by {}, matched on {} \
         principal coordinates, seed {}, {seconds:.1} s. Slices seen from the normal, lit from \
         θ 30°, φ 45°.</p>\
         <figure><img src=sample.png><figcaption>sample</figcaption></figure>\
         <figure><img src=result.png><figcaption>result</figcaption></figure>\
         <figure><img src=random.png><figcaption>random tiling</figcaption></figure>\
         <table><tr><th></th><th>result</th><th>random tiling</th><th>sample tiled</th></tr>\
         <tr><td>coherence (mean 7×7 patch distance to the sample; lower is better)</td><td>{:.4}</td><td>{:.4}</td><td></td></tr>\
         <tr><td>seam energy (1: seams invisible)</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td></tr>\
         <tr><td>worst tile-mean difference over dome pairs</td><td>{:.2}%</td><td></td><td></td></tr>\
         <tr><td>the same, texels as copied (before mean matching)</td><td>{:.2}%</td><td></td><td></td></tr></table>",
        esc(a.output.display().to_string()),
        made.btf.width,
        made.btf.height,
        sample.width,
        sample.height,
        esc(a.sample.display().to_string()),
        a.method.unwrap_or(PlaneMethod::Quilt).name(),
        made.features.channels,
        a.seed,
        m.coherence,
        m.random_coherence,
        m.seam_energy,
        m.random_seam_energy,
        m.tiled_seam_energy,
        100.0 * m.worst_mean_error,
        100.0 * m.copied_worst_mean_error,
    );
    crate::btf::write_files(
        dir,
        &[
            (
                "report.json",
                serde_json::to_vec_pretty(&json).unwrap_or_default(),
            ),
            ("report.html", html.into_bytes()),
        ],
    )
}
