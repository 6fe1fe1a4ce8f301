//! The result of surface synthesis: per sample, where in the exemplar its value comes from.
//! Stored instead of colours, so that any stack of maps — or a BTF's geometry maps, stored once
//! and referenced per texel — is read through it.

use super::exemplar::bilinear;
use crate::Image;
use glam::Vec2;

/// Where every surface sample takes its value from: a point of the exemplar, the rotation of
/// the exemplar's axes against the sample's tangent frame, and the patch it came with.
#[derive(Clone, Debug, PartialEq)]
pub struct Indirection {
    /// Exemplar pixel coordinates (pixel (x, y)'s centre at (x, y)).
    pub src: Vec<Vec2>,
    /// Rotation in radians: a step δ in the tangent frame moves `rotate((δx, −δy) / texel, angle)`
    /// in the exemplar.
    pub angle: Vec<f32>,
    /// Patch index (samples of one patch are continuous with each other).
    pub patch: Vec<u32>,
    /// World units per exemplar pixel.
    pub texel_size: f32,
}

impl Indirection {
    /// The values every sample reads from `ex` (any channel count), sample-major.
    pub fn values(&self, ex: &Image) -> Vec<f32> {
        let ch = ex.channels;
        let mut out = vec![0.0; self.src.len() * ch];
        for (o, &s) in out.chunks_exact_mut(ch).zip(&self.src) {
            bilinear(ex, s, o);
        }
        out
    }
}
