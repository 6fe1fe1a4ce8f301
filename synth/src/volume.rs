//! Volumes: f32 voxels of any channel count, for solid textures, and their file format.
//!
//! The `.wvol` format, written and read here: a text header of two lines,
//! `weft-volume 1` and `WIDTH HEIGHT DEPTH CHANNELS` (decimal, single spaces, each line ending
//! in `\n`), then WIDTH·HEIGHT·DEPTH·CHANNELS little-endian IEEE-754 f32 values: x fastest,
//! then y, then z, channels interleaved per voxel. Values keep the exemplar's encoding (an
//! sRGB exemplar gives sRGB voxels), like [`crate::Image`].

use crate::error::{Error, Result};
use crate::Image;
use std::io::Write;
use std::path::Path;

/// A `width` × `height` × `depth` volume of `channels` f32 values per voxel.
#[derive(Clone, Debug, PartialEq)]
pub struct Volume {
    /// Voxels along x.
    pub width: usize,
    /// Voxels along y.
    pub height: usize,
    /// Voxels along z.
    pub depth: usize,
    /// Values per voxel.
    pub channels: usize,
    /// The values, x fastest, then y, then z, channels interleaved.
    pub data: Vec<f32>,
}

const MAGIC: &str = "weft-volume 1";

impl Volume {
    /// A zero volume.
    pub fn new(width: usize, height: usize, depth: usize, channels: usize) -> Self {
        Volume {
            width,
            height,
            depth,
            channels,
            data: vec![0.0; width * height * depth * channels],
        }
    }

    /// Index of voxel (x, y, z)'s first channel.
    #[inline]
    pub fn index(&self, x: usize, y: usize, z: usize) -> usize {
        ((z * self.height + y) * self.width + x) * self.channels
    }

    /// Voxel (x, y, z)'s channels.
    #[inline]
    pub fn voxel(&self, x: usize, y: usize, z: usize) -> &[f32] {
        let i = self.index(x, y, z);
        &self.data[i..i + self.channels]
    }

    /// The slice orthogonal to `axis` (0 = x, 1 = y, 2 = z) at coordinate `k`, as an image
    /// whose (u, v) are (y, z) for x, (x, z) for y and (x, y) for z.
    pub fn slice(&self, axis: usize, k: usize) -> Image {
        let (w, h) = match axis {
            0 => (self.height, self.depth),
            1 => (self.width, self.depth),
            _ => (self.width, self.height),
        };
        let mut img = Image::new(w, h, self.channels);
        for v in 0..h {
            for u in 0..w {
                let (x, y, z) = match axis {
                    0 => (k, u, v),
                    1 => (u, k, v),
                    _ => (u, v, k),
                };
                img.pixel_mut(u, v).copy_from_slice(self.voxel(x, y, z));
            }
        }
        img
    }

    /// Writes the `.wvol` format through a temporary file, so a failure leaves any older file.
    pub fn save(&self, path: &Path) -> Result<()> {
        let bad = |msg: String| Error::File {
            file: path.to_owned(),
            msg,
        };
        if let Some(i) = self.data.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "refusing to write: value {i} is {} (every written volume is finite)",
                self.data[i]
            )));
        }
        crate::io::write_atomic(path, |f| {
            let mut write = || -> std::io::Result<()> {
                writeln!(f, "{MAGIC}")?;
                writeln!(
                    f,
                    "{} {} {} {}",
                    self.width, self.height, self.depth, self.channels
                )?;
                for v in &self.data {
                    f.write_all(&v.to_le_bytes())?;
                }
                Ok(())
            };
            write().map_err(|e| e.to_string())
        })
        .map_err(|e| bad(format!("cannot write: {e}")))
    }

    /// Reads the `.wvol` format.
    pub fn load(path: &Path) -> Result<Volume> {
        let bad = |msg: String| Error::File {
            file: path.to_owned(),
            msg,
        };
        let bytes = crate::io::read_input(path).map_err(|e| bad(format!("cannot open: {e}")))?;
        let mut lines = bytes.splitn(3, |&b| b == b'\n');
        let magic = lines.next().unwrap_or_default();
        if magic != MAGIC.as_bytes() {
            return Err(bad(format!("not a weft volume (no `{MAGIC}` header)")));
        }
        let dims = std::str::from_utf8(lines.next().unwrap_or_default()).unwrap_or("");
        let n: Vec<usize> = dims
            .split(' ')
            .map(|t| {
                t.parse()
                    .map_err(|_| bad(format!("bad size line `{dims}`")))
            })
            .collect::<Result<_>>()?;
        let [w, h, d, c] = n[..] else {
            return Err(bad(format!("bad size line `{dims}`: expected W H D C")));
        };
        let values = [w, h, d, c]
            .iter()
            .try_fold(1usize, |a, &b| a.checked_mul(b))
            .filter(|&n| n > 0 && n <= 1 << 31)
            .ok_or_else(|| bad(format!("bad size {w}x{h}x{d}, {c} channels")))?;
        let body = lines.next().unwrap_or_default();
        if body.len() != values * 4 {
            return Err(bad(format!(
                "{} bytes of voxels, expected {} for {w}x{h}x{d}x{c}",
                body.len(),
                values * 4
            )));
        }
        let data: Vec<f32> = body
            .chunks_exact(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        if let Some(i) = data.iter().position(|v| !v.is_finite()) {
            return Err(bad(format!(
                "value {i} is {}: volumes must hold finite values",
                data[i]
            )));
        }
        Ok(Volume {
            width: w,
            height: h,
            depth: d,
            channels: c,
            data,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_slices() {
        let mut v = Volume::new(3, 2, 4, 2);
        for (i, x) in v.data.iter_mut().enumerate() {
            *x = i as f32 * 0.5;
        }
        let dir = std::env::temp_dir().join(format!("weft-vol-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("v.wvol");
        v.save(&p).unwrap();
        assert_eq!(Volume::load(&p).unwrap(), v);
        let s = v.slice(1, 1);
        assert_eq!((s.width, s.height), (3, 4));
        assert_eq!(s.pixel(2, 3), v.voxel(2, 1, 3));
        std::fs::write(&p, b"weft-volume 1\n3 2 4 2\nshort").unwrap();
        assert!(Volume::load(&p).is_err());
        std::fs::remove_dir_all(dir).unwrap();
    }
}
