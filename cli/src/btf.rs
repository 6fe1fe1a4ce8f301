//! `weft btf …`: capture a BTF from a microgeometry tile, compress it, inspect it, slice it and
//! import Bonn DFMF files. Every command reads weft's BTF EXR and DFMF `.btf` alike.

use crate::check_output;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use weft_render::btf::{self, Btf, BtfData, Direction, InterpolationKind};
use weft_render::error::{Error, Result};

/// `weft btf` subcommands.
#[derive(clap::Subcommand, Debug)]
pub enum BtfCommand {
    /// Capture a BTF from a tile file (scene-format textures, materials and shapes plus a
    /// [btf] table): one period of microgeometry path traced from every dome view under every
    /// dome light, rectified to the reference plane, optionally compressed.
    Capture(crate::btf_capture::CaptureArgs),
    /// Compress a BTF by truncated SVD into K terms (geometry maps × angular factors); with
    /// --report DIR, write the error against K (JSON, SVG, HTML).
    Compress(CompressArgs),
    /// Print a BTF's domes, texels, colour model, form, terms, bytes, compression ratio and
    /// recorded error.
    Info(InfoArgs),
    /// Write the tile for one (light, view) pair, or with --paf one texel's 4D function
    /// (rows light, columns view), as PNG or EXR.
    Slice(SliceArgs),
    /// Import a Bonn University DFMF `.btf` (UBO2014 and others) into weft's BTF EXR.
    Import(ImportArgs),
    /// Synthesize a larger BTF from a small sample (quilting, graphcut or pixel synthesis
    /// matched on its leading principal coordinates); the result keeps the sample's angular
    /// factors, so every other btf command and the btf material read it.
    Synth(crate::btf_synth::SynthArgs),
    /// Paint a sample's imperfection (stain, crack) where a target mask says, by constrained
    /// graphcut on its leading principal coordinates, in the plane or on a mesh's atlas.
    Paint(crate::btf_paint::PaintArgs),
}

