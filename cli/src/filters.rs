//! `weft filters` (the filter evaluator, its table and its HTML report) and `weft lookup`
//! (filtering a list of footprints, for comparisons with other texture systems).

use crate::progress::terminal_progress;
use std::path::PathBuf;
use weft_render::error::Error;
use weft_render::sampler::SamplerKind;
use weft_render::scene::toml::MAX_SPP;
use weft_render::texture::FilterKind;

/// Arguments of `weft lookup`.
#[derive(clap::Args, Debug)]
pub struct LookupArgs {
    /// The texture (PNG, JPEG, TGA, HDR or EXR; 8-bit images are sRGB-decoded).
    pub texture: PathBuf,
    /// CSV of footprints, one per line: u,v,dudx,dvdx,dudy,dvdy (uv with v = 0 at the bottom);
    /// a first line that is not numbers is read as a header and skipped.
    #[arg(long)]
    pub footprints: PathBuf,
    /// How 8-bit texels are decoded: srgb (the default) or linear, as a scene's `color_space`.
    #[arg(long, value_parser = ["srgb", "linear"])]
    pub color_space: Option<String>,
    /// Wrap mode of both axes: repeat (the default), clamp or mirror, as a scene's `wrap`.
    #[arg(long, default_value = "repeat", value_parser = ["repeat", "clamp", "mirror"])]
    pub wrap: String,
    /// Filter: point, bilinear, trilinear, ripmap, aniso, ewa, stochastic or area.
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filter: FilterKind,
    /// Cap on footprint eccentricity (pbrt-v4's EWA uses 8).
    #[arg(long, default_value_t = 16.0)]
    pub max_anisotropy: f32,
    /// Levels added to the mip-based filters' level choice (positive: blurrier).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true, value_parser = crate::render::parse_lod_bias)]
    pub lod_bias: f32,
    /// EWA's Gaussian falloff α (weight exp(−α r²) − exp(−α)), in (0, 64].
    #[arg(long, default_value_t = weft_render::texture::ewa::DEFAULT_ALPHA, value_parser = parse_ewa_alpha)]
    pub ewa_alpha: f32,
    /// Output CSV: a header line `r,g,b,texels`, then one line per footprint.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Pyramid levels: build (weft's own, Lanczos-3 from level 0) or file (a tiled mipmap or
    /// ripmap EXR's own levels, e.g. from OpenImageIO's maketx or `weft maketx`).
    #[arg(long, default_value = "build", value_parser = ["build", "file"])]
    pub levels: String,
    /// Seed of the stochastic filter's texel choices (one stream for the whole file); the
    /// other filters are deterministic.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

fn parse_ewa_alpha(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(a) if a > 0.0 && a <= 64.0 => Ok(a),
        _ => Err(format!("ewa alpha `{s}` must be a number in (0, 64]")),
    }
}

/// The `--color-space` flag of the texture commands: `None` keeps the format's default.
pub(crate) fn color_space_flag(flag: Option<&str>) -> Option<weft_render::texture::ColorSpace> {
    use weft_render::texture::ColorSpace;
    flag.map(|c| match c {
        "linear" => ColorSpace::Linear,
        _ => ColorSpace::Srgb,
    })
}

/// The `--wrap` flag of the texture commands (repeat, clamp or mirror) for both axes.
pub(crate) fn wrap_flag(flag: &str) -> weft_render::texture::Wrap {
    use weft_render::texture::{Wrap, WrapMode};
    Wrap::both(match flag {
        "clamp" => WrapMode::Clamp,
        "mirror" => WrapMode::Mirror,
        _ => WrapMode::Repeat,
    })
}

