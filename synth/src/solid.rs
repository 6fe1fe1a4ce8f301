//! Solid texture synthesis from 2D exemplars (Kopf et al. 2007): texture optimization in 3D,
//! where every voxel's three axis-aligned slice neighbourhoods should each look like a
//! neighbourhood of the exemplar seen along that axis. EM as in [`crate::optimize`]: the E-step
//! finds, for slice neighbourhoods (8 × 8, every second voxel along each axis, for each of the
//! three axes), the nearest exemplar neighbourhood; the M-step sets each voxel to the robust
//! (IRLS) weighted mean of all the values those matches propose for it, then the volume's
//! per-channel histograms are matched to the exemplars'. Coarse to fine over `levels`, each
//! level starting from the coarser one upsampled; the volume is periodic in all three axes.
//! Plain EM averages the exemplar's detail away (the mean of some 48 proposals that never
//! agree exactly), and a blurred solid then matches the exemplar's smoothest neighbourhoods
//! and stays blurred. Four things keep the detail: each site's weight is divided by how
//! over-used its exemplar neighbourhood is (Kopf et al.'s index histogram, [`usage_factors`]);
//! the E-step searches with each query's detail boosted by an unsharp mask ([`unsharp`]); each
//! M-step's mean is moved towards the voxels' best proposals until the slices have the
//! exemplar's finest-band detail energy ([`restore_detail`](crate::solid_detail::restore_detail)); and `sharpen_passes` final
//! passes nearly copy each voxel's best-matching proposal ([`sharpen_pass`]). Sites lie on a
//! grid whose phase alternates between iterations ([`Grid`]), so the solid is not layered.
//!
//! Exemplars: one for all three axes, or one per axis — slices orthogonal to x have
//! (u, v) = (y, z), to y (x, z), to z (x, y) ([`Volume::slice`]). Parameters: `iterations`
//! per level (default 3), `levels` (default 3), `sharpen_passes` (default 1).

use crate::em::{match_histograms, Level, ROBUST};
use crate::solid_detail::{detail_target, restore_detail};
use crate::volume::Volume;
use crate::{Error, Image, Options, Result};
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

/// Solid synthesis parameters.
#[derive(Clone, Copy, Debug)]
pub struct Solid {
    /// EM iterations per level.
    pub iterations: usize,
    /// Pyramid levels, coarse to fine.
    pub levels: usize,
    /// Sharpening passes at the finest level (see [`sharpen_pass`]).
    pub sharpen_passes: usize,
}

impl Default for Solid {
    fn default() -> Self {
        Solid {
            iterations: 3,
            levels: 3,
            sharpen_passes: 1,
        }
    }
}

impl Solid {
    /// Solid synthesis from parameters `iterations`, `levels` and `sharpen_passes` (defaults:
    /// [`Default`]).
    pub fn from_params(p: &mut crate::params::Params) -> Result<Self> {
        let d = Self::default();
        Ok(Solid {
            iterations: p.usize("iterations", d.iterations)?,
            levels: p.usize("levels", d.levels)?,
            sharpen_passes: p.usize("sharpen_passes", d.sharpen_passes)?,
        })
    }
}

/// Slice neighbourhood side.
const N: usize = 8;
/// Sizes a solid may have along each axis.
pub const SIDES: std::ops::RangeInclusive<usize> = 32..=256;

/// Voxel (x, y, z) of the slice orthogonal to `axis` at in-plane offset (i, j) from `at`.
fn in_slice(axis: usize, at: [usize; 3], i: usize, j: usize, size: [usize; 3]) -> [usize; 3] {
    let [x, y, z] = at;
    let p = match axis {
        0 => [x, y + i, z + j],
        1 => [x + i, y, z + j],
        _ => [x + i, y + j, z],
    };
    [p[0] % size[0], p[1] % size[1], p[2] % size[2]]
}

fn slice_neighbourhood(v: &Volume, axis: usize, at: [usize; 3]) -> Vec<f32> {
    let size = [v.width, v.height, v.depth];
    let mut out = Vec::with_capacity(N * N * v.channels);
    for j in 0..N {
        for i in 0..N {
            let [x, y, z] = in_slice(axis, at, i, j, size);
            out.extend_from_slice(v.voxel(x, y, z));
        }
    }
    out
}

