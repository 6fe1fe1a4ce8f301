//! The `[camera]` table of a TOML scene, with its optional keyframed path
//! (`[[camera.keys]]`, see `camera_path.rs`); documented in `scenes/README.md`.

use super::camera_path::{CameraKey, CameraPath, Interpolation};
use super::description::{CameraSpec, Description};
use super::toml::Ctx;
use super::toml_schema::CameraT;
use crate::camera::FovAxis;
use crate::error::{Error, Result};
use glam::Vec3;

/// Default field of view, in degrees.
pub const DEFAULT_FOV: f32 = 60.0;
/// Default frames per second of a camera path.
pub const DEFAULT_FPS: f64 = 24.0;

/// Reads `[camera]` into `d.camera` and, when it has keys, `d.camera_path` (whose first frame
/// is then `d.camera`).
pub(super) fn camera(ctx: &Ctx, c: &CameraT, d: &mut Description) -> Result<()> {
    if let Some(k) = &c.kind {
        if k.get_ref() != "perspective" {
            return Err(ctx.at(
                k,
                format!(
                    "unknown camera type `{}`, expected perspective",
                    k.get_ref()
                ),
            ));
        }
    }
    let fov_of = |v: &toml::Spanned<f32>| -> Result<f32> {
        let f = *v.get_ref();
        if f > 0.0 && f < 180.0 {
            Ok(f)
        } else {
            Err(ctx.at(
                v,
                format!("camera fov must be in (0, 180) degrees, got {f}"),
            ))
        }
    };
    let fov = c
        .fov
        .as_ref()
        .map(fov_of)
        .transpose()?
        .unwrap_or(DEFAULT_FOV);
    let fov_axis = match &c.fov_axis {
        None => FovAxis::X,
        Some(a) => match a.get_ref().as_str() {
            "x" => FovAxis::X,
            "y" => FovAxis::Y,
            other => return Err(ctx.at(a, format!("unknown fov_axis `{other}`, expected x or y"))),
        },
    };
    let up = Vec3::from(c.up.unwrap_or([0.0, 1.0, 0.0]));
    if c.keys.is_empty() {
        for (key, s) in [
            ("interpolation", c.interpolation.is_some()),
            ("fps", c.fps.is_some()),
        ] {
            if s {
                return Err(Error::file(
                    ctx.file,
                    format!("[camera] {key} needs a path: add [[camera.keys]]"),
                ));
            }
        }
        let (Some(eye), Some(target)) = (c.eye, c.target) else {
            return Err(Error::file(
                ctx.file,
                "[camera] needs eye and target (or a path of [[camera.keys]])",
            ));
        };
        let (eye, target) = (Vec3::from(eye), Vec3::from(target));
        if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
            return Err(Error::file(
                ctx.file,
                "[camera] eye, target and up must be finite",
            ));
        }
        d.camera = Some(CameraSpec {
            eye,
            target,
            up,
            fov,
            fov_axis,
            ortho: None,
        });
        return Ok(());
    }
    let interpolation = match &c.interpolation {
        None => Interpolation::CatmullRom,
        Some(s) => s.get_ref().parse().map_err(|m: String| ctx.at(s, m))?,
    };
    let fps = c.fps.as_ref().map_or(DEFAULT_FPS, |f| *f.get_ref());
    let mut keys = Vec::with_capacity(c.keys.len());
    for (i, k) in c.keys.iter().enumerate() {
        let kr = k.get_ref();
        let (Some(eye), Some(target)) = (kr.eye.or(c.eye), kr.target.or(c.target)) else {
            return Err(ctx.at(
                k,
                format!(
                    "[[camera.keys]] #{}: needs eye and target (here or in [camera])",
                    i + 1
                ),
            ));
        };
        keys.push(CameraKey {
            time: kr.time,
            eye: Vec3::from(eye),
            target: Vec3::from(target),
            up: kr.up.map_or(up, Vec3::from),
            fov: kr.fov.as_ref().map(fov_of).transpose()?.unwrap_or(fov),
        });
    }
    let path = CameraPath::new(keys, interpolation, fps, fov_axis)
        .map_err(|m| Error::file(ctx.file, format!("[camera] path: {m}")))?;
    d.camera = Some(
        path.frame(*path.frames().start())
            .expect("the first frame is on the path"),
    );
    d.camera_path = Some(path);
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scene::toml::parse;
    use std::path::Path;

    const SHAPE: &str = "[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\n";

    #[test]
    fn keys_take_what_they_leave_out_from_the_camera() {
        let src = format!(
            "[camera]\neye = [0, 0, 5]\nfov = 30\nup = [0, 1, 0]\nfps = 10\ninterpolation = \"linear\"\n\
             [[camera.keys]]\ntime = 0\ntarget = [0, 0, 0]\n\
             [[camera.keys]]\ntime = 1\ntarget = [1, 0, 0]\nfov = 50\n{SHAPE}"
        );
        let d = parse(Path::new("pan.toml"), &src).unwrap();
        let p = d.camera_path.as_ref().unwrap();
        assert_eq!(p.frames(), 0..=10);
        let mid = p.frame(5).unwrap();
        assert_eq!(mid.eye, glam::Vec3::new(0.0, 0.0, 5.0));
        assert!((mid.target.x - 0.5).abs() < 1e-6 && (mid.fov - 40.0).abs() < 1e-4);
        assert_eq!(d.camera.unwrap().target, glam::Vec3::ZERO, "first frame");
    }

    #[test]
    fn path_keys_without_a_path_or_a_place_are_errors() {
        let e = |src: String| parse(Path::new("c.toml"), &src).unwrap_err().to_string();
        let msg = e(format!(
            "[camera]\neye = [0, 0, 5]\ntarget = [0, 0, 0]\nfps = 10\n{SHAPE}"
        ));
        assert!(msg.contains("fps needs a path"), "{msg}");
        let msg = e(format!(
            "[camera]\n[[camera.keys]]\ntime = 0\neye = [0, 0, 5]\n{SHAPE}"
        ));
        assert!(
            msg.contains("c.toml:2:") && msg.contains("needs eye and target"),
            "{msg}"
        );
        let msg = e(format!("[camera]\nfov = 40\n{SHAPE}"));
        assert!(msg.contains("needs eye and target"), "{msg}");
    }
}
