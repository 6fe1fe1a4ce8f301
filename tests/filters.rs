//! Aliasing regression tests: every filter on every texture-filter scene, at pixel centres
//! (the `center` sampler, one lookup per pixel: the filter's own error) and under the default
//! Sobol sampler at the scenes' 16 spp, stays under a threshold against the stored ground truth
//! (`reference/filters/`), and the orderings and goals users rely on hold.
//!
//! Thresholds are the mean RMSE over six seeds (100–105) plus four standard deviations across
//! those seeds plus 1% of the mean — the floor for renders that do not depend on the seed (every
//! filter but `stochastic` at pixel centres) — so that noise alone does not fail a test and a
//! regression of more than 1% does. Measured 2026-12-16 with `weft render --sampler S --spp N
//! --filter F --seed K` against the same ground truths; the figures are in the comments.
//! Cost is texels read per lookup: deterministic, unlike wall time.

use std::path::{Path, PathBuf};
use weft_render::evaluate::{load_for_evaluation, render_frame, rgb, Motion, Sampling};
use weft_render::io::read_rgb_exr;
use weft_render::metrics;
use weft_render::sampler::SamplerKind;
use weft_render::texture::FilterKind;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

// In `FilterKind::ALL` order: point, bilinear, trilinear, ripmap, aniso, ewa, stochastic, area;
// each comment gives the mean over seeds 100-105 and (σ).
// grazing, center1: 0.12002(0.00000) 0.10926(0.00000) 0.05405(0.00000) 0.03032(0.00000) 0.02431(0.00000) 0.01910(0.00000) 0.13766(0.00104) 0.01214(0.00000)
const GRAZING_CENTER: [f64; FilterKind::COUNT] = [
    0.12122, 0.11035, 0.05459, 0.03063, 0.02455, 0.01929, 0.14320, 0.01226,
];
// grazing, sobol16: 0.02435(0.00015) 0.01630(0.00021) 0.01846(0.00002) 0.01032(0.00003) 0.00782(0.00001) 0.00673(0.00002) 0.02829(0.00021) 0.00618(0.00003)
const GRAZING_SOBOL16: [f64; FilterKind::COUNT] = [
    0.02518, 0.01731, 0.01874, 0.01054, 0.00795, 0.00686, 0.02943, 0.00637,
];
// zoneplate, center1: 0.23572(0.00000) 0.12928(0.00000) 0.09403(0.00000) 0.06499(0.00000) 0.04538(0.00000) 0.02116(0.00000) 0.28645(0.00053) 0.01167(0.00000)
const ZONEPLATE_CENTER: [f64; FilterKind::COUNT] = [
    0.23808, 0.13058, 0.09497, 0.06564, 0.04583, 0.02138, 0.29141, 0.01178,
];
// zoneplate, sobol16: 0.04180(0.00025) 0.01323(0.00005) 0.00926(0.00005) 0.00980(0.00004) 0.00966(0.00004) 0.01035(0.00004) 0.06527(0.00029) 0.00963(0.00004)
const ZONEPLATE_SOBOL16: [f64; FilterKind::COUNT] = [
    0.04323, 0.01358, 0.00955, 0.01006, 0.00993, 0.01059, 0.06709, 0.00989,
];
// mirror, center1: 0.23063(0.00000) 0.22167(0.00000) 0.07685(0.00000) 0.05504(0.00000) 0.03605(0.00000) 0.02914(0.00000) 0.23268(0.00035) 0.02655(0.00000)
const MIRROR_CENTER: [f64; FilterKind::COUNT] = [
    0.23294, 0.22388, 0.07762, 0.05559, 0.03641, 0.02943, 0.23640, 0.02682,
];
// mirror, sobol16: 0.03606(0.00018) 0.03341(0.00020) 0.02209(0.00006) 0.01691(0.00006) 0.01479(0.00005) 0.01517(0.00005) 0.04963(0.00030) 0.01527(0.00004)
const MIRROR_SOBOL16: [f64; FilterKind::COUNT] = [
    0.03714, 0.03452, 0.02254, 0.01733, 0.01513, 0.01551, 0.05134, 0.01559,
];
/// Stochastic filtering's RMSE at 16 spp may be at most this multiple of EWA's (measured 4.2
/// on the grazing plane with Sobol samples: one texel per lookup leaves the checker's contrast
/// as per-sample variance that the other filters average away).
const STOCHASTIC_MARGIN: f64 = 4.5;

