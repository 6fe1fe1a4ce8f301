//! The camera moves `weft filters --frames` measures flicker along: three small built-in moves
//! from the scene's camera (a dolly, a pan, an orbit), or the scene's own camera path.
//!
//! The built-in steps are small enough that consecutive frames overlap almost entirely, so
//! that Δt of the ground truth is the motion of the texture under the pixels and flicker
//! measures how a filter's result jumps as texels cross pixel and mip-level boundaries.

use crate::error::{Error, Result};
use crate::scene::description::CameraSpec;
use crate::scene::Scene;
use glam::{Quat, Vec3};

/// Fraction of the eye–target distance the camera moves along its view per dolly frame.
pub const DOLLY_STEP: f32 = 0.01;
/// Degrees the view turns about the up vector per pan frame (the eye stays).
pub const PAN_STEP: f32 = 0.25;
/// Degrees the eye circles the target about the up vector per orbit frame.
pub const ORBIT_STEP: f32 = 0.5;

/// A camera move of `weft filters`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Motion {
    /// Eye and target move along the view by [`DOLLY_STEP`] of their distance per frame.
    Dolly,
    /// The view turns about the up vector through the eye by [`PAN_STEP`] degrees per frame.
    Pan,
    /// The eye circles the target about the up vector by [`ORBIT_STEP`] degrees per frame.
    Orbit,
    /// The scene's camera path (`[[camera.keys]]`), from its first frame on.
    Path,
}

impl Motion {
    /// Every motion, in `--motion`'s order.
    pub const ALL: [Motion; 4] = [Motion::Dolly, Motion::Pan, Motion::Orbit, Motion::Path];

    /// The name `--motion` takes.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Dolly => "dolly",
            Motion::Pan => "pan",
            Motion::Orbit => "orbit",
            Motion::Path => "path",
        }
    }

    /// One line for the report: what moves, by how much per frame.
    pub fn describe(self) -> String {
        match self {
            Motion::Dolly => format!(
                "a dolly along the view, {}% of the eye–target distance per frame",
                DOLLY_STEP * 100.0
            ),
            Motion::Pan => format!("a pan about the up vector, {PAN_STEP}° per frame"),
            Motion::Orbit => {
                format!("an orbit of the eye about the target, {ORBIT_STEP}° per frame")
            }
            Motion::Path => "the scene's camera path, frame by frame".into(),
        }
    }

    /// The motion a scene gets when none is asked for: its path if it has one, else a dolly.
    pub fn default_for(scene: &Scene) -> Motion {
        if scene.camera_path.is_some() {
            Motion::Path
        } else {
            Motion::Dolly
        }
    }

    /// The camera of each of `frames` frames, starting from `scene`'s camera (for `Path`, from
    /// the path's first frame); an error when the scene has no path or too few frames.
    pub fn cameras(self, scene: &Scene, frames: u32) -> Result<Vec<CameraSpec>> {
        let base = scene.camera_spec;
        let axis = base.up.normalize_or(Vec3::Y);
        let turn = |deg: f32, v: Vec3| Quat::from_axis_angle(axis, deg.to_radians()) * v;
        let step = |k: u32| -> Result<CameraSpec> {
            let k32 = k as f32;
            let mut c = base;
            match self {
                Motion::Dolly => {
                    let d = (base.target - base.eye) * (DOLLY_STEP * k32);
                    c.eye += d;
                    c.target += d;
                }
                Motion::Pan => c.target = base.eye + turn(PAN_STEP * k32, base.target - base.eye),
                Motion::Orbit => {
                    c.eye = base.target + turn(ORBIT_STEP * k32, base.eye - base.target)
                }
                Motion::Path => {
                    let Some(p) = &scene.camera_path else {
                        return Err(Error::Usage(
                            "--motion path: the scene has no camera path ([[camera.keys]])".into(),
                        ));
                    };
                    let (first, last) = (*p.frames().start(), *p.frames().end());
                    if last - first + 1 < frames as i64 {
                        return Err(Error::Usage(format!(
                            "--frames {frames}: the camera path has {} frames ({first}..{last})",
                            last - first + 1
                        )));
                    }
                    c = p.frame(first + k as i64).map_err(Error::Usage)?;
                }
            }
            Ok(c)
        };
        (0..frames.max(1)).map(step).collect()
    }
}

impl std::str::FromStr for Motion {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        Motion::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| format!("unknown motion `{s}`, expected dolly, pan, orbit or path"))
    }
}
