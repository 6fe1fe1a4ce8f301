//! Camera paths: keyframes in time (eye, target, up, field of view), interpolated linearly or
//! by a Catmull–Rom spline, and sampled at frames `n / fps`. `weft render --frame/--frames`
//! renders them; `weft filters` measures flicker along them.
//!
//! The Catmull–Rom spline is the cubic Hermite spline through the keys whose tangent at key i
//! is (p[i+1] − p[i−1]) / (t[i+1] − t[i−1]) (one-sided at the two ends), so unevenly spaced
//! keys keep their speed (Catmull & Rom 1974, in its non-uniform form). Up vectors are
//! interpolated like points and normalised; fields of view likewise, then clamped into
//! (0, 180).

use super::description::CameraSpec;
use crate::camera::FovAxis;
use glam::Vec3;
use std::ops::RangeInclusive;

/// Most frames a path may span (a bound on loops over its frames, and on typos in `time`).
pub const MAX_FRAMES: i64 = 1_000_000;

/// How positions between keys are found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    /// Straight lines between keys, at constant speed per segment.
    Linear,
    /// A C¹ cubic spline through every key (see the module's documentation).
    CatmullRom,
}

impl std::str::FromStr for Interpolation {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "linear" => Ok(Self::Linear),
            "catmull-rom" => Ok(Self::CatmullRom),
            _ => Err(format!(
                "unknown interpolation `{s}`, expected linear or catmull-rom"
            )),
        }
    }
}

/// One keyframe: where the camera is at `time` seconds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraKey {
    /// Time in seconds.
    pub time: f64,
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up vector.
    pub up: Vec3,
    /// Field of view in degrees.
    pub fov: f32,
}

/// A keyframed camera path; frame `n` is the camera at time `n / fps`.
#[derive(Clone, Debug, PartialEq)]
pub struct CameraPath {
    keys: Vec<CameraKey>,
    interpolation: Interpolation,
    fps: f64,
    fov_axis: FovAxis,
}

impl CameraPath {
    /// A path through `keys` (at least one, times strictly increasing and finite), sampled at
    /// `fps` frames per second; the error says what is wrong.
    pub fn new(
        keys: Vec<CameraKey>,
        interpolation: Interpolation,
        fps: f64,
        fov_axis: FovAxis,
    ) -> Result<Self, String> {
        if keys.is_empty() {
            return Err("a camera path needs at least one key".into());
        }
        if !(fps.is_finite() && fps > 0.0) {
            return Err(format!("fps must be a positive number, got {fps}"));
        }
        for (i, k) in keys.iter().enumerate() {
            if !k.time.is_finite() {
                return Err(format!("key #{}: time must be finite", i + 1));
            }
            if !(k.eye.is_finite() && k.target.is_finite() && k.up.is_finite()) {
                return Err(format!("key #{}: eye, target and up must be finite", i + 1));
            }
            if !(k.fov > 0.0 && k.fov < 180.0) {
                return Err(format!(
                    "key #{}: fov must be in (0, 180) degrees, got {}",
                    i + 1,
                    k.fov
                ));
            }
            if i > 0 && k.time <= keys[i - 1].time {
                return Err(format!(
                    "key #{}: times must increase (time {} follows {})",
                    i + 1,
                    k.time,
                    keys[i - 1].time
                ));
            }
        }
        let path = CameraPath {
            keys,
            interpolation,
            fps,
            fov_axis,
        };
        let (a, b) = path.frame_bounds();
        if a > b {
            return Err(format!(
                "the keys span no frame at {fps} fps (times {} to {})",
                path.keys[0].time,
                path.keys.last().unwrap().time
            ));
        }
        if b - a >= MAX_FRAMES {
            return Err(format!(
                "the keys span {} frames at {fps} fps; at most {MAX_FRAMES}",
                b - a + 1
            ));
        }
        Ok(path)
    }

    /// The keys, in time order.
    pub fn keys(&self) -> &[CameraKey] {
        &self.keys
    }

    /// Frames per second.
    pub fn fps(&self) -> f64 {
        self.fps
    }

