#![deny(missing_docs)]
//! The `weft` command line: one module per command group, over the weft-render and weft-synth
//! libraries (which return data and errors and never print). Every bad input ends in one
//! line on stderr and exit code 2; `weft compare` and `weft regress` exit 1 when a test fails.

/// `println!` for results on stdout: when the reader has gone (`weft … | head -1`), weft stops
/// quietly with exit code 0 instead of panicking on the broken pipe.
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::print_line(format_args!($($t)*))
    };
}

mod atlas;
mod btf;
mod btf_capture;
mod btf_paint;
mod btf_surface;
mod btf_synth;
mod export;
mod filters;
mod filters_report;
mod inverse;
mod maketx;
mod merge;
mod paint;
mod progress;
mod regress;
mod render;
mod solid;
mod stack;
mod synth;
mod tonemap;

use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

/// weft: an offline CPU ray tracer with a texture-sampling focus.
#[derive(Parser, Debug)]
#[command(name = "weft", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
    /// Memory limit, e.g. 8G or 512M (default: three quarters of physical memory). Renders,
    /// textures, synthesis and meshes whose estimated memory exceeds it are refused before
    /// they start, with the estimate and the limit in the message.
    #[arg(long, global = true, value_parser = weft_synth::memory::parse_size)]
    pub max_memory: Option<u64>,
}

/// weft's subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene (weft TOML, OBJ, or glTF 2.0 .gltf/.glb) to EXR or PNG.
    Render(render::RenderArgs),
    /// Evaluate texture filters against a ground truth: images, FLIP maps, report.json and
    /// report.html (RMSE, PSNR, SSIM, FLIP, time, texels per lookup, flicker).
    Filters(filters::FiltersArgs),
    /// Filter a list of footprints on one texture, for side-by-side comparisons with other
    /// texture systems: reads CSV rows `u,v,dudx,dvdx,dudy,dvdy`, writes `r,g,b,texels`.
    Lookup(filters::LookupArgs),
    /// Write the texture footprints of a scene's pixel-centre camera rays (one-pixel
    /// differentials, first hits on image-textured surfaces) as CSV, for `weft lookup` and
    /// other texture systems.
    Footprints(filters::FootprintsArgs),
    /// Export a scene for another renderer: `weft export mitsuba SCENE DIR` writes
    /// DIR/scene.xml for Mitsuba 3 with its meshes (OBJ) and textures (EXR).
    Export(export::ExportArgs),
    /// Show an EXR as a PNG: exposure (stops) and a tone-mapping curve (clamp, reinhard,
    /// aces), of the beauty image or one of its layers (albedo, normal, depth, variance).
    Tonemap(tonemap::TonemapArgs),
    /// Put a render back together from the parts `weft render --tile I/N` (or `--crop`)
    /// wrote: checks they come from one render and cover every pixel once, and writes the
    /// EXR the whole render would have written, byte for byte.
    Merge(merge::MergeArgs),
    /// Write an image's mipmap or ripmap (weft's Lanczos-3 levels, or a box cascade) as a
    /// tiled EXR that OpenImageIO and other texture systems read.
    Maketx(maketx::MaketxArgs),
    /// Compare two EXR renders: RMSE, PSNR, SSIM and FLIP always; with variances (from
    /// `--var-a/--var-b` files or `variance.R/G/B` layers) the per-pixel Welch t-test,
    /// Šidák-corrected, passing when ≥ 99.75% of pixels pass. Exits 1 when that test fails.
    Compare(regress::CompareArgs),
    /// Render every scene in the reference manifest (reference/references.toml), compare each
    /// with its reference by the Welch test, write an HTML report; exits 1 when any fails.
    /// `--update` re-renders the references instead.
    Regress(regress::RegressArgs),
    /// Synthesize a texture from an exemplar (weft-synth): `weft synth quilt EXEMPLAR -o OUT
    /// --size WxH [--seed S] [--tileable] [method options]`.
    #[command(subcommand)]
    Synth(synth::Method),
    /// Measure a synthesized texture against its exemplar: coherence and completeness (mean,
    /// p95, p99), exact copies, histogram and spectrum distances, seam energy.
    SynthEval(synth::EvalArgs),
    /// Bidirectional texture functions: capture one from a microgeometry tile, compress it,
    /// inspect and slice it, import Bonn DFMF files.
    #[command(subcommand)]
    Btf(btf::BtfCommand),
    /// Give a mesh a texture atlas (OBJ or glTF in, OBJ out): its own uvs when they form one
    /// (inside [0, 1]², no overlaps), else a generated one (charts by normal, LSCM, shelf packing).
    Atlas(atlas::AtlasArgs),
    /// Make a procedural texture (weft-synth): Perlin noise, fBm, turbulence, marble, wood,
    /// Worley cells or a diamond-square heightmap, seeded, tileable on request.
    Procedural(synth::ProceduralArgs),
}

