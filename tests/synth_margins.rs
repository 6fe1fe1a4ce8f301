//! Every exemplar method of weft-synth against random non-overlapping patch tiling, on every
//! exemplar in scenes/textures: lower 99th-percentile coherence (no broken structure) and lower
//! seam energy (no visible block edges), each by a recorded margin (one recorded exception:
//! tile-and-blend on the regular bricks, see `margins`) — and the exemplar's sharpness kept:
//! the finest detail band's energy, over the whole result and over its least detailed tenth
//! (`metrics::sharpness`, `metrics::local_sharpness`), each at least a recorded fraction of the
//! exemplar's. The table of measured values prints with
//! `cargo test --release --test synth_margins -- --nocapture`.

mod common;

use common::random_tiling;
use std::path::Path;
use weft_synth::graphcut::Graphcut;
use weft_synth::optimize::Optimize;
use weft_synth::pixel::Pixel;
use weft_synth::procedural::{Kind, Procedural};
use weft_synth::quilt::Quilt;
use weft_synth::tile_blend::TileBlend;
use weft_synth::transfer::Transfer;
use weft_synth::{metrics, Image, Options, Synthesizer};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const SIZE: usize = 192;

/// Every method keeps at least this fraction of the exemplar's finest-band detail energy
/// (worst measured: 0.72, transfer and pixel on grass).
const SHARPNESS_MIN: f64 = 0.65;
/// And its least detailed tenth of 16² tiles at least this fraction of the exemplar's (worst
/// measured: 0.54, optimize on brick; next 0.75, transfer on grass). Before optimize's final
/// copy passes its brick result was 0.37 at seed 0 (0.62 with them): the blotches this catches.
const LOCAL_SHARPNESS_MIN: f64 = 0.5;

/// Recorded margins: a method's p99 coherence and seam energy are at most these fractions of
/// random tiling's with blocks of the method's patch size. The worst measured ratios (seed 11)
/// are in the comments.
fn margins(method: &str, exemplar: &str) -> (f64, f64) {
    match (method, exemplar) {
        // Worst: coherence 0.78 (grass), seam 0.40 (grass).
        ("quilt", _) => (0.85, 0.6),
        // Worst: coherence 0.84 (grass), seam 0.40 (bricks_color).
        ("graphcut", _) => (0.9, 0.6),
        // The one exception, by the method's design: tile-and-blend is for stochastic
        // textures, and on the regular running bond its blends ghost bricks that random
        // tiling keeps whole (measured 1.01 at sharpness 3, 1.06 at the paper's 1). It is held
        // to no worse than random there, and still has a fraction of random tiling's seams.
        ("tile-blend", "bricks_color") => (1.05, 0.6),
        // Worst elsewhere: coherence 0.94 (brick), seam 0.41 (grass).
        ("tile-blend", _) => (0.97, 0.6),
        // Worst: coherence 0.86 (bricks_color), seam 0.44 (grass).
        ("transfer", _) => (0.9, 0.6),
        // Worst: coherence 0.71 (grass), seam 0.47 (grass).
        ("optimize", _) => (0.8, 0.6),
        // Worst: coherence 0.94 (grass), seam 0.51 (grass).
        ("pixel", _) => (0.97, 0.6),
        (m, _) => panic!("no margin for {m}"),
    }
}

/// The top-left `side`² of `img` (the whole of a smaller one): the 512² photographs are
/// cropped to keep the test's run time down.
fn crop(img: &Image, side: usize) -> Image {
    let (w, h) = (img.width.min(side), img.height.min(side));
    let mut out = Image::new(w, h, img.channels);
    for y in 0..h {
        for x in 0..w {
            out.pixel_mut(x, y).copy_from_slice(img.pixel(x, y));
        }
    }
    out
}

