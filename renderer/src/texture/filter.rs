//! The filter trait and the names a scene or `--filter` can ask for.

use super::aniso::Aniso;
use super::area::Area;
use super::bilinear::Bilinear;
use super::ewa::Ewa;
use super::point::Point;
use super::ripmap::Ripmap;
use super::stochastic::Stochastic;
use super::trilinear::Trilinear;
use super::{FilterStats, ImageTexture, UvFootprint};
use glam::Vec4;
use serde::Deserialize;

/// A texture filter: turns a footprint into one filtered RGBA value.
pub trait TextureFilter: Sync {
    /// Filtered linear RGBA of `tex` over footprint `fp`; `u` holds four uniform samples in [0, 1)
    /// (used only by stochastic filters); texels read are recorded in `stats`.
    fn lookup(
        &self,
        tex: &ImageTexture,
        fp: &UvFootprint,
        u: Vec4,
        stats: &mut FilterStats,
    ) -> Vec4;

    /// [`TextureFilter::lookup`] of every footprint in `fps` (with its sample in `u`) into
    /// `out`, bit-identical to one call per footprint, stats included. Filters whose lookups
    /// have independent latency chains override it to run several in SIMD lanes.
    ///
    /// # Panics
    /// If the three slices differ in length.
    fn lookup_batch(
        &self,
        tex: &ImageTexture,
        fps: &[UvFootprint],
        u: &[Vec4],
        out: &mut [Vec4],
        stats: &mut FilterStats,
    ) {
        assert!(fps.len() == u.len() && fps.len() == out.len());
        for ((fp, u), o) in fps.iter().zip(u).zip(out.iter_mut()) {
            *o = self.lookup(tex, fp, *u, stats);
        }
    }
}

/// Every filter name the scene format accepts.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FilterKind {
    /// Nearest texel of level 0.
    Point,
    /// Bilinear interpolation of level 0.
    #[default]
    Bilinear,
    /// Mipmap, isotropic level selection, interpolated between levels (Williams 1983).
    Trilinear,
    /// Ripmap: separate u and v levels, interpolated among the four nearest.
    Ripmap,
    /// Feline-style anisotropic probes along the major axis (McCormack et al. 1999).
    Aniso,
    /// Elliptical weighted average with a Gaussian (Greene & Heckbert 1986; Heckbert 1989).
    Ewa,
    /// One texel per lookup drawn from the EWA weights (Pharr et al. 2024).
    Stochastic,
    /// The exact integral over the box pixel's footprint parallelogram of a level's bilinear
    /// reconstruction: what a box-filtered render converges to.
    Area,
}

impl FilterKind {
    /// The implementation behind this name.
    pub fn filter(self) -> &'static dyn TextureFilter {
        match self {
            FilterKind::Point => &Point,
            FilterKind::Bilinear => &Bilinear,
            FilterKind::Trilinear => &Trilinear,
            FilterKind::Ripmap => &Ripmap,
            FilterKind::Aniso => &Aniso,
            FilterKind::Ewa => &Ewa,
            FilterKind::Stochastic => &Stochastic,
            FilterKind::Area => &Area,
        }
    }

    /// True for the filters that read a mipmap.
    pub fn needs_mipmap(self) -> bool {
        matches!(
            self,
            FilterKind::Trilinear
                | FilterKind::Aniso
                | FilterKind::Ewa
                | FilterKind::Stochastic
                | FilterKind::Area
        )
    }
}

impl FilterKind {
    /// Every filter, in the order the docs list them (and `as usize`; `area` came last).
    pub const ALL: [FilterKind; 8] = [
        FilterKind::Point,
        FilterKind::Bilinear,
        FilterKind::Trilinear,
        FilterKind::Ripmap,
        FilterKind::Aniso,
        FilterKind::Ewa,
        FilterKind::Stochastic,
        FilterKind::Area,
    ];
    /// How many filters there are: the length of per-filter tables.
    pub const COUNT: usize = Self::ALL.len();
    /// Every accepted name, in [`FilterKind::ALL`]'s order.
    pub const NAMES: [&'static str; Self::COUNT] = [
        "point",
        "bilinear",
        "trilinear",
        "ripmap",
        "aniso",
        "ewa",
        "stochastic",
        "area",
    ];

    /// The name the scene format uses for this filter.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }
}

impl std::str::FromStr for FilterKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown filter `{s}`, expected one of {}",
                    Self::NAMES.join(", ")
                )
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn all_names_and_indices_agree() {
        for (i, f) in FilterKind::ALL.into_iter().enumerate() {
            assert_eq!(f as usize, i);
            assert_eq!(f.name().parse::<FilterKind>(), Ok(f));
            let parsed: FilterKind = toml::Value::String(f.name().into()).try_into().unwrap();
            assert_eq!(parsed, f, "serde and FromStr agree on {}", f.name());
        }
    }
}
