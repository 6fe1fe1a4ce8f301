//! `weft maketx`: an image to a tiled mipmap or ripmap EXR of weft's own levels, which
//! OpenImageIO and other texture systems read (and weft reads back with `levels = "file"`).

use std::path::PathBuf;
use weft_render::error::Error;
use weft_render::texture::pyramid_file::{encode_levels, FileLevels};
use weft_render::texture::{Image, MipMap, RipMap};

/// Arguments of `weft maketx`.
#[derive(clap::Args, Debug)]
pub struct MaketxArgs {
    /// The image (PNG, JPEG, TGA, HDR or EXR; 8-bit images are sRGB-decoded).
    pub input: PathBuf,
    /// The tiled EXR to write (linear float, 64² tiles, sides rounded up per level).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Write a ripmap (every pair of u and v reductions) instead of a mipmap.
    #[arg(long)]
    pub ripmap: bool,
    /// Reduction filter: lanczos3 (weft's own levels, each made from level 0 by the separable
    /// Lanczos-3 kernel scaled to its ratio) or box (a 2 × 2 box cascade, as `maketx --filter
    /// box`).
    #[arg(long, default_value = "lanczos3", value_parser = ["lanczos3", "box"])]
    pub filter: String,
    /// Wrap mode the Lanczos kernel reads across the edges with: repeat, clamp or mirror
    /// (the texture's own wrap gives levels that tile as it does).
    #[arg(long, default_value = "repeat", value_parser = ["repeat", "clamp", "mirror"])]
    pub wrap: String,
    /// How 8-bit texels are decoded: srgb (the default) or linear.
    #[arg(long, value_parser = ["srgb", "linear"])]
    pub color_space: Option<String>,
}

/// Runs `weft maketx`.
pub fn run(a: &MaketxArgs) -> Result<(), Error> {
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("exr") {
        return Err(Error::file(&a.output, "unknown output type: expected .exr"));
    }
    crate::check_output(&a.output)?;
    let img = Image::load(
        &a.input,
        crate::filters::color_space_flag(a.color_space.as_deref()),
    )?;
    let wrap = crate::filters::wrap_flag(&a.wrap);
    let boxed = a.filter == "box";
    let levels = match (a.ripmap, boxed) {
        (false, false) => FileLevels::Mip(MipMap::build(&img, wrap)),
        (false, true) => FileLevels::Mip(MipMap::build_box(&img)),
        (true, false) => FileLevels::Rip(RipMap::build(&img, wrap)),
        (true, true) => FileLevels::Rip(RipMap::build_box(&img)),
    };
    let count = match &levels {
        FileLevels::Mip(m) => format!("{} mip levels", m.levels.len()),
        FileLevels::Rip(r) => format!("{} × {} rip levels", r.nu, r.nv),
        FileLevels::Single(_) => "1 level".into(),
    };
    let bytes = encode_levels(&levels).map_err(|e| Error::file(&a.output, e))?;
    weft_render::io::write_bytes(&a.output, &bytes)?;
    eprintln!(
        "{}: {}x{}, {count} ({})",
        a.output.display(),
        img.width,
        img.height,
        a.filter
    );
    Ok(())
}