/// Strength of the unsharp mask on E-step queries (see [`unsharp`]).
pub const QUERY_UNSHARP: f32 = 1.0;

/// A slice neighbourhood (N × N, `ch` channels) with its detail boosted for the search:
/// q + [`QUERY_UNSHARP`] · (q − its 3 × 3 box mean, clipped at the border). A solid blurred by
/// the M-step's averaging finds its nearest exemplar neighbourhoods among the exemplar's
/// smoothest, copies their smoothness and stays blurred; searching with the detail restored
/// finds the neighbourhoods the blur came from. Measured before [`restore_detail`] (64³,
/// seed 2, finest-band sharpness): the gravel resized to 160² 0.59–0.63 → 0.74–0.80 (strength
/// 3: 0.86–0.93, with p99 coherence 0.12 against 0.11); with it, a 256² crop of the gravel
/// 0.80–0.82 → 1.07–1.09.
fn unsharp(q: &[f32], ch: usize) -> Vec<f32> {
    let n = N as i32;
    let mut out = q.to_vec();
    for j in 0..n {
        for i in 0..n {
            for c in 0..ch {
                let (mut acc, mut k) = (0.0f32, 0.0f32);
                for dj in -1..=1 {
                    for di in -1..=1 {
                        let (x, y) = (i + di, j + dj);
                        if x >= 0 && y >= 0 && x < n && y < n {
                            acc += q[((y * n + x) as usize) * ch + c];
                            k += 1.0;
                        }
                    }
                }
                let p = ((j * n + i) as usize) * ch + c;
                out[p] = q[p] + QUERY_UNSHARP * (q[p] - acc / k);
            }
        }
    }
    out
}

/// Where an E-step places its slice neighbourhoods. In-plane they are every second voxel (each
/// voxel is covered by 16 of each plane through it); along the slice's normal either every
/// second voxel too, from `phase` (0 or 1, alternated between iterations so no set of planes
/// is favoured), or every voxel (`Dense`, twice the searches). A fixed sparse grid layers the
/// solid: planes holding sites of their own axis get 16 more in-plane proposals than the
/// planes between, and nearest upsampling carries that to period 4 — measured on the gravel
/// at 160², 64³, finest-band sharpness cycling 0.78, 1.00, 0.85, 1.4 along every axis.
#[derive(Clone, Copy, Debug)]
enum Grid {
    Sparse { phase: usize },
    Dense,
}

/// Every slice-neighbourhood site of one E-step (each axis, on `grid`) and its nearest
/// exemplar neighbourhood with the distance, in a fixed order.
type Matches = (Vec<(usize, [usize; 3])>, Vec<((usize, usize), f64)>);

fn e_step<'a>(
    vol: &Volume,
    for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
    grid: Grid,
) -> Matches {
    let size = [vol.width, vol.height, vol.depth];
    let (normal_step, phase) = match grid {
        Grid::Sparse { phase } => (2, phase),
        Grid::Dense => (1, 0),
    };
    let sites: Vec<(usize, [usize; 3])> = (0..3)
        .flat_map(|axis| {
            let step = move |a: usize| if a == axis { normal_step } else { 2 };
            (phase..size[2]).step_by(step(2)).flat_map(move |z| {
                (phase..size[1]).step_by(step(1)).flat_map(move |y| {
                    (phase..size[0])
                        .step_by(step(0))
                        .map(move |x| (axis, [x, y, z]))
                })
            })
        })
        .collect();
    let matches = sites
        .par_iter()
        .map(|&(axis, at)| {
            for_axis(axis).nearest(&unsharp(&slice_neighbourhood(vol, axis, at), vol.channels))
        })
        .collect();
    (sites, matches)
}

/// Exponent of the sharpening passes' weights (see [`sharpen_pass`]).
pub const SHARPEN_EXPONENT: f64 = 32.0;

