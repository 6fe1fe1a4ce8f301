//! Detail restoration for solid synthesis ([`crate::solid`]): how much of the exemplars'
//! finest-band detail a solid's slices should have, and the blend of the EM mean towards the
//! best proposals that gives it to them.

use crate::volume::Volume;
use crate::Image;
use rayon::prelude::*;

/// The finest-band detail energy a level's slices should have: the mean over the three axes
/// of their exemplars' (`exemplars` holds one for all axes or three).
pub(crate) fn detail_target(exemplars: &[Image]) -> f64 {
    let per: Vec<f64> = exemplars
        .iter()
        .map(|e| crate::sharpness::band_energies(e)[0])
        .collect();
    (0..3)
        .map(|a| per[if per.len() == 3 { a } else { 0 }])
        .sum::<f64>()
        / 3.0
}

/// `soft` moved towards `best` (soft + α (best − soft), α ∈ [0, 1] the least that reaches it)
/// until its slices' finest-band detail energy (along all three axes) is `target`, the
/// exemplars'. Heeger and Bergen (1995) match each pyramid band's histogram; this matches the
/// finest band's energy, with the detail taken from the best-matching proposals — genuine
/// exemplar detail — rather than by amplifying what the averaging left. A solid already as
/// detailed as its exemplar is left as it is. Applied in every EM iteration, it keeps the
/// queries detailed, so they keep finding detailed matches: at 64³, seed 2, the 512² gravel's
/// finest-band sharpness goes from 0.43–0.47 (final pass only; 0.09–0.10 plain EM) to
/// 1.07–1.09 at p99 coherence 0.093, a 256² crop of it from 0.58–0.60 to 1.07–1.09 at p99
/// 0.10 (2D `optimize` at 64² on the crop: 0.099, sharpness 1.05), the pebbles 0.98–1.01.
/// Without the unsharp queries the crop reaches only 0.80–0.82.
pub(crate) fn restore_detail(mut soft: Volume, best: &Volume, target: f64) -> Volume {
    // The band is linear in the volume: band(soft + α d) = a + α b, so the energy is the
    // quadratic A + 2αB + α²C, summed over every slice of every axis.
    let mut diff = best.clone();
    for (d, s) in diff.data.iter_mut().zip(&soft.data) {
        *d -= s;
    }
    let lens = [soft.width, soft.height, soft.depth];
    let terms: Vec<[f64; 4]> = (0..3)
        .into_par_iter()
        .flat_map_iter(|axis| (0..lens[axis]).map(move |k| (axis, k)))
        .map(|(axis, k)| {
            let a = &crate::sharpness::band_maps(&soft.slice(axis, k))[0];
            let b = &crate::sharpness::band_maps(&diff.slice(axis, k))[0];
            let mut t = [0.0, 0.0, 0.0, a.len() as f64];
            for (x, y) in a.iter().zip(b) {
                t[0] += x * x;
                t[1] += x * y;
                t[2] += y * y;
            }
            t
        })
        .collect();
    let sum = |i: usize| terms.iter().map(|t| t[i]).sum::<f64>();
    let (a, b, c, count) = (sum(0), sum(1), sum(2), sum(3));
    let goal = target * count;
    let alpha = if a >= goal || c <= 0.0 {
        0.0
    } else {
        // The root of C α² + 2B α + (A − goal) = 0 above zero (A < goal, C > 0: one root).
        ((-b + (b * b - c * (a - goal)).sqrt()) / c).min(1.0)
    };
    if alpha > 0.0 {
        for (s, d) in soft.data.iter_mut().zip(&diff.data) {
            *s += alpha as f32 * d;
        }
    }
    soft
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slice_energy(v: &Volume) -> f64 {
        let lens = [v.width, v.height, v.depth];
        let e: Vec<f64> = (0..3)
            .flat_map(|a| (0..lens[a]).map(move |k| (a, k)))
            .map(|(a, k)| crate::sharpness::band_energies(&v.slice(a, k))[0])
            .collect();
        e.iter().sum::<f64>() / e.len() as f64
    }

    #[test]
    fn restoring_detail_reaches_the_target_and_no_further() {
        // `soft` flat, `best` it plus a voxel checker: the blend is linear in α, so its band
        // energy is quadratic and the target is met exactly.
        let mut soft = Volume::new(16, 16, 16, 1);
        let mut best = soft.clone();
        for z in 0..16 {
            for y in 0..16 {
                for x in 0..16 {
                    let i = soft.index(x, y, z);
                    soft.data[i] = 0.5;
                    best.data[i] = soft.data[i] + if (x + y + z) % 2 == 0 { 0.1 } else { -0.1 };
                }
            }
        }
        let full = slice_energy(&best);
        assert_eq!(slice_energy(&soft), 0.0);
        let out = restore_detail(soft.clone(), &best, full / 4.0);
        let e = slice_energy(&out);
        assert!(
            (e / (full / 4.0) - 1.0).abs() < 1e-3,
            "{e} vs {}",
            full / 4.0
        );
        // Detail energy scales as α²: a quarter of the energy is half-way to `best`.
        let d = out.data[out.index(3, 5, 7)] - soft.data[soft.index(3, 5, 7)];
        assert!((d.abs() - 0.05).abs() < 1e-3, "{d}");
        // Already detailed enough: unchanged. Asking for more than `best` has: `best`.
        assert_eq!(restore_detail(best.clone(), &soft, full / 2.0), best);
        assert_eq!(restore_detail(soft, &best, 4.0 * full), best);
    }
}
