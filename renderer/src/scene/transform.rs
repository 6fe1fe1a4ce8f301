//! Shape transforms from scene files: translate / rotate / scale, or a 4×4 matrix.

use glam::{Mat3, Mat4, Vec3};
use serde::Deserialize;

/// A scalar or a per-axis vector (for `scale`).
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(untagged)]
pub enum ScaleSpec {
    /// The same factor on every axis.
    Uniform(f32),
    /// One factor per axis.
    PerAxis([f32; 3]),
}

/// A rotation by `angle` degrees about `axis` (right-handed).
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RotateSpec {
    /// Rotation axis (need not be unit length).
    pub axis: [f32; 3],
    /// Angle in degrees.
    pub angle: f32,
}

/// `transform = { ... }` on a shape. Applied as translate · rotate · scale, or `matrix`
/// (row-major, 4 rows of 4) alone.
#[derive(Clone, Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TransformSpec {
    /// Translation.
    pub translate: Option<[f32; 3]>,
    /// Rotation.
    pub rotate: Option<RotateSpec>,
    /// Scale.
    pub scale: Option<ScaleSpec>,
    /// Full affine matrix, row-major; excludes the other keys.
    pub matrix: Option<[[f32; 4]; 4]>,
}

impl TransformSpec {
    /// The matrix this describes, or a reason it is invalid.
    pub fn to_mat4(&self) -> Result<Mat4, String> {
        if let Some(m) = self.matrix {
            if self.translate.is_some() || self.rotate.is_some() || self.scale.is_some() {
                return Err("`matrix` cannot be combined with translate, rotate or scale".into());
            }
            let m = Mat4::from_cols_array_2d(&m).transpose();
            if !m.is_finite() || m.determinant() == 0.0 {
                return Err("transform matrix is singular or not finite".into());
            }
            return Ok(m);
        }
        let t = Vec3::from(self.translate.unwrap_or([0.0; 3]));
        let s = match self.scale {
            None => Vec3::ONE,
            Some(ScaleSpec::Uniform(s)) => Vec3::splat(s),
            Some(ScaleSpec::PerAxis(s)) => Vec3::from(s),
        };
        if s.x * s.y * s.z == 0.0 || !s.is_finite() {
            return Err("transform scale must be finite and non-zero".into());
        }
        let r = match self.rotate {
            None => Mat4::IDENTITY,
            Some(r) => {
                let axis = Vec3::from(r.axis);
                if axis.length_squared() == 0.0 || !axis.is_finite() {
                    return Err("rotate axis must be a non-zero vector".into());
                }
                Mat4::from_axis_angle(axis.normalize(), r.angle.to_radians())
            }
        };
        Ok(Mat4::from_translation(t) * r * Mat4::from_scale(s))
    }
}

/// Applies `m` to a mesh's positions and normals in place. Winding is kept, so a mirroring
/// transform flips the front side, exactly as in Mitsuba.
pub fn transform_mesh(mesh: &mut super::Mesh, m: &Mat4) {
    mesh.world_to_object *= m.inverse();
    for p in &mut mesh.positions {
        *p = m.transform_point3(*p);
    }
    let nm = Mat3::from_mat4(*m).inverse().transpose();
    for n in &mut mesh.normals {
        *n = (nm * *n).normalize_or_zero();
    }
}
