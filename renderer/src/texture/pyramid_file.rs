//! Pyramids in files: tiled OpenEXR mipmaps and ripmaps (as OpenImageIO's `maketx` writes
//! them), read with their own levels for `levels = "file"` and written from weft's pyramids
//! by `weft maketx`, so texture systems can be compared on exactly the same levels.
//!
//! Decisions: levels are written in 64 × 64 tiles, ZIP-compressed, increasing line order (the
//! same pixels give the same file), rounding sides up (weft's ⌈n/2⌉; OpenEXR's `ROUND_UP`).
//! Files with either rounding are read: every level keeps its own size. The channels read are
//! R, G, B and A when present, else one grey channel (Y, or the first) in all three colours;
//! texels are linear, as in any float EXR.

use super::pyramid::{MipMap, RipMap};
use super::Image;
use glam::Vec4;

/// The levels a file holds.
#[derive(Debug)]
pub enum FileLevels {
    /// One image, no levels.
    Single(Image),
    /// A mipmap, finest first.
    Mip(MipMap),
    /// A ripmap.
    Rip(RipMap),
}

type Samples = exr::image::FlatSamples;

/// The images of one channel set: (level images from the R, G, B, A sample lists).
fn to_image(w: usize, h: usize, rgba: [Option<&Samples>; 4]) -> Result<Image, String> {
    let n = w * h;
    let grey = rgba[0].ok_or("the EXR has no colour channel")?;
    for s in rgba.iter().flatten() {
        if s.len() != n {
            return Err("an EXR level has the wrong number of samples".into());
        }
    }
    let get =
        |s: Option<&Samples>, i: usize, d: f32| s.map_or(d, |s| s.value_by_flat_index(i).to_f32());
    let colour = rgba[1].is_some() && rgba[2].is_some();
    let texels: Vec<Vec4> = (0..n)
        .map(|i| {
            let r = get(Some(grey), i, 0.0);
            let (g, b) = if colour {
                (get(rgba[1], i, 0.0), get(rgba[2], i, 0.0))
            } else {
                (r, r)
            };
            Vec4::new(r, g, b, get(rgba[3], i, 1.0))
        })
        .collect();
    if let Some(i) = texels.iter().position(|t| !t.is_finite()) {
        return Err(format!(
            "texel ({}, {}) of a {w}×{h} level is not finite",
            i % w,
            i / w
        ));
    }
    Ok(Image {
        width: w,
        height: h,
        channels: if colour { 3 } else { 1 } + usize::from(rgba[3].is_some()),
        texels,
    })
}