#[test]
fn every_method_beats_random_tiling_on_every_exemplar() {
    let names = ["bricks_color", "pebbles_color", "brick", "grass", "gravel"];
    let mut rows = Vec::new();
    let mut failures = Vec::new();
    for name in names {
        let path = Path::new(ROOT).join(format!("scenes/textures/{name}.png"));
        let ex = crop(&Image::load(&path).unwrap(), 256);
        // Blocks of a fifth of the exemplar: 32 on the 160² exemplars, 48 on the 256² crops.
        let b = if ex.width <= 160 { 32 } else { 48 };
        let (baseline, bsrc) = random_tiling(&ex, SIZE, SIZE, b, 7);
        let mr = metrics::evaluate(&ex, &baseline, Some(b));
        let (rc, rs) = (mr.coherence.p99, mr.seam_energy.unwrap());
        let rs_sources = metrics::seam_energy_of_sources(&ex, &baseline, &bsrc);
        let o = Options {
            seed: 11,
            ..Default::default()
        };
        let target = Procedural::new(Kind::Fbm, 5).image(SIZE, SIZE).unwrap();
        for method in [
            "quilt",
            "graphcut",
            "tile-blend",
            "transfer",
            "optimize",
            "pixel",
        ] {
            let (img, seam) = match method {
                "quilt" => {
                    let q = Quilt {
                        patch: b,
                        ..Default::default()
                    };
                    let img = q.synthesize(&ex, SIZE, SIZE, &o).unwrap();
                    let step = b - b / 6;
                    let m = metrics::evaluate(&ex, &img, Some(step));
                    (m, None)
                }
                "graphcut" => {
                    let g = Graphcut {
                        patch: Some(b),
                        ..Default::default()
                    };
                    let (img, src) = g.synthesize_with_sources(&ex, SIZE, SIZE, &o).unwrap();
                    let seam = metrics::seam_energy_of_sources(&ex, &img, &src);
                    (metrics::evaluate(&ex, &img, None), Some(seam))
                }
                "optimize" => {
                    let img = Optimize::default().synthesize(&ex, SIZE, SIZE, &o).unwrap();
                    (metrics::evaluate(&ex, &img, Some(b)), None)
                }
                "pixel" => {
                    // Its seams are where Ashikhmin's coherent runs meet: from its sources.
                    let (img, src) = Pixel::default()
                        .synthesize_with_sources(&ex, SIZE, SIZE, &o)
                        .unwrap();
                    let seam = metrics::seam_energy_of_sources(&ex, &img, &src);
                    (metrics::evaluate(&ex, &img, None), Some(seam))
                }
                "tile-blend" => {
                    let t = TileBlend {
                        tile: Some(b),
                        ..Default::default()
                    };
                    let img = t.synthesize(&ex, SIZE, SIZE, &o).unwrap();
                    (metrics::evaluate(&ex, &img, Some(b)), None)
                }
                _ => {
                    let mut t = Transfer::new(target.clone());
                    t.patch = b;
                    t.iterations = 2;
                    let img = t.synthesize(&ex, SIZE, SIZE, &o).unwrap();
                    // The last pass's blocks: two thirds of the first's, stepping by
                    // block − block / 6.
                    let last = (b as f64 * 2.0 / 3.0).round() as usize;
                    (metrics::evaluate(&ex, &img, Some(last - last / 6)), None)
                }
            };
            let (c, s) = (img.coherence.p99, seam.or(img.seam_energy).unwrap());
            // Graphcut's and pixel's seams are measured from their sources, and so are the
            // baseline's then.
            let rs = if seam.is_some() { rs_sources } else { rs };
            let (mc, ms) = margins(method, name);
            let (sh, lsh) = (img.sharpness[0], img.local_sharpness);
            rows.push(format!(
                "{name:14} {method:10} p99 {c:.4} vs {rc:.4} ({:.2})  seam {s:.3} vs {rs:.3} ({:.2})  sharpness {sh:.3} local {lsh:.3}",
                c / rc,
                s / rs
            ));
            if c > mc * rc || s > ms * rs || sh < SHARPNESS_MIN || lsh < LOCAL_SHARPNESS_MIN {
                failures.push(rows.last().unwrap().clone());
            }
        }
    }
    println!("{}", rows.join("\n"));
    assert!(
        failures.is_empty(),
        "over the margins:\n{}",
        failures.join("\n")
    );
}
