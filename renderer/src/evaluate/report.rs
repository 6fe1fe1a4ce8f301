//! The evaluator's files: `report.json` and the FLIP error maps. `report.html`, with its
//! plots, is drawn by the command line (`weft filters`) from the same [`Report`].

use super::Report;
use crate::error::{Error, Result};
use std::path::Path;

/// Writes the report as pretty JSON.
pub fn write_json(r: &Report, path: &Path) -> Result<()> {
    let s = serde_json::to_string_pretty(r).map_err(|e| Error::file(path, e.to_string()))?;
    crate::io::write_bytes(path, s.as_bytes())
}

/// Writes a per-pixel error map (0–1) as a PNG in FLIP's magma colour map.
pub fn write_error_map(map: &[f32], w: usize, h: usize, path: &Path) -> Result<()> {
    let img = nv_flip::FlipImageFloat::with_data(w as u32, h as u32, map);
    let rgb = img.apply_color_lut(&nv_flip::magma_lut()).to_vec();
    crate::io::write_png_rgb8(path, w, h, &rgb)
}
