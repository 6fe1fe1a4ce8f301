#![deny(missing_docs)]
//! weft-render: an offline CPU ray tracer with a texture-sampling focus.
//!
//! Data flows one way: [`scene`] → [`accel`] → [`integrator`] → [`film`], driven by
//! [`render`] and written by [`io`]. [`texture`] is self-contained.

pub mod accel;
pub mod bsdf;
pub mod btf;
pub mod camera;
pub mod capture;
pub mod chi2;
pub mod color;
pub mod error;
pub mod evaluate;
pub mod export;
pub mod film;
pub mod geometry;
pub mod integrator;
pub mod io;
pub mod light;
pub mod metrics;
pub mod progress;
pub mod regress;
pub mod render;
pub mod sampler;
pub mod sampling;
pub mod scene;
pub mod shape;
pub mod texture;
pub mod tonemap;

pub use error::{Error, Result};
