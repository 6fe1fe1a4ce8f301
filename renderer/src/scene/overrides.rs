//! Command-line camera and sky settings applied to a loaded scene description.

use super::description::{CameraSpec, Description};
use super::frame::{frame_bounds, world_bounds};
use super::{CameraOverrides, Sky};
use crate::error::{Error, Result};
use crate::light::{ConstantLight, EnvMapLight, Light};
use crate::texture::Image;

/// Applies `o` to `d`'s camera: `index` checks a non-glTF file has that camera, and each of
/// eye, target, up and fov replaces the file's value, or the default framing's when the file
/// has no camera.
pub(super) fn apply_camera(d: &mut Description, o: &CameraOverrides) -> Result<()> {
    let is_gltf = d
        .source
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"));
    if let (Some(i), false) = (o.index, is_gltf) {
        if i != 0 || d.camera.is_none() {
            return Err(Error::file(
                &d.source,
                format!(
                    "--camera {i}: the file has {} (numbered cameras are glTF's)",
                    if d.camera.is_some() {
                        "one camera, number 0"
                    } else {
                        "no camera"
                    }
                ),
            ));
        }
    }
    if o.eye.is_none() && o.target.is_none() && o.up.is_none() && o.fov.is_none() {
        return Ok(());
    }
    if let Some(p) = &mut d.camera_path {
        p.override_all(o.eye, o.target, o.up, o.fov);
    }
    let base: CameraSpec = match d.camera {
        Some(c) => c,
        None => match world_bounds(&d.meshes, &d.spheres) {
            Some(b) => frame_bounds(b, d.film.width, d.film.height),
            None => {
                return Err(Error::file(
                    &d.source,
                    "scene has no geometry and no camera",
                ))
            }
        },
    };
    let mut c = base;
    c.eye = o.eye.unwrap_or(c.eye);
    c.target = o.target.unwrap_or(c.target);
    c.up = o.up.unwrap_or(c.up);
    if let Some(fov) = o.fov {
        c.fov = fov;
        c.fov_axis = crate::camera::FovAxis::X;
        c.ortho = None;
    }
    d.camera = Some(c);
    Ok(())
}

/// Replaces `d`'s environment light (constant or envmap), if any, by `sky`.
pub(super) fn apply_sky(d: &mut Description, sky: &Sky) -> Result<()> {
    let light = match sky {
        Sky::Color(c) => Light::Constant(ConstantLight { radiance: *c }),
        Sky::EnvMap(p) => Light::EnvMap(EnvMapLight::new(Image::load(p, None)?, 1.0)),
    };
    d.lights
        .retain(|l| !matches!(l, Light::Constant(_) | Light::EnvMap(_)));
    d.lights.push(light);
    Ok(())
}