    /// The interpolation between keys.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// Replaces eye, target, up or fov on every key (`weft render --eye …` on a path).
    pub fn override_all(
        &mut self,
        eye: Option<Vec3>,
        target: Option<Vec3>,
        up: Option<Vec3>,
        fov: Option<f32>,
    ) {
        for k in &mut self.keys {
            k.eye = eye.unwrap_or(k.eye);
            k.target = target.unwrap_or(k.target);
            k.up = up.unwrap_or(k.up);
            k.fov = fov.unwrap_or(k.fov);
        }
        if fov.is_some() {
            self.fov_axis = FovAxis::X;
        }
    }

    fn frame_bounds(&self) -> (i64, i64) {
        // A key at t·fps within 1e-6 of an integer falls on that frame.
        let (t0, t1) = (self.keys[0].time, self.keys.last().unwrap().time);
        let lo = (t0 * self.fps - 1e-6).ceil();
        let hi = (t1 * self.fps + 1e-6).floor();
        let clamp = |v: f64| v.clamp(-9e15, 9e15) as i64;
        (clamp(lo), clamp(hi))
    }

    /// The frames inside the keys' time span: the first key's frame (rounded up) to the
    /// last's (rounded down).
    pub fn frames(&self) -> RangeInclusive<i64> {
        let (a, b) = self.frame_bounds();
        a..=b
    }

    /// The camera at frame `n`, or an error naming the path's frames when `n` is outside them.
    pub fn frame(&self, n: i64) -> Result<CameraSpec, String> {
        let r = self.frames();
        if !r.contains(&n) {
            return Err(format!(
                "frame {n} is outside the camera path's frames {}..{}",
                r.start(),
                r.end()
            ));
        }
        let t = (n as f64 / self.fps).clamp(self.keys[0].time, self.keys.last().unwrap().time);
        Ok(self.at(t))
    }

    /// The camera at time `t` seconds (held at the first or last key outside their span).
    pub fn at(&self, t: f64) -> CameraSpec {
        let k = &self.keys;
        let last = k.len() - 1;
        let i = k
            .partition_point(|key| key.time <= t)
            .saturating_sub(1)
            .min(last);
        let key = if i == last || t <= k[0].time {
            *if t <= k[0].time { &k[0] } else { &k[last] }
        } else {
            let s = ((t - k[i].time) / (k[i + 1].time - k[i].time)) as f32;
            self.between(i, s)
        };
        CameraSpec {
            eye: key.eye,
            target: key.target,
            up: key.up.normalize_or(Vec3::Y),
            fov: key.fov.clamp(1e-3, 179.999),
            fov_axis: self.fov_axis,
            ortho: None,
        }
    }

