//! Volume textures: a periodic 3D texel grid with its 3D mip pyramid (each level a 2 × 2 × 2
//! box reduction of the last), looked up with trilinear interpolation in the two levels whose
//! voxel size brackets the footprint's width and a linear blend between them — the 3D
//! analogue of trilinear mipmapping. Texture space is [0, 1)³, repeating.

use glam::{Vec3, Vec4};

/// One level of the pyramid.
#[derive(Clone, Debug)]
struct Level {
    size: [usize; 3],
    texels: Vec<Vec4>,
}

impl Level {
    fn at(&self, x: i64, y: i64, z: i64) -> Vec4 {
        let [w, h, d] = self.size.map(|v| v as i64);
        let (x, y, z) = (x.rem_euclid(w), y.rem_euclid(h), z.rem_euclid(d));
        self.texels[((z * h + y) * w + x) as usize]
    }

    /// Trilinear interpolation at texture point `p` (texel centres at (i + ½) / size).
    fn trilinear(&self, p: Vec3) -> Vec4 {
        let s = Vec3::new(
            self.size[0] as f32,
            self.size[1] as f32,
            self.size[2] as f32,
        );
        let q = p * s - Vec3::splat(0.5);
        let f = q.floor();
        let t = q - f;
        let (x, y, z) = (f.x as i64, f.y as i64, f.z as i64);
        let mut out = Vec4::ZERO;
        for (dz, wz) in [(0, 1.0 - t.z), (1, t.z)] {
            for (dy, wy) in [(0, 1.0 - t.y), (1, t.y)] {
                for (dx, wx) in [(0, 1.0 - t.x), (1, t.x)] {
                    out += self.at(x + dx, y + dy, z + dz) * (wx * wy * wz);
                }
            }
        }
        out
    }

    /// The next level: half the size (rounded up), each texel the mean of the 2 × 2 × 2 block.
    fn reduce(&self) -> Level {
        let size = self.size.map(|v| v.div_ceil(2));
        let mut texels = Vec::with_capacity(size[0] * size[1] * size[2]);
        for z in 0..size[2] as i64 {
            for y in 0..size[1] as i64 {
                for x in 0..size[0] as i64 {
                    let mut sum = Vec4::ZERO;
                    for (dx, dy, dz) in (0..8).map(|k| (k & 1, (k >> 1) & 1, k >> 2)) {
                        sum += self.at(2 * x + dx, 2 * y + dy, 2 * z + dz);
                    }
                    texels.push(sum / 8.0);
                }
            }
        }
        Level { size, texels }
    }
}

/// A repeating volume texture with its mip pyramid.
#[derive(Clone, Debug)]
pub struct VolumeTexture {
    levels: Vec<Level>,
}

impl VolumeTexture {
    /// The texture of a `size` grid of linear RGBA texels (x fastest, then y, then z).
    pub fn new(size: [usize; 3], texels: Vec<Vec4>) -> Self {
        assert_eq!(texels.len(), size[0] * size[1] * size[2], "texel count");
        let mut levels = vec![Level { size, texels }];
        while levels.last().unwrap().size.iter().any(|&v| v > 1) {
            let next = levels.last().unwrap().reduce();
            levels.push(next);
        }
        VolumeTexture { levels }
    }

    /// Number of pyramid levels.
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// The filtered value at texture point `p` for a footprint `width` texture units wide
    /// (level λ = log2(width × the largest side), clamped to the pyramid).
    pub fn lookup(&self, p: Vec3, width: f32) -> Vec4 {
        let side = *self.levels[0].size.iter().max().unwrap_or(&1) as f32;
        let lambda = (width * side).max(1e-8).log2();
        let top = (self.levels.len() - 1) as f32;
        let l = lambda.clamp(0.0, top);
        let (l0, t) = (l.floor() as usize, l.fract());
        let a = self.levels[l0].trilinear(p);
        if t == 0.0 || l0 + 1 >= self.levels.len() {
            return a;
        }
        a * (1.0 - t) + self.levels[l0 + 1].trilinear(p) * t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker(n: usize) -> VolumeTexture {
        let texels = (0..n * n * n)
            .map(|i| {
                let (x, y, z) = (i % n, (i / n) % n, i / (n * n));
                Vec4::splat(((x + y + z) % 2) as f32)
            })
            .collect();
        VolumeTexture::new([n, n, n], texels)
    }

    #[test]
    fn texel_centres_read_back_and_wide_footprints_average() {
        let v = checker(8);
        assert_eq!(v.level_count(), 4);
        // The centre of texel (1, 0, 0) at level 0.
        let p = Vec3::new(1.5 / 8.0, 0.5 / 8.0, 0.5 / 8.0);
        assert!((v.lookup(p, 0.0).x - 1.0).abs() < 1e-6);
        // Periodic: one period away reads the same.
        assert!((v.lookup(p + Vec3::ONE, 0.0).x - 1.0).abs() < 1e-6);
        // A footprint of two texels reads level 1, where the checker has averaged to ½.
        assert!((v.lookup(p, 2.0 / 8.0).x - 0.5).abs() < 1e-6);
        // Half-way between texel centres along x: the mean of the two.
        let m = Vec3::new(1.0 / 8.0, 0.5 / 8.0, 0.5 / 8.0);
        assert!((v.lookup(m, 0.0).x - 0.5).abs() < 1e-6);
    }
}
