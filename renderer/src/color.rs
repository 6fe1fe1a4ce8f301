//! Colour: the sRGB transfer functions (texture decoding, PNG encoding) and linear sRGB to
//! CIE XYZ (the variance layer Mitsuba's cross-check reads). A leaf module: it depends on
//! nothing else of weft, so [`crate::texture`] stays self-contained with it.

/// sRGB transfer function, decoded to linear (IEC 61966-2-1).
#[inline]
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// sRGB transfer function, encoding linear to display values.
#[inline]
pub fn linear_to_srgb(c: f32) -> f32 {
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Linear sRGB (Rec. 709 primaries, D65) to CIE XYZ, rows X, Y, Z: Mitsuba 3's coefficients.
pub const SRGB_TO_XYZ: [[f64; 3]; 3] = [
    [0.412453, 0.357580, 0.180423],
    [0.212671, 0.715160, 0.072169],
    [0.019334, 0.119193, 0.950227],
];

/// [`SRGB_TO_XYZ`] applied to `c`.
pub fn srgb_to_xyz(c: glam::Vec3) -> glam::Vec3 {
    let m = |r: [f64; 3]| (r[0] * c.x as f64 + r[1] * c.y as f64 + r[2] * c.z as f64) as f32;
    glam::Vec3::new(m(SRGB_TO_XYZ[0]), m(SRGB_TO_XYZ[1]), m(SRGB_TO_XYZ[2]))
}
