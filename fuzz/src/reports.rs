//! Fuzz seeds and readers for the reports shards leave for a merge: `weft regress --shard`'s
//! `report.json` and `weft filters --shard`'s `shard.json`.

use std::path::Path;

/// A regress report with a passing and a failing scene, and a filters shard record of two
/// runs and two frames, as the shards write them.
pub(crate) fn seeds(_root: &Path) -> Vec<Vec<u8>> {
    let regress = r#"{
  "weft": "0.1.0",
  "scenes": [
    {"name": "cornell", "scene": "scenes/cornell.toml", "passed": true, "problem": null,
     "welch": {"pass_rate": 0.9991, "alpha_per_test": 1.2e-7, "passed": true,
               "mean_rel_error": 0.0012, "mean_z": 0.7},
     "mean_z": 0.7, "rmse": 0.004, "psnr": 48.1, "ssim": 0.998, "flip_mean": 0.01,
     "spp": [64, 1024], "seconds": [0.8, 12.5], "size": [64, 64]},
    {"name": "dir/biased", "scene": "scenes/biased.toml", "passed": false,
     "problem": "the image mean is 9.1 standard errors from the reference's", "welch": null,
     "mean_z": 9.1, "rmse": 0.04, "psnr": null, "ssim": 0.91, "flip_mean": 0.2,
     "spp": [16, 256], "seconds": [0.1, 2.0], "size": [32, 16]}
  ]
}"#;
    let run = r#"{"render_s": 0.25, "lookups": 1536, "texels": 9000, "max_texels": 40, "probes": 1600, "clamped": 3}"#;
    let shard = format!(
        r#"{{
  "header": {{"scene": "scenes/filters/grazing.toml", "width": 48, "height": 32, "spp": 16,
    "scene_sampler": "sobol", "gt_spp": 256, "frames": 2, "motion": "dolly",
    "runs": [["ewa", "center"], ["bilinear", "sobol"]]}},
  "shard": 1, "of": 3,
  "ground_truth": {run},
  "runs": [{run}, {run}]
}}"#
    );
    vec![regress.as_bytes().to_vec(), shard.into_bytes()]
}

/// Reads the input as both kinds of report, as the merges do (`regress --merge`,
/// `filters --merge`); the filters merge then looks for its parts, which are absent.
pub(crate) fn run(file: &Path) -> Result<(), String> {
    let bytes = std::fs::read(file).map_err(|e| e.to_string())?;
    let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
    std::fs::write(dir.path().join("report.json"), &bytes).map_err(|e| e.to_string())?;
    std::fs::write(dir.path().join("shard.json"), &bytes).map_err(|e| e.to_string())?;
    let regress = weft_render::regress::report::read(dir.path()).map(drop);
    // The merge reads the record, then fails on the first absent part: what counts as read
    // is the record itself.
    let _ = weft_render::evaluate::shard::merge_shards(
        &[dir.path().to_owned()],
        &dir.path().join("merged"),
    );
    let shard = weft_render::evaluate::shard::parse_record(&bytes).map(drop);
    match (regress, shard) {
        (Err(a), Err(b)) => Err(format!("{a}; {b}")),
        _ => Ok(()),
    }
}
