//! A filter evaluation split over machines (`weft filters --shard I/N`, then `--merge`).
//!
//! The ground truth dominates an evaluation's cost (thousands of samples per pixel against
//! the filters' few), so a shard is not a subset of the filters but a band of the image's rows
//! ([`Crop::tile`]): shard I renders band I of the ground truth and of every (filter, sampler)
//! run, every frame, and writes each as an EXR part plus `shard.json` (the evaluation's
//! [`Header`] and frame 0's times and texel counts). The merge checks that the shards belong
//! to one evaluation and cover it once, assembles each image with [`crate::io::merge`] (so
//! the images are bit-identical to an unsplit evaluation's), and scores them as
//! [`super::evaluate`] does. Render times and lookup counts are summed over the shards; the
//! metrics need the whole images (SSIM windows and FLIP cross band edges), so they are
//! computed only at the merge.

use super::{plan, render_all, score, EvalOptions, Gathered, Header, Report, Sampling};
use crate::error::{Error, Result};
use crate::render::{Crop, RenderOutput};
use crate::texture::{FilterKind, FilterStats};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The file a shard writes beside its parts.
pub const SHARD_FILE: &str = "shard.json";

/// Frame 0's figures of one render of a shard, summed at the merge.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartStats {
    /// Render time, seconds.
    pub render_s: f64,
    /// The render's lookup counters for its filter (written beside `render_s`).
    #[serde(flatten)]
    pub lookups: FilterStats,
}

impl PartStats {
    fn of(out: &RenderOutput, f: FilterKind) -> Self {
        PartStats {
            render_s: out.stats.wall.as_secs_f64(),
            lookups: out.stats.filters[f as usize],
        }
    }
}

/// What `shard.json` holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardRecord {
    /// The evaluation this shard is part of.
    pub header: Header,
    /// This shard's index, 0-based.
    pub shard: usize,
    /// How many shards the evaluation was split into.
    pub of: usize,
    /// The ground truth's frame-0 figures.
    pub ground_truth: PartStats,
    /// Each run's frame-0 figures, in the header's run order.
    pub runs: Vec<PartStats>,
}

/// The part file of one image of one frame: `ground_truth_f0.exr`, `ewa_center_f3.exr`, ….
pub fn part_name(stem: &str, frame: usize) -> String {
    format!("{stem}_f{frame}.exr")
}

fn stem_of(header: &Header, run: Option<usize>) -> String {
    match run {
        None => "ground_truth".into(),
        Some(i) => format!("{}_{}", header.runs[i][0], header.runs[i][1]),
    }
}

/// Renders shard `i` of `n` of the evaluation of `scene_path` into `out_dir`.
pub fn evaluate_shard(
    scene_path: &Path,
    out_dir: &Path,
    opts: &EvalOptions,
    (i, n): (usize, usize),
) -> Result<ShardRecord> {
    let mut plan = plan(scene_path, out_dir, opts)?;
    let header = plan.header.clone();
    if n == 0 || i >= n || n > header.height {
        return Err(Error::Usage(format!(
            "shard {i}/{n}: needs 0 ≤ I < N ≤ the image's {} rows",
            header.height
        )));
    }
    let crop = Crop::tile(i, n, header.width, header.height);
    let mut record = ShardRecord {
        header: header.clone(),
        shard: i,
        of: n,
        ground_truth: PartStats::default(),
        runs: vec![PartStats::default(); header.runs.len()],
    };
    let kinds: Vec<FilterKind> = plan.runs.iter().map(|r| r.0).collect();
    render_all(&mut plan, opts, Some(crop), |k, run, out| {
        let stem = stem_of(&header, run);
        // The metadata names the image, so that the merge refuses parts of different ones.
        let meta = vec![
            ("evaluation".to_string(), header.scene.clone()),
            ("image".to_string(), stem.clone()),
            ("frame".to_string(), k.to_string()),
        ];
        let path = out_dir.join(part_name(&stem, k));
        crate::io::output::write_with_metadata(&out, &path, &meta)?;
        if k == 0 {
            match run {
                None => record.ground_truth = PartStats::of(&out, FilterKind::Bilinear),
                Some(r) => record.runs[r] = PartStats::of(&out, kinds[r]),
            }
        }
        Ok(())
    })?;
    let path = out_dir.join(SHARD_FILE);
    let text =
        serde_json::to_string_pretty(&record).map_err(|e| Error::file(&path, e.to_string()))?;
    crate::io::write_bytes(&path, text.as_bytes())?;
    Ok(record)
}

