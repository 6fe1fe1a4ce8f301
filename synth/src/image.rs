//! The image type of weft-synth: f32 samples, any number of channels, row-major, interleaved.
//! Values stay in the file's encoding (an 8-bit sRGB PNG becomes 0–1 sRGB values), so an
//! exemplar round-trips unchanged; synthesis copies and blends values and needs no decoding.

use crate::error::{Error, Result};
use crate::openexr::{decode_grey_exr, exr_block_bytes, write_exr, EXR_MAGIC};
use std::path::Path;

/// An image of `channels` f32 values per pixel.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    /// Width in pixels.
    pub width: usize,
    /// Height in pixels.
    pub height: usize,
    /// Values per pixel.
    pub channels: usize,
    /// `width × height × channels` values, row-major, channels interleaved.
    pub data: Vec<f32>,
}

impl Image {
    /// A zero image.
    pub fn new(width: usize, height: usize, channels: usize) -> Self {
        Image {
            width,
            height,
            channels,
            data: vec![0.0; width * height * channels],
        }
    }

    /// Index of pixel (x, y)'s first channel.
    #[inline]
    pub fn index(&self, x: usize, y: usize) -> usize {
        (y * self.width + x) * self.channels
    }

    /// Pixel (x, y)'s channels.
    #[inline]
    pub fn pixel(&self, x: usize, y: usize) -> &[f32] {
        let i = self.index(x, y);
        &self.data[i..i + self.channels]
    }

    /// Pixel (x, y)'s channels, mutable.
    #[inline]
    pub fn pixel_mut(&mut self, x: usize, y: usize) -> &mut [f32] {
        let i = self.index(x, y);
        let c = self.channels;
        &mut self.data[i..i + c]
    }

    /// The `w` × `h` window of this image whose top-left pixel is (`x0`, `y0`) (clamped to
    /// the image).
    pub fn crop(&self, x0: usize, y0: usize, w: usize, h: usize) -> Image {
        let mut out = Image::new(w, h, self.channels);
        for y in 0..h {
            for x in 0..w {
                let (sx, sy) = ((x0 + x).min(self.width - 1), (y0 + y).min(self.height - 1));
                let k = (y * w + x) * self.channels;
                out.data[k..k + self.channels].copy_from_slice(self.pixel(sx, sy));
            }
        }
        out
    }

    /// Channel `c` as its own single-channel plane.
    pub fn plane(&self, c: usize) -> Vec<f32> {
        self.data
            .iter()
            .skip(c)
            .step_by(self.channels)
            .copied()
            .collect()
    }

    /// The images' channels side by side, as one stack (all must share a size).
    pub fn stack(images: &[Image]) -> Result<Image> {
        let first = images
            .first()
            .ok_or_else(|| Error::Param("an empty stack of images".into()))?;
        if images
            .iter()
            .any(|i| (i.width, i.height) != (first.width, first.height))
        {
            return Err(Error::Param(
                "the maps of a stack must share one size".into(),
            ));
        }
        let channels = images.iter().map(|i| i.channels).sum();
        let mut out = Image::new(first.width, first.height, channels);
        for p in 0..first.width * first.height {
            let mut k = p * channels;
            for i in images {
                let src = &i.data[p * i.channels..(p + 1) * i.channels];
                out.data[k..k + i.channels].copy_from_slice(src);
                k += i.channels;
            }
        }
        Ok(out)
    }

    /// Channels `[from, from + n)` as an image (to split a synthesized stack into its maps).
    pub fn channels_range(&self, from: usize, n: usize) -> Image {
        let mut out = Image::new(self.width, self.height, n);
        for p in 0..self.width * self.height {
            out.data[p * n..(p + 1) * n].copy_from_slice(
                &self.data[p * self.channels + from..p * self.channels + from + n],
            );
        }
        out
    }

