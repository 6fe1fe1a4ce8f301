//! Files in and out: the atomic writer every output goes through, render outputs (EXR with AOV
//! layers, PNG), and EXR reading for comparisons. Texture images are read by
//! [`crate::texture::image`]; scenes by [`crate::scene`].

pub mod exr;
pub mod output;

pub use exr::{read_exr_channels, read_rgb_exr};

use crate::error::{Error, Result};
use std::path::Path;

/// Writes `path` atomically (weft-synth's one writer, shared by both crates): `write` fills a
/// temporary file in the same folder, with the same extension, which then replaces `path`.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&Path) -> std::result::Result<(), String>,
) -> Result<()> {
    weft_synth::io::write_atomic(path, write)
        .map_err(|e| Error::file(path, format!("cannot write: {e}")))
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic(path, |tmp| {
        std::fs::write(tmp, bytes).map_err(|e| e.to_string())
    })
}

/// Writes 8-bit RGB pixels as a PNG, atomically.
pub fn write_png_rgb8(path: &Path, w: usize, h: usize, rgb8: &[u8]) -> Result<()> {
    write_atomic(path, |tmp| {
        image::save_buffer_with_format(
            tmp,
            rgb8,
            w as u32,
            h as u32,
            image::ExtendedColorType::Rgb8,
            image::ImageFormat::Png,
        )
        .map_err(|e| e.to_string())
    })
}
