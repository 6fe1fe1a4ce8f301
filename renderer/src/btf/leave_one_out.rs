//! Leave-one-direction-out error of an angular interpolation: each stored view direction in
//! turn is removed from the view dome and its values at every light are predicted from the
//! rest, which says how well the method fills the space between stored directions.

use super::{Btf, Dome, InterpolationKind};

/// ‖predicted − stored‖ / ‖stored‖ over every texel, held-out view, light and colour.
pub fn view_error(b: &Btf, kind: InterpolationKind) -> f64 {
    let views = b.views.vectors();
    let lights = b.lights.vectors();
    let (mut err, mut norm) = (0.0f64, 0.0f64);
    for (held, &v) in views.iter().enumerate() {
        let rest = Dome {
            name: format!("{} without {held}", b.views.name),
            directions: b
                .views
                .directions
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != held)
                .map(|(_, d)| *d)
                .collect(),
        };
        if rest.validate().is_err() {
            continue;
        }
        let interp = kind.build(&rest, &b.lights);
        let cos: Vec<f32> = lights.iter().map(|l| l.z).collect();
        for (l, &ld) in lights.iter().enumerate() {
            let w = interp.weights(v, ld).per_cosine(ld.z, &cos);
            for t in 0..b.texels() {
                let predicted = w
                    .as_slice()
                    .iter()
                    .fold(glam::Vec3::ZERO, |a, &(vv, ll, wt)| {
                        let original = if (vv as usize) < held {
                            vv as usize
                        } else {
                            vv as usize + 1
                        };
                        a + wt * b.value(t, original, ll as usize)
                    });
                let stored = b.value(t, held, l);
                err += (predicted - stored).length_squared() as f64;
                norm += stored.length_squared() as f64;
            }
        }
    }
    (err / norm.max(f64::MIN_POSITIVE)).sqrt()
}

#[cfg(test)]
mod tests {
    use super::super::test_btf::analytic;
    use super::*;

    #[test]
    fn barycentric_beats_idw_beats_nearest_on_a_smooth_btf() {
        let b = analytic(&Dome::coarse(), 2, 2);
        let e: Vec<f64> = InterpolationKind::ALL
            .into_iter()
            .map(|k| view_error(&b, k))
            .collect();
        assert!(e[0] < e[1] && e[1] < e[2], "{e:?}");
    }
}
