//! `weft regress`: renders every scene of the reference manifest, compares it with its
//! reference by the per-pixel Welch test (the one Mitsuba 3 runs on itself), and writes an
//! HTML report; `--update` re-renders the references themselves.
//!
//! A reference `NAME` is three files in the reference folder: `NAME.exr` (the mean, RGB),
//! `NAME.var.exr` (per-pixel variance of that mean, RGB, from the sample moments) and
//! `NAME.json` (how it was made: spp, seed, size, seconds, weft's version). A fourth,
//! `NAME.xyzvar.exr`, holds the variance of the mean in CIE XYZ (in its R, G, B channels) for
//! `reference/crosscheck.py`: Mitsuba's `moment` integrator records XYZ moments.

pub mod manifest;
pub mod report;

use crate::accel::Accel;
use crate::error::{Error, Result};
use crate::film::Aovs;
use crate::io::read_rgb_exr;
use crate::metrics::welch::{same_renderer_mean_z, welch_map, WelchResult, MEAN_Z_LIMIT};
use crate::render::{render, RenderOptions};
use crate::scene::{Overrides, PixelFilter, Scene};
pub use manifest::Entry;
use std::path::{Path, PathBuf};

/// What `NAME.json` records about a reference.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RefInfo {
    /// The scene file, relative to the scenes folder.
    pub scene: String,
    /// Samples per pixel.
    pub spp: u32,
    /// Seed.
    pub seed: u64,
    /// Image size.
    pub width: usize,
    /// Image size.
    pub height: usize,
    /// Render time, seconds (render loop only).
    pub seconds: f64,
    /// Worker threads used.
    pub threads: usize,
    /// The weft version that rendered it.
    pub weft: String,
    /// Texture-filter override, if any.
    pub filter: Option<String>,
    /// Content hash of each image file of the reference (file name → FNV-1a 64, hex), written
    /// with them in one update: a file that disagrees is from another update (an interrupted
    /// one) and the reference is refused.
    #[serde(default)]
    pub files: std::collections::BTreeMap<String, String>,
}

/// The content hash [`RefInfo::files`] records.
pub fn content_hash(bytes: &[u8]) -> String {
    format!("{:016x}", crate::scene::synth_texture::fnv1a(&[bytes]))
}

/// Checks that `file` (of a reference described by `info`) has the bytes `info` recorded.
fn verify(info: &RefInfo, file: &Path, bytes: &[u8]) -> Result<()> {
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    match info.files.get(&name) {
        Some(h) if *h == content_hash(bytes) => Ok(()),
        Some(_) => Err(Error::file(
            file,
            "does not match the hash its reference's JSON records (a mixed reference, from an interrupted update?); re-run `weft regress --update` for it",
        )),
        None => Err(Error::file(
            file,
            "its reference's JSON records no hash for it; re-run `weft regress --update` for it",
        )),
    }
}

/// One scene rendered: the mean image, the variance of its mean, and timing.
pub struct Rendered {
    /// Width.
    pub width: usize,
    /// Height.
    pub height: usize,
    /// RGB means.
    pub mean: Vec<f32>,
    /// RGB variances of the means.
    pub var: Vec<f32>,
    /// CIE XYZ variances of the means (for the Mitsuba cross-check).
    pub var_xyz: Vec<f32>,
    /// Render time, seconds.
    pub seconds: f64,
}

/// Renders `e` from `scenes` at (`spp`, `seed`) with the variance layer, the box filter and
/// the independent sampler.
pub fn render_entry(
    scenes: &Path,
    e: &Entry,
    spp: u32,
    seed: u64,
    threads: Option<usize>,
    progress: Option<crate::progress::Progress>,
) -> Result<Rendered> {
    let o = Overrides {
        spp: Some(spp),
        seed: Some(seed),
        filter: e.filter,
        pixel_filter: Some(PixelFilter::Box),
        // The Welch test needs unbiased per-pixel variances: independent samples only.
        sampler: Some(crate::sampler::SamplerKind::Independent),
        ..Default::default()
    };
    let scene = Scene::load_with(&scenes.join(&e.path), &o)?;
    let accel = Accel::build(&scene);
    let aovs = Aovs {
        variance: true,
        variance_xyz: true,
        ..Default::default()
    };
    let out = render(
        &scene,
        &accel,
        &RenderOptions {
            crop: None,
            threads,
            aovs,
            progress,
        },
    );
    let c = out.channels(); // RGB, variance, variance_xyz
    let (mut mean, mut var, mut var_xyz) = (Vec::new(), Vec::new(), Vec::new());
    for px in out.pixels.chunks_exact(c) {
        mean.extend_from_slice(&px[..3]);
        var.extend_from_slice(&px[3..6]);
        var_xyz.extend_from_slice(&px[6..9]);
    }
    Ok(Rendered {
        width: out.width,
        height: out.height,
        mean,
        var,
        var_xyz,
        seconds: out.stats.wall.as_secs_f64(),
    })
}