/// Runs `weft lookup`.
pub fn run_lookup(a: &LookupArgs) -> Result<(), Error> {
    use weft_render::texture::{FilterStats, Image, ImageTexture, UvFootprint};
    crate::check_output(&a.output)?;
    let img = Image::load(&a.texture, color_space_flag(a.color_space.as_deref()))?;
    let mut tex = ImageTexture::new(img, wrap_flag(&a.wrap), a.filter, a.max_anisotropy.max(1.0));
    tex.lod_bias = a.lod_bias;
    tex.ewa_alpha = a.ewa_alpha;
    if a.levels == "file" {
        let found = weft_render::scene::contain::read_file_levels(&a.texture)?;
        tex.use_file_levels(found, a.filter)
            .map_err(|e| Error::file(&a.texture, e))?;
    }
    tex.prepare(a.filter);
    let text = weft_render::io::read_text(&a.footprints)
        .map_err(|e| Error::file(&a.footprints, format!("cannot read: {e}")))?;
    let mut out = String::from("r,g,b,texels\n");
    let mut rng = weft_render::sampling::Rng::for_sample(a.seed, 0, 0);
    let is_header = |l: &str| l.split(',').any(|x| x.trim().parse::<f32>().is_err());
    for (k, (i, line)) in text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .enumerate()
    {
        if k == 0 && is_header(line) && line.chars().any(|c| c.is_ascii_alphabetic()) {
            continue;
        }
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
    /// Samplers to render each filter under, comma-separated: center (one lookup per pixel at
    /// its centre: the filter's own error), sobol, stratified, independent (at the scene's spp:
    /// the filter's error plus the sampling error). Default: center and the scene's sampler.
    #[arg(long, value_delimiter = ',', value_parser = |s: &str| s.parse::<SamplerKind>())]
    pub sampler: Option<Vec<SamplerKind>>,
    /// Samples per pixel of the ground truth (box pixel filter, bilinear level-0 lookups).
    #[arg(long, default_value_t = 4096, value_parser = clap::value_parser!(u32).range(1..=MAX_SPP as i64))]
    pub gt_spp: u32,
    /// Frames of the camera move (--motion); above 1 adds a temporal flicker figure per filter
    /// (the mean |Δt(filter) − Δt(ground truth)| over pixels, channels and frame pairs, Δt the
    /// change between consecutive frames), one per frame pair, and animated GIFs of the frames.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frames: u32,
    /// The camera move of --frames: dolly (along the view, 1% of the eye-target distance per
    /// frame), pan (the view turns 0.25° per frame about the up vector), orbit (the eye
    /// circles the target 0.5° per frame) or path (the scene's [[camera.keys]], its first
    /// --frames frames). Default: path when the scene has one, else dolly.
    #[arg(long, value_parser = |s: &str| s.parse::<weft_render::evaluate::Motion>())]
    pub motion: Option<weft_render::evaluate::Motion>,
    /// Worker threads (default: one per core).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Render only shard I of N (0 ≤ I < N): band I of the image's rows, of the ground truth
    /// and of every filter and frame, written to --out as EXR parts with shard.json; no
    /// metrics. Merge the N shards' folders with --merge. The ground truth dominates the cost,
    /// so the split is by pixels, not by filters.
    #[arg(long, value_parser = crate::render::parse_tile)]
    pub shard: Option<(usize, usize)>,
    /// Render nothing: merge these shard folders (all N of one evaluation, any order) into
    /// the report an unsplit run would write to --out (images bit-identical; times and texel
    /// counts summed over the shards). The scene argument must be the shards' scene.
    #[arg(long, num_args = 1.., conflicts_with_all = ["shard", "filters", "sampler", "frames", "motion"])]
    pub merge: Vec<PathBuf>,
}

/// Runs `weft filters` and prints its table.
pub fn run_filters(a: &FiltersArgs) -> Result<(), Error> {
    if !a.merge.is_empty() {
        let r = weft_render::evaluate::shard::merge_shards(&a.merge, &a.out)?;
        // Shards may run from other folders: the scene is recognised by its file name.
        if std::path::Path::new(&r.scene).file_name() != a.scene.file_name() {
            return Err(Error::file(
                &a.scene,
                format!("the shards evaluated {}, not this scene", r.scene),
            ));
        }
        crate::filters_report::write_html(&r, &a.out)?;
        return print_table(a, &r);
    }
    let filters = a
        .filters
        .clone()
        .unwrap_or_else(|| FilterKind::ALL.to_vec());
    let opts = weft_render::evaluate::EvalOptions {
        filters,
        samplers: a.sampler.clone(),
        gt_spp: a.gt_spp,
        frames: a.frames,
        motion: a.motion,
        threads: a.threads.map(|t| t as usize),
        progress: terminal_progress(true),
    };
    if let Some(shard) = a.shard {
        let r = weft_render::evaluate::shard::evaluate_shard(&a.scene, &a.out, &opts, shard)?;
        outln!(
            "{}: shard {} of {} rendered to {} ({} runs, {} frames, ground truth {:.1} s); merge with --merge",
            r.header.scene,
            r.shard,
            r.of,
            a.out.display(),
            r.runs.len(),
            r.header.frames,
            r.ground_truth.render_s
        );
        return Ok(());
    }
    let r = weft_render::evaluate::evaluate(&a.scene, &a.out, &opts)?;
    crate::filters_report::write_html(&r, &a.out)?;
    print_table(a, &r)
}

/// Prints the evaluation's table and where its report is.
fn print_table(a: &FiltersArgs, r: &weft_render::evaluate::Report) -> Result<(), Error> {
    outln!(
        "{}: {}x{}, scene sampler {} at {} spp, ground truth at {} spp ({:.1} s){}",
        r.scene,
        r.width,
        r.height,
        r.scene_sampler,
        r.spp,
        r.gt_spp,
        r.gt_render_s,
        if r.frames > 1 {
            format!(", {} frames of {}", r.frames, r.motion)
        } else {
            String::new()
        }
    );
    outln!(
        "{:<11} {:<12} {:>5} {:>9} {:>8} {:>7} {:>9} {:>9} {:>8} {:>13} {:>9}",
        "filter",
        "sampler",
        "spp",
        "RMSE",
        "PSNR",
        "SSIM",
        "FLIP",
        "FLIP p95",
        "time s",
        "texels/lookup",
        "flicker"
    );
    for x in &r.results {
        outln!(
            "{:<11} {:<12} {:>5} {:>9.5} {:>8.2} {:>7.4} {:>9.4} {:>9.4} {:>8.2} {:>13.2} {:>9}",
            x.filter,
            x.sampler,
            x.spp,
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
    outln!("report: {}", a.out.join("report.html").display());
    Ok(())
}

/// Arguments of `weft footprints`.
#[derive(clap::Args, Debug)]
pub struct FootprintsArgs {
    /// Scene file (as for `weft render`).
    pub scene: PathBuf,
    /// Output CSV, one row per pixel whose centre ray first hits an image-textured surface:
    /// x,y,texture,u,v,dudx,dvdx,dudy,dvdy,covered (texture: index in the scene's [textures]
    /// order; derivatives per one-pixel step; columns 4-9 are `weft lookup`'s input; covered
    /// is 1 when the rays through the pixel's four corners hit the same shape as its centre).
    #[arg(short, long)]
    pub output: PathBuf,
}

/// Runs `weft footprints`.
pub fn run_footprints(a: &FootprintsArgs) -> Result<(), Error> {
    use weft_render::scene::Scene;
    crate::check_output(&a.output)?;
    let scene = Scene::load(&a.scene)?;
    let accel = weft_render::accel::Accel::build(&scene);
    let mut out = String::new();
    for l in weft_render::evaluate::footprints::centre_footprints(&scene, &accel) {
        let f = l.footprint;
        out += &format!(
            "{},{},{},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e},{}\n",
            l.x,
            l.y,
            l.texture,
            f.uv.x,
            f.uv.y,
            f.duv_dx.x,
            f.duv_dx.y,
            f.duv_dy.x,
            f.duv_dy.y,
            u8::from(l.covered)
        );
    }
    weft_render::io::write_bytes(&a.output, out.as_bytes())
}