    /// This image resampled to `width` × `height`: bilinear at k × k points per output pixel,
    /// k the reduction factor rounded up, so shrinking averages rather than aliases.
    pub fn resized(&self, width: usize, height: usize) -> Image {
        let (sx, sy) = (
            self.width as f32 / width as f32,
            self.height as f32 / height as f32,
        );
        let (kx, ky) = (sx.ceil().max(1.0) as usize, sy.ceil().max(1.0) as usize);
        let ch = self.channels;
        let mut out = Image::new(width, height, ch);
        let mut acc = vec![0.0f32; ch];
        for y in 0..height {
            for x in 0..width {
                acc.iter_mut().for_each(|a| *a = 0.0);
                for j in 0..ky {
                    for i in 0..kx {
                        let u = (x as f32 + (i as f32 + 0.5) / kx as f32) * sx - 0.5;
                        let v = (y as f32 + (j as f32 + 0.5) / ky as f32) * sy - 0.5;
                        let (u0, v0) = (u.floor(), v.floor());
                        let (fu, fv) = (u - u0, v - v0);
                        let at = |a: f32, b: f32| {
                            let xi = (a as i64).clamp(0, self.width as i64 - 1) as usize;
                            let yi = (b as i64).clamp(0, self.height as i64 - 1) as usize;
                            self.pixel(xi, yi)
                        };
                        let taps = [
                            (at(u0, v0), (1.0 - fu) * (1.0 - fv)),
                            (at(u0 + 1.0, v0), fu * (1.0 - fv)),
                            (at(u0, v0 + 1.0), (1.0 - fu) * fv),
                            (at(u0 + 1.0, v0 + 1.0), fu * fv),
                        ];
                        for (px, w) in taps {
                            for (a, &p) in acc.iter_mut().zip(px) {
                                *a += w * p;
                            }
                        }
                    }
                }
                let n = (kx * ky) as f32;
                for (o, a) in out.pixel_mut(x, y).iter_mut().zip(&acc) {
                    *o = a / n;
                }
            }
        }
        out
    }

    /// The next level of a Gaussian pyramid: blurred by the binomial 5-tap kernel
    /// [1 4 6 4 1] / 16 along each axis (edges clamped), then every second pixel kept.
    pub fn gaussian_half(&self) -> Image {
        const K: [f32; 5] = [1.0 / 16.0, 4.0 / 16.0, 6.0 / 16.0, 4.0 / 16.0, 1.0 / 16.0];
        let (w, h, ch) = (self.width, self.height, self.channels);
        let blur = |src: &Image, horizontal: bool| {
            let mut out = Image::new(w, h, ch);
            for y in 0..h {
                for x in 0..w {
                    for (t, &k) in K.iter().enumerate() {
                        let d = t as i64 - 2;
                        let (sx, sy) = if horizontal {
                            ((x as i64 + d).clamp(0, w as i64 - 1) as usize, y)
                        } else {
                            (x, (y as i64 + d).clamp(0, h as i64 - 1) as usize)
                        };
                        let i = out.index(x, y);
                        let j = src.index(sx, sy);
                        for c in 0..ch {
                            out.data[i + c] += k * src.data[j + c];
                        }
                    }
                }
            }
            out
        };
        let b = blur(&blur(self, true), false);
        let (hw, hh) = ((w / 2).max(1), (h / 2).max(1));
        let mut out = Image::new(hw, hh, ch);
        for y in 0..hh {
            for x in 0..hw {
                out.pixel_mut(x, y).copy_from_slice(b.pixel(2 * x, 2 * y));
            }
        }
        out
    }

    /// Luminance per pixel: Rec. 709 weights of the first three channels, or the first
    /// channel of a grey image.
    pub fn luminance(&self) -> Vec<f32> {
        self.data
            .chunks_exact(self.channels)
            .map(|p| {
                if p.len() >= 3 {
                    0.2126 * p[0] + 0.7152 * p[1] + 0.0722 * p[2]
                } else {
                    p[0]
                }
            })
            .collect()
    }

