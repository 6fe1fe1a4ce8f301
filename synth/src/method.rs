//! The trait every exemplar-based synthesis method implements, and the options they share.

use crate::{Image, Result};

/// What every method takes besides its own parameters.
#[derive(Clone, Copy, Default)]
pub struct Options<'a> {
    /// Seed of every random choice; the output is bit-identical for a seed on any thread count.
    pub seed: u64,
    /// Make the output wrap without a seam (its right edge continues into its left, its bottom
    /// into its top).
    pub tileable: bool,
    /// Called with the fraction done, from 0 to 1, as the work proceeds.
    pub progress: Option<&'a (dyn Fn(f32) + Sync)>,
}

impl Options<'_> {
    /// Reports progress `f` (0–1) if anyone listens.
    pub fn report(&self, f: f32) {
        if let Some(p) = self.progress {
            p(f.clamp(0.0, 1.0));
        }
    }
}

/// A texture synthesis method: an output of the requested size resembling the exemplar.
pub trait Synthesizer: Sync {
    /// The method's command-line name.
    fn name(&self) -> &'static str;
    /// Synthesizes a `width` × `height` image with the exemplar's channels.
    fn synthesize(
        &self,
        exemplar: &Image,
        width: usize,
        height: usize,
        o: &Options,
    ) -> Result<Image>;

    /// The exemplar pixel (x, y) that each pixel of a `width` × `height` output copies,
    /// row-major, for methods whose output is made only of exemplar pixels (quilt, graphcut,
    /// pixel). Through it any stack aligned with the exemplar is synthesized at once — a BTF's
    /// full set of geometry maps matched on its first few ([`crate::source_map`]). Methods
    /// that blend pixels refuse.
    fn sources(
        &self,
        exemplar: &Image,
        width: usize,
        height: usize,
        o: &Options,
    ) -> Result<Vec<[i32; 2]>> {
        let _ = (exemplar, width, height, o);
        Err(crate::Error::Param(format!(
            "`{}` blends exemplar pixels, so its output has no source per pixel; use quilt, graphcut or pixel",
            self.name()
        )))
    }
}

/// Copies of the output a method may hold at once (the output, its distances and candidates,
/// pyramid levels): the basis of [`check_memory`]'s estimate.
pub const WORKING_COPIES: u64 = 8;

/// Refuses an output of `width` × `height` × `channels` whose working memory (estimated as
/// [`WORKING_COPIES`] f32 copies plus per-texel bookkeeping) exceeds the memory limit.
pub fn check_memory(width: usize, height: usize, channels: usize) -> Result<()> {
    let texels = (width as u64).saturating_mul(height as u64);
    let per_texel = (channels as u64 * 4 + 16) * WORKING_COPIES;
    crate::memory::check(
        &format!("synthesizing a {width}×{height} texture of {channels} channels"),
        crate::memory::bytes_of(texels, per_texel),
    )
    .map_err(crate::Error::Param)
}
