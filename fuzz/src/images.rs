//! Fuzz seeds and readers for image files (PNG, JPEG, TGA, HDR, EXR) and weft volumes.

use crate::targets::files_with;
use std::path::Path;

pub(crate) fn png_seeds(root: &Path) -> Vec<Vec<u8>> {
    let mut s = files_with(&root.join("scenes"), "png");
    // Small textures only: mutation time goes where headers and chunk structure are.
    s.retain(|b| b.len() < 64 << 10);
    s.push(encode(small_image(root), image::ImageFormat::Png));
    s
}

pub(crate) fn small_image(root: &Path) -> image::DynamicImage {
    image::open(root.join("scenes/textures/brick.png"))
        .map(|i| i.resize_exact(24, 16, image::imageops::FilterType::Triangle))
        .unwrap_or_else(|_| image::DynamicImage::new_rgb8(8, 8))
}

pub(crate) fn encode(img: image::DynamicImage, format: image::ImageFormat) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let _ = img.write_to(&mut out, format);
    out.into_inner()
}

pub(crate) fn jpeg_seeds(root: &Path) -> Vec<Vec<u8>> {
    let img = small_image(root);
    vec![
        encode(img.clone(), image::ImageFormat::Jpeg),
        encode(img.grayscale(), image::ImageFormat::Jpeg),
    ]
}

pub(crate) fn tga_seeds(root: &Path) -> Vec<Vec<u8>> {
    let img = small_image(root);
    vec![
        encode(img.clone(), image::ImageFormat::Tga),
        encode(
            image::DynamicImage::ImageRgba8(img.to_rgba8()),
            image::ImageFormat::Tga,
        ),
    ]
}

pub(crate) fn hdr_seeds(root: &Path) -> Vec<Vec<u8>> {
    files_with(&root.join("scenes"), "hdr")
}

/// A 4 × 3 EXR with the one channel `name` (a grey map, as Substance writes).
fn grey_exr(name: &str) -> Vec<u8> {
    use exr::prelude::*;
    let v: Vec<f32> = (0..12).map(|i| i as f32 / 11.0).collect();
    let layer = Layer::new(
        (4, 3),
        LayerAttributes::default(),
        Encoding::FAST_LOSSLESS,
        AnyChannels::sort(vec![AnyChannel::new(name, FlatSamples::F32(v))].into()),
    );
    let mut out = std::io::Cursor::new(Vec::new());
    match exr::prelude::Image::from_layer(layer)
        .write()
        .to_buffered(&mut out)
    {
        Ok(()) => out.into_inner(),
        Err(_) => Vec::new(),
    }
}

pub(crate) fn exr_seeds(root: &Path) -> Vec<Vec<u8>> {
    let img = small_image(root);
    vec![
        grey_exr("Y"),
        grey_exr("R"),
        encode(
            image::DynamicImage::ImageRgb32F(img.to_rgb32f()),
            image::ImageFormat::OpenExr,
        ),
        encode(
            image::DynamicImage::ImageRgba32F(img.to_rgba32f()),
            image::ImageFormat::OpenExr,
        ),
    ]
}

pub(crate) fn wvol_seeds(_: &Path) -> Vec<Vec<u8>> {
    let mut out = Vec::new();
    for (w, h, d, c) in [(4, 3, 2, 3), (2, 2, 2, 1)] {
        let mut v = weft_synth::volume::Volume::new(w, h, d, c);
        for (i, x) in v.data.iter_mut().enumerate() {
            *x = (i % 7) as f32 / 7.0;
        }
        let dir = tempfile::tempdir().expect("temporary folder");
        let p = dir.path().join("seed.wvol");
        if v.save(&p).is_ok() {
            out.extend(std::fs::read(&p).ok());
        }
    }
    out
}

pub(crate) fn run_image(file: &Path) -> Result<(), String> {
    let a = weft_render::texture::Image::load(file, None).map(drop);
    let b = weft_synth::Image::load(file).map(drop);
    a.map_err(|e| e.to_string())?;
    b.map_err(|e| e.to_string())
}

pub(crate) fn run_texture(file: &Path) -> Result<(), String> {
    weft_render::texture::Image::load(file, None)
        .map(drop)
        .map_err(|e| e.to_string())
}

