//! `weft synth solid` (solid textures from 2D exemplars, written as `.wvol` volumes) and the
//! volume half of `weft synth-eval`.

use crate::synth::synth_error;
use clap::Args;
use std::path::{Path, PathBuf};
use weft_render::error::Error;
use weft_synth::solid::Solid;
use weft_synth::volume::Volume;
use weft_synth::{metrics, Image, Options};

/// `weft synth solid`'s arguments.
#[derive(Args, Debug)]
pub struct SolidArgs {
    /// The exemplar for all three axes, or three comma-separated (for the slices orthogonal to
    /// x, y and z; same channels).
    #[arg(value_delimiter = ',', required = true)]
    pub exemplar: Vec<PathBuf>,
    /// Output volume (.wvol: a two-line text header then little-endian f32 voxels; see
    /// scenes/README.md).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Volume size as XxYxZ, each side 32 to 256.
    #[arg(long, value_parser = parse_size3)]
    pub size: [usize; 3],
    /// Seed of every random choice: the same seed gives bit-identical output on any thread count.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// EM iterations per pyramid level.
    #[arg(long, default_value_t = Solid::default().iterations)]
    pub iterations: usize,
    /// Pyramid levels, coarse to fine.
    #[arg(long, default_value_t = Solid::default().levels)]
    pub levels: usize,
    /// Final passes at the finest level in which each voxel nearly copies the exemplar value of
    /// its best-matching slice neighbourhood instead of averaging all of them (keeps the
    /// exemplar's sharpness; 0: the EM result alone).
    #[arg(long, default_value_t = Solid::default().sharpen_passes)]
    pub sharpen_passes: usize,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not draw the progress bar.
    #[arg(short, long)]
    pub quiet: bool,
}

fn parse_size3(s: &str) -> Result<[usize; 3], String> {
    let bad = || format!("size `{s}` is not XxYxZ with sides 32 to 256");
    let v: Vec<usize> = s
        .split(['x', 'X'])
        .map(|t| t.trim().parse::<usize>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x, y, z]
            if [x, y, z]
                .iter()
                .all(|n| weft_synth::solid::SIDES.contains(n)) =>
        {
            Ok([x, y, z])
        }
        _ => Err(bad()),
    }
}

fn load_all(paths: &[PathBuf]) -> Result<Vec<Image>, Error> {
    paths
        .iter()
        .map(|p| Image::load(p).map_err(synth_error))
        .collect()
}

/// Runs `weft synth solid`.
pub fn run(a: &SolidArgs) -> Result<(), Error> {
    if a.output.extension().and_then(|e| e.to_str()) != Some("wvol") {
        return Err(Error::file(
            &a.output,
            "unknown output type: a solid is written as .wvol",
        ));
    }
    crate::check_output(&a.output)?;
    let exemplars = load_all(&a.exemplar)?;
    let bar = crate::progress::bar(!a.quiet, 1000);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let opts = Options {
        seed: a.seed,
        tileable: true,
        progress: Some(&progress),
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start threads: {e}")))?;
    let solid = Solid {
        iterations: a.iterations,
        levels: a.levels,
        sharpen_passes: a.sharpen_passes,
    };
    let start = std::time::Instant::now();
    let vol = pool
        .install(|| solid.synthesize(&exemplars, a.size, &opts))
        .map_err(|e| crate::synth::output_error(e, &a.output))?;
    bar.finish_and_clear();
    vol.save(&a.output).map_err(synth_error)?;
    if !a.quiet {
        eprintln!(
            "{}: {}x{}x{} solid in {:.2} s",
            a.output.display(),
            vol.width,
            vol.height,
            vol.depth,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

/// `weft synth-eval EXEMPLAR[,EY,EZ] VOLUME.wvol`: per-axis slice metrics.
pub fn eval(exemplars: &[PathBuf], volume: &Path, json: bool) -> Result<(), Error> {
    let ex = load_all(exemplars)?;
    if !(ex.len() == 1 || ex.len() == 3) {
        return Err(Error::Usage(format!(
            "{} exemplars: give one, or three (for the x, y and z slices)",
            ex.len()
        )));
    }
    let v = Volume::load(volume).map_err(synth_error)?;
    if ex.iter().any(|e| e.channels != v.channels) {
        return Err(Error::file(
            volume,
            format!(
                "{} channels, the exemplar has {}",
                v.channels, ex[0].channels
            ),
        ));
    }
    let m = metrics::evaluate_volume(&ex, &v);
    if json {
        let names = ["x", "y", "z"];
        let obj: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .zip(&m)
            .map(|(n, s)| (n.to_string(), serde_json::to_value(s).unwrap_or_default()))
            .collect();
        outln!("{}", serde_json::to_string_pretty(&obj).unwrap_or_default());
        return Ok(());
    }
    for (axis, s) in ["x", "y", "z"].iter().zip(&m) {
        outln!(
            "slices ⟂ {axis}   coherence mean {:.4}  p95 {:.4}  p99 {:.4}   histogram W1 {}   sharpness {} (finest first; 1 = as sharp as the exemplar)  local {:.3}",
            s.coherence.mean,
            s.coherence.p95,
            s.coherence.p99,
            s.histogram_w1
                .iter()
                .map(|v| format!("{v:.4}"))
                .collect::<Vec<_>>()
                .join(" "),
            s.sharpness
                .iter()
                .map(|v| format!("{v:.3}"))
                .collect::<Vec<_>>()
                .join(" "),
            s.local_sharpness
        );
    }
    Ok(())
}
