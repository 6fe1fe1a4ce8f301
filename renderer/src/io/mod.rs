//! Files in and out: the atomic writer every output goes through, render outputs (EXR with AOV
//! layers, PNG), and EXR reading for comparisons. Texture images are read by
//! [`crate::texture::image`]; scenes by [`crate::scene`].

pub mod animation;
pub mod exr;
pub mod merge;
pub mod output;

pub use exr::{read_exr_channels, read_exr_metadata, read_rgb_exr};

use crate::error::{Error, Result};
use std::path::Path;

pub use weft_synth::io::{check_output, read_input, read_text, Sink};

/// Writes `path` atomically (weft-synth's one writer, shared by both crates): `write` streams
/// into a temporary file in the same folder, which replaces `path` only once every write, the
/// flush and the fsync have succeeded.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut Sink) -> std::result::Result<(), String>,
) -> Result<()> {
    weft_synth::io::write_atomic(path, write)
        .map_err(|e| Error::file(path, format!("cannot write: {e}")))
}

/// Writes `bytes` to `path` atomically.
pub fn write_bytes(path: &Path, bytes: &[u8]) -> Result<()> {
    weft_synth::io::write_bytes_atomic(path, bytes)
        .map_err(|e| Error::file(path, format!("cannot write: {e}")))
}

/// Writes 8-bit RGB pixels as a PNG, atomically.
pub fn write_png_rgb8(path: &Path, w: usize, h: usize, rgb8: &[u8]) -> Result<()> {
    write_atomic(path, |sink| {
        use image::ImageEncoder;
        image::codecs::png::PngEncoder::new(sink)
            .write_image(rgb8, w as u32, h as u32, image::ExtendedColorType::Rgb8)
            .map_err(|e| e.to_string())
    })
}
