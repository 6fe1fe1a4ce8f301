//! weft's BTF file: one multi-part OpenEXR (`.exr`), so any EXR viewer opens it.
//!
//! Version 1, documented in `docs/btf.md`:
//! - One header attribute on every part, `weftBtf`: JSON with `version` (1), `form`
//!   (`factored` or `full`), `color` (`linear-rgb`), `width` and `height` (texels),
//!   `view_dome` / `light_dome` (names), `views` / `lights` (the domes as text, one `θ φ` in
//!   radians per line, every bit kept) and, when measured, `texel_error` / `mean_error`
//!   (relative RMSE of the factorization).
//! - Factored: part `maps`, W × H with channels `g0000` … (one per term; the tile with y
//!   growing downwards), and part `factors`, K × pairs with channels R, G, B (pixel (k, pair)
//!   holds p_k(pair)).
//! - Full: part `values`, pairs × texels with channels R, G, B (pixel (pair, texel)).
//!
//! All samples are f32, ZIP-compressed, so a file round-trips bit for bit.

use super::{Btf, BtfData, Dome, RecordedError};
use crate::error::{Error, Result};
use exr::prelude::*;
use std::path::Path;

/// The format version this build writes and reads.
pub const VERSION: i32 = 1;
/// The header attribute holding the metadata as JSON.
pub const ATTRIBUTE: &str = "weftBtf";

/// The metadata of a weft BTF file (the `weftBtf` attribute, JSON).
#[derive(serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct Header {
    version: i32,
    form: String,
    color: String,
    width: usize,
    height: usize,
    view_dome: String,
    light_dome: String,
    views: String,
    lights: String,
    texel_error: Option<f64>,
    mean_error: Option<f64>,
}

/// Most terms a factored file may hold (channels of the `maps` part).
pub const MAX_TERMS: usize = 4096;

fn encoding() -> Encoding {
    // Increasing line order: files are identical from run to run.
    Encoding {
        compression: Compression::ZIP16,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    }
}

fn rgb_layer(name: &str, w: usize, h: usize, rgb: &[f32]) -> Layer<AnyChannels<FlatSamples>> {
    let list: Vec<AnyChannel<FlatSamples>> = ["R", "G", "B"]
        .iter()
        .enumerate()
        .map(|(c, n)| {
            AnyChannel::new(
                *n,
                FlatSamples::F32(rgb.iter().skip(c).step_by(3).copied().collect()),
            )
        })
        .collect();
    Layer::new(
        (w, h),
        LayerAttributes::named(name),
        encoding(),
        AnyChannels::sort(list.into()),
    )
}

/// Encodes `btf` as the bytes of a weft BTF file.
pub fn encode(btf: &Btf) -> Result<Vec<u8>> {
    btf.validate().map_err(Error::Usage)?;
    let pairs = btf.pairs();
    let layers = match &btf.data {
        BtfData::Factored {
            terms,
            maps,
            factors,
        } => {
            if *terms > MAX_TERMS {
                return Err(Error::Usage(format!(
                    "{terms} terms exceed the file format's {MAX_TERMS}"
                )));
            }
            let list: Vec<AnyChannel<FlatSamples>> = (0..*terms)
                .map(|k| {
                    AnyChannel::new(
                        format!("g{k:04}").as_str(),
                        FlatSamples::F32(maps.iter().skip(k).step_by(*terms).copied().collect()),
                    )
                })
                .collect();
            let maps_layer = Layer::new(
                (btf.width, btf.height),
                LayerAttributes::named("maps"),
                encoding(),
                AnyChannels::sort(list.into()),
            );
            // factors are pair-major, (pair · K + k) · 3 + c: exactly row `pair`, column k.
            vec![maps_layer, rgb_layer("factors", *terms, pairs, factors)]
        }
        BtfData::Full(v) => vec![rgb_layer("values", pairs, btf.texels(), v)],
    };
    let header = Header {
        version: VERSION,
        form: match btf.data {
            BtfData::Full(_) => "full".into(),
            BtfData::Factored { .. } => "factored".into(),
        },
        color: "linear-rgb".into(),
        width: btf.width,
        height: btf.height,
        view_dome: btf.views.name.clone(),
        light_dome: btf.lights.name.clone(),
        views: btf.views.to_radians_text(),
        lights: btf.lights.to_radians_text(),
        texel_error: btf.error.map(|e| e.texel_rel_rmse),
        mean_error: btf.error.map(|e| e.mean_rel_rmse),
    };
    let json = serde_json::to_string(&header).map_err(|e| Error::Usage(e.to_string()))?;
    // One attribute: the exr crate keeps custom attributes in a hash map and writes them in
    // its iteration order, which would make files differ from run to run.
    let mut other = std::collections::HashMap::new();
    other.insert(
        Text::from(ATTRIBUTE),
        AttributeValue::Text(Text::from(json.as_str())),
    );
    // On every part, so a reader of any one part sees them.
    let layers: Vec<_> = layers
        .into_iter()
        .map(|mut l| {
            l.attributes.other.extend(other.clone());
            l
        })
        .collect();
    let image = Image::from_layers(
        ImageAttributes::new(IntegerBounds::from_dimensions((1, 1))),
        layers,
    );
    let mut cursor = std::io::Cursor::new(Vec::new());
    image
        .write()
        .non_parallel()
        .to_buffered(&mut cursor)
        .map_err(|e| Error::Usage(format!("cannot encode BTF: {e}")))?;
    Ok(cursor.into_inner())
}