/// A final pass at the finest level: one more E-step, on the dense grid (every plane along
/// each slice's normal), then each voxel becomes the mean of the exemplar values its covering
/// slice neighbourhoods (of all three axes) propose, weighted by ((d_min + ε) / (d + ε))^
/// [`SHARPEN_EXPONENT`], d a proposal's neighbourhood distance and d_min the voxel's best —
/// nearly a copy of the best-matching proposal — and [`restore_detail`] as in the EM
/// iterations. A hard copy of the best proposal scatters voxels from neighbourhoods of
/// different axes (sharpness 1.1–1.3 with 2 passes: noise); measured on the pebbles without
/// [`usage_factors`], exponents 2, 8, 16 and 32 gave 0.23, 0.37, 0.56 and 0.78, and the
/// proposal nearest the mean 0.25. Deterministic: sums in site order.
fn sharpen_pass<'a>(
    vol: &Volume,
    for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
    detail: f64,
) -> Volume {
    let (sites, matches) = e_step(vol, for_axis, Grid::Dense);
    let (dmin, best) = best_proposals(vol, &sites, &matches, for_axis);
    let soft = weighted_mean(vol, &sites, &matches, for_axis, &|_, p, d| {
        ((dmin[p] + 1e-3) / (d + 1e-3)).powf(SHARPEN_EXPONENT)
    });
    restore_detail(soft, &best, detail)
}

/// Each voxel's best proposal (the value its nearest-matching covering neighbourhood
/// proposes, the first in site order on a tie) and that neighbourhood's distance.
fn best_proposals<'a>(
    vol: &Volume,
    sites: &[(usize, [usize; 3])],
    matches: &[((usize, usize), f64)],
    for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
) -> (Vec<f64>, Volume) {
    let ch = vol.channels;
    let mut dmin = vec![f64::INFINITY; vol.width * vol.height * vol.depth];
    let mut best = vol.clone();
    for_each_proposal(vol, sites, matches, for_axis, &mut |_, p, v, d| {
        if d < dmin[p] {
            dmin[p] = d;
            best.data[p * ch..(p + 1) * ch].copy_from_slice(v);
        }
    });
    (dmin, best)
}

/// A visitor of proposals: (site, voxel, proposed value, distance).
type Visit<'v> = dyn FnMut(usize, usize, &[f32], f64) + 'v;

/// Calls `f(site, voxel, proposed value, distance)` for every voxel of every matched site's
/// slice neighbourhood, in site order (so sums over it are deterministic).
fn for_each_proposal<'a>(
    vol: &Volume,
    sites: &[(usize, [usize; 3])],
    matches: &[((usize, usize), f64)],
    for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
    f: &mut Visit,
) {
    let size = [vol.width, vol.height, vol.depth];
    for (k, (&(axis, at), &((zx, zy), d))) in sites.iter().zip(matches).enumerate() {
        let ex = for_axis(axis).ex;
        for j in 0..N {
            for i in 0..N {
                let [x, y, z] = in_slice(axis, at, i, j, size);
                let p = (z * vol.height + y) * vol.width + x;
                f(k, p, ex.pixel(zx + i, zy + j), d);
            }
        }
    }
}

/// The M-step: each voxel the mean of its proposals weighted by `weight(site, voxel,
/// distance)`; a voxel no proposal weighs keeps its value.
fn weighted_mean<'a>(
    vol: &Volume,
    sites: &[(usize, [usize; 3])],
    matches: &[((usize, usize), f64)],
    for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
    weight_of: &dyn Fn(usize, usize, f64) -> f64,
) -> Volume {
    let (ch, n) = (vol.channels, vol.width * vol.height * vol.depth);
    let mut sum = vec![0.0f64; n * ch];
    let mut weight = vec![0.0f64; n];
    for_each_proposal(vol, sites, matches, for_axis, &mut |k, p, v, d| {
        let w = weight_of(k, p, d);
        weight[p] += w;
        for (c, &e) in v.iter().enumerate() {
            sum[p * ch + c] += w * e as f64;
        }
    });
    let mut next = vol.clone();
    for p in 0..n {
        if weight[p] > 0.0 {
            for c in 0..ch {
                next.data[p * ch + c] = (sum[p * ch + c] / weight[p]) as f32;
            }
        }
    }
    next
}