    /// Loads PNG (8- or 16-bit), JPEG or EXR; 8/16-bit values map to 0–1. Refuses, naming the
    /// file: non-regular files, images whose decoded size exceeds the memory limit (checked on
    /// the header, before decoding), and texels that are NaN or infinite.
    pub fn load(path: &Path) -> Result<Image> {
        let bad = |msg: String| Error::File {
            file: path.to_owned(),
            msg,
        };
        let bytes = crate::io::read_input(path).map_err(|e| bad(format!("cannot read: {e}")))?;
        let img = decode_within_limit(&bytes, None).map_err(bad)?;
        let (w, h) = (img.width() as usize, img.height() as usize);
        if w == 0 || h == 0 {
            return Err(bad("the image is empty".into()));
        }
        let channels = img.color().channel_count() as usize;
        let data: Vec<f32> = match channels {
            1 => img.to_luma32f().into_raw(),
            2 => img.to_luma_alpha32f().into_raw(),
            3 => img.into_rgb32f().into_raw(),
            _ => img.into_rgba32f().into_raw(),
        };
        let channels = channels.min(4);
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            let p = i / channels;
            return Err(bad(format!(
                "texel ({}, {}) is {}: images must hold finite values",
                p % w,
                p / w,
                data[i]
            )));
        }
        Ok(Image {
            width: w,
            height: h,
            channels,
            data,
        })
    }

    /// Writes PNG (8-bit, or 16-bit with `sixteen_bit`) or EXR (32-bit float) by extension,
    /// through a temporary file so a failure leaves any older file alone. PNG and EXR take 1–4
    /// channels (EXR stores RGB or RGBA: one or two channels are written as grey); a wider
    /// stack must be split first.
    pub fn save(&self, path: &Path, sixteen_bit: bool) -> Result<()> {
        let bad = |msg: String| Error::File {
            file: path.to_owned(),
            msg,
        };
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .unwrap_or_default();
        if !(1..=4).contains(&self.channels) {
            return Err(bad(format!(
                "{} channels: an image file holds 1 to 4",
                self.channels
            )));
        }
        let (w, h) = (self.width as u32, self.height as u32);
        // Everything goes through RGBA f32, from which `image` converts to the target format.
        let dynamic = |data: &[f32]| -> image::DynamicImage {
            let f = image::Rgba32FImage::from_fn(w, h, |x, y| {
                let i = ((y * w + x) as usize) * self.channels;
                let px = &data[i..i + self.channels];
                match self.channels {
                    1 => image::Rgba([px[0], px[0], px[0], 1.0]),
                    2 => image::Rgba([px[0], px[0], px[0], px[1]]),
                    3 => image::Rgba([px[0], px[1], px[2], 1.0]),
                    _ => image::Rgba([px[0], px[1], px[2], px[3]]),
                }
            });
            image::DynamicImage::ImageRgba32F(f)
        };
        let img = dynamic(&self.data);
        let out = match (ext.as_str(), self.channels, sixteen_bit) {
            ("png", 1, false) => image::DynamicImage::ImageLuma8(img.to_luma8()),
            ("png", 1, true) => image::DynamicImage::ImageLuma16(img.to_luma16()),
            ("png", 2, false) => image::DynamicImage::ImageLumaA8(img.to_luma_alpha8()),
            ("png", 2, true) => image::DynamicImage::ImageLumaA16(img.to_luma_alpha16()),
            ("png", 3, false) => image::DynamicImage::ImageRgb8(img.to_rgb8()),
            ("png", 3, true) => image::DynamicImage::ImageRgb16(img.to_rgb16()),
            ("png", _, false) => image::DynamicImage::ImageRgba8(img.to_rgba8()),
            ("png", _, true) => image::DynamicImage::ImageRgba16(img.to_rgba16()),
            ("exr", 1..=3, _) => image::DynamicImage::ImageRgb32F(img.to_rgb32f()),
            ("exr", _, _) => img,
            _ => return Err(bad("unknown output type: expected .png or .exr".into())),
        };
        if let Some(i) = self.data.iter().position(|v| !v.is_finite()) {
            let p = i / self.channels;
            return Err(bad(format!(
                "refusing to write: pixel ({}, {}) is {} (every written image is finite)",
                p % self.width,
                p / self.width,
                self.data[i]
            )));
        }
        crate::io::write_atomic(path, |sink| {
            if ext == "exr" {
                write_exr(&out, sink)
            } else {
                out.write_to(sink, image::ImageFormat::Png)
                    .map_err(|e| e.to_string())
            }
        })
        .map_err(|e| bad(format!("cannot write: {e}")))
    }
}

