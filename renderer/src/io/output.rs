//! Writing renders: EXR (32-bit float RGB plus named AOV layers) or PNG (sRGB, clamped),
//! chosen by extension. Files are written beside the target under a temporary name and
//! renamed into place, so a failed run never leaves a broken file or clobbers an old one.

use crate::color::linear_to_srgb;
use crate::error::{Error, Result};
use crate::film::Aovs;
use crate::render::RenderOutput;
use std::path::Path;
use weft_synth::io::Sink;

/// Output formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// OpenEXR, 32-bit float.
    Exr,
    /// PNG, 8-bit sRGB.
    Png,
}

/// The format for `path`'s extension, or an error naming it.
pub fn format_of(path: &Path) -> Result<Format> {
    match path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
        .as_deref()
    {
        Some("exr") => Ok(Format::Exr),
        Some("png") => Ok(Format::Png),
        _ => Err(Error::file(
            path,
            "unknown output type: expected .exr or .png",
        )),
    }
}

/// Channel names in the order [`RenderOutput`] stores them (OpenEXR layer.channel style).
pub fn channel_names(out: &RenderOutput) -> Vec<&'static str> {
    layer_channel_names(out.aovs)
}

/// The channel names a render with `aovs` stores, in its order.
pub fn layer_channel_names(aovs: Aovs) -> Vec<&'static str> {
    let mut n = vec!["R", "G", "B"];
    if aovs.albedo {
        n.extend(["albedo.R", "albedo.G", "albedo.B"]);
    }
    if aovs.normal {
        n.extend(["normal.X", "normal.Y", "normal.Z"]);
    }
    if aovs.depth {
        n.push("depth.Z");
    }
    if aovs.variance {
        n.extend(["variance.R", "variance.G", "variance.B"]);
    }
    if aovs.variance_xyz {
        n.extend(["variance_xyz.X", "variance_xyz.Y", "variance_xyz.Z"]);
    }
    n
}

/// Header metadata of an EXR: (key, value) pairs, in order.
pub type Metadata = Vec<(String, String)>;

/// Name of the one EXR header attribute (a text of `key=value` lines) that holds weft's
/// metadata: one attribute, because the exr crate writes several custom ones in hash order,
/// and weft's files must be bit-identical from run to run.
pub const METADATA_ATTRIBUTE: &str = "weft";

/// Writes `out` to `path` atomically (temporary file + rename).
pub fn write(out: &RenderOutput, path: &Path) -> Result<()> {
    write_with_metadata(out, path, &Metadata::new())
}

/// [`write`] with `meta` in the EXR header (the [`METADATA_ATTRIBUTE`] attribute, and
/// `software` = weft's version); PNGs carry none.
pub fn write_with_metadata(out: &RenderOutput, path: &Path, meta: &Metadata) -> Result<()> {
    let format = format_of(path)?;
    if let Some(i) = out.pixels.iter().position(|v| !v.is_finite()) {
        let c = out.channels();
        let names = channel_names(out);
        let p = i / c;
        return Err(Error::file(
            path,
            format!(
                "refusing to write: channel {} of pixel ({}, {}) is {} (every written image is finite)",
                names[i % c],
                p % out.width,
                p / out.width,
                out.pixels[i]
            ),
        ));
    }
    weft_synth::io::write_atomic(path, |sink| match format {
        Format::Exr => write_exr(out, sink, meta),
        Format::Png => write_png(out, sink),
    })
    .map_err(|msg| Error::file(path, format!("cannot write image: {msg}")))
}

/// Writes a `width` × `height` RGB float image (row-major, 3 floats per pixel) as EXR or PNG
/// by `path`'s extension, atomically as [`write`] does.
pub fn write_rgb(width: usize, height: usize, rgb: Vec<f32>, path: &Path) -> Result<()> {
    write(&rgb_output(width, height, rgb), path)
}

/// A plain RGB image as a [`RenderOutput`] (no layers, no statistics).
fn rgb_output(width: usize, height: usize, pixels: Vec<f32>) -> RenderOutput {
    RenderOutput {
        width,
        height,
        window: ((0, 0), (width, height)),
        aovs: Default::default(),
        pixels,
        stats: Default::default(),
    }
}

/// An RGB float image (as [`write_rgb`] takes it) encoded as EXR bytes, for writers that
/// commit several files together ([`weft_synth::io::write_atomic_all`]).
pub fn encode_rgb_exr(width: usize, height: usize, rgb: Vec<f32>) -> Result<Vec<u8>> {
    let out = rgb_output(width, height, rgb);
    if out.pixels.iter().any(|v| !v.is_finite()) {
        return Err(Error::Usage("refusing to encode a non-finite image".into()));
    }
    let mut cursor = std::io::Cursor::new(Vec::new());
    write_exr(&out, &mut cursor, &Metadata::new()).map_err(Error::Usage)?;
    Ok(cursor.into_inner())
}

fn write_exr(
    out: &RenderOutput,
    sink: &mut (impl std::io::Write + std::io::Seek),
    meta: &Metadata,
) -> std::result::Result<(), String> {
    use exr::prelude::*;
    let c = out.channels();
    let names = channel_names(out);
    let list: Vec<AnyChannel<FlatSamples>> = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let samples: Vec<f32> = out.pixels.iter().skip(k).step_by(c).copied().collect();
            AnyChannel::new(*name, FlatSamples::F32(samples))
        })
        .collect();
    let channels = AnyChannels::sort(list.into());
    // Increasing line order: with the default (unspecified) order the exr crate writes chunks as
    // its compression threads finish them, and files would differ from run to run.
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let mut attributes = LayerAttributes::default();
    if !meta.is_empty() {
        attributes.software_name = Some(Text::from(
            format!("weft {}", env!("CARGO_PKG_VERSION")).as_str(),
        ));
        let text: String = meta
            .iter()
            .map(|(k, v)| format!("{k}={}\n", v.replace('\n', " ")))
            .collect();
        attributes.other.insert(
            Text::from(METADATA_ATTRIBUTE),
            AttributeValue::Text(Text::from(text.as_str())),
        );
    }
    // A part of an image (a crop) is written as OpenEXR means it: its data window placed in
    // the whole image's display window, so viewers show it in place and `weft merge` can
    // check that parts fit together.
    let ((x0, y0), full) = out.window;
    attributes.layer_position = Vec2(x0 as i32, y0 as i32);
    let layer = Layer::new((out.width, out.height), attributes, encoding, channels);
    Image::new(
        ImageAttributes::new(IntegerBounds::new((0, 0), full)),
        layer,
    )
    .write()
    .to_buffered(sink)
    .map_err(|e| e.to_string())
}

fn write_png(out: &RenderOutput, sink: &mut Sink) -> std::result::Result<(), String> {
    use image::ImageEncoder;
    let c = out.channels();
    let bytes: Vec<u8> = out
        .pixels
        .chunks_exact(c)
        .flat_map(|p| {
            [p[0], p[1], p[2]].map(|v| (linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8)
        })
        .collect();
    image::codecs::png::PngEncoder::new(sink)
        .write_image(
            &bytes,
            out.width as u32,
            out.height as u32,
            image::ExtendedColorType::Rgb8,
        )
        .map_err(|e| e.to_string())
}