/// Per filter: RMSE against the ground truth per frame, and texels per lookup (frame 0).
struct Measured {
    rmse: Vec<Vec<f64>>,
    texels: Vec<f64>,
    frames: Vec<Vec<Vec<f32>>>,
    gt: Vec<Vec<f32>>,
}

fn measure(scene: &str, sampler: SamplerKind, spp: Option<u32>, frames: u32) -> Measured {
    let path = PathBuf::from(format!("{ROOT}/scenes/filters/{scene}.toml"));
    let filters = FilterKind::ALL.to_vec();
    let (mut s, accel) = load_for_evaluation(&path, &filters).unwrap();
    let cameras = Motion::Dolly.cameras(&s, frames).unwrap();
    let sampling = Sampling::new(sampler, spp.unwrap_or(s.film.spp));
    let gt: Vec<Vec<f32>> = (0..frames)
        .map(|k| {
            let f = Path::new(ROOT).join(format!("reference/filters/{scene}_f{k}.exr"));
            let (w, h, px) = read_rgb_exr(&f).unwrap();
            assert_eq!(
                (w as u32, h as u32),
                (s.film.width, s.film.height),
                "{f:?} has another size"
            );
            px
        })
        .collect();
    let mut m = Measured {
        rmse: vec![],
        texels: vec![],
        frames: vec![],
        gt: gt.clone(),
    };
    for &f in &filters {
        let mut errs = vec![];
        let mut imgs = vec![];
        for k in 0..frames {
            let out = render_frame(&mut s, &accel, &cameras[k as usize], f, sampling, None);
            if k == 0 {
                m.texels
                    .push(out.stats.filters[f as usize].texels_per_lookup());
            }
            let img = rgb(&out);
            errs.push(metrics::rmse(&gt[k as usize], &img));
            imgs.push(img);
        }
        m.rmse.push(errs);
        m.frames.push(imgs);
    }
    m
}

fn e(m: &Measured, f: FilterKind) -> f64 {
    m.rmse[f as usize][0]
}

fn psnr(rmse: f64) -> f64 {
    -20.0 * rmse.log10()
}

/// Checks every filter's frame-0 RMSE against its threshold.
fn check_thresholds(what: &str, m: &Measured, thresholds: [f64; FilterKind::COUNT]) {
    for (i, name) in FilterKind::NAMES.iter().enumerate() {
        let e = m.rmse[i][0];
        eprintln!(
            "{what} {name:<10} rmse {e:.5} (threshold {:.5}) psnr {:.2} texels/lookup {:.2}",
            thresholds[i],
            psnr(e),
            m.texels[i]
        );
        assert!(
            e < thresholds[i],
            "{what}: {name} RMSE {e:.5} over its threshold {:.5}",
            thresholds[i]
        );
    }
}

/// At pixel centres: `area` ≥ `ewa` ≥ `aniso` > `trilinear` (errors in the other order).
fn check_centre_ordering(what: &str, m: &Measured) {
    use FilterKind::*;
    assert!(
        e(m, Area) <= e(m, Ewa) && e(m, Ewa) <= e(m, Aniso) && e(m, Aniso) < e(m, Trilinear),
        "{what}: area {} ewa {} aniso {} trilinear {}",
        e(m, Area),
        e(m, Ewa),
        e(m, Aniso),
        e(m, Trilinear)
    );
}

