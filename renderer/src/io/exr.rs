//! Reading EXR files weft (or anyone) wrote: RGB, or any three named channels of the first
//! layer, as interleaved floats. Writing is in [`super::output`].

use crate::error::{Error, Result};
use std::path::Path;

/// Every part of an EXR held in `bytes`, all channels as flat samples. The headers are read
/// first and the decoded size (`bytes_per_value` per sample, plus the exr crate's per-block
/// buffers) is checked against weft's memory limit, so a data window claiming billions of
/// pixels, or blocks claiming gigabytes, is refused before the exr crate allocates for them.
pub fn read_all_layers(
    bytes: &[u8],
    what: &str,
    bytes_per_value: u64,
) -> std::result::Result<
    exr::image::Image<exr::image::Layers<exr::image::AnyChannels<exr::image::FlatSamples>>>,
    String,
> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| format!("cannot read EXR: {e}"))?;
    let values: u64 = meta
        .headers
        .iter()
        .map(|h| {
            let n = h.layer_size.width() as u64 * h.layer_size.height() as u64;
            n.saturating_mul(h.channels.list.len() as u64)
        })
        .fold(0u64, u64::saturating_add);
    weft_synth::memory::check(
        what,
        values
            .saturating_mul(bytes_per_value)
            .saturating_add(weft_synth::openexr::exr_block_bytes(&meta)),
    )?;
    read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .non_parallel()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| format!("cannot read EXR: {e}"))
}

/// Loads an RGB EXR written by weft (or any RGB EXR) as (width, height, RGB floats).
pub fn read_rgb_exr(path: &Path) -> Result<(usize, usize, Vec<f32>)> {
    read_exr_channels(path, ["R", "G", "B"])?
        .ok_or_else(|| Error::file(path, "EXR has no R, G and B channels"))
}

/// Reads three named channels (e.g. `variance.R/G/B`) of an EXR's first layer, interleaved;
/// `Ok(None)` when the file lacks them.
pub fn read_exr_channels(
    path: &Path,
    names: [&str; 3],
) -> Result<Option<(usize, usize, Vec<f32>)>> {
    let bytes = crate::io::read_input(path).map_err(|e| Error::file(path, e))?;
    let img = read_all_layers(&bytes, "reading this EXR", 4 + 4 + 12)
        .map_err(|e| Error::file(path, e))?;
    let Some(layer) = img.layer_data.first() else {
        return Ok(None);
    };
    let (w, h) = (layer.size.width(), layer.size.height());
    let mut found = Vec::new();
    for n in names {
        match layer
            .channel_data
            .list
            .iter()
            .find(|c| c.name.to_string() == n)
        {
            Some(c) => found.push(&c.sample_data),
            None => return Ok(None),
        }
    }
    let mut px = vec![0.0f32; w * h * 3];
    for (k, samples) in found.iter().enumerate() {
        for i in 0..w * h {
            px[i * 3 + k] = samples.value_by_flat_index(i).to_f32();
        }
    }
    Ok(Some((w, h, px)))
}

/// The weft metadata of an EXR's header (written by
/// [`super::output::write_with_metadata`]): (key, value) pairs in order, empty for files
/// without it. Non-ASCII header text the exr crate cannot read as text is skipped.
pub fn read_exr_metadata(path: &Path) -> Result<Vec<(String, String)>> {
    let bytes = crate::io::read_input(path).map_err(|e| Error::file(path, e))?;
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(&bytes[..]), false)
        .map_err(|e| Error::file(path, format!("cannot read EXR: {e}")))?;
    let Some(h) = meta.headers.first() else {
        return Ok(Vec::new());
    };
    let name = exr::meta::attribute::Text::from(super::output::METADATA_ATTRIBUTE);
    let Some(exr::meta::attribute::AttributeValue::Text(t)) = h.own_attributes.other.get(&name)
    else {
        return Ok(Vec::new());
    };
    Ok(parse_metadata(&t.to_string()))
}

/// The (key, value) pairs of a weft metadata text (`key=value` lines), in order.
pub fn parse_metadata(text: &str) -> Vec<(String, String)> {
    text.lines()
        .filter_map(|l| l.split_once('='))
        .map(|(k, v)| (k.to_owned(), v.to_owned()))
        .collect()
}
