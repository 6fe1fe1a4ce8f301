//! `weft merge`: a render assembled from the parts `weft render --tile I/N` (or `--crop`)
//! wrote, on one machine or many.

use std::path::PathBuf;
use weft_render::error::Error;

/// Arguments of `weft merge`.
#[derive(clap::Args, Debug)]
pub struct MergeArgs {
    /// The parts (EXR files written by `weft render --tile` or `--crop`), in any order. They
    /// must come from one render (same scene settings, channels and image size) and cover
    /// every pixel exactly once.
    #[arg(required = true)]
    pub parts: Vec<PathBuf>,
    /// The whole image to write (.exr): byte-identical to rendering it in one run.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Do not print the summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Runs `weft merge`.
pub fn run(a: &MergeArgs) -> Result<(), Error> {
    if weft_render::io::output::format_of(&a.output)? != weft_render::io::output::Format::Exr {
        return Err(Error::file(
            &a.output,
            "unknown output type: a merged render is written as .exr",
        ));
    }
    crate::check_output(&a.output)?;
    if a.parts.contains(&a.output) {
        return Err(Error::file(&a.output, "is also one of the parts"));
    }
    let (out, meta) = weft_render::io::merge::merge(&a.parts)?;
    weft_render::io::output::write_with_metadata(&out, &a.output, &meta)?;
    if !a.quiet {
        eprintln!(
            "{}: {}x{} from {} parts",
            a.output.display(),
            out.width,
            out.height,
            a.parts.len()
        );
    }
    Ok(())
}
