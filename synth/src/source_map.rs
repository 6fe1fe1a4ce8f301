//! Source maps: for every output pixel, the exemplar pixel it copies.
//!
//! Methods that only copy pixels (quilt, graphcut, pixel) report their result this way
//! ([`crate::Synthesizer::sources`]), and values are read through it afterwards. That is what
//! lets one synthesis serve a whole stack aligned with the exemplar: a BTF is matched on a few
//! of its geometry maps and every map is then gathered through the same sources (Liu et al.
//! 2004, Zhou et al. 2005), and a colour texture is the stack of one. The two baselines that
//! synthesis is measured against, tiling the exemplar and laying its blocks at random, are
//! source maps too.

use crate::{Error, Image, Result};
use rand::{Rng, SeedableRng};

/// The `width` × `height` image whose pixel (x, y) is `ex`'s pixel `sources[y · width + x]`,
/// for any channel count; an error if a source lies outside `ex` or the count is wrong.
pub fn gather(ex: &Image, sources: &[[i32; 2]], width: usize, height: usize) -> Result<Image> {
    if sources.len() != width * height {
        return Err(Error::Param(format!(
            "{} sources for a {width}×{height} output",
            sources.len()
        )));
    }
    let ch = ex.channels;
    let mut out = Image::new(width, height, ch);
    for (o, &[x, y]) in out.data.chunks_exact_mut(ch).zip(sources) {
        if x < 0 || y < 0 || x as usize >= ex.width || y as usize >= ex.height {
            return Err(Error::Param(format!(
                "source ({x}, {y}) lies outside the {}×{} exemplar",
                ex.width, ex.height
            )));
        }
        o.copy_from_slice(ex.pixel(x as usize, y as usize));
    }
    Ok(out)
}

/// The exemplar repeated edge to edge (pixel (x, y) copies (x mod W, y mod H)): the naive
/// tiling whose seams synthesis must beat.
pub fn tiled(ex_width: usize, ex_height: usize, width: usize, height: usize) -> Vec<[i32; 2]> {
    (0..height)
        .flat_map(|y| (0..width).map(move |x| [(x % ex_width) as i32, (y % ex_height) as i32]))
        .collect()
}

/// Blocks of side `block` taken from random places in the exemplar and laid edge to edge
/// without overlap or cut: the random tiling whose coherence synthesis must beat. `block` is
/// clipped to the exemplar.
pub fn random_blocks(
    ex_width: usize,
    ex_height: usize,
    width: usize,
    height: usize,
    block: usize,
    seed: u64,
) -> Vec<[i32; 2]> {
    let (bw, bh) = (block.clamp(1, ex_width), block.clamp(1, ex_height));
    let (nx, ny) = (width.div_ceil(bw), height.div_ceil(bh));
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let origins: Vec<[usize; 2]> = (0..nx * ny)
        .map(|_| {
            [
                rng.gen_range(0..=ex_width - bw),
                rng.gen_range(0..=ex_height - bh),
            ]
        })
        .collect();
    (0..height)
        .flat_map(|y| (0..width).map(move |x| (x, y)))
        .map(|(x, y)| {
            let [ox, oy] = origins[(y / bh) * nx + x / bw];
            [(ox + x % bw) as i32, (oy + y % bh) as i32]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Options, Synthesizer};

    fn ramp(w: usize, h: usize, ch: usize) -> Image {
        let mut ex = Image::new(w, h, ch);
        for (i, v) in ex.data.iter_mut().enumerate() {
            *v = i as f32;
        }
        ex
    }

    #[test]
    fn gather_copies_every_channel_and_refuses_outside_sources() {
        let ex = ramp(3, 2, 2);
        let out = gather(&ex, &[[2, 1], [0, 0]], 2, 1).unwrap();
        assert_eq!(out.data, vec![10.0, 11.0, 0.0, 1.0]);
        assert!(gather(&ex, &[[3, 0]], 1, 1).is_err());
        assert!(gather(&ex, &[[0, -1]], 1, 1).is_err());
        assert!(gather(&ex, &[[0, 0]], 2, 1).is_err());
    }

    #[test]
    fn tiling_repeats_and_random_blocks_stay_inside_and_continuous() {
        assert_eq!(tiled(2, 2, 3, 1), vec![[0, 0], [1, 0], [0, 0]]);
        let s = random_blocks(10, 8, 13, 9, 4, 3);
        assert_eq!(s.len(), 13 * 9);
        for y in 0..9 {
            for x in 0..13 {
                let [sx, sy] = s[y * 13 + x];
                assert!((0..10).contains(&sx) && (0..8).contains(&sy));
                // Inside a block, the neighbour's source is the next exemplar pixel.
                if x % 4 != 3 && x + 1 < 13 {
                    assert_eq!(s[y * 13 + x + 1], [sx + 1, sy]);
                }
            }
        }
        assert_eq!(s, random_blocks(10, 8, 13, 9, 4, 3));
        assert_ne!(s, random_blocks(10, 8, 13, 9, 4, 4));
    }

    /// A copying method's image is its sources gathered, bit for bit, so a stack synthesized
    /// through the sources is what the method would have made of it.
    #[test]
    fn every_copying_method_is_its_sources_gathered() {
        let mut ex = Image::new(24, 24, 3);
        for (i, v) in ex.data.iter_mut().enumerate() {
            *v = ((i * 7919) % 101) as f32 / 101.0;
        }
        let o = Options {
            seed: 5,
            ..Default::default()
        };
        for name in ["quilt", "graphcut", "pixel"] {
            let mut src = crate::params::TextSource::default();
            if name != "graphcut" {
                src.values.push((
                    if name == "quilt" { "patch" } else { "window" }.into(),
                    if name == "quilt" { "8" } else { "5" }.into(),
                ));
            }
            let m =
                crate::registry::build(name, &mut crate::params::Params::new(&mut src)).unwrap();
            let img = m.synthesize(&ex, 20, 18, &o).unwrap();
            let s = m.sources(&ex, 20, 18, &o).unwrap();
            assert_eq!(gather(&ex, &s, 20, 18).unwrap(), img, "{name}");
        }
        let opt = crate::optimize::Optimize::default();
        assert!(opt.sources(&ex, 8, 8, &o).is_err());
    }
}