/// Rewrites every PNG chunk's CRC-32 (ISO 3309, the PNG specification's; a few lines, no
/// crate needed) so that a mutated chunk is decoded rather than rejected by its checksum.
pub(crate) fn fix_png_crcs(v: &mut [u8]) {
    let mut table = [0u32; 256];
    for (n, t) in table.iter_mut().enumerate() {
        let mut c = n as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                0xedb8_8320 ^ (c >> 1)
            } else {
                c >> 1
            };
        }
        *t = c;
    }
    let mut i = 8; // the signature
    while i + 12 <= v.len() {
        let len = u32::from_be_bytes([v[i], v[i + 1], v[i + 2], v[i + 3]]) as usize;
        let Some(end) = (i + 8).checked_add(len).filter(|&e| e + 4 <= v.len()) else {
            break;
        };
        let crc = !v[i + 4..end].iter().fold(!0u32, |c, &b| {
            table[((c ^ b as u32) & 0xff) as usize] ^ (c >> 8)
        });
        v[end..end + 4].copy_from_slice(&crc.to_be_bytes());
        i = end + 4;
    }
}

pub(crate) fn run_exr(file: &Path) -> Result<(), String> {
    let a = run_image(file);
    let b = weft_render::io::read_rgb_exr(file).map(drop);
    a?;
    b.map_err(|e| e.to_string())
}

/// Parts of a 5 × 4 render as `weft render --tile` writes them — rows 0–1 and 2–3 (each
/// refused alone: it leaves pixels uncovered) — and a whole 5 × 2 render (merged), with an
/// albedo and a variance layer and weft's metadata.
pub(crate) fn part_seeds(_root: &Path) -> Vec<Vec<u8>> {
    use weft_render::film::Aovs;
    use weft_render::render::RenderOutput;
    let dir = tempfile::tempdir().expect("a temporary folder");
    let meta = vec![
        ("spp".to_owned(), "4".to_owned()),
        ("seed".into(), "1".into()),
    ];
    (0..3)
        .filter_map(|i| {
            let aovs = Aovs {
                albedo: true,
                variance: true,
                ..Default::default()
            };
            let out = RenderOutput {
                width: 5,
                height: 2,
                window: if i < 2 {
                    ((0, 2 * i), (5, 4))
                } else {
                    ((0, 0), (5, 2))
                },
                aovs,
                pixels: (0..5 * 2 * aovs.channels())
                    .map(|k| k as f32 / 7.0)
                    .collect(),
                stats: Default::default(),
            };
            let path = dir.path().join(format!("part{i}.exr"));
            weft_render::io::output::write_with_metadata(&out, &path, &meta).ok()?;
            std::fs::read(&path).ok()
        })
        .collect()
}

pub(crate) fn run_part(file: &Path) -> Result<(), String> {
    weft_render::io::merge::merge(&[file.to_owned()])
        .map(drop)
        .map_err(|e| e.to_string())
}

pub(crate) fn run_wvol(file: &Path) -> Result<(), String> {
    weft_synth::volume::Volume::load(file)
        .map(drop)
        .map_err(|e| e.to_string())
}

/// Tiled pyramids of a small image: a mipmap and a ripmap, as `weft maketx` writes them.
pub(crate) fn levels_seeds(root: &Path) -> Vec<Vec<u8>> {
    use weft_render::texture::pyramid_file::{encode_levels, FileLevels};
    use weft_render::texture::{Image, MipMap, RipMap, Wrap};
    let img = small_image(root).to_rgb32f();
    let base = Image {
        width: img.width() as usize,
        height: img.height() as usize,
        channels: 3,
        texels: img
            .pixels()
            .map(|p| glam::Vec4::new(p[0], p[1], p[2], 1.0))
            .collect(),
    };
    [
        FileLevels::Mip(MipMap::build(&base, Wrap::default())),
        FileLevels::Rip(RipMap::build_box(&base)),
    ]
    .iter()
    .filter_map(|l| encode_levels(l).ok())
    .collect()
}

pub(crate) fn run_levels(file: &Path) -> Result<(), String> {
    let levels = weft_render::scene::contain::read_file_levels(file).map_err(|e| e.to_string())?;
    let img = weft_render::texture::Image {
        width: 1,
        height: 1,
        channels: 3,
        texels: vec![glam::Vec4::ONE],
    };
    let mut tex = weft_render::texture::ImageTexture::new(
        img,
        Default::default(),
        weft_render::texture::FilterKind::Ewa,
        16.0,
    );
    tex.use_file_levels(levels, weft_render::texture::FilterKind::Ewa)
}
