//! An image as a surface: a flat rectangle whose atlas is the image itself, so that the surface
//! methods (painting above all) run on flat images with the same code. Pixel (x, y) is sample
//! `y * width + x`, and the exemplar's axes follow the image's (x right, y down).

use super::field::Field;
use super::graph::Surface;
use super::mcgim::Mcgim;
use super::mesh::SurfaceMesh;
use crate::{Error, Image, Result};
use glam::{Vec2, Vec3};

/// A `width` × `height` image as a geometry image, one exemplar pixel per image pixel.
pub struct Plane {
    /// The image's width.
    pub width: usize,
    /// The image's height.
    pub height: usize,
    /// The samples: one per pixel, in row-major order.
    pub mcgim: Mcgim,
}

impl Plane {
    /// The plane of a `width` × `height` image (each side 2–16384).
    pub fn new(width: usize, height: usize) -> Result<Plane> {
        if !(2..=16384).contains(&width) || !(2..=16384).contains(&height) {
            return Err(Error::Param(format!(
                "a {width}x{height} image: each side must be within 2–16384"
            )));
        }
        let n = width.max(height);
        let (u, v) = (width as f32 / n as f32, height as f32 / n as f32);
        // Positions equal uvs; the quad spans the image's texels at the atlas's top left.
        let corners = [
            Vec2::new(0.0, 1.0 - v),
            Vec2::new(u, 1.0 - v),
            Vec2::new(u, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        let mesh = SurfaceMesh {
            positions: corners.iter().map(|c| Vec3::new(c.x, c.y, 0.0)).collect(),
            uvs: corners.to_vec(),
            faces: vec![[0, 1, 2], [0, 2, 3]],
        };
        // Tangent +x and normal +z: the exemplar's x along the image's, its y down the rows.
        let mcgim = Mcgim::new(&mesh, n, &Field::Up(Vec3::X));
        debug_assert_eq!(mcgim.len(), width * height);
        Ok(Plane {
            width,
            height,
            mcgim,
        })
    }

    /// The sample graph at one exemplar pixel per image pixel.
    pub fn surface(&self) -> Surface<'_> {
        Surface::new(&self.mcgim, 1.0 / self.mcgim.n as f32)
    }

    /// Per-sample values (sample-major) of an image of the plane's size.
    pub fn samples(&self, img: &Image) -> Vec<f32> {
        let ch = img.channels;
        let mut out = vec![0.0; self.mcgim.len() * ch];
        for (p, &t) in self.mcgim.texel.iter().enumerate() {
            let (x, y) = (t as usize % self.mcgim.n, t as usize / self.mcgim.n);
            out[p * ch..(p + 1) * ch].copy_from_slice(img.pixel(x, y));
        }
        out
    }

    /// The image of per-sample values with `channels` channels.
    pub fn image(&self, values: &[f32], channels: usize) -> Image {
        let mut img = Image::new(self.width, self.height, channels);
        for (p, &t) in self.mcgim.texel.iter().enumerate() {
            let (x, y) = (t as usize % self.mcgim.n, t as usize / self.mcgim.n);
            img.pixel_mut(x, y)
                .copy_from_slice(&values[p * channels..(p + 1) * channels]);
        }
        img
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pixels_are_samples_and_steps_follow_the_image() {
        let p = Plane::new(7, 4).unwrap();
        assert_eq!(p.mcgim.len(), 28);
        let img = Image {
            width: 7,
            height: 4,
            channels: 1,
            data: (0..28).map(|i| i as f32).collect(),
        };
        let v = p.samples(&img);
        assert_eq!(v, img.data);
        assert_eq!(p.image(&v, 1).data, img.data);
        // Every pixel's +x neighbour is the next pixel, one exemplar pixel along +x.
        let s = p.surface();
        let q = p.mcgim.neighbours[9][0] as usize;
        assert_eq!(q, 10);
        let d = s.step(9, q);
        assert!((d - Vec2::X).length() < 1e-4, "{d}");
        let down = p.mcgim.neighbours[9][2] as usize;
        assert_eq!(down, 16);
        assert!((s.step(9, down) - Vec2::Y).length() < 1e-4);
    }
}
