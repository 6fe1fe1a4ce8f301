//! `weft btf capture TILE.toml -o OUT`: path trace a microgeometry tile into a BTF.

use crate::check_output;
use crate::progress::terminal_progress;
use std::path::PathBuf;
use weft_render::btf::{self, Dome};
use weft_render::capture::{capture, memory_needed, CaptureOptions};
use weft_render::error::{Error, Result};
use weft_render::scene::tile::{load_tile, MAX_TEXELS};

/// Arguments of `weft btf capture`.
#[derive(clap::Args, Debug)]
pub struct CaptureArgs {
    /// Tile file: the scene format's [textures.*], [materials.*] and [[shapes]] over one period
    /// x, y ∈ [0, 1) (z up), plus a [btf] table (texels, dome, spp, max_depth, terms).
    pub tile: PathBuf,
    /// Output BTF (weft's EXR BTF file).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Texels per side, overriding [btf] texels (default 64).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_TEXELS as i64))]
    pub texels: Option<u32>,
    /// Direction set for views and lights, overriding [btf] dome: ubo2014 (151 directions),
    /// coarse (41), or a file of `θ φ` lines in degrees.
    #[arg(long)]
    pub dome: Option<String>,
    /// Camera paths per texel and view, overriding [btf] spp (default 16).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    pub spp: Option<u32>,
    /// Path depth, overriding [btf] max_depth (default 8; 2 = direct light only; -1 unlimited).
    #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(i32).range(-1..=65536))]
    pub max_depth: Option<i32>,
    /// Compress into K SVD terms, overriding [btf] terms (default: store the full matrix).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=4096))]
    pub terms: Option<u32>,
    /// Seed of the sample streams.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Trace one path set per (view, light) pair instead of sharing each view's paths among
    /// all lights: the naive method, for benchmarks (same result in expectation, far slower).
    #[arg(long)]
    pub naive: bool,
    /// Worker threads (default: one per core); the BTF does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not print the progress bar or the summary line.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Runs `weft btf capture`.
pub fn run(a: &CaptureArgs) -> Result<()> {
    check_output(&a.output)?;
    if a.max_depth == Some(0) {
        return Err(Error::Usage("--max-depth must be -1 or at least 1".into()));
    }
    let tile = load_tile(&a.tile)?;
    let s = &tile.settings;
    let dome = match &a.dome {
        Some(name) => Dome::by_name(name, std::path::Path::new("."))
            .map_err(|e| Error::Usage(format!("--dome: {e}")))?,
        None => s.dome.clone(),
    };
    let texels = a.texels.map_or(s.texels, |t| t as usize);
    let terms = a.terms.map(|t| t as usize).or(s.terms);
    if let Some(k) = terms {
        if k > texels * texels {
            return Err(Error::Usage(format!(
                "{k} terms exceed the {} texels of a {texels}² capture",
                texels * texels
            )));
        }
    }
    weft_synth::memory::check(
        "this capture",
        memory_needed(texels, dome.len(), dome.len()).saturating_mul(if terms.is_some() {
            3
        } else {
            1
        }),
    )
    .map_err(Error::Usage)?;
    let o = CaptureOptions {
        texels,
        views: dome.clone(),
        lights: dome,
        spp: a.spp.unwrap_or(s.spp),
        max_depth: a.max_depth.unwrap_or(s.max_depth),
        seed: a.seed,
        shared_paths: !a.naive,
        progress: terminal_progress(!a.quiet),
    };
    let start = std::time::Instant::now();
    let (mut b, stats) = match a.threads {
        None => capture(&tile, &o),
        Some(t) => rayon::ThreadPoolBuilder::new()
            .num_threads(t as usize)
            .build()
            .map_err(|e| Error::Usage(format!("cannot start {t} threads: {e}")))?
            .install(|| capture(&tile, &o)),
    };
    let traced = start.elapsed().as_secs_f64();
    if let Some(k) = terms {
        b = b
            .compress(k, a.seed)
            .map_err(|e| Error::file(&a.tile, e))?
            .0;
    }
    btf::file::write(&b, &a.output)?;
    if !a.quiet {
        let e = b
            .error
            .map(|e| {
                format!(
                    ", {} terms, relative RMSE {:.5} per texel",
                    b.terms().unwrap_or(0),
                    e.texel_rel_rmse
                )
            })
            .unwrap_or_default();
        outln!(
            "{}: {texels}² texels × {} views × {} lights at {} spp in {traced:.1} s ({} paths, {:.1} M ray queries){e}",
            a.output.display(),
            o.views.len(),
            o.lights.len(),
            o.spp,
            stats.paths,
            stats.rays as f64 * 1e-6
        );
    }
    Ok(())
}
