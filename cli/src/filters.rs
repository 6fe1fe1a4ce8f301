//! `weft filters` (the filter evaluator, its table and its HTML report) and `weft lookup`
//! (filtering a list of footprints, for comparisons with other texture systems).

use crate::progress::terminal_progress;
use std::path::PathBuf;
use weft_render::error::Error;
use weft_render::scene::toml::MAX_SPP;
use weft_render::texture::FilterKind;

/// Arguments of `weft lookup`.
#[derive(clap::Args, Debug)]
pub struct LookupArgs {
    /// The texture (PNG, JPEG, TGA, HDR or EXR; 8-bit images are sRGB-decoded).
    pub texture: PathBuf,
    /// CSV of footprints, one per line: u,v,dudx,dvdx,dudy,dvdy (uv with v = 0 at the bottom).
    #[arg(long)]
    pub footprints: PathBuf,
    /// Filter: point, bilinear, trilinear, ripmap, aniso, ewa or stochastic.
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filter: FilterKind,
    /// Cap on footprint eccentricity.
    #[arg(long, default_value_t = 16.0)]
    pub max_anisotropy: f32,
    /// Output CSV (r,g,b,texels per line).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Runs `weft lookup`.
pub fn run_lookup(a: &LookupArgs) -> Result<(), Error> {
    use weft_render::texture::{FilterStats, Image, ImageTexture, UvFootprint, Wrap};
    crate::check_output(&a.output)?;
    let img = Image::load(&a.texture, None)?;
    let mut tex = ImageTexture::new(img, Wrap::default(), a.filter, a.max_anisotropy.max(1.0));
    tex.prepare(a.filter);
    let text = weft_render::io::read_text(&a.footprints)
        .map_err(|e| Error::file(&a.footprints, format!("cannot read: {e}")))?;
    let mut out = String::new();
    let mut rng = weft_render::sampling::Rng::new(0, 0);
    for (i, line) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
    {
        let v: Vec<f32> = line
            .split(',')
            .map(|x| x.trim().parse::<f32>())
            .collect::<Result<_, _>>()
            .map_err(|_| Error::At {
                file: a.footprints.clone(),
                line: i + 1,
                col: 1,
                msg: "expected six numbers u,v,dudx,dvdx,dudy,dvdy".into(),
            })?;
        if v.len() != 6 {
            return Err(Error::At {
                file: a.footprints.clone(),
                line: i + 1,
                col: 1,
                msg: format!("expected 6 numbers, got {}", v.len()),
            });
        }
        let fp = UvFootprint {
            uv: glam::Vec2::new(v[0], v[1]),
            duv_dx: glam::Vec2::new(v[2], v[3]),
            duv_dy: glam::Vec2::new(v[4], v[5]),
        };
        let mut st = FilterStats::default();
        let c = tex.lookup(&fp, a.filter, rng.next_4d(), &mut st);
        out += &format!("{},{},{},{}\n", c.x, c.y, c.z, st.texels);
    }
    weft_render::io::write_bytes(&a.output, out.as_bytes())
}

/// Arguments of `weft filters`.
#[derive(clap::Args, Debug)]
pub struct FiltersArgs {
    /// Scene file (as for `weft render`); its spp is the filters' spp.
    pub scene: PathBuf,
    /// Folder for the report (created if missing; files in it are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Filters to compare, comma-separated (default: all of them).
    #[arg(long, value_delimiter = ',', value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filters: Option<Vec<FilterKind>>,
    /// Samples per pixel of the ground truth (box pixel filter, bilinear level-0 lookups).
    #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u32).range(1..=MAX_SPP as i64))]
    pub gt_spp: u32,
    /// Frames of a camera dolly along the view direction (1% of the eye-target distance per
    /// frame); above 1 adds a temporal flicker figure per filter.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frames: u32,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
}

/// Runs `weft filters` and prints its table.
pub fn run_filters(a: &FiltersArgs) -> Result<(), Error> {
    let filters = a
        .filters
        .clone()
        .unwrap_or_else(|| FilterKind::ALL.to_vec());
    let opts = weft_render::evaluate::EvalOptions {
        filters,
        gt_spp: a.gt_spp,
        frames: a.frames,
        threads: a.threads.map(|t| t as usize),
        progress: terminal_progress(true),
    };
    let r = weft_render::evaluate::evaluate(&a.scene, &a.out, &opts)?;
    crate::filters_report::write_html(&r, &a.out)?;
    println!(
        "{}: {}x{}, filters at {} spp, ground truth at {} spp ({:.1} s){}",
        r.scene,
        r.width,
        r.height,
        r.spp,
        r.gt_spp,
        r.gt_render_s,
        if r.frames > 1 {
            format!(", {} frames", r.frames)
        } else {
            String::new()
        }
    );
    println!(
        "{:<11} {:>9} {:>8} {:>7} {:>9} {:>9} {:>8} {:>13} {:>9}",
        "filter", "RMSE", "PSNR", "SSIM", "FLIP", "FLIP p95", "time s", "texels/lookup", "flicker"
    );
    for x in &r.results {
        println!(
            "{:<11} {:>9.5} {:>8.2} {:>7.4} {:>9.4} {:>9.4} {:>8.2} {:>13.2} {:>9}",
            x.filter,
            x.rmse,
            x.psnr,
            x.ssim,
            x.flip_mean,
            x.flip_p95,
            x.render_s,
            x.texels_per_lookup,
            x.flicker.map_or("-".into(), |f| format!("{f:.5}"))
        );
    }
    println!("report: {}", a.out.join("report.html").display());
    Ok(())
}
