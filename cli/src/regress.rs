//! `weft regress` (every reference scene rendered anew and checked by the Welch test, with an
//! HTML report) and `weft compare` (two EXR renders side by side, by the numbers).

use crate::progress::terminal_progress;
use std::path::PathBuf;
use weft_render::error::Error;
use weft_render::regress::{check, manifest, reference_files, report, update, Entry};

/// Arguments of `weft regress`.
#[derive(clap::Args, Debug)]
pub struct RegressArgs {
    /// Folder the manifest's scene paths are relative to.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Folder with references.toml and the references (NAME.exr, NAME.var.exr, NAME.json).
    #[arg(long, default_value = "reference")]
    pub reference: PathBuf,
    /// Folder for the report (report.html, report.json, images); created if missing.
    #[arg(long, default_value = "regress-report")]
    pub report: PathBuf,
    /// Only these references, comma-separated names (e.g. cornell,filters/grazing).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Re-render the references at their spp and seed (overwrites them) instead of checking.
    #[arg(long)]
    pub update: bool,
    /// Worker threads (default: one per core); images do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Check only shard I of N (0 ≤ I < N): every Nth of the chosen references, starting with
    /// the Ith, in manifest order, so N machines run a suite between them. Merge their report
    /// folders with --merge.
    #[arg(long, value_parser = crate::render::parse_tile, conflicts_with = "update")]
    pub shard: Option<(usize, usize)>,
    /// Render nothing: merge the reports in these folders (shards' --report folders, each
    /// with its report.json and images) into one report in --report, in manifest order;
    /// exits 1 when any scene failed. A scene in two folders is refused.
    #[arg(long, num_args = 1.., conflicts_with_all = ["update", "shard", "only"])]
    pub merge: Vec<PathBuf>,
}

/// Arguments of `weft compare`.
#[derive(clap::Args, Debug)]
pub struct CompareArgs {
    /// First image (EXR, RGB channels).
    pub a: PathBuf,
    /// Second image (EXR, RGB channels; the reference for relative errors).
    pub b: PathBuf,
    /// Per-pixel variance of A's mean (EXR, RGB); default: A's variance.R/G/B layer if any.
    #[arg(long)]
    pub var_a: Option<PathBuf>,
    /// Per-pixel variance of B's mean (EXR, RGB); default: B's variance.R/G/B layer if any.
    #[arg(long)]
    pub var_b: Option<PathBuf>,
    /// Samples per pixel behind A (sets the Welch degrees of freedom); default: the `spp` in
    /// A's header, which `weft render` writes.
    #[arg(long)]
    pub spp_a: Option<u32>,
    /// Samples per pixel behind B; default: the `spp` in B's header.
    #[arg(long)]
    pub spp_b: Option<u32>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn variance_of(image: &std::path::Path, file: &Option<PathBuf>) -> Result<Option<Vec<f32>>, Error> {
    use weft_render::io::{read_exr_channels, read_rgb_exr};
    Ok(match file {
        Some(f) => Some(read_rgb_exr(f)?.2),
        None => read_exr_channels(image, ["variance.R", "variance.G", "variance.B"])?.map(|x| x.2),
    })
}

/// Samples per pixel behind `image`: `given`, else the `spp` of its weft header.
fn spp_of(image: &std::path::Path, given: Option<u32>, flag: &str) -> Result<u32, Error> {
    if let Some(n) = given {
        return Ok(n);
    }
    let meta = weft_render::io::read_exr_metadata(image)?;
    match meta
        .iter()
        .find(|(k, _)| k == "spp")
        .map(|(_, v)| v.parse::<u32>())
    {
        Some(Ok(n)) if n > 0 => Ok(n),
        Some(_) => Err(Error::file(
            image,
            "the `spp` in its weft header is not a count",
        )),
        None => Err(Error::file(
            image,
            format!("its header has no weft `spp` (not written by `weft render`); give {flag}"),
        )),
    }
}

/// Runs `weft compare`; returns whether the statistical test (if any) passed.
pub fn run_compare(a: &CompareArgs) -> Result<bool, Error> {
    use weft_render::io::read_rgb_exr;
    let (wa, ha, pa) = read_rgb_exr(&a.a)?;
    let (wb, hb, pb) = read_rgb_exr(&a.b)?;
    if (wa, ha) != (wb, hb) {
        return Err(Error::Usage(format!(
            "{} is {wa}x{ha} but {} is {wb}x{hb}",
            a.a.display(),
            a.b.display()
        )));
    }
    let fl = weft_render::metrics::flip(&pb, &pa, wa, ha);
    let mut j = serde_json::json!({
        "a": a.a.display().to_string(), "b": a.b.display().to_string(),
        "rmse": weft_render::metrics::rmse(&pa, &pb), "psnr": weft_render::metrics::psnr(&pa, &pb),
        "ssim": weft_render::metrics::ssim(&pa, &pb, wa, ha), "flip_mean": fl.mean, "flip_p95": fl.p95,
    });
    let (va, vb) = (variance_of(&a.a, &a.var_a)?, variance_of(&a.b, &a.var_b)?);
    let mut passed = true;
    if let (Some(va), Some(vb)) = (&va, &vb) {
        if va.len() != pa.len() || vb.len() != pb.len() {
            return Err(Error::Usage(
                "variance images differ in size from their renders".into(),
            ));
        }
        let spp_a = spp_of(&a.a, a.spp_a, "--spp-a")?;
        let spp_b = spp_of(&a.b, a.spp_b, "--spp-b")?;
        let w = weft_render::metrics::welch::welch(&pa, va, spp_a as f64, &pb, vb, spp_b as f64);
        j["spp_a"] = spp_a.into();
        j["spp_b"] = spp_b.into();
        passed = w.passed;
        j["welch"] = serde_json::to_value(&w).unwrap_or_default();
    }
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&j).unwrap_or_default());
    } else {
        outln!(
            "RMSE {:.6}  PSNR {:.2} dB  SSIM {:.4}  FLIP {:.4} (p95 {:.4})",
            j["rmse"].as_f64().unwrap_or(0.0),
            j["psnr"].as_f64().unwrap_or(0.0),
            j["ssim"].as_f64().unwrap_or(0.0),
            fl.mean,
            fl.p95
        );
        match j.get("welch") {
            Some(w) => outln!(
                "Welch t-test: {:.2}% of pixels pass (need 99.75%), mean relative error {:.4}: {}\n\
                 image-mean z {:+.2} (informative here; `weft regress` also fails beyond ±{})",
                100.0 * w["pass_rate"].as_f64().unwrap_or(0.0),
                w["mean_rel_error"].as_f64().unwrap_or(0.0),
                if passed { "PASS" } else { "FAIL" },
                w["mean_z"].as_f64().unwrap_or(0.0),
                weft_render::metrics::welch::MEAN_Z_LIMIT
            ),
            None => outln!("no variances given: statistical test skipped"),
        }
    }
    Ok(passed)
}

