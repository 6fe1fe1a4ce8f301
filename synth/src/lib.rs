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
pub mod memory;
pub mod method;
pub mod metrics;
pub mod nearest;
pub mod noise;
pub mod openexr;
pub mod optimize;
pub mod params;
pub mod pixel;
pub mod procedural;
pub mod quilt;
pub mod registry;
pub mod sharpness;
pub mod solid;
mod solid_detail;
pub mod source_map;
pub mod surface;
pub mod tile_blend;
pub mod transfer;
pub mod volume;

pub use error::{Error, Result};
pub use image::Image;
pub use method::{Options, Synthesizer};

/// The random-number policy of both weft crates: every stream is a PCG generator seeded only
/// from the user's seed (and, in the renderer, the pixel and sample), so that outputs are
/// bit-identical for a seed on any thread count; and a stream's exact values are pinned — the
/// renderer's hand-written PCG32 by the PCG paper's reference output, weft-synth's
/// `rand_pcg::Pcg64Mcg` with `rand`'s range and shuffle algorithms by exact crate versions and
/// the values tested here, so that no dependency upgrade silently changes a synthesized
/// texture or a reference made from one.
pub mod rng {
    #[cfg(test)]
    mod tests {
        use rand::seq::SliceRandom;
        use rand::{Rng, SeedableRng};

        #[test]
        fn the_synthesis_stream_is_pinned() {
            // Recorded from rand 0.8.8 / rand_pcg 0.3.1: a change here changes every
            // synthesized output (re-render the synth references if it is deliberate).
            let mut r = rand_pcg::Pcg64Mcg::seed_from_u64(42);
            let words: Vec<u64> = (0..2).map(|_| r.gen::<u64>()).collect();
            let ranged: Vec<usize> = (0..4).map(|_| r.gen_range(0..1000)).collect();
            let mut v: Vec<u32> = (0..8).collect();
            v.shuffle(&mut r);
            let got = format!("{words:?} {ranged:?} {v:?}");
            assert_eq!(got, RECORDED, "the stream changed");
        }

        const RECORDED: &str =
            "[10580897095847554459, 2459073333136617071] [355, 225, 117, 355] [2, 0, 7, 1, 6, 3, 4, 5]";

        #[test]
        fn the_generator_is_pcg64_mcg_xsl_rr() {
            // Checked against the algorithm itself: a 128-bit multiplicative step, then the
            // XSL-RR output function (O'Neill 2014), from an explicit state.
            const M: u128 = 0x2360_ed05_1fc6_5da4_4385_df64_9fcc_f645;
            let state: u128 = 0x0123_4567_89ab_cdef_fedc_ba98_7654_3211;
            let mut r = rand_pcg::Pcg64Mcg::new(state);
            let mut s = state;
            for _ in 0..3 {
                s = s.wrapping_mul(M);
                let xsl = ((s >> 64) as u64) ^ (s as u64);
                assert_eq!(r.gen::<u64>(), xsl.rotate_right((s >> 122) as u32));
            }
        }
    }
}