/// Kopf et al.'s index-histogram weighting: a site whose match is an exemplar neighbourhood
/// used more often than a uniform use of the exemplar would give (`count` against `expected`)
/// has its weight divided by 1 + (count / expected − 1). Without it the optimisation settles
/// on the few smooth neighbourhoods that match an average best, and the solid washes out.
fn usage_factors<'a>(
    sites: &[(usize, [usize; 3])],
    matches: &[((usize, usize), f64)],
    for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
) -> Vec<f64> {
    // Counts per exemplar (keyed by its address: one exemplar may serve all three axes).
    let mut counts: Vec<(*const Image, usize, Vec<u32>)> = Vec::new();
    let slot = |counts: &mut Vec<(*const Image, usize, Vec<u32>)>, axis: usize| -> usize {
        let ex = for_axis(axis).ex as *const Image;
        if let Some(i) = counts.iter().position(|c| c.0 == ex) {
            return i;
        }
        let e = for_axis(axis).ex;
        let nx = e.width - N + 1;
        counts.push((ex, nx, vec![0; nx * (e.height - N + 1)]));
        counts.len() - 1
    };
    let mut which = Vec::with_capacity(sites.len());
    for (&(axis, _), &((zx, zy), _)) in sites.iter().zip(matches) {
        let s = slot(&mut counts, axis);
        let i = zy * counts[s].1 + zx;
        counts[s].2[i] += 1;
        which.push((s, i));
    }
    let uses: Vec<f64> = counts
        .iter()
        .map(|c| c.2.iter().map(|&n| n as f64).sum::<f64>() / c.2.len() as f64)
        .collect();
    which
        .iter()
        .map(|&(s, i)| {
            let over = counts[s].2[i] as f64 / uses[s] - 1.0;
            1.0 / (1.0 + over.max(0.0))
        })
        .collect()
}

/// `v` upsampled to `size` by nearest voxel.
fn upsample(v: &Volume, size: [usize; 3]) -> Volume {
    let mut out = Volume::new(size[0], size[1], size[2], v.channels);
    let c = v.channels;
    for z in 0..size[2] {
        for y in 0..size[1] {
            for x in 0..size[0] {
                let src = v.voxel(
                    x * v.width / size[0],
                    y * v.height / size[1],
                    z * v.depth / size[2],
                );
                let i = out.index(x, y, z);
                out.data[i..i + c].copy_from_slice(src);
            }
        }
    }
    out
}

impl Solid {
    /// A `size[0]` × `size[1]` × `size[2]` solid texture from one exemplar (all axes) or three
    /// (for the slices orthogonal to x, y and z), all with the same channels.
    pub fn synthesize(&self, exemplars: &[Image], size: [usize; 3], o: &Options) -> Result<Volume> {
        if !(exemplars.len() == 1 || exemplars.len() == 3) {
            return Err(Error::Param(format!(
                "{} exemplars: give one, or three (for the x, y and z slices)",
                exemplars.len()
            )));
        }
        if let Some(s) = size.iter().find(|&&s| !SIDES.contains(&s)) {
            return Err(Error::Param(format!(
                "solid side {s} must be in {}..={}",
                SIDES.start(),
                SIDES.end()
            )));
        }
        let channels = exemplars[0].channels as u64;
        let voxels = size.iter().map(|&s| s as u64).product::<u64>();
        // The volume, its candidate maps and the pyramid above it.
        crate::memory::check(
            &format!("a {}×{}×{} solid", size[0], size[1], size[2]),
            crate::memory::bytes_of(voxels, (channels * 4 + 16) * 3),
        )
        .map_err(Error::Param)?;
        if self.iterations == 0 || self.levels == 0 {
            return Err(Error::Param(
                "iterations and levels must be at least 1".into(),
            ));
        }
        let ch = exemplars[0].channels;
        for e in exemplars {
            if e.channels != ch {
                return Err(Error::Param("the exemplars' channel counts differ".into()));
            }
            if e.width < 2 * N || e.height < 2 * N {
                return Err(Error::Param(format!(
                    "the {}x{} exemplar is too small: solid needs at least {s}x{s}",
                    e.width,
                    e.height,
                    s = 2 * N
                )));
            }
        }
        // Pyramids, finest first: each exemplar, and the volume's size.
        let mut exs: Vec<Vec<Image>> = vec![exemplars.to_vec()];
        let mut sizes = vec![size];
        while exs.len() < self.levels {
            let last = exs.last().unwrap();
            let s = *sizes.last().unwrap();
            let small = last
                .iter()
                .any(|e| e.width / 2 < 2 * N || e.height / 2 < 2 * N);
            if small || s.iter().any(|&v| v / 2 < 2 * N) {
                break;
            }
            exs.push(last.iter().map(|e| e.gaussian_half()).collect());
            sizes.push(s.map(|v| v / 2));
        }
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(o.seed);
        let coarse = sizes.last().unwrap();
        let mut vol = Volume::new(coarse[0], coarse[1], coarse[2], ch);
        let first = &exs.last().unwrap()[0];
        for p in vol.data.chunks_exact_mut(ch) {
            let (x, y) = (
                rng.gen_range(0..first.width),
                rng.gen_range(0..first.height),
            );
            p.copy_from_slice(first.pixel(x, y));
        }
        let total = (exs.len() * self.iterations + self.sharpen_passes) as f32;
        let mut done = 0;
        for l in (0..exs.len()).rev() {
            if [vol.width, vol.height, vol.depth] != sizes[l] {
                vol = upsample(&vol, sizes[l]);
            }
            let levels: Vec<Level> = exs[l].iter().map(|e| Level::new(e, N)).collect();
            let for_axis = |a: usize| &levels[if levels.len() == 3 { a } else { 0 }];
            let detail = detail_target(&exs[l]);
            // The histogram target: every exemplar's values together.
            let all = Image {
                width: exs[l].iter().map(|e| e.width * e.height).sum(),
                height: 1,
                channels: ch,
                data: exs[l].iter().flat_map(|e| e.data.iter().copied()).collect(),
            };
            for _ in 0..self.iterations {
                vol = self.iterate(&vol, &for_axis, &all, detail, done % 2);
                done += 1;
                o.report(done as f32 / total);
            }
            if l == 0 {
                for _ in 0..self.sharpen_passes {
                    vol = sharpen_pass(&vol, &for_axis, detail);
                    done += 1;
                    o.report(done as f32 / total);
                }
            }
        }
        Ok(vol)
    }

