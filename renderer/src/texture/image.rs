//! Linear-space images: loading PNG, JPEG, TGA, HDR and EXR, decoding sRGB, texel access.

use crate::color::srgb_to_linear;
use glam::{Vec2, Vec4};
use serde::Deserialize;
use std::path::{Path, PathBuf};

/// How stored values map to linear ones.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorSpace {
    /// Values are sRGB-encoded (decoded on load); alpha is always linear.
    Srgb,
    /// Values are already linear.
    Linear,
}

/// Why an image could not be loaded.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    /// The file does not exist, cannot be read, or is not a regular file.
    #[error(
        "{}: cannot read image: {}",
        crate::error::escape_path(path),
        weft_synth::error::escape(msg)
    )]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause, one line.
        msg: String,
    },
    /// The file is not an image this module can decode.
    #[error(
        "{}: cannot decode image: {}",
        crate::error::escape_path(path),
        weft_synth::error::escape(msg)
    )]
    Decode {
        /// The file.
        path: PathBuf,
        /// The decoder's one-line reason.
        msg: String,
    },
}

/// A linear RGBA f32 image, row 0 at the top; `channels` records how many the file had.
#[derive(Clone, Debug)]
pub struct Image {
    /// Width in texels.
    pub width: usize,
    /// Height in texels.
    pub height: usize,
    /// Channels in the source file (1–4); storage is always RGBA.
    pub channels: usize,
    /// Row-major RGBA texels.
    pub texels: Vec<Vec4>,
}

impl Image {
    /// A constant-colour image.
    pub fn filled(width: usize, height: usize, c: Vec4) -> Self {
        Image {
            width,
            height,
            channels: 4,
            texels: vec![c; width * height],
        }
    }

    /// Loads `path`; `space` overrides the default (sRGB for integer formats, linear for float).
    /// Only regular files are read, and an image whose decoded size exceeds weft's memory limit
    /// ([`weft_synth::memory`]) is refused from its header, before anything is decoded.
    pub fn load(path: &Path, space: Option<ColorSpace>) -> Result<Self, ImageError> {
        let bytes = weft_synth::io::read_input(path).map_err(|msg| ImageError::Io {
            path: path.to_owned(),
            msg,
        })?;
        Self::decode(&bytes, path, space)
    }

    /// Decodes an in-memory encoded image (`path` only names it in errors and picks the format
    /// when the bytes do not). Texels that are NaN or infinite are refused.
    pub fn decode(
        bytes: &[u8],
        path: &Path,
        space: Option<ColorSpace>,
    ) -> Result<Self, ImageError> {
        let err = |msg: String| ImageError::Decode {
            path: path.to_owned(),
            msg,
        };
        // weft-synth's decoder: the memory check from the header, the limit on the decoder.
        let hint = image::ImageFormat::from_path(path).ok();
        let dynimg = weft_synth::image::decode_within_limit(bytes, hint).map_err(|m| {
            err(m
                .strip_prefix("cannot decode image: ")
                .unwrap_or(&m)
                .to_owned())
        })?;
        let float_format = matches!(
            dynimg.color(),
            image::ColorType::Rgb32F | image::ColorType::Rgba32F
        );
        let channels = dynimg.color().channel_count() as usize;
        let space = space.unwrap_or(if float_format {
            ColorSpace::Linear
        } else {
            ColorSpace::Srgb
        });
        let (width, height) = (dynimg.width() as usize, dynimg.height() as usize);
        if width == 0 || height == 0 {
            return Err(err("image has no texels".into()));
        }
        let rgba = dynimg.into_rgba32f();
        let decode = |c: f32| {
            if space == ColorSpace::Srgb {
                srgb_to_linear(c)
            } else {
                c
            }
        };
        let texels: Vec<Vec4> = rgba
            .pixels()
            .map(|p| Vec4::new(decode(p[0]), decode(p[1]), decode(p[2]), p[3]))
            .collect();
        if let Some(i) = texels.iter().position(|t| !t.is_finite()) {
            return Err(err(format!(
                "texel ({}, {}) is not finite ({:?}): textures must hold finite values",
                i % width,
                i / width,
                texels[i].to_array()
            )));
        }
        Ok(Image {
            width,
            height,
            channels,
            texels,
        })
    }

    /// Texel (x, y), both in range; row 0 is the top of the image.
    #[inline]
    pub fn texel(&self, x: usize, y: usize) -> Vec4 {
        self.texels[y * self.width + x]
    }

    /// Asks for large images' texels to be backed by huge pages (`huge_pages.rs`): fewer TLB
    /// misses for lookups at scattered positions. No effect on contents.
    pub fn advise_huge_pages(&self) {
        super::huge_pages::advise(&self.texels);
    }

    /// A hint to bring texel `i` (row-major index)'s cache line into L1; no effect on results.
    /// No bounds check: an index past the end only wastes the hint (the address is never
    /// dereferenced), and the check cost two instructions per prefetch in the lookup loops.
    #[inline(always)]
    pub fn prefetch(&self, i: usize) {
        let t = self.texels.as_ptr().wrapping_add(i);
        #[cfg(target_arch = "x86_64")]
        // SAFETY: a prefetch never faults and writes nothing, whatever the address.
        unsafe {
            use std::arch::x86_64::{_mm_prefetch, _MM_HINT_T0};
            _mm_prefetch::<_MM_HINT_T0>(t.cast());
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = t;
    }

    /// Continuous texel coordinates of `uv`: u = 0 is the left edge, v = 0 the bottom edge.
    #[inline]
    pub fn uv_to_texel(&self, uv: Vec2) -> (f32, f32) {
        let dim = super::round::dim_f32;
        (uv.x * dim(self.width), (1.0 - uv.y) * dim(self.height))
    }
}
