//! Aliasing regression tests: every filter on every texture-filter scene stays under a
//! recorded error against the stored ground truth (`reference/filters/`), and the orderings
//! users rely on hold.
//!
//! Renders are seeded, so each figure is exactly reproducible; thresholds sit 10% above the
//! figures measured when the ground truths were made (2026-12-12), so that a real regression
//! fails while an equivalent change of code does not have to re-record them. Cost is texels
//! read per lookup: deterministic, unlike wall time, and what the filters trade for quality.

use std::path::{Path, PathBuf};
use weft_render::evaluate::{load_for_evaluation, render_frame, rgb, Sampling};
use weft_render::sampler::SamplerKind;
const SAMPLER: SamplerKind = SamplerKind::Sobol;
use weft_render::io::read_rgb_exr;
use weft_render::metrics;
use weft_render::texture::FilterKind;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

// RMSE thresholds in `FilterKind::ALL` order (a new filter does not compile without one) (point, bilinear, trilinear, ripmap, aniso,
// ewa, stochastic): 10% above what was measured against the 4096-spp ground truths.
// Measured, grazing:   0.03646 0.03042 0.02530 0.02203 0.02119 0.02122 0.03445
// Measured, zoneplate: 0.07120 0.04435 0.04051 0.04132 0.04029 0.04115 0.06994
// Measured, mirror:    0.06424 0.06259 0.04131 0.04368 0.04494 0.04315 0.06169
const GRAZING: [f64; FilterKind::COUNT] = [0.0402, 0.0335, 0.0279, 0.0243, 0.0234, 0.0234, 0.0379, 0.0234];
const ZONEPLATE: [f64; FilterKind::COUNT] =
    [0.0784, 0.0488, 0.0446, 0.0455, 0.0444, 0.0453, 0.0770, 0.0453];
const MIRROR: [f64; FilterKind::COUNT] = [0.0707, 0.0689, 0.0455, 0.0481, 0.0495, 0.0475, 0.0679, 0.0475];
/// Stochastic filtering's RMSE at 16 spp may be at most this multiple of EWA's (measured 1.62:
/// one texel per lookup leaves the checker's full contrast as per-sample variance).
const STOCHASTIC_MARGIN: f64 = 1.75;

fn all_filters() -> Vec<FilterKind> {
    FilterKind::ALL.to_vec()
}

/// Per filter: RMSE against the ground truth per frame, and texels per lookup (frame 0).
struct Measured {
    rmse: Vec<Vec<f64>>,
    texels: Vec<f64>,
    frames: Vec<Vec<Vec<f32>>>,
    gt: Vec<Vec<f32>>,
}

fn measure(scene: &str, frames: u32) -> Measured {
    let path = PathBuf::from(format!("{ROOT}/scenes/filters/{scene}.toml"));
    let filters = all_filters();
    let (mut s, accel) = load_for_evaluation(&path, &filters).unwrap();
    let base = s.camera_spec;
    let spp = s.film.spp;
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
            let out = render_frame(&mut s, &accel, &base, k, f, Sampling::new(SAMPLER, spp), None);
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

fn idx(f: FilterKind) -> usize {
    f as usize
}

/// Checks every filter's frame-0 RMSE against its threshold (in `FilterKind::NAMES` order).
fn check_thresholds(scene: &str, m: &Measured, thresholds: [f64; FilterKind::COUNT]) {
    for (i, name) in FilterKind::NAMES.iter().enumerate() {
        let e = m.rmse[i][0];
        eprintln!(
            "{scene} {name:<10} rmse {e:.5} (threshold {:.5}) texels/lookup {:.2}",
            thresholds[i], m.texels[i]
        );
        assert!(
            e < thresholds[i],
            "{scene}: {name} RMSE {e:.5} over its threshold {:.5}",
            thresholds[i]
        );
    }
}

/// No filter both reads more texels per lookup and has a larger error than another.
fn check_no_dominated(scene: &str, m: &Measured) {
    for a in 0..FilterKind::COUNT {
        for b in 0..FilterKind::COUNT {
            let (na, nb) = (FilterKind::NAMES[a], FilterKind::NAMES[b]);
            assert!(
                !(m.texels[a] > m.texels[b] + 1e-9 && m.rmse[a][0] > m.rmse[b][0]),
                "{scene}: {na} reads more texels ({:.2} vs {:.2}) and errs more ({:.5} vs {:.5}) than {nb}",
                m.texels[a], m.texels[b], m.rmse[a][0], m.rmse[b][0]
            );
        }
    }
}

#[test]
fn grazing_plane_orders_and_thresholds() {
    use FilterKind::*;
    let m = measure("grazing", 4);
    check_thresholds("grazing", &m, GRAZING);
    let e = |f: FilterKind| m.rmse[idx(f)][0];
    // EWA and the anisotropic probes beat trilinear by a recorded margin (measured ~16%).
    assert!(
        e(Ewa) < 0.92 * e(Trilinear),
        "ewa {} vs trilinear {}",
        e(Ewa),
        e(Trilinear)
    );
    assert!(
        e(Aniso) < 0.92 * e(Trilinear),
        "aniso {} vs trilinear {}",
        e(Aniso),
        e(Trilinear)
    );
    // Trilinear beats bilinear and point.
    assert!(e(Trilinear) < e(Bilinear) && e(Trilinear) < e(Point));
    check_no_dominated("grazing", &m);
    // EWA flickers less than trilinear along the dolly.
    let fl = |f: FilterKind| weft_render::evaluate::flicker(&m.gt, &m.frames[idx(f)]);
    assert!(
        fl(Ewa) < fl(Trilinear),
        "flicker ewa {} vs trilinear {}",
        fl(Ewa),
        fl(Trilinear)
    );
    // Stochastic filtering at 16 spp stays within a recorded margin of EWA at 16 spp.
    assert!(
        e(Stochastic) < STOCHASTIC_MARGIN * e(Ewa),
        "stochastic {} vs ewa {}",
        e(Stochastic),
        e(Ewa)
    );
}

#[test]
fn zone_plate_thresholds() {
    let m = measure("zoneplate", 1);
    check_thresholds("zoneplate", &m, ZONEPLATE);
    let e = |f: FilterKind| m.rmse[idx(f)][0];
    // Every prefiltering filter beats the unfiltered lookups.
    for f in [
        FilterKind::Trilinear,
        FilterKind::Ripmap,
        FilterKind::Aniso,
        FilterKind::Ewa,
    ] {
        assert!(
            e(f) < e(FilterKind::Bilinear) && e(f) < e(FilterKind::Point),
            "{f:?}: {}",
            e(f)
        );
    }
}

#[test]
fn mirror_reflecting_a_fine_floor_thresholds() {
    let m = measure("mirror", 1);
    check_thresholds("mirror", &m, MIRROR);
    let e = |f: FilterKind| m.rmse[idx(f)][0];
    // Only the differentials propagated by the mirror let the reflected floor be prefiltered:
    // without them every filter would degrade to a level-0 lookup and match bilinear.
    for f in [
        FilterKind::Trilinear,
        FilterKind::Ripmap,
        FilterKind::Aniso,
        FilterKind::Ewa,
    ] {
        assert!(
            e(f) < 0.8 * e(FilterKind::Bilinear),
            "{f:?}: {} vs bilinear {}",
            e(f),
            e(FilterKind::Bilinear)
        );
    }
}