/// Reads every level of an EXR held in `bytes` (its decoded size checked against weft's
/// memory limit first). The exr crate can panic on malformed tiled files: callers that read
/// outside data run this inside [`crate::scene::contain::contain`].
pub fn read_levels(bytes: &[u8]) -> Result<FileLevels, String> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    if !bytes.starts_with(&weft_synth::openexr::EXR_MAGIC) {
        return Err("has no levels: not an EXR (write a tiled mipmap with `weft maketx`)".into());
    }
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| format!("cannot read EXR: {e}"))?;
    let h = meta.headers.first().ok_or("the EXR has no parts")?;
    let texels = h.layer_size.width() as u64 * h.layer_size.height() as u64;
    // A ripmap holds up to four times level 0; each texel becomes 16 bytes, plus the samples
    // (the header's own count of every level's bytes, up to twice that decoded, and the
    // offset tables, and the exr crate's per-block buffers).
    let channels = h.channels.list.len().max(1) as u64;
    weft_synth::memory::check(
        "reading this EXR's levels",
        texels
            .saturating_mul(4 * (16 + 4 * channels))
            .saturating_add((h.total_pixel_bytes() as u64).saturating_mul(2 + 16 / channels))
            .saturating_add((h.chunk_count as u64).saturating_mul(64))
            .saturating_add(weft_synth::openexr::exr_block_bytes(&meta)),
    )?;
    let img = read()
        .no_deep_data()
        .all_resolution_levels()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| format!("cannot read EXR: {e}"))?;
    let layer = &img.layer_data;
    let list = &layer.channel_data.list;
    let find = |n: &str| list.iter().position(|c| c.name.to_string() == n);
    let r = find("R").or_else(|| find("Y")).unwrap_or(0);
    let idx = [Some(r), find("G"), find("B"), find("A")];
    let (w0, h0) = (layer.size.width(), layer.size.height());
    let round = |mode: exr::math::RoundingMode, full: usize, l: usize| {
        exr::meta::compute_level_size(mode, full, l)
    };
    match &list[r].sample_data {
        exr::image::Levels::Singular(_) => {
            let pick = idx.map(|i| {
                i.map(|i| match &list[i].sample_data {
                    exr::image::Levels::Singular(s) => s,
                    _ => unreachable!("a part's channels share one level mode"),
                })
            });
            Ok(FileLevels::Single(to_image(w0, h0, pick)?))
        }
        exr::image::Levels::Mip {
            rounding_mode,
            level_data,
        } => {
            let mut levels = Vec::with_capacity(level_data.len());
            for l in 0..level_data.len() {
                let pick = idx.map(|i| {
                    i.and_then(|i| match &list[i].sample_data {
                        exr::image::Levels::Mip { level_data, .. } => level_data.get(l),
                        _ => None,
                    })
                });
                let (w, h) = (round(*rounding_mode, w0, l), round(*rounding_mode, h0, l));
                levels.push(to_image(w, h, pick)?);
            }
            Ok(FileLevels::Mip(MipMap { levels }))
        }
        exr::image::Levels::Rip {
            rounding_mode,
            level_data,
        } => {
            let (nu, nv) = (level_data.level_count.x(), level_data.level_count.y());
            let mut levels = Vec::with_capacity(nu * nv);
            for j in 0..nv {
                for i in 0..nu {
                    let at = exr::math::Vec2(i, j);
                    let pick = idx.map(|k| {
                        k.and_then(|k| match &list[k].sample_data {
                            exr::image::Levels::Rip { level_data, .. } => {
                                level_data.get_by_level(at)
                            }
                            _ => None,
                        })
                    });
                    let (w, h) = (round(*rounding_mode, w0, i), round(*rounding_mode, h0, j));
                    levels.push(to_image(w, h, pick)?);
                }
            }
            Ok(FileLevels::Rip(RipMap { nu, nv, levels }))
        }
    }
}

/// The mipmap of a file's levels: its mipmap, or a ripmap's diagonal (level (i, i) is mip
/// level i); `None` for a single image.
pub fn mip_of(levels: &FileLevels) -> Option<MipMap> {
    match levels {
        FileLevels::Single(_) => None,
        FileLevels::Mip(m) => Some(MipMap {
            levels: m.levels.clone(),
        }),
        FileLevels::Rip(r) => Some(MipMap {
            levels: (0..r.nu.max(r.nv)).map(|i| r.level(i, i).clone()).collect(),
        }),
    }
}

