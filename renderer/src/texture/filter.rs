//! The filter trait and the names a scene or `--filter` can ask for.

use super::{bilinear::Bilinear, point::Point, Image, UvFootprint, Wrap};
use glam::Vec4;
use serde::Deserialize;

/// A texture filter: turns a footprint into one filtered RGBA value.
pub trait TextureFilter: Sync {
    /// Filtered linear RGBA of `image` over footprint `fp`.
    fn lookup(&self, image: &Image, wrap: Wrap, fp: &UvFootprint) -> Vec4;
}

/// Every filter name the scene format accepts.
///
/// Until the texture-sampling work lands, the prefiltering kinds (`trilinear` … `stochastic`)
/// fall back to bilinear lookups on level 0; `--stats` and the docs say so.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterKind {
    /// Nearest texel of level 0.
    Point,
    /// Bilinear interpolation of level 0.
    #[default]
    Bilinear,
    /// Mipmap, isotropic level selection (falls back to bilinear for now).
    Trilinear,
    /// Ripmap, axis-aligned anisotropy (falls back to bilinear for now).
    Ripmap,
    /// Feline-style anisotropic probes (falls back to bilinear for now).
    Aniso,
    /// Elliptical weighted average (falls back to bilinear for now).
    Ewa,
    /// Stochastic texture filtering (falls back to bilinear for now).
    Stochastic,
}

impl FilterKind {
    /// The implementation behind this name.
    pub fn filter(self) -> &'static dyn TextureFilter {
        match self {
            FilterKind::Point => &Point,
            _ => &Bilinear,
        }
    }
}

impl FilterKind {
    /// Every accepted name, in the order of increasing quality the docs list them.
    pub const NAMES: [&'static str; 7] = [
        "point",
        "bilinear",
        "trilinear",
        "ripmap",
        "aniso",
        "ewa",
        "stochastic",
    ];

    /// The name the scene format uses for this filter.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

impl std::str::FromStr for FilterKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        use FilterKind::*;
        Ok(match s {
            "point" => Point,
            "bilinear" => Bilinear,
            "trilinear" => Trilinear,
            "ripmap" => Ripmap,
            "aniso" => Aniso,
            "ewa" => Ewa,
            "stochastic" => Stochastic,
            _ => {
                return Err(format!(
                    "unknown filter `{s}`, expected one of {}",
                    Self::NAMES.join(", ")
                ))
            }
        })
    }
}
