//! Assembling a render from parts rendered apart (`weft render --tile I/N` or `--crop`, on
//! one machine or a farm): each part is an EXR whose data window sits in the whole image's
//! display window ([`super::output`] writes them so). The parts must come from the same render
//! — the same display window, channels and weft metadata (scene, spp, seed, sampler, …) — and
//! tile the image exactly: no pixel missing, none twice. The merged image is written as the
//! whole render would have been, so it is byte-identical to it.

use crate::error::{Error, Result};
use crate::film::Aovs;
use crate::render::RenderOutput;
use std::path::{Path, PathBuf};

/// One part read back: where it sits, its channels by name and its metadata text.
struct Part {
    path: PathBuf,
    /// Display window size (the whole image).
    full: (usize, usize),
    /// Data window origin and size.
    origin: (usize, usize),
    size: (usize, usize),
    /// (name, samples) sorted by name, as OpenEXR stores them.
    channels: Vec<(String, Vec<f32>)>,
    metadata: String,
}

fn read_part(path: &Path) -> Result<Part> {
    let bad = |m: String| Error::file(path, m);
    let bytes = crate::io::read_input(path).map_err(|e| bad(e.to_string()))?;
    let img = super::exr::read_all_layers(&bytes, "reading this part", 4 + 4)
        .map_err(|e| bad(e.to_string()))?;
    let [layer] = &img.layer_data[..] else {
        return Err(bad(format!(
            "{} layers: a part of a weft render has one",
            img.layer_data.len()
        )));
    };
    let d = img.attributes.display_window;
    let p = layer.attributes.layer_position;
    if d.position.0 != 0 || d.position.1 != 0 || p.0 < 0 || p.1 < 0 {
        return Err(bad(format!(
            "display window at ({}, {}), data window at ({}, {}): not a part of a weft render",
            d.position.0, d.position.1, p.0, p.1
        )));
    }
    let name = exr::meta::attribute::Text::from(super::output::METADATA_ATTRIBUTE);
    let metadata = match layer.attributes.other.get(&name) {
        Some(exr::meta::attribute::AttributeValue::Text(t)) => t.to_string(),
        _ => return Err(bad("no weft metadata: not rendered by weft render".into())),
    };
    let n = layer.size.area();
    let channels = layer
        .channel_data
        .list
        .iter()
        .map(|c| {
            let v = (0..n)
                .map(|i| c.sample_data.value_by_flat_index(i).to_f32())
                .collect();
            (c.name.to_string(), v)
        })
        .collect();
    Ok(Part {
        path: path.to_owned(),
        full: (d.size.0, d.size.1),
        origin: (p.0 as usize, p.1 as usize),
        size: (layer.size.0, layer.size.1),
        channels,
        metadata,
    })
}

/// The layers whose channels these are, or `None` if weft never writes that set.
fn aovs_of(names: &[&str]) -> Option<Aovs> {
    let has = |n: &str| names.contains(&n);
    let aovs = Aovs {
        albedo: has("albedo.R"),
        normal: has("normal.X"),
        depth: has("depth.Z"),
        variance: has("variance.R"),
        variance_xyz: has("variance_xyz.X"),
    };
    let mut expected = super::output::layer_channel_names(aovs);
    expected.sort_unstable();
    let mut given = names.to_vec();
    given.sort_unstable();
    (expected == given).then_some(aovs)
}

/// The parts at `paths` assembled into the whole render, with its metadata; the error names
/// the part that does not fit and why.
pub fn merge(paths: &[PathBuf]) -> Result<(RenderOutput, super::output::Metadata)> {
    let Some(first) = paths.first() else {
        return Err(Error::Usage("merge needs at least one part".into()));
    };
    let parts: Vec<Part> = paths.iter().map(|p| read_part(p)).collect::<Result<_>>()?;
    let head = &parts[0];
    let names: Vec<&str> = head.channels.iter().map(|(n, _)| n.as_str()).collect();
    let aovs = aovs_of(&names).ok_or_else(|| {
        Error::file(
            first,
            format!("channels {names:?} are not those of a weft render"),
        )
    })?;
    let (w, h) = head.full;
    // The ownership map and the merged image, before allocating them for the size a display
    // window claims.
    weft_synth::memory::check(
        &format!("merging a {w}×{h} image"),
        weft_synth::memory::bytes_of(w as u64 * h as u64, 4 + 4 * names.len() as u64 * 2),
    )
    .map_err(|e| Error::file(first, e))?;
    let mut owner: Vec<u32> = vec![u32::MAX; w * h];
    for (k, p) in parts.iter().enumerate() {
        let bad = |m: String| Error::file(&p.path, m);
        if p.full != head.full {
            return Err(bad(format!(
                "part of a {}x{} image, {} is of a {w}x{h} one",
                p.full.0,
                p.full.1,
                head.path.display()
            )));
        }
        let these: Vec<&str> = p.channels.iter().map(|(n, _)| n.as_str()).collect();
        if these != names {
            return Err(bad(format!(
                "channels {these:?} differ from {}'s {names:?}",
                head.path.display()
            )));
        }
        if p.metadata != head.metadata {
            let differ = p
                .metadata
                .lines()
                .zip(head.metadata.lines())
                .find(|(a, b)| a != b)
                .map(|(a, b)| format!("{a} against {b}"))
                .unwrap_or_else(|| "a setting".into());
            return Err(bad(format!(
                "rendered with other settings than {} ({differ})",
                head.path.display()
            )));
        }
        let ((x0, y0), (pw, ph)) = (p.origin, p.size);
        if x0 + pw > w || y0 + ph > h {
            return Err(bad(format!(
                "its pixels {x0},{y0} to {},{} fall outside the {w}x{h} image",
                x0 + pw,
                y0 + ph
            )));
        }
        for y in y0..y0 + ph {
            for x in x0..x0 + pw {
                let o = &mut owner[y * w + x];
                if *o != u32::MAX {
                    return Err(bad(format!(
                        "pixel ({x}, {y}) is also in {}",
                        parts[*o as usize].path.display()
                    )));
                }
                *o = k as u32;
            }
        }
    }
    if let Some(i) = owner.iter().position(|&o| o == u32::MAX) {
        let missing = owner.iter().filter(|&&o| o == u32::MAX).count();
        return Err(Error::file(
            first,
            format!(
                "the parts leave {missing} pixels of the {w}x{h} image uncovered, the first ({}, {})",
                i % w,
                i / w
            ),
        ));
    }
    let mut out = RenderOutput {
        width: w,
        height: h,
        window: ((0, 0), (w, h)),
        aovs,
        pixels: Vec::new(),
        stats: Default::default(),
    };
    let order = super::output::layer_channel_names(aovs);
    let c = order.len();
    let mut pixels = vec![0.0f32; w * h * c];
    for p in &parts {
        let ((x0, y0), (pw, _)) = (p.origin, p.size);
        for (k, name) in order.iter().enumerate() {
            let samples = &p.channels.iter().find(|(n, _)| n == name).unwrap().1;
            for (i, &v) in samples.iter().enumerate() {
                let (x, y) = (x0 + i % pw, y0 + i / pw);
                pixels[(y * w + x) * c + k] = v;
            }
        }
    }
    out.pixels = pixels;
    Ok((out, super::exr::parse_metadata(&head.metadata)))
}