/// The three files of reference `name` in `dir`.
pub fn reference_files(dir: &Path, name: &str) -> (PathBuf, PathBuf, PathBuf) {
    (
        dir.join(format!("{name}.exr")),
        dir.join(format!("{name}.var.exr")),
        dir.join(format!("{name}.json")),
    )
}

/// Renders reference `e` at its spp and seed and writes its four files as one update
/// (`NAME.exr`, `NAME.var.exr`, `NAME.xyzvar.exr`, then `NAME.json` with their hashes).
pub fn update(
    scenes: &Path,
    refs: &Path,
    e: &Entry,
    threads: Option<usize>,
    progress: Option<crate::progress::Progress>,
) -> Result<RefInfo> {
    let r = render_entry(scenes, e, e.spp, e.seed, threads, progress)?;
    let (img, var, json) = reference_files(refs, &e.name);
    if let Some(parent) = img.parent() {
        std::fs::create_dir_all(parent)
            .map_err(|err| Error::file(parent, format!("cannot create folder: {err}")))?;
    }
    let xyz = refs.join(format!("{}.xyzvar.exr", e.name));
    let images = [
        (
            &img,
            crate::io::output::encode_rgb_exr(r.width, r.height, r.mean)?,
        ),
        (
            &var,
            crate::io::output::encode_rgb_exr(r.width, r.height, r.var)?,
        ),
        (
            &xyz,
            crate::io::output::encode_rgb_exr(r.width, r.height, r.var_xyz)?,
        ),
    ];
    let info = RefInfo {
        scene: e.path.clone(),
        spp: e.spp,
        seed: e.seed,
        width: r.width,
        height: r.height,
        seconds: r.seconds,
        threads: threads.unwrap_or_else(rayon::current_num_threads),
        weft: env!("CARGO_PKG_VERSION").into(),
        filter: e.filter.map(|f| f.name().to_string()),
        files: images
            .iter()
            .map(|(p, b)| {
                let name = p.file_name().unwrap_or_default().to_string_lossy();
                (name.into_owned(), content_hash(b))
            })
            .collect(),
    };
    let json_bytes = serde_json::to_string_pretty(&info).unwrap_or_default();
    // All four files or none; the JSON, which holds the others' hashes, goes last.
    let mut set: Vec<(&Path, &[u8])> = images
        .iter()
        .map(|(p, b)| (p.as_path(), b.as_slice()))
        .collect();
    set.push((&json, json_bytes.as_bytes()));
    weft_synth::io::write_atomic_all(&set)
        .map_err(|m| Error::file(&json, format!("cannot write the reference: {m}")))?;
    Ok(info)
}

/// Reads `NAME.json`.
pub fn read_info(path: &Path) -> Result<RefInfo> {
    let s = crate::io::read_text(path).map_err(|e| {
        Error::file(
            path,
            format!("cannot read reference info ({e}); make it with `weft regress --update`"),
        )
    })?;
    serde_json::from_str(&s).map_err(|e| Error::file(path, format!("bad reference info: {e}")))
}

