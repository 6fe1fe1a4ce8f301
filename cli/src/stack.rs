//! Map stacks on the command line: several images synthesized jointly are read as one stack
//! and written back as OUT, OUT's stem + `_1`, `_2`, ….

use crate::synth::synth_error;
use std::path::{Path, PathBuf};
use weft_render::error::Error;
use weft_synth::Image;

/// Loads comma-given maps as one stack: the stacked image and each map's channel count.
pub(crate) fn load_stack(paths: &[PathBuf]) -> Result<(Image, Vec<usize>), Error> {
    let maps: Vec<Image> = paths
        .iter()
        .map(|p| Image::load(p).map_err(synth_error))
        .collect::<Result<_, _>>()?;
    let widths = maps.iter().map(|m| m.channels).collect();
    Ok((Image::stack(&maps).map_err(synth_error)?, widths))
}

/// Saves the maps of a stack `img` (channel counts `widths`) as `out`, `out`'s stem + `_1`, …;
/// returns their names joined for a summary line.
pub(crate) fn save_stack(
    img: &Image,
    widths: &[usize],
    out: &Path,
    sixteen_bit: bool,
) -> Result<String, Error> {
    let mut from = 0;
    let mut names = Vec::new();
    for (k, &n) in widths.iter().enumerate() {
        let p = stack_output(out, k);
        img.channels_range(from, n)
            .save(&p, sixteen_bit)
            .map_err(synth_error)?;
        names.push(p.display().to_string());
        from += n;
    }
    Ok(names.join(", "))
}

/// Output path of map `k` of a stack: OUT itself, then OUT's stem + `_k`.
pub fn stack_output(out: &Path, k: usize) -> PathBuf {
    if k == 0 {
        return out.to_owned();
    }
    let stem = out.file_stem().and_then(|s| s.to_str()).unwrap_or("out");
    let ext = out.extension().and_then(|s| s.to_str()).unwrap_or("png");
    out.with_file_name(format!("{stem}_{k}.{ext}"))
}