    /// The interpolated key at fraction `s` ∈ [0, 1] of the segment from key `i` to `i + 1`.
    fn between(&self, i: usize, s: f32) -> CameraKey {
        let k = &self.keys;
        let lerp = |f: fn(&CameraKey) -> Vec3| f(&k[i]).lerp(f(&k[i + 1]), s);
        let lerp_fov = k[i].fov + (k[i + 1].fov - k[i].fov) * s;
        if self.interpolation == Interpolation::Linear {
            return CameraKey {
                time: 0.0,
                eye: lerp(|k| k.eye),
                target: lerp(|k| k.target),
                up: lerp(|k| k.up),
                fov: lerp_fov,
            };
        }
        let h = (k[i + 1].time - k[i].time) as f32;
        // Tangent (per unit time) at key j.
        let tangent = |j: usize, f: &dyn Fn(&CameraKey) -> Vec3| -> Vec3 {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(k.len() - 1));
            (f(&k[b]) - f(&k[a])) / (k[b].time - k[a].time) as f32
        };
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (
            2.0 * s3 - 3.0 * s2 + 1.0,
            s3 - 2.0 * s2 + s,
            -2.0 * s3 + 3.0 * s2,
            s3 - s2,
        );
        let hermite = |f: &dyn Fn(&CameraKey) -> Vec3| -> Vec3 {
            h00 * f(&k[i])
                + h10 * h * tangent(i, f)
                + h01 * f(&k[i + 1])
                + h11 * h * tangent(i + 1, f)
        };
        let fov = hermite(&|k: &CameraKey| Vec3::splat(k.fov)).x;
        CameraKey {
            time: 0.0,
            eye: hermite(&|k: &CameraKey| k.eye),
            target: hermite(&|k: &CameraKey| k.target),
            up: hermite(&|k: &CameraKey| k.up),
            fov,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(time: f64, x: f32) -> CameraKey {
        CameraKey {
            time,
            eye: Vec3::new(x, 0.0, 5.0),
            target: Vec3::new(x, 0.0, 0.0),
            up: Vec3::Y,
            fov: 40.0,
        }
    }

    #[test]
    fn frames_span_the_keys_and_pass_through_them() {
        let keys = vec![key(0.5, 0.0), key(1.0, 1.0), key(2.0, 4.0)];
        for interp in [Interpolation::Linear, Interpolation::CatmullRom] {
            let p = CameraPath::new(keys.clone(), interp, 24.0, FovAxis::X).unwrap();
            assert_eq!(p.frames(), 12..=48);
            assert_eq!(p.frame(12).unwrap().eye.x, 0.0);
            assert!((p.frame(24).unwrap().eye.x - 1.0).abs() < 1e-6);
            assert!((p.frame(48).unwrap().eye.x - 4.0).abs() < 1e-6);
            assert!(p.frame(11).unwrap_err().contains("outside"));
            assert!(p.frame(49).is_err());
        }
    }

    #[test]
    fn linear_is_piecewise_linear_and_catmull_rom_is_smooth() {
        let keys = vec![key(0.0, 0.0), key(1.0, 1.0), key(2.0, 4.0)];
        let lin = CameraPath::new(keys.clone(), Interpolation::Linear, 10.0, FovAxis::X).unwrap();
        assert!((lin.at(0.5).eye.x - 0.5).abs() < 1e-6);
        assert!((lin.at(1.5).eye.x - 2.5).abs() < 1e-6);
        let cr = CameraPath::new(keys, Interpolation::CatmullRom, 10.0, FovAxis::X).unwrap();
        // Velocity just before and after the middle key agree (C¹), and equal the tangent
        // (4 − 0) / (2 − 0) = 2; the linear path jumps from 1 to 3 there.
        let v = |p: &CameraPath, t: f64, dt: f64| (p.at(t + dt).eye.x - p.at(t).eye.x) / dt as f32;
        let (before, after) = (v(&cr, 1.0 - 1e-3, 1e-3), v(&cr, 1.0, 1e-3));
        assert!((before - 2.0).abs() < 0.01, "{before}");
        assert!((after - 2.0).abs() < 0.01, "{after}");
        assert!((v(&lin, 1.0 - 1e-3, 1e-3) - 1.0).abs() < 0.01);
        assert!((v(&lin, 1.0, 1e-3) - 3.0).abs() < 0.01);
        // Midway along the first segment: h00·0 + h10·1·1 + h01·1 + h11·1·2 = 0.125 + 0.5 − 0.25.
        assert!(
            (cr.at(0.5).eye.x - 0.375).abs() < 1e-6,
            "{}",
            cr.at(0.5).eye.x
        );
    }

    #[test]
    fn a_straight_line_of_evenly_spaced_keys_is_the_same_under_both() {
        let keys: Vec<_> = (0..5).map(|i| key(i as f64, 2.0 * i as f32)).collect();
        let lin = CameraPath::new(keys.clone(), Interpolation::Linear, 7.0, FovAxis::X).unwrap();
        let cr = CameraPath::new(keys, Interpolation::CatmullRom, 7.0, FovAxis::X).unwrap();
        for n in lin.frames() {
            let (a, b) = (lin.frame(n).unwrap().eye, cr.frame(n).unwrap().eye);
            assert!((a - b).length() < 1e-5, "frame {n}: {a} vs {b}");
        }
    }

    #[test]
    fn bad_paths_are_refused_with_a_reason() {
        let e = |keys: Vec<CameraKey>, fps: f64| {
            CameraPath::new(keys, Interpolation::Linear, fps, FovAxis::X).unwrap_err()
        };
        assert!(e(vec![], 24.0).contains("at least one"));
        assert!(e(vec![key(1.0, 0.0), key(1.0, 1.0)], 24.0).contains("increase"));
        assert!(e(vec![key(0.0, 0.0)], 0.0).contains("fps"));
        assert!(e(vec![key(0.01, 0.0), key(0.02, 1.0)], 24.0).contains("no frame"));
        assert!(e(vec![key(0.0, 0.0), key(1e9, 1.0)], 24.0).contains("at most"));
        let mut k = key(0.0, 0.0);
        k.fov = 180.0;
        assert!(e(vec![k], 24.0).contains("fov"));
    }
}