/// The outcome of one scene's regression.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    /// Reference name.
    pub name: String,
    /// Scene file under the scenes folder.
    pub scene: String,
    /// Passed the Welch test (false also when it could not run; see `problem`).
    pub passed: bool,
    /// Why the comparison could not run (missing or mismatched reference), if so.
    pub problem: Option<String>,
    /// The Welch test's result.
    pub welch: Option<WelchResult>,
    /// The image-mean z score with the reference's per-sample variance
    /// ([`same_renderer_mean_z`]); beyond ±[`MEAN_Z_LIMIT`] the scene fails.
    pub mean_z: f64,
    /// RMSE against the reference.
    pub rmse: f64,
    /// PSNR, dB (infinite for identical images: JSON's null, read back as such).
    #[serde(deserialize_with = "null_is_infinite")]
    pub psnr: f64,
    /// SSIM.
    pub ssim: f64,
    /// Mean FLIP (8-bit sRGB, clamped).
    pub flip_mean: f64,
    /// Samples per pixel of the new render and of the reference.
    pub spp: (u32, u32),
    /// Render time of the new render and of the reference, seconds.
    pub seconds: (f64, f64),
    /// Image size.
    pub size: (usize, usize),
}

/// A number JSON wrote as null (serde_json writes infinities so) read back as +∞.
fn null_is_infinite<'de, D: serde::Deserializer<'de>>(d: D) -> std::result::Result<f64, D::Error> {
    use serde::Deserialize;
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}

/// Renders `e` at its test spp and compares it with its reference; writes the report images
/// into `report_dir`.
pub fn check(
    scenes: &Path,
    refs: &Path,
    report_dir: &Path,
    e: &Entry,
    threads: Option<usize>,
    progress: Option<crate::progress::Progress>,
) -> Result<Outcome> {
    let mut o = Outcome {
        name: e.name.clone(),
        scene: e.path.clone(),
        passed: false,
        problem: None,
        welch: None,
        mean_z: 0.0,
        rmse: 0.0,
        psnr: 0.0,
        ssim: 0.0,
        flip_mean: 0.0,
        spp: (e.test_spp, 0),
        seconds: (0.0, 0.0),
        size: (0, 0),
    };
    let r = render_entry(scenes, e, e.test_spp, e.test_seed, threads, progress)?;
    o.seconds.0 = r.seconds;
    o.size = (r.width, r.height);
    let (img, var, json) = reference_files(refs, &e.name);
    let reference = (|| -> Result<_> {
        let info = read_info(&json)?;
        for f in [&img, &var] {
            let bytes = crate::io::read_input(f).map_err(|m| Error::file(f, m))?;
            verify(&info, f, &bytes)?;
        }
        let (w, h, mean) = read_rgb_exr(&img)?;
        let (wv, hv, v) = read_rgb_exr(&var)?;
        if (w, h) != (r.width, r.height) || (wv, hv) != (w, h) {
            return Err(Error::file(
                &img,
                format!(
                    "reference is {w}x{h} (variance {wv}x{hv}) but the scene renders {}x{}; run `weft regress --update`",
                    r.width, r.height
                ),
            ));
        }
        Ok((info, mean, v))
    })();
    let (info, mean, v) = match reference {
        Ok(x) => x,
        Err(err) => {
            o.problem = Some(err.to_string());
            report::write_images(report_dir, &e.name, &r, None, None)?;
            return Ok(o);
        }
    };
    o.spp.1 = info.spp;
    o.seconds.1 = info.seconds;
    let (w, failed) = welch_map(
        &r.mean,
        &r.var,
        e.test_spp as f64,
        &mean,
        &v,
        info.spp as f64,
    );
    // Mitsuba's per-pixel rule, and the image mean within MEAN_Z_LIMIT standard errors: the
    // per-pixel rule alone lets a global bias of tens of percent through on noisy pixels.
    o.mean_z = same_renderer_mean_z(&r.mean, e.test_spp as f64, &mean, &v, info.spp as f64);
    o.passed = w.passed && o.mean_z.abs() <= MEAN_Z_LIMIT;
    o.welch = Some(w);
    o.rmse = crate::metrics::rmse(&r.mean, &mean);
    o.psnr = crate::metrics::psnr(&r.mean, &mean);
    o.ssim = crate::metrics::ssim(&r.mean, &mean, r.width, r.height);
    o.flip_mean = crate::metrics::flip(&mean, &r.mean, r.width, r.height).mean;
    report::write_images(report_dir, &e.name, &r, Some(&mean), Some(&failed))?;
    Ok(o)
}