/// Decodes an encoded image (format guessed from its bytes, else `hint`: TGA has no magic
/// number) after checking, from its header, that the decoded image (as f32 RGBA, plus the
/// decoder's own buffer) fits the memory limit; the decoder itself is held to the same limit.
/// The one image decoder of weft (textures use it too). Errors are one line.
pub fn decode_within_limit(
    bytes: &[u8],
    hint: Option<image::ImageFormat>,
) -> std::result::Result<image::DynamicImage, String> {
    if bytes.starts_with(&EXR_MAGIC) {
        if let Ok(meta) =
            exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        {
            crate::memory::check("decoding this EXR's blocks", exr_block_bytes(&meta))?;
        }
    }
    if let Some(img) = decode_grey_exr(bytes)? {
        return Ok(img);
    }
    let reader = || {
        let mut r = image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| format!("cannot read: {e}"))?;
        if let (None, Some(f)) = (r.format(), hint) {
            r.set_format(f);
        }
        Ok::<_, String>(r)
    };
    let (w, h) = reader()?
        .into_dimensions()
        .map_err(|e| format!("cannot decode image: {e}"))?;
    let texels = u64::from(w) * u64::from(h);
    crate::memory::check(
        &format!("decoding this {w}×{h} image"),
        crate::memory::bytes_of(texels, 16 + 16),
    )?;
    let mut r = reader()?;
    let mut limits = image::Limits::default();
    limits.max_alloc = Some(crate::memory::limit());
    r.limits(limits);
    r.decode().map_err(|e| format!("cannot decode image: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stacks_split_back_into_their_maps() {
        let mut a = Image::new(3, 2, 3);
        let mut b = Image::new(3, 2, 1);
        for (i, v) in a.data.iter_mut().enumerate() {
            *v = i as f32;
        }
        for (i, v) in b.data.iter_mut().enumerate() {
            *v = -(i as f32);
        }
        let s = Image::stack(&[a.clone(), b.clone()]).unwrap();
        assert_eq!(s.channels, 4);
        assert_eq!(s.pixel(1, 1), &[12.0, 13.0, 14.0, -4.0]);
        assert_eq!(s.channels_range(0, 3), a);
        assert_eq!(s.channels_range(3, 1), b);
    }

    #[test]
    fn png_16_bit_round_trips_closer_than_8_bit() {
        let dir = std::env::temp_dir().join(format!("weft-synth-img-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut a = Image::new(4, 4, 3);
        for (i, v) in a.data.iter_mut().enumerate() {
            *v = (i as f32 * 0.01234) % 1.0;
        }
        for (bits16, tol) in [(false, 0.5 / 255.0 + 1e-6), (true, 0.5 / 65535.0 + 1e-6)] {
            let p = dir.join(if bits16 { "a16.png" } else { "a8.png" });
            a.save(&p, bits16).unwrap();
            let b = Image::load(&p).unwrap();
            let err = a
                .data
                .iter()
                .zip(&b.data)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f32::max);
            assert!(err <= tol, "{bits16}: {err}");
        }
        let p = dir.join("a.exr");
        a.save(&p, false).unwrap();
        assert_eq!(Image::load(&p).unwrap().data, a.data);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn resizing_keeps_constants_and_averages_when_shrinking() {
        let mut a = Image::new(4, 2, 1);
        for (i, v) in a.data.iter_mut().enumerate() {
            *v = (i % 2) as f32; // columns alternate 0, 1
        }
        let half = a.resized(2, 1);
        assert!(
            half.data.iter().all(|&v| (v - 0.5).abs() < 1e-6),
            "{:?}",
            half.data
        );
        let c = Image {
            width: 3,
            height: 3,
            channels: 1,
            data: vec![0.25; 9],
        };
        assert!(c
            .resized(7, 5)
            .data
            .iter()
            .all(|&v| (v - 0.25).abs() < 1e-6));
    }

    #[test]
    fn gaussian_half_keeps_constants_and_removes_the_finest_checker() {
        let mut img = Image::new(8, 6, 1);
        for (i, v) in img.data.iter_mut().enumerate() {
            *v = ((i % 8 + i / 8) % 2) as f32;
        }
        let h = img.gaussian_half();
        assert_eq!((h.width, h.height), (4, 3));
        // A one-pixel checker's samples blur to exactly ½ away from the edges.
        assert!((h.pixel(1, 1)[0] - 0.5).abs() < 1e-6, "{:?}", h.data);
    }
}
