//! Animated previews: a sequence of linear RGB frames as a looping GIF, tonemapped as weft's
//! PNGs are (clamp to [0, 1], sRGB), for reports that show camera moves (`weft filters`).

use crate::color::linear_to_srgb;
use crate::error::{Error, Result};
use std::path::Path;

/// Time each frame is shown, in milliseconds (10 frames per second: slow enough to see
/// flicker frame by frame).
pub const FRAME_MS: u32 = 100;

/// Writes `frames` (each `width` × `height` linear RGB, 3 floats per pixel) to `path` as a
/// GIF that loops forever, atomically. GIF keeps 256 colours per frame: a preview, not data.
pub fn write_gif(frames: &[Vec<f32>], width: usize, height: usize, path: &Path) -> Result<()> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame, RgbaImage};
    let mut bytes = Vec::new();
    {
        let mut enc = GifEncoder::new_with_speed(&mut bytes, 10);
        enc.set_repeat(Repeat::Infinite)
            .map_err(|e| Error::file(path, format!("cannot encode GIF: {e}")))?;
        for f in frames {
            let rgba: Vec<u8> = f
                .chunks_exact(3)
                .flat_map(|p| {
                    let [r, g, b] = [p[0], p[1], p[2]]
                        .map(|v| (linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8);
                    [r, g, b, 255]
                })
                .collect();
            let img = RgbaImage::from_raw(width as u32, height as u32, rgba)
                .ok_or_else(|| Error::file(path, "frame size does not match width × height"))?;
            let frame = Frame::from_parts(img, 0, 0, Delay::from_numer_denom_ms(FRAME_MS, 1));
            enc.encode_frame(frame)
                .map_err(|e| Error::file(path, format!("cannot encode GIF: {e}")))?;
        }
    }
    crate::io::write_bytes(path, &bytes)
}