/// Writes `btf` to `path` atomically.
pub fn write(btf: &Btf, path: &Path) -> Result<()> {
    let bytes = encode(btf).map_err(|e| Error::file(path, e.to_string()))?;
    crate::io::write_bytes(path, &bytes)
}

/// Reads a weft BTF file.
pub fn read(path: &Path) -> Result<Btf> {
    let bytes = crate::io::read_input(path).map_err(|e| Error::file(path, e))?;
    decode(&bytes).map_err(|e| Error::file(path, e))
}

/// Reads a BTF from either format, told apart by the first bytes: a Bonn DFMF `.btf` (imported
/// as [`super::dfmf::decode`] describes) or a weft BTF EXR.
pub fn read_any(path: &Path) -> Result<Btf> {
    let bytes = crate::io::read_input(path).map_err(|e| Error::file(path, e))?;
    decode_any(&bytes).map_err(|e| Error::file(path, e))
}

/// [`read_any`] on bytes.
pub fn decode_any(bytes: &[u8]) -> std::result::Result<Btf, String> {
    if bytes.starts_with(b"!DFMF") {
        super::dfmf::decode(bytes).map(|(b, _)| b)
    } else {
        decode(bytes)
    }
}

/// Decodes the bytes of a weft BTF file; every failure is one line.
pub fn decode(bytes: &[u8]) -> std::result::Result<Btf, String> {
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| format!("not a weft BTF (cannot read EXR header: {e})"))?;
    let header = meta.headers.first().ok_or("EXR has no parts")?;
    let h: Header = match header.own_attributes.other.get(&Text::from(ATTRIBUTE)) {
        Some(AttributeValue::Text(t)) => serde_json::from_str(&t.to_string())
            .map_err(|e| format!("{ATTRIBUTE} attribute: {e}"))?,
        Some(_) => return Err(format!("attribute {ATTRIBUTE} is not text")),
        None => return Err(format!("not a weft BTF (no {ATTRIBUTE} attribute)")),
    };
    if h.version != VERSION {
        return Err(format!(
            "BTF file version {}; this weft reads version {VERSION}",
            h.version
        ));
    }
    let form = h.form.clone();
    if h.color != "linear-rgb" {
        return Err(format!("colour model `{}` is not linear-rgb", h.color));
    }
    let views =
        Dome::parse_radians(&h.views, &h.view_dome).map_err(|e| format!("view dome: {e}"))?;
    let lights =
        Dome::parse_radians(&h.lights, &h.light_dome).map_err(|e| format!("light dome: {e}"))?;
    let error = match (h.texel_error, h.mean_error) {
        (Some(t), Some(m)) => Some(RecordedError {
            texel_rel_rmse: t,
            mean_rel_rmse: m,
        }),
        _ => None,
    };
    let image = crate::io::exr::read_all_layers(bytes, "reading this BTF", 12)?;
    let layer = |name: &str| {
        image
            .layer_data
            .iter()
            .find(|l| {
                l.attributes
                    .layer_name
                    .as_ref()
                    .map(|n| n.to_string())
                    .as_deref()
                    == Some(name)
            })
            .ok_or_else(|| format!("no `{name}` part"))
    };
    let rgb = |l: &Layer<AnyChannels<FlatSamples>>| -> std::result::Result<Vec<f32>, String> {
        let n = l.size.width() * l.size.height();
        let mut out = vec![0.0f32; n * 3];
        for (c, name) in ["R", "G", "B"].iter().enumerate() {
            let ch = l
                .channel_data
                .list
                .iter()
                .find(|ch| ch.name.to_string() == *name)
                .ok_or_else(|| format!("part has no {name} channel"))?;
            for i in 0..n {
                out[i * 3 + c] = ch.sample_data.value_by_flat_index(i).to_f32();
            }
        }
        Ok(out)
    };
    let pairs = views.len() * lights.len();
    let (width, height, data) = match form.as_str() {
        "factored" => {
            let maps_l = layer("maps")?;
            let fac_l = layer("factors")?;
            let terms = maps_l.channel_data.list.len();
            let (w, h) = (maps_l.size.width(), maps_l.size.height());
            if terms == 0 || terms > MAX_TERMS {
                return Err(format!("maps part has {terms} channels"));
            }
            if fac_l.size.width() != terms || fac_l.size.height() != pairs {
                return Err(format!(
                    "factors part is {}×{}, expected {terms} terms × {pairs} pairs",
                    fac_l.size.width(),
                    fac_l.size.height()
                ));
            }
            let mut maps = vec![0.0f32; w * h * terms];
            for (k, ch) in maps_l.channel_data.list.iter().enumerate() {
                if ch.name.to_string() != format!("g{k:04}") {
                    return Err(format!("maps channel {k} is named `{}`", ch.name));
                }
                for i in 0..w * h {
                    maps[i * terms + k] = ch.sample_data.value_by_flat_index(i).to_f32();
                }
            }
            (
                w,
                h,
                BtfData::Factored {
                    terms,
                    maps,
                    factors: rgb(fac_l)?,
                },
            )
        }
        "full" => {
            let l = layer("values")?;
            if l.size.width() != pairs {
                return Err(format!(
                    "values part is {} wide, expected {pairs} pairs",
                    l.size.width()
                ));
            }
            let (w, h) = (h.width, h.height);
            if w.saturating_mul(h) != l.size.height() {
                return Err(format!(
                    "values part holds {} texels, the header says {w}×{h}",
                    l.size.height()
                ));
            }
            (w, h, BtfData::Full(rgb(l)?))
        }
        other => return Err(format!("unknown form `{other}`")),
    };
    let btf = Btf {
        views,
        lights,
        width,
        height,
        data,
        error,
    };
    btf.validate()?;
    Ok(btf)
}

#[cfg(test)]
mod tests {
    use super::super::test_btf::analytic;
    use super::*;

    #[test]
    fn both_forms_round_trip_bit_for_bit() {
        let full = analytic(&Dome::coarse(), 4, 4);
        let back = decode(&encode(&full).unwrap()).unwrap();
        assert_eq!(back, full);
        let (fac, _) = full.compress(5, 2).unwrap();
        let back = decode(&encode(&fac).unwrap()).unwrap();
        assert_eq!(back, fac);
    }

    #[test]
    fn bad_files_are_one_line_errors() {
        assert!(decode(b"not an exr")
            .unwrap_err()
            .contains("not a weft BTF"));
        let full = analytic(&Dome::coarse(), 4, 4);
        let bytes = encode(&full).unwrap();
        for cut in [10, bytes.len() / 2, bytes.len() - 3] {
            let e = decode(&bytes[..cut]).unwrap_err();
            assert!(!e.contains('\n'), "{e}");
        }
        // An ordinary EXR is not a BTF.
        let plain = crate::io::output::encode_rgb_exr(2, 2, vec![0.5; 12]).unwrap();
        assert!(decode(&plain).unwrap_err().contains("weftBtf"));
    }
}