/// `levels` as a tiled EXR (RGB, or RGBA when level 0 has four channels).
pub fn encode_levels(levels: &FileLevels) -> Result<Vec<u8>, String> {
    use exr::image::{Levels, RipMaps};
    use exr::math::{RoundingMode, Vec2};
    use exr::prelude::{
        AnyChannel, AnyChannels, Blocks, Compression, Encoding, FlatSamples, Layer,
        LayerAttributes, LineOrder, WritableImage,
    };
    let images: Vec<&Image> = match levels {
        FileLevels::Single(i) => vec![i],
        FileLevels::Mip(m) => m.levels.iter().collect(),
        FileLevels::Rip(r) => r.levels.iter().collect(),
    };
    let base = images[0];
    let names: &[&str] = if base.channels == 4 || base.channels == 2 {
        &["R", "G", "B", "A"]
    } else {
        &["R", "G", "B"]
    };
    let plane = |img: &Image, c: usize| -> FlatSamples {
        FlatSamples::F32(img.texels.iter().map(|t| t[c]).collect())
    };
    let size = (base.width, base.height);
    let channels: Vec<AnyChannel<Levels<FlatSamples>>> = names
        .iter()
        .enumerate()
        .map(|(c, name)| {
            let data = match levels {
                FileLevels::Single(i) => Levels::Singular(plane(i, c)),
                FileLevels::Mip(m) => Levels::Mip {
                    rounding_mode: RoundingMode::Up,
                    level_data: m.levels.iter().map(|l| plane(l, c)).collect(),
                },
                FileLevels::Rip(r) => Levels::Rip {
                    rounding_mode: RoundingMode::Up,
                    level_data: RipMaps {
                        map_data: r.levels.iter().map(|l| plane(l, c)).collect(),
                        level_count: Vec2(r.nu, r.nv),
                    },
                },
            };
            AnyChannel::new(*name, data)
        })
        .collect();
    let encoding = Encoding {
        compression: Compression::ZIP16,
        // The level mode and rounding follow the channels' `Levels`.
        blocks: Blocks::Tiles(Vec2(64, 64)),
        line_order: LineOrder::Increasing,
    };
    let layer = Layer::new(
        size,
        LayerAttributes::default(),
        encoding,
        AnyChannels::sort(channels.into()),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    exr::image::Image::from_layer(layer)
        .write()
        .non_parallel()
        .to_buffered(&mut out)
        .map_err(|e| format!("cannot encode EXR: {e}"))?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::texture::Wrap;

    fn ramp(w: usize, h: usize) -> Image {
        Image {
            width: w,
            height: h,
            channels: 3,
            texels: (0..w * h)
                .map(|i| {
                    Vec4::new(
                        (i % w) as f32 / w as f32,
                        (i / w) as f32 / h as f32,
                        0.5,
                        1.0,
                    )
                })
                .collect(),
        }
    }

    /// Same size and RGB (a three-channel file stores no alpha).
    fn same(a: &Image, b: &Image) -> bool {
        (a.width, a.height) == (b.width, b.height)
            && a.texels
                .iter()
                .zip(&b.texels)
                .all(|(x, y)| x.truncate() == y.truncate())
    }

    #[test]
    fn mip_and_rip_levels_survive_a_file_bit_for_bit() {
        let base = ramp(37, 20);
        let mip = MipMap::build(&base, Wrap::default());
        let bytes = encode_levels(&FileLevels::Mip(MipMap {
            levels: mip.levels.clone(),
        }))
        .unwrap();
        let FileLevels::Mip(back) = read_levels(&bytes).unwrap() else {
            panic!("not a mipmap");
        };
        assert_eq!(back.levels.len(), mip.levels.len());
        for (k, (a, b)) in back.levels.iter().zip(&mip.levels).enumerate() {
            assert!(same(a, b), "mip level {k} differs");
        }
        let rip = RipMap::build(&base, Wrap::default());
        let bytes = encode_levels(&FileLevels::Rip(RipMap {
            nu: rip.nu,
            nv: rip.nv,
            levels: rip.levels.clone(),
        }))
        .unwrap();
        let levels = read_levels(&bytes).unwrap();
        let diagonal = mip_of(&levels).unwrap();
        let FileLevels::Rip(back) = levels else {
            panic!("not a ripmap");
        };
        assert_eq!((back.nu, back.nv), (rip.nu, rip.nv));
        for (k, (a, b)) in back.levels.iter().zip(&rip.levels).enumerate() {
            assert!(same(a, b), "rip level {k} differs");
        }
        assert_eq!(diagonal.levels.len(), rip.nu.max(rip.nv));
        assert!(same(&diagonal.levels[2], rip.level(2, 2)));
        // The same levels give the same bytes.
        assert_eq!(
            bytes,
            encode_levels(&FileLevels::Rip(RipMap {
                nu: rip.nu,
                nv: rip.nv,
                levels: rip.levels.clone(),
            }))
            .unwrap()
        );
    }
}