#[test]
fn grazing_plane_at_pixel_centres() {
    use FilterKind::*;
    let m = measure("grazing", SamplerKind::Center, None, 1);
    check_thresholds("grazing center", &m, GRAZING_CENTER);
    check_centre_ordering("grazing center", &m);
    // The pixel-area filter reaches 36 dB with one lookup per pixel and at most 100 texels.
    assert!(
        psnr(e(&m, Area)) >= 36.0,
        "area {:.2} dB",
        psnr(e(&m, Area))
    );
    assert!(
        m.texels[Area as usize] <= 100.0,
        "{}",
        m.texels[Area as usize]
    );
}

#[test]
fn grazing_plane_under_sobol_samples() {
    use FilterKind::*;
    let m = measure("grazing", SamplerKind::Sobol, None, 4);
    check_thresholds("grazing sobol16", &m, GRAZING_SOBOL16);
    for f in [Ewa, Area] {
        assert!(psnr(e(&m, f)) >= 36.0, "{f:?}: {:.2} dB", psnr(e(&m, f)));
    }
    // EWA and the anisotropic probes beat trilinear, and trilinear beats point.
    assert!(e(&m, Ewa) < 0.92 * e(&m, Trilinear) && e(&m, Aniso) < 0.92 * e(&m, Trilinear));
    assert!(e(&m, Trilinear) < e(&m, Point));
    // EWA flickers less than trilinear along the dolly.
    let fl = |f: FilterKind| weft_render::evaluate::flicker(&m.gt, &m.frames[f as usize]);
    assert!(fl(Ewa) < fl(Trilinear), "{} vs {}", fl(Ewa), fl(Trilinear));
    assert!(e(&m, Stochastic) < STOCHASTIC_MARGIN * e(&m, Ewa));
    // More samples never make a filter worse: 16 spp at most 4 spp's error.
    let four = measure("grazing", SamplerKind::Sobol, Some(4), 1);
    for f in FilterKind::ALL {
        assert!(
            e(&m, f) <= e(&four, f),
            "{f:?}: {} at 16 spp, {} at 4",
            e(&m, f),
            e(&four, f)
        );
    }
    // Stratified samples reach the same goal.
    let st = measure("grazing", SamplerKind::Stratified, None, 1);
    for f in [Ewa, Area] {
        assert!(
            psnr(e(&st, f)) >= 36.0,
            "stratified {f:?}: {:.2} dB",
            psnr(e(&st, f))
        );
    }
}

#[test]
fn zone_plate_thresholds() {
    let c = measure("zoneplate", SamplerKind::Center, None, 1);
    check_thresholds("zoneplate center", &c, ZONEPLATE_CENTER);
    check_centre_ordering("zoneplate center", &c);
    let m = measure("zoneplate", SamplerKind::Sobol, None, 1);
    check_thresholds("zoneplate sobol16", &m, ZONEPLATE_SOBOL16);
    // At pixel centres every prefiltering filter beats the unfiltered lookups.
    use FilterKind::*;
    for f in [Trilinear, Ripmap, Aniso, Ewa, Area] {
        assert!(
            e(&c, f) < e(&c, Bilinear) && e(&c, f) < e(&c, Point),
            "{f:?}"
        );
    }
}

#[test]
fn mirror_reflecting_a_fine_floor_thresholds() {
    use FilterKind::*;
    let c = measure("mirror", SamplerKind::Center, None, 1);
    check_thresholds("mirror center", &c, MIRROR_CENTER);
    check_centre_ordering("mirror center", &c);
    // Only the differentials propagated by the mirror let the reflected floor be prefiltered:
    // without them every filter would degrade to a level-0 lookup and match bilinear.
    for f in [Trilinear, Ripmap, Aniso, Ewa, Area] {
        assert!(e(&c, f) < 0.8 * e(&c, Bilinear), "{f:?}: {}", e(&c, f));
    }
    let m = measure("mirror", SamplerKind::Sobol, None, 1);
    check_thresholds("mirror sobol16", &m, MIRROR_SOBOL16);
}