/// Arguments of `weft btf compress`.
#[derive(clap::Args, Debug)]
pub struct CompressArgs {
    /// Input BTF (weft EXR or DFMF .btf).
    pub input: PathBuf,
    /// Output BTF (weft EXR).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Terms K to keep (Zhou et al. 2005 use 40), at most the texel count.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub terms: u32,
    /// Folder for report.json, error.svg and report.html (created if missing).
    #[arg(long)]
    pub report: Option<PathBuf>,
    /// Seed of the randomized SVD's sketch.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// Arguments of `weft btf info`.
#[derive(clap::Args, Debug)]
pub struct InfoArgs {
    /// BTF file (weft EXR or DFMF .btf).
    pub input: PathBuf,
    /// Also measure each angular interpolation's leave-one-view-out error: every stored view
    /// in turn predicted from the others, relative RMSE over texels, lights and colours.
    #[arg(long)]
    pub leave_one_out: bool,
}

/// Arguments of `weft btf slice`.
#[derive(clap::Args, Debug)]
pub struct SliceArgs {
    /// BTF file (weft EXR or DFMF .btf).
    pub input: PathBuf,
    /// Light direction θ,φ in degrees (θ from the normal, φ from tile +x towards +y).
    #[arg(long, value_parser = parse_direction, required_unless_present = "paf")]
    pub light: Option<Direction>,
    /// View direction θ,φ in degrees.
    #[arg(long, value_parser = parse_direction, required_unless_present = "paf")]
    pub view: Option<Direction>,
    /// Instead of a slice, texel X,Y's 4D function packed as an image (rows light, columns view).
    #[arg(long, value_parser = parse_texel, conflicts_with_all = ["light", "view"])]
    pub paf: Option<(usize, usize)>,
    /// Angular interpolation between stored directions: barycentric, idw or nearest.
    #[arg(long, default_value = "barycentric", value_parser = |s: &str| s.parse::<InterpolationKind>())]
    pub interpolation: InterpolationKind,
    /// Output image (.png tone-clamped sRGB, or .exr linear).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Arguments of `weft btf import`.
#[derive(clap::Args, Debug)]
pub struct ImportArgs {
    /// DFMF file (`!DFMF08FC…` signature).
    pub input: PathBuf,
    /// Output BTF (weft EXR).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Parses `θ,φ` in degrees into a direction, θ in [0, 90].
pub fn parse_direction(s: &str) -> std::result::Result<Direction, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|p| {
            p.trim()
                .parse::<f32>()
                .map_err(|_| format!("`{s}` is not θ,φ in degrees"))
        })
        .collect::<std::result::Result<_, _>>()?;
    match v[..] {
        [t, p] if (0.0..=90.0).contains(&t) && p.is_finite() => Ok(Direction::degrees(t, p)),
        [_, _] => Err(format!("`{s}`: θ must be in [0, 90] degrees")),
        _ => Err(format!("`{s}` is not θ,φ in degrees")),
    }
}

fn parse_texel(s: &str) -> std::result::Result<(usize, usize), String> {
    match s
        .split_once(',')
        .map(|(a, b)| (a.trim().parse(), b.trim().parse()))
    {
        Some((Ok(x), Ok(y))) => Ok((x, y)),
        _ => Err(format!("`{s}` is not a texel X,Y")),
    }
}

/// Runs a `weft btf` subcommand.
pub fn run(c: &BtfCommand) -> Result<()> {
    match c {
        BtfCommand::Capture(a) => crate::btf_capture::run(a),
        BtfCommand::Compress(a) => compress(a),
        BtfCommand::Info(a) => info(a),
        BtfCommand::Slice(a) => slice(a),
        BtfCommand::Import(a) => import(a),
        BtfCommand::Synth(a) => crate::btf_synth::run(a),
        BtfCommand::Paint(a) => crate::btf_paint::run(a),
    }
}

fn compress(a: &CompressArgs) -> Result<()> {
    check_output(&a.output)?;
    let b = btf::file::read_any(&a.input)?;
    if a.terms as usize > b.texels() {
        return Err(Error::Usage(format!(
            "--terms {} exceeds the BTF's {} texels",
            a.terms,
            b.texels()
        )));
    }
    let start = std::time::Instant::now();
    let (c, curve) = b
        .compress(a.terms as usize, a.seed)
        .map_err(|e| Error::file(&a.input, e))?;
    let seconds = start.elapsed().as_secs_f64();
    btf::file::write(&c, &a.output)?;
    let ratios: Vec<f64> = curve.terms.iter().map(|&k| ratio(&b, k)).collect();
    outln!(
        "{}: {} terms, relative RMSE {:.5} per texel, {:.6} of the tile mean, ratio {:.1}:1 ({seconds:.1} s)",
        a.output.display(),
        c.terms().unwrap_or(0),
        curve.texel_rel_rmse.last().unwrap_or(&0.0),
        curve.mean_rel_rmse.last().unwrap_or(&0.0),
        c.compression_ratio()
    );
    if let Some(dir) = &a.report {
        write_report(dir, &a.input, &curve, &ratios, seconds)?;
    }
    Ok(())
}

/// Uncompressed over stored bytes for K terms of `b`'s size.
fn ratio(b: &Btf, k: usize) -> f64 {
    (b.texels() * b.columns()) as f64 / (b.texels() * k + b.pairs() * k * 3) as f64
}

fn write_report(
    dir: &Path,
    input: &Path,
    curve: &btf::svd::ErrorCurve,
    ratios: &[f64],
    seconds: f64,
) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    let json = serde_json::json!({
        "input": input.display().to_string(),
        "seconds": seconds,
        "terms": curve.terms,
        "texel_rel_rmse": curve.texel_rel_rmse,
        "mean_rel_rmse": curve.mean_rel_rmse,
        "compression_ratio": ratios,
    });
    let svg = error_plot(curve);
    let rows: String = curve
        .terms
        .iter()
        .enumerate()
        .map(|(i, k)| {
            format!(
                "<tr><td>{k}</td><td>{:.5}</td><td>{:.6}</td><td>{:.1}</td></tr>",
                curve.texel_rel_rmse[i], curve.mean_rel_rmse[i], ratios[i]
            )
        })
        .collect();
    let html = format!(
        "<!doctype html><meta charset=utf-8><title>BTF compression</title>\
         <style>body{{font-family:sans-serif;margin:2em}}td,th{{padding:2px 10px;text-align:right}}</style>\
         <h1>BTF compression: {}</h1><p>Relative RMSE against the number of SVD terms, per texel \
         (every texel and direction pair) and of the tile mean; compression ratio = uncompressed \
         f32 bytes over stored bytes. {seconds:.1} s.</p>{svg}\
         <table><tr><th>terms</th><th>per-texel rel. RMSE</th><th>tile-mean rel. RMSE</th><th>ratio</th></tr>{rows}</table>",
        input.display().to_string().replace('<', "&lt;")
    );
    crate::btf::write_files(
        dir,
        &[
            (
                "report.json",
                serde_json::to_vec_pretty(&json).unwrap_or_default(),
            ),
            ("error.svg", svg.into_bytes()),
            ("report.html", html.into_bytes()),
        ],
    )
}

/// Both error curves against K on a log scale.
fn error_plot(curve: &btf::svd::ErrorCurve) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 400)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let all: Vec<f64> = curve
            .texel_rel_rmse
            .iter()
            .chain(&curve.mean_rel_rmse)
            .copied()
            .filter(|v| *v > 0.0)
            .collect();
        let lo = all.iter().copied().fold(1.0, f64::min).max(1e-9) * 0.5;
        let hi = all.iter().copied().fold(lo * 2.0, f64::max) * 2.0;
        let kmax = *curve.terms.last().unwrap_or(&1) as f64;
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.5..kmax + 0.5, (lo..hi).log_scale())
        {
            let _ = chart
                .configure_mesh()
                .x_desc("terms K")
                .y_desc("relative RMSE")
                .draw();
            for (vals, name, color) in [
                (&curve.texel_rel_rmse, "per texel", RED),
                (&curve.mean_rel_rmse, "tile mean", BLUE),
            ] {
                let pts: Vec<(f64, f64)> = curve
                    .terms
                    .iter()
                    .zip(vals.iter())
                    .map(|(&k, &v)| (k as f64, v.max(lo)))
                    .collect();
                if let Ok(s) = chart.draw_series(LineSeries::new(pts, color.stroke_width(2))) {
                    s.label(name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))
                    });
                }
            }
            let _ = chart
                .configure_series_labels()
                .border_style(BLACK)
                .background_style(WHITE)
                .draw();
        }
        let _ = root.present();
    }
    svg
}