    /// One EM iteration.
    fn iterate<'a>(
        &self,
        vol: &Volume,
        for_axis: &(dyn Fn(usize) -> &'a Level<'a> + Sync),
        histogram: &Image,
        detail: f64,
        phase: usize,
    ) -> Volume {
        let ch = vol.channels;
        let (sites, matches) = e_step(vol, for_axis, Grid::Sparse { phase });
        let usage = usage_factors(&sites, &matches, for_axis);
        let next = weighted_mean(vol, &sites, &matches, for_axis, &|k, _, d| {
            (d + 1e-3).powf(ROBUST - 2.0) * usage[k]
        });
        let (_, best) = best_proposals(vol, &sites, &matches, for_axis);
        let mut next = restore_detail(next, &best, detail);
        let n = next.width * next.height * next.depth;
        let mut flat = Image {
            width: n,
            height: 1,
            channels: ch,
            data: std::mem::take(&mut next.data),
        };
        match_histograms(&mut flat, histogram);
        next.data = flat.data;
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slices_wrap_and_follow_their_axes() {
        let size = [4, 5, 6];
        assert_eq!(in_slice(0, [1, 4, 5], 1, 1, size), [1, 0, 0]);
        assert_eq!(in_slice(1, [3, 2, 0], 2, 3, size), [1, 2, 3]);
        assert_eq!(in_slice(2, [0, 0, 5], 1, 2, size), [1, 2, 5]);
    }

    /// Mean finest-band energy of every slice of `v` along all three axes.
    #[test]
    fn keeps_the_exemplar_histogram_and_is_seeded() {
        let mut e = Image::new(32, 32, 1);
        for (i, v) in e.data.iter_mut().enumerate() {
            *v = ((i * 7919) % 101) as f32 / 100.0;
        }
        let s = Solid {
            iterations: 1,
            levels: 1,
            sharpen_passes: 0,
        };
        let o = Options {
            seed: 4,
            ..Default::default()
        };
        let v = s.synthesize(&[e.clone()], [32, 32, 32], &o).unwrap();
        assert_eq!(v, s.synthesize(&[e.clone()], [32, 32, 32], &o).unwrap());
        // Histogram matched: the volume's sorted values are the exemplar's, 32 times over.
        let mut a = v.data.clone();
        a.sort_by(f32::total_cmp);
        let mut b = e.data.clone();
        b.sort_by(f32::total_cmp);
        assert!((0..a.len()).all(|i| a[i] == b[i / 32]));
    }
}