/// Runs `weft regress`; returns whether every scene passed (always true for `--update`).
pub fn run(o: &RegressArgs) -> Result<bool, Error> {
    let threads = o.threads.map(|t| t as usize);
    let entries = manifest::load(&o.reference)?;
    for n in &o.only {
        if !entries.iter().any(|e| &e.name == n) {
            return Err(Error::Usage(format!(
                "--only: `{n}` is not in {}",
                o.reference.join(manifest::FILE_NAME).display()
            )));
        }
    }
    if !o.merge.is_empty() {
        return merge_reports(o, &entries);
    }
    let chosen: Vec<&Entry> = entries
        .iter()
        .filter(|e| o.only.is_empty() || o.only.contains(&e.name))
        .enumerate()
        .filter(|(k, _)| o.shard.is_none_or(|(i, n)| k % n == i))
        .map(|(_, e)| e)
        .collect();
    if o.update {
        for e in chosen {
            let i = update(&o.scenes, &o.reference, e, threads, terminal_progress(true))?;
            eprintln!(
                "{}: {}x{} at {} spp in {:.1} s → {}",
                e.name,
                i.width,
                i.height,
                i.spp,
                i.seconds,
                reference_files(&o.reference, &e.name).0.display()
            );
        }
        return Ok(true);
    }
    std::fs::create_dir_all(&o.report)
        .map_err(|err| Error::file(&o.report, format!("cannot create folder: {err}")))?;
    let mut outcomes = Vec::new();
    for e in chosen {
        let r = check(
            &o.scenes,
            &o.reference,
            &o.report,
            e,
            threads,
            terminal_progress(true),
        )?;
        let what = match (&r.problem, &r.welch) {
            (Some(p), _) => format!("FAIL: {p}"),
            (None, Some(w)) => format!(
                "{}: {:.3}% of pixels pass, image-mean z {:+.2}, mean relative error {:.4}",
                if r.passed { "pass" } else { "FAIL" },
                100.0 * w.pass_rate,
                r.mean_z,
                w.mean_rel_error
            ),
            _ => String::new(),
        };
        eprintln!("{:<24} {what}", e.name);
        outcomes.push(r);
    }
    report::write(&o.report, &outcomes)?;
    let passed = outcomes.iter().filter(|x| x.passed).count();
    eprintln!(
        "{passed} of {} scenes pass; report: {}",
        outcomes.len(),
        o.report.join("report.html").display()
    );
    Ok(passed == outcomes.len())
}

/// `weft regress --merge DIR…`: the shards' reports as one, images copied beside it.
fn merge_reports(o: &RegressArgs, entries: &[Entry]) -> Result<bool, Error> {
    std::fs::create_dir_all(&o.report)
        .map_err(|err| Error::file(&o.report, format!("cannot create folder: {err}")))?;
    let mut outcomes: Vec<(std::path::PathBuf, weft_render::regress::Outcome)> = Vec::new();
    for dir in &o.merge {
        if dir == &o.report {
            return Err(Error::file(dir, "is also the --report folder"));
        }
        for r in report::read(dir)? {
            if let Some((other, _)) = outcomes.iter().find(|(_, x)| x.name == r.name) {
                return Err(Error::file(
                    dir,
                    format!("`{}` is also in {}", r.name, other.display()),
                ));
            }
            outcomes.push((dir.clone(), r));
        }
    }
    let rank = |name: &str| {
        entries
            .iter()
            .position(|e| e.name == name)
            .unwrap_or(usize::MAX)
    };
    outcomes.sort_by_key(|(_, r)| rank(&r.name));
    for (dir, r) in &outcomes {
        for suffix in report::IMAGE_SUFFIXES {
            let file = format!("{}.{suffix}.png", report::stem(&r.name));
            let from = dir.join(&file);
            if from.exists() {
                let bytes =
                    weft_render::io::read_input(&from).map_err(|e| Error::file(&from, e))?;
                weft_render::io::write_bytes(&o.report.join(&file), &bytes)?;
            }
        }
    }
    let outcomes: Vec<_> = outcomes.into_iter().map(|(_, r)| r).collect();
    report::write(&o.report, &outcomes)?;
    let passed = outcomes.iter().filter(|x| x.passed).count();
    eprintln!(
        "{passed} of {} scenes pass (merged from {} reports); report: {}",
        outcomes.len(),
        o.merge.len(),
        o.report.join("report.html").display()
    );
    Ok(passed == outcomes.len())
}