fn info(a: &InfoArgs) -> Result<()> {
    let bytes = weft_render::io::read_input(&a.input).map_err(|e| Error::file(&a.input, e))?;
    let (b, dfmf) = if bytes.starts_with(b"!DFMF") {
        let (b, m) = btf::dfmf::decode(&bytes).map_err(|e| Error::file(&a.input, e))?;
        (b, Some(m))
    } else {
        (
            btf::file::decode(&bytes).map_err(|e| Error::file(&a.input, e))?,
            None,
        )
    };
    outln!("file: {} ({} bytes)", a.input.display(), bytes.len());
    match &dfmf {
        Some(m) => outln!(
            "format: Bonn DFMF, meta version {}, colour model {}, cosine flag {}, components {:?}, rgb scale {:?} (imported as linear RGB, cosine included)",
            m.version, m.color_model, m.cosine, m.components, m.rgb_scale
        ),
        None => outln!("format: weft BTF EXR v{}, colour model linear-rgb", btf::file::VERSION),
    }
    outln!(
        "views: {} ({}), lights: {} ({}), pairs: {}",
        b.views.len(),
        b.views.name,
        b.lights.len(),
        b.lights.name,
        b.pairs()
    );
    outln!("texels: {}×{}", b.width, b.height);
    match &b.data {
        BtfData::Full(_) => outln!("form: full (uncompressed)"),
        BtfData::Factored { terms, .. } => outln!("form: factored, {terms} terms"),
    }
    outln!(
        "values: {} bytes as f32, compression ratio {:.1}:1",
        b.value_bytes(),
        b.compression_ratio()
    );
    match b.error {
        Some(e) => outln!(
            "recorded error: relative RMSE {:.5} per texel, {:.6} of the tile mean",
            e.texel_rel_rmse,
            e.mean_rel_rmse
        ),
        None => outln!("recorded error: none"),
    }
    if a.leave_one_out {
        for k in InterpolationKind::ALL {
            outln!(
                "leave-one-view-out error, {}: {:.5}",
                k.name(),
                btf::leave_one_out::view_error(&b, k)
            );
        }
    }
    Ok(())
}

fn slice(a: &SliceArgs) -> Result<()> {
    check_output(&a.output)?;
    weft_render::io::output::format_of(&a.output)?;
    let b = btf::file::read_any(&a.input)?;
    let (w, h, rgb) = if let Some((x, y)) = a.paf {
        if x >= b.width || y >= b.height {
            return Err(Error::Usage(format!(
                "--paf {x},{y} is outside the {}×{} tile",
                b.width, b.height
            )));
        }
        (b.views.len(), b.lights.len(), b.paf(y * b.width + x))
    } else {
        let (Some(l), Some(v)) = (a.light, a.view) else {
            return Err(Error::Usage("give --light and --view, or --paf".into()));
        };
        let interp = a.interpolation.build(&b.views, &b.lights);
        (
            b.width,
            b.height,
            b.slice(v.vector(), l.vector(), interp.as_ref()),
        )
    };
    weft_render::io::output::write_rgb(w, h, rgb, &a.output)
}

fn import(a: &ImportArgs) -> Result<()> {
    check_output(&a.output)?;
    let bytes = weft_render::io::read_input(&a.input).map_err(|e| Error::file(&a.input, e))?;
    let (b, m) = btf::dfmf::decode(&bytes).map_err(|e| Error::file(&a.input, e))?;
    btf::file::write(&b, &a.output)?;
    outln!(
        "{}: {}×{} texels, {} views × {} lights, colour model {} → linear RGB, {} terms",
        a.output.display(),
        b.width,
        b.height,
        b.views.len(),
        b.lights.len(),
        m.color_model,
        b.terms().unwrap_or(0)
    );
    Ok(())
}

/// Writes a report's files (name, bytes) into `dir` together, atomically: all of them or none.
pub(crate) fn write_files(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    let paths: Vec<PathBuf> = files.iter().map(|(n, _)| dir.join(n)).collect();
    let refs: Vec<(&Path, &[u8])> = paths
        .iter()
        .zip(files)
        .map(|(p, (_, b))| (p.as_path(), b.as_slice()))
        .collect();
    weft_synth::io::write_atomic_all(&refs).map_err(|e| Error::file(dir, e))
}
