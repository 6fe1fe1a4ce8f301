//! Image comparison metrics: RMSE and PSNR on linear values, SSIM and FLIP on tonemapped
//! (clamped, sRGB-encoded) ones. Images are RGB, 3 interleaved floats per pixel.

pub mod flip;
pub mod rmse;
pub mod ssim;
pub mod welch;

pub use flip::{flip, FlipScore};
pub use rmse::{psnr, rmse};
pub use ssim::ssim;

use crate::color::linear_to_srgb;

/// Display encoding used before SSIM and FLIP: clamp to [0, 1], then the sRGB curve.
#[inline]
pub fn tonemap(v: f32) -> f32 {
    linear_to_srgb(v.clamp(0.0, 1.0))
}

/// Rec. 709 luminance of an RGB triple.
#[inline]
pub fn luminance(r: f32, g: f32, b: f32) -> f32 {
    0.2126 * r + 0.7152 * g + 0.0722 * b
}
