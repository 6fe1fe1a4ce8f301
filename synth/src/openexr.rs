//! What weft-synth does with OpenEXR files beyond the image crate: recognising them, bounding
//! the exr crate's per-block allocations, reading single-channel (grey) maps the image crate
//! refuses, and writing files whose bytes do not depend on thread timing.

/// The first bytes of every OpenEXR file.
pub const EXR_MAGIC: [u8; 4] = [0x76, 0x2f, 0x31, 0x01];

/// Bytes the exr crate allocates per block it reads, over and above the image: a compressed
/// buffer of up to a block's size (allocated before reading, from the size the file claims)
/// and the decompressed block, for each part's largest block. A malformed header with huge
/// tiles makes this gigabytes while the image itself is small, so every EXR reader of weft
/// adds it to its memory estimate.
pub fn exr_block_bytes(meta: &exr::meta::MetaData) -> u64 {
    meta.headers
        .iter()
        .map(|h| (h.max_block_byte_size() as u64).saturating_mul(2))
        .fold(0, u64::saturating_add)
}

/// An EXR without R, G and B channels (a roughness, height or mask map: `Y` or `R` only, as
/// Substance and OpenImageIO write them), which the image crate refuses, decoded as grey: its
/// `Y`, else `R`, else first channel, in all three colours, with its `A` if any. `None` for
/// other files (the image crate reads them).
pub(crate) fn decode_grey_exr(
    bytes: &[u8],
) -> std::result::Result<Option<image::DynamicImage>, String> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    if !bytes.starts_with(&EXR_MAGIC) {
        return Ok(None);
    }
    let Ok(meta) = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
    else {
        return Ok(None); // the image crate reports it
    };
    let Some(h) = meta.headers.first() else {
        return Ok(None);
    };
    let names: Vec<String> = h.channels.list.iter().map(|c| c.name.to_string()).collect();
    let has = |n: &str| names.iter().any(|x| x == n);
    if names.is_empty() || (has("R") && has("G") && has("B")) {
        return Ok(None);
    }
    let (w, hgt) = (h.layer_size.width(), h.layer_size.height());
    crate::memory::check(
        &format!("decoding this {w}×{hgt} image"),
        crate::memory::bytes_of(w as u64 * hgt as u64, 16 + 16 + 4 * names.len() as u64),
    )?;
    let img = read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| format!("cannot decode image: {e}"))?;
    let list = &img.layer_data.channel_data.list;
    let find = |n: &str| list.iter().find(|c| c.name.to_string() == n);
    let grey = find("Y").or_else(|| find("R")).unwrap_or(&list[0]);
    let alpha = find("A").filter(|a| !std::ptr::eq(*a, grey));
    let n = w * hgt;
    let value = |c: &exr::image::AnyChannel<exr::image::FlatSamples>, i: usize| {
        c.sample_data.value_by_flat_index(i).to_f32()
    };
    Ok(Some(match alpha {
        Some(a) => {
            let data: Vec<f32> = (0..n)
                .flat_map(|i| {
                    let g = value(grey, i);
                    [g, g, g, value(a, i)]
                })
                .collect();
            image::DynamicImage::ImageRgba32F(
                image::ImageBuffer::from_raw(w as u32, hgt as u32, data)
                    .ok_or("cannot decode image: wrong sample count")?,
            )
        }
        None => {
            let data: Vec<f32> = (0..n)
                .flat_map(|i| {
                    let g = value(grey, i);
                    [g, g, g]
                })
                .collect();
            image::DynamicImage::ImageRgb32F(
                image::ImageBuffer::from_raw(w as u32, hgt as u32, data)
                    .ok_or("cannot decode image: wrong sample count")?,
            )
        }
    }))
}

/// Writes an RGB or RGBA float image as EXR in increasing line order: the image crate's
/// encoder leaves the order unspecified and writes chunks as its threads finish them, so the
/// same pixels would give different files from run to run.
pub(crate) fn write_exr(
    img: &image::DynamicImage,
    sink: &mut crate::io::Sink,
) -> std::result::Result<(), String> {
    use exr::prelude::*;
    let (w, h) = (img.width() as usize, img.height() as usize);
    let (data, names): (Vec<f32>, &[&str]) = match img {
        image::DynamicImage::ImageRgb32F(b) => (b.as_raw().clone(), &["R", "G", "B"]),
        other => (other.to_rgba32f().into_raw(), &["R", "G", "B", "A"]),
    };
    let c = names.len();
    let list: Vec<AnyChannel<FlatSamples>> = names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let samples = data.iter().skip(k).step_by(c).copied().collect();
            AnyChannel::new(*name, FlatSamples::F32(samples))
        })
        .collect();
    let encoding = Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new(
        (w, h),
        LayerAttributes::default(),
        encoding,
        AnyChannels::sort(list.into()),
    );
    exr::prelude::Image::from_layer(layer)
        .write()
        .to_buffered(sink)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use crate::image::decode_within_limit;

    /// An EXR holding only the named channels, 2 × 1 pixels of `values[channel][pixel]`.
    fn exr_with(names: &[&str], values: &[[f32; 2]]) -> Vec<u8> {
        use exr::prelude::*;
        let list: Vec<AnyChannel<FlatSamples>> = names
            .iter()
            .zip(values)
            .map(|(n, v)| AnyChannel::new(*n, FlatSamples::F32(v.to_vec())))
            .collect();
        let layer = Layer::new(
            (2, 1),
            LayerAttributes::default(),
            Encoding::UNCOMPRESSED,
            AnyChannels::sort(list.into()),
        );
        let mut out = std::io::Cursor::new(Vec::new());
        exr::prelude::Image::from_layer(layer)
            .write()
            .to_buffered(&mut out)
            .unwrap();
        out.into_inner()
    }

    #[test]
    fn single_channel_exrs_decode_as_grey() {
        for name in ["Y", "R", "height"] {
            let img = decode_within_limit(&exr_with(&[name], &[[0.25, 2.0]]), None).unwrap();
            let px = img.to_rgba32f().into_raw();
            assert_eq!(
                px,
                vec![0.25, 0.25, 0.25, 1.0, 2.0, 2.0, 2.0, 1.0],
                "{name}"
            );
        }
        let img =
            decode_within_limit(&exr_with(&["A", "Y"], &[[0.5, 1.0], [0.1, 0.2]]), None).unwrap();
        assert_eq!(
            img.to_rgba32f().into_raw(),
            vec![0.1, 0.1, 0.1, 0.5, 0.2, 0.2, 0.2, 1.0]
        );
    }
}