/// Reads a shard's `shard.json` from its folder.
pub fn read_record(dir: &Path) -> Result<ShardRecord> {
    let path = dir.join(SHARD_FILE);
    let bytes = crate::io::read_input(&path).map_err(|e| Error::file(&path, e.to_string()))?;
    parse_record(&bytes).map_err(|e| Error::file(&path, e))
}

/// Parses a `shard.json`'s bytes, checking what the merge relies on.
pub fn parse_record(bytes: &[u8]) -> std::result::Result<ShardRecord, String> {
    let r: ShardRecord = serde_json::from_slice(bytes)
        .map_err(|e| format!("not a weft filters shard record: {e}"))?;
    if r.of == 0 || r.shard >= r.of {
        return Err(format!(
            "shard {} of {}: needs 0 ≤ shard < of",
            r.shard, r.of
        ));
    }
    if r.runs.len() != r.header.runs.len() {
        return Err(format!(
            "{} run figures for {} runs",
            r.runs.len(),
            r.header.runs.len()
        ));
    }
    if r.header.frames == 0 || r.header.width == 0 || r.header.height == 0 {
        return Err("no frames or an empty image".into());
    }
    Ok(r)
}

fn runs_of(header: &Header) -> std::result::Result<Vec<(FilterKind, Sampling)>, String> {
    header
        .runs
        .iter()
        .map(|[f, s]| Ok((f.parse()?, Sampling::new(s.parse()?, header.spp))))
        .collect()
}

/// Merges the shards in `dirs` (every shard of one evaluation, in any order) into the report
/// an unsplit evaluation would have written to `out_dir`.
pub fn merge_shards(dirs: &[PathBuf], out_dir: &Path) -> Result<Report> {
    let records: Vec<ShardRecord> = dirs.iter().map(|d| read_record(d)).collect::<Result<_>>()?;
    let Some(head) = records.first() else {
        return Err(Error::Usage("--merge needs the shards' folders".into()));
    };
    let file = |k: usize| dirs[k].join(SHARD_FILE);
    if head.of > dirs.len() {
        return Err(Error::Usage(format!(
            "shards are missing from the merge: the evaluation has {} shards, {} folders were given",
            head.of,
            dirs.len()
        )));
    }
    let mut seen = vec![None; head.of];
    for (k, r) in records.iter().enumerate() {
        if r.header != head.header || r.of != head.of {
            return Err(Error::file(
                &file(k),
                format!(
                    "is a shard of another evaluation than {} (scene, size, spp, frames or runs differ, or the shard count)",
                    file(0).display()
                ),
            ));
        }
        if let Some(j) = seen[r.shard].replace(k) {
            return Err(Error::file(
                &file(k),
                format!("is shard {} again: so is {}", r.shard, file(j).display()),
            ));
        }
    }
    let header = &head.header;
    let runs = runs_of(header).map_err(|e| Error::file(&file(0), e))?;
    std::fs::create_dir_all(out_dir)
        .map_err(|e| Error::file(out_dir, format!("cannot create the report folder: {e}")))?;
    let mut got = Gathered::new(runs.len());
    for k in 0..header.frames as usize {
        for run in std::iter::once(None).chain((0..runs.len()).map(Some)) {
            let stem = stem_of(header, run);
            let parts: Vec<PathBuf> = dirs.iter().map(|d| d.join(part_name(&stem, k))).collect();
            let (mut out, _) = crate::io::merge::merge(&parts)?;
            if (out.width, out.height) != (header.width, header.height) {
                return Err(Error::file(
                    &parts[0],
                    format!(
                        "is part of a {}x{} image, the evaluation's is {}x{}",
                        out.width, out.height, header.width, header.height
                    ),
                ));
            }
            if run.is_none() && header.frames > 1 {
                crate::io::output::write(&out, &out_dir.join(format!("ground_truth_f{k}.exr")))?;
            }
            if k == 0 {
                let (f, stats): (FilterKind, Vec<PartStats>) = match run {
                    None => (
                        FilterKind::Bilinear,
                        records.iter().map(|r| r.ground_truth).collect(),
                    ),
                    Some(i) => (runs[i].0, records.iter().map(|r| r.runs[i]).collect()),
                };
                let mut sum = FilterStats::default();
                let mut wall = 0.0;
                for s in &stats {
                    wall += s.render_s;
                    sum.merge(&s.lookups);
                }
                out.stats.filters[f as usize] = sum;
                out.stats.wall = Duration::from_secs_f64(wall.max(0.0));
            }
            got.add(k, run, out);
        }
    }
    score(header, &runs, got, out_dir)
}