/// Exit code of a statistical test: 0 when it passed, 1 when it failed.
fn verdict(passed: bool) -> i32 {
    if passed {
        0
    } else {
        1
    }
}

/// Parses arguments and runs; exits with 0, 1 (a failed statistical test) or 2 (bad input).
fn main() {
    let matches = match Cli::command().try_get_matches() {
        Ok(m) => m,
        Err(e) => usage_error(e),
    };
    let cli = Cli::from_arg_matches(&matches).unwrap_or_else(|e| usage_error(e));
    if let Some(limit) = cli.max_memory {
        weft_synth::memory::set_limit(limit);
    }
    remove_temporaries_on_signals();
    let synth_matches = matches.subcommand_matches("synth");
    let r = match &cli.command {
        Command::Render(a) => render::run_render(a).map(|()| 0),
        Command::Filters(a) => filters::run_filters(a).map(|()| 0),
        Command::Lookup(a) => filters::run_lookup(a).map(|()| 0),
        Command::Footprints(a) => filters::run_footprints(a).map(|()| 0),
        Command::Compare(a) => regress::run_compare(a).map(verdict),
        Command::Synth(m) => synth_matches
            .map_or(Ok(()), |sm| synth::run_synth(m, sm))
            .map(|()| 0),
        Command::SynthEval(a) => synth::run_eval(a).map(|()| 0),
        Command::Procedural(a) => matches
            .subcommand_matches("procedural")
            .map_or(Ok(()), |pm| synth::run_procedural(a, pm))
            .map(|()| 0),
        Command::Regress(a) => regress::run(a).map(verdict),
        Command::Export(a) => export::run(a).map(|()| 0),
        Command::Tonemap(a) => tonemap::run(a).map(|()| 0),
        Command::Merge(a) => merge::run(a).map(|()| 0),
        Command::Maketx(a) => maketx::run(a).map(|()| 0),
        Command::Btf(c) => btf::run(c).map(|()| 0),
        Command::Atlas(a) => atlas::run_atlas(a).map(|()| 0),
    };
    let code = r.unwrap_or_else(|e| {
        eprintln!("error: {}", one_line(&e.to_string()));
        2
    });
    std::process::exit(code);
}

/// Refuses, before any work, an output that cannot be written (a folder, a missing folder, a
/// read-only place): a long run must not fail only at its last step.
pub(crate) fn check_output(path: &std::path::Path) -> Result<(), weft_render::error::Error> {
    weft_render::io::check_output(path).map_err(|e| weft_render::error::Error::file(path, e))
}

/// `s` as one line with control characters escaped (the libraries' messages already are; this
/// is the last guard before the terminal).
fn one_line(s: &str) -> String {
    weft_synth::error::escape(&s.split(['\n', '\r']).collect::<Vec<_>>().join(" "))
}

/// Help and version go to stdout as clap prints them; an argument error becomes one line on
/// stderr (clap's first line, without its usage block) and exit code 2.
fn usage_error(e: clap::Error) -> ! {
    use clap::error::ErrorKind;
    if matches!(
        e.kind(),
        ErrorKind::DisplayHelp
            | ErrorKind::DisplayVersion
            | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand
    ) {
        e.exit()
    }
    let text = e.to_string();
    let first = text.lines().next().unwrap_or("bad arguments");
    let first = first.strip_prefix("error: ").unwrap_or(first);
    eprintln!("error: {} (see weft --help)", one_line(first));
    std::process::exit(2)
}

/// On SIGINT, SIGTERM or SIGHUP: delete the temporary files being written (the outputs they
/// would replace stay as they were) and exit with 128 + the signal's number.
fn remove_temporaries_on_signals() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            weft_synth::io::remove_temporaries();
            eprintln!("error: interrupted by signal {sig}; temporary files removed, outputs not yet written left as they were");
            std::process::exit(128 + sig);
        }
    });
}

/// Writes one line to stdout (see `outln!`); a closed pipe ends the process quietly.
pub(crate) fn print_line(args: std::fmt::Arguments) {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    if let Err(e) = writeln!(out, "{args}").and_then(|()| out.flush()) {
        if e.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
    }
}
