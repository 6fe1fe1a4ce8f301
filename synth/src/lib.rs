#![deny(missing_docs)]
//! weft-synth: texture synthesis from exemplars and procedures, and the metrics that judge it.
//!
//! Images are [`Image`]s: f32, any channel count, so stacks of maps (albedo + normal +
//! roughness) are synthesized jointly and stay aligned. Every exemplar method implements
//! [`Synthesizer`]; every result is bit-identical for a seed whatever the thread count.
//! This crate never depends on the renderer.

pub mod em;
pub mod error;
pub mod graphcut;
pub mod image;
pub mod inverse;
pub mod io;
pub mod masked_ssd;
pub mod maxflow;
pub mod method;
pub mod metrics;
pub mod nearest;
pub mod noise;
pub mod optimize;
pub mod params;
pub mod pixel;
pub mod procedural;
pub mod quilt;
pub mod registry;
pub mod solid;
pub mod tile_blend;
pub mod transfer;
pub mod volume;

pub use error::{Error, Result};
pub use image::Image;
pub use method::{Options, Synthesizer};
