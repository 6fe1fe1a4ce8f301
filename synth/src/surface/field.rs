//! Orientation fields: the tangent direction an anisotropic texture follows over a surface —
//! a global direction projected on the tangent plane, or directions given at key faces and
//! interpolated over the surface with radial basis functions (Zhou et al. 2005, §III).
//!
//! Key file format: one key per line, `FACE DX DY DZ` (a face index of the mesh, zero-based,
//! and a direction in space); blank lines and lines starting with `#` are skipped.

use super::mesh::SurfaceMesh;
use crate::{Error, Result};
use glam::Vec3;

/// A direction field over space, projected on each tangent plane where used.
#[derive(Clone, Debug)]
pub enum Field {
    /// One direction everywhere (the texture's "up" maps to it).
    Up(Vec3),
    /// Directions at key points, blended by inverse multiquadric radial basis functions whose
    /// weights make the field pass through every key.
    Keys {
        /// Key positions.
        centres: Vec<Vec3>,
        /// Per key, the weight vector of its basis function.
        weights: Vec<Vec3>,
        /// The basis functions' scale (a tenth of the mesh's bounding-box diagonal).
        scale: f32,
    },
}

/// The default field: the exemplar's up along +y everywhere (`weft synth atlas` without
/// `--up` or `--field`).
impl Default for Field {
    fn default() -> Self {
        Field::Up(Vec3::Y)
    }
}

fn basis(r2: f32, scale: f32) -> f32 {
    1.0 / (r2 + scale * scale).sqrt()
}

impl Field {
    /// A global direction field; refuses a zero or non-finite direction.
    pub fn up(d: Vec3) -> Result<Field> {
        if !(d.is_finite() && d.length() > 1e-12) {
            return Err(Error::Param(format!(
                "the up direction {d} must be finite and non-zero"
            )));
        }
        Ok(Field::Up(d.normalize()))
    }

    /// The field through `keys` (face, direction) on `mesh`: each key at its face's centroid.
    pub fn from_keys(mesh: &SurfaceMesh, keys: &[(usize, Vec3)]) -> Result<Field> {
        if keys.is_empty() {
            return Err(Error::Param("the field has no keys".into()));
        }
        let centres: Vec<Vec3> = keys
            .iter()
            .map(|&(f, _)| mesh.triangle(f).iter().sum::<Vec3>() / 3.0)
            .collect();
        let (lo, hi) = mesh.positions.iter().fold(
            (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)),
            |(l, h), &p| (l.min(p), h.max(p)),
        );
        let scale = ((hi - lo).length() * 0.1).max(1e-6);
        let k = keys.len();
        let a = nalgebra::DMatrix::<f64>::from_fn(k, k, |i, j| {
            basis((centres[i] - centres[j]).length_squared(), scale) as f64
        });
        let lu = a.lu();
        let mut weights = vec![Vec3::ZERO; k];
        for c in 0..3 {
            let b = nalgebra::DVector::<f64>::from_fn(k, |i, _| keys[i].1.normalize()[c] as f64);
            let x = lu.solve(&b).ok_or_else(|| {
                Error::Param("the field's keys coincide (two keys at one face)".into())
            })?;
            for (w, v) in weights.iter_mut().zip(x.iter()) {
                w[c] = *v as f32;
            }
        }
        Ok(Field::Keys {
            centres,
            weights,
            scale,
        })
    }

    /// Parses a key file (see the module docs) for `mesh`; `what` names it in messages.
    pub fn parse_keys(text: &str, mesh: &SurfaceMesh, what: &str) -> Result<Field> {
        let mut keys = Vec::new();
        for (i, line) in text.lines().enumerate() {
            let line = line.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let bad = |m: &str| Error::Param(format!("{what}: line {}: {m}", i + 1));
            let words: Vec<&str> = line.split_whitespace().collect();
            if words.len() != 4 {
                return Err(bad("expected `FACE DX DY DZ`"));
            }
            let f: usize = words[0]
                .parse()
                .map_err(|_| bad("the face must be a non-negative integer"))?;
            if f >= mesh.faces.len() {
                return Err(bad(&format!(
                    "face {f} is past the mesh's {} faces",
                    mesh.faces.len()
                )));
            }
            let mut d = [0.0f32; 3];
            for (c, w) in d.iter_mut().zip(&words[1..]) {
                *c = w
                    .parse()
                    .ok()
                    .filter(|v: &f32| v.is_finite())
                    .ok_or_else(|| bad("the direction must be three finite numbers"))?;
            }
            let d = Vec3::from(d);
            if d.length() < 1e-12 {
                return Err(bad("the direction is zero"));
            }
            if keys.iter().any(|&(g, _)| g == f) {
                return Err(bad(&format!("face {f} has a key already")));
            }
            keys.push((f, d));
        }
        Field::from_keys(mesh, &keys).map_err(|e| Error::Param(format!("{what}: {e}")))
    }

    /// The field's direction at `p`, before projection.
    pub fn direction(&self, p: Vec3) -> Vec3 {
        match self {
            Field::Up(d) => *d,
            Field::Keys {
                centres,
                weights,
                scale,
            } => centres
                .iter()
                .zip(weights)
                .map(|(c, w)| *w * basis((p - *c).length_squared(), *scale))
                .sum(),
        }
    }

    /// The unit tangent at `p` with normal `n`: the field projected on the tangent plane, or,
    /// where the field is (nearly) normal to the surface, a fixed perpendicular of `n`.
    pub fn tangent(&self, p: Vec3, n: Vec3) -> Vec3 {
        let d = self.direction(p);
        let t = d - n * d.dot(n);
        if t.length() > 1e-3 * d.length().max(1e-20) {
            t.normalize()
        } else {
            n.any_orthonormal_vector()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::surface::mesh::tests::cube;

    #[test]
    fn keys_are_interpolated_exactly_and_smoothly() {
        let m = cube();
        let f = Field::parse_keys("# keys\n0 0 1 0\n4 1 0 0\n\n8 0 0 1\n", &m, "keys").unwrap();
        for (face, d) in [(0usize, Vec3::Y), (4, Vec3::X), (8, Vec3::Z)] {
            let c = m.triangle(face).iter().sum::<Vec3>() / 3.0;
            let got = f.direction(c);
            assert!((got - d).length() < 1e-4, "face {face}: {got}");
        }
        let e = Field::parse_keys("0 0 1\n", &m, "keys.txt")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("keys.txt: line 1:"), "{e}");
        let e = Field::parse_keys("99 0 1 0\n", &m, "k")
            .unwrap_err()
            .to_string();
        assert!(e.contains("past the mesh's 12 faces"), "{e}");
    }

    #[test]
    fn the_tangent_is_in_the_plane() {
        let f = Field::up(Vec3::new(0.0, 1.0, 0.3)).unwrap();
        let n = Vec3::new(1.0, 1.0, 0.0).normalize();
        let t = f.tangent(Vec3::ZERO, n);
        assert!(t.dot(n).abs() < 1e-6 && (t.length() - 1.0).abs() < 1e-6);
        // Up along the normal: a perpendicular all the same.
        let t = Field::Up(Vec3::Z).tangent(Vec3::ZERO, Vec3::Z);
        assert!(t.dot(Vec3::Z).abs() < 1e-6);
    }
}
