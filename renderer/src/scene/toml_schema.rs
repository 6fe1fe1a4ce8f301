//! The serde schema of weft's TOML scene files: one struct per table, every one rejecting
//! unknown keys. Conversion into a [`super::description::Description`] is in `toml.rs`.

use serde::Deserialize;
use std::collections::BTreeMap;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FileT {
    pub(super) film: Option<FilmT>,
    pub(super) camera: Option<CameraT>,
    pub(super) integrator: Option<IntegratorT>,
    #[serde(default)]
    pub(super) textures: BTreeMap<String, Spanned<super::params::RawTable>>,
    #[serde(default)]
    pub(super) materials: BTreeMap<String, Spanned<super::params::RawTable>>,
    #[serde(default)]
    pub(super) shapes: Vec<Spanned<super::params::RawTable>>,
    #[serde(default)]
    pub(super) lights: Vec<Spanned<super::params::RawTable>>,
    /// Only in BTF tile files (`weft btf capture`); see `tile.rs`.
    pub(super) btf: Option<Spanned<super::params::RawTable>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct FilmT {
    pub(super) width: Option<Spanned<i64>>,
    pub(super) height: Option<Spanned<i64>>,
    pub(super) spp: Option<Spanned<i64>>,
    pub(super) pixel_filter: Option<Spanned<String>>,
    pub(super) seed: Option<u64>,
    pub(super) sampler: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CameraT {
    #[serde(rename = "type")]
    pub(super) kind: Option<Spanned<String>>,
    pub(super) eye: Option<[f32; 3]>,
    pub(super) target: Option<[f32; 3]>,
    pub(super) up: Option<[f32; 3]>,
    pub(super) fov: Option<Spanned<f32>>,
    pub(super) fov_axis: Option<Spanned<String>>,
    pub(super) interpolation: Option<Spanned<String>>,
    pub(super) fps: Option<Spanned<f64>>,
    #[serde(default)]
    pub(super) keys: Vec<Spanned<CameraKeyT>>,
}

/// One `[[camera.keys]]` entry; missing values come from `[camera]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CameraKeyT {
    pub(super) time: f64,
    pub(super) eye: Option<[f32; 3]>,
    pub(super) target: Option<[f32; 3]>,
    pub(super) up: Option<[f32; 3]>,
    pub(super) fov: Option<Spanned<f32>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct IntegratorT {
    #[serde(rename = "type")]
    pub(super) kind: Option<Spanned<String>>,
    pub(super) max_depth: Option<Spanned<i64>>,
}
