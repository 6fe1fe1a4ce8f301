//! `weft render`: a scene file to an image, with its summary line and `--stats` table.

use crate::progress::terminal_progress;
use clap::ValueEnum;
use glam::Vec3;
use std::path::PathBuf;
use weft_render::accel::{Accel, BvhLayout};
use weft_render::error::Error;
use weft_render::film::Aovs;
use weft_render::render::{render, Crop, RenderOptions};
use weft_render::sampler::SamplerKind;
use weft_render::scene::toml::{MAX_SIDE, MAX_SPP};
use weft_render::scene::{CameraOverrides, Overrides, PixelFilter, Scene, Sky};
use weft_render::texture::FilterKind;

/// The BVH layouts `--bvh` offers.
#[derive(Clone, Copy, Debug, ValueEnum)]
pub enum Bvh {
    /// weft's wide BVH: eight boxes per test where the CPU has AVX2, four elsewhere, four
    /// triangles per test (the default: fastest on this project's benchmarks).
    Wide,
    /// weft's wide BVH with four boxes per test even where the CPU has AVX2.
    Wide4,
    /// obvhs's binary BVH, traced by obvhs.
    Bvh2,
    /// obvhs's compressed 8-wide BVH.
    Cwbvh,
}

impl From<Bvh> for BvhLayout {
    fn from(b: Bvh) -> Self {
        match b {
            Bvh::Wide => BvhLayout::Wide,
            Bvh::Wide4 => BvhLayout::Wide4,
            Bvh::Bvh2 => BvhLayout::Bvh2,
            Bvh::Cwbvh => BvhLayout::CwBvh,
        }
    }
}

/// Parses `box` or `gaussian`.
pub fn parse_pixel_filter(s: &str) -> Result<PixelFilter, String> {
    match s {
        "box" => Ok(PixelFilter::Box),
        "gaussian" => Ok(PixelFilter::Gaussian),
        _ => Err(format!(
            "unknown pixel filter `{s}`, expected box or gaussian"
        )),
    }
}

/// Arguments of `weft render`.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// Scene file: .toml (weft's format, see scenes/README.md), .obj (with its .mtl), .gltf or .glb.
    pub scene: PathBuf,
    /// Output image; .exr writes 32-bit float RGB (plus AOV layers, and the render's settings
    /// in its header), .png writes clamped sRGB. Repeat for several files from one render
    /// (`-o a.exr -o a.png`).
    #[arg(short, long, required = true)]
    pub output: Vec<PathBuf>,
    /// Samples per pixel, overriding [film] spp (1 to 1048576).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SPP as i64))]
    pub spp: Option<u32>,
    /// Image size as WIDTHxHEIGHT, overriding [film] width and height (each 1 to 16384).
    #[arg(long, value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
    /// Random seed, overriding [film] seed; the same seed gives bit-identical images.
    #[arg(long)]
    pub seed: Option<u64>,
    /// Worker threads (default: one per core); the image does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Extra EXR layers, comma-separated: albedo (albedo.R/G/B), normal (normal.X/Y/Z),
    /// depth (depth.Z, distance along the camera ray), variance (variance.R/G/B: variance of
    /// each pixel's mean, s²/n of its samples; unbiased with --sampler independent, an
    /// over-estimate with stratified and sobol). EXR output only.
    #[arg(long, value_parser = Aovs::parse)]
    pub aov: Option<Aovs>,
    /// Texture filter for every texture, overriding each texture's `filter`: point, bilinear,
    /// trilinear, ripmap, aniso, ewa, stochastic or area.
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filter: Option<FilterKind>,
    /// Filter for file textures that choose none (OBJ maps; glTF textures whose sampler's
    /// minFilter is mipmapped or absent), overriding the default trilinear. Names as --filter.
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub default_filter: Option<FilterKind>,
    /// Camera position as X,Y,Z, replacing the file's (or the default framing's).
    #[arg(long, value_parser = crate::atlas::parse_vec3, allow_negative_numbers = true)]
    pub eye: Option<Vec3>,
    /// Point the camera looks at, as X,Y,Z.
    #[arg(long, value_parser = crate::atlas::parse_vec3, allow_negative_numbers = true)]
    pub target: Option<Vec3>,
    /// Camera up vector, as X,Y,Z.
    #[arg(long, value_parser = crate::atlas::parse_vec3, allow_negative_numbers = true)]
    pub up: Option<Vec3>,
    /// Horizontal field of view in degrees, within (0, 180); makes the camera perspective.
    #[arg(long, value_parser = parse_fov)]
    pub fov: Option<f32>,
    /// glTF camera to render through, numbered as in the file's `cameras` (default: the
    /// lowest-numbered one a node places). A TOML scene's camera is number 0.
    #[arg(long)]
    pub camera: Option<usize>,
    /// Constant sky of this radiance (R,G,B or one grey value), replacing the file's
    /// environment light and the default lighting (a grey sky of 0.3 and a sun, added to
    /// files without lights).
    #[arg(long, value_parser = parse_sky, conflicts_with = "envmap")]
    pub sky: Option<Vec3>,
    /// Equirectangular environment map (.exr, .hdr, .png) lighting the scene, replacing the
    /// file's environment light and the default lighting.
    #[arg(long)]
    pub envmap: Option<PathBuf>,
    /// Levels added to every texture's mip level choice, overriding each texture's `lod_bias`
    /// (trilinear, ripmap, aniso, ewa, stochastic, area; positive: blurrier, within ±16).
    #[arg(long, allow_negative_numbers = true, value_parser = parse_lod_bias)]
    pub lod_bias: Option<f32>,
    /// Pixel filter, overriding [film] pixel_filter: box (one pixel wide) or gaussian
    /// (Mitsuba's, standard deviation 0.5 pixel).
    #[arg(long, value_parser = parse_pixel_filter)]
    pub pixel_filter: Option<PixelFilter>,
    /// Sampler, overriding [film] sampler: sobol (the default: padded Owen-scrambled Sobol,
    /// lowest error at equal spp), stratified (jittered strata in every dimension), independent
    /// (uniform random; the only one whose variance layer is unbiased) or center (every sample
    /// at the pixel centre with one-pixel footprints: filter evaluation at 1 spp).
    #[arg(long, value_parser = |s: &str| s.parse::<SamplerKind>())]
    pub sampler: Option<SamplerKind>,
    /// BVH layout to trace with: wide (weft's tree, 8-wide with AVX2 and 4-wide without; the
    /// default, fastest on this project's benchmarks), wide4 (weft's tree, always 4-wide),
    /// bvh2 (obvhs's binary tree) or cwbvh (obvhs's compressed 8-wide).
    #[arg(long, value_enum, default_value = "wide")]
    pub bvh: Bvh,
    /// After rendering, print per-filter texture statistics: lookups, texels read per lookup
    /// (mean and max), probes per lookup, how often anisotropy was clamped, pyramid memory.
    #[arg(long)]
    pub stats: bool,
    /// Render frame N of the scene's camera path ([[camera.keys]]; frame N is the camera at
    /// time N / fps). Output names get the frame number: a run of `#` in the name is replaced
    /// by the zero-padded number (`shot_###.exr` → `shot_024.exr`), otherwise `_NNNN` goes
    /// before the extension (`out.exr` → `out_0024.exr`).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "frames")]
    pub frame: Option<i64>,
    /// Render frames A to B of the camera path, both included (`--frames 0..47`), or `all` of
    /// its frames, each to its own numbered files (named as with --frame).
    #[arg(long, value_parser = parse_frames, allow_hyphen_values = true)]
    pub frames: Option<Frames>,
    /// Render only part I of N of the image (0 ≤ I < N): bands of whole rows, the first
    /// height mod N one row taller. Its pixels are bit-identical to those of the whole render;
    /// the output must be .exr, holding the part in place (OpenEXR data window in the
    /// display window); `weft merge` puts the parts together. For farms: docs/scale-out.md.
    #[arg(long, value_parser = parse_tile, conflicts_with = "crop")]
    pub tile: Option<(usize, usize)>,
    /// Render only the pixels X0..X1 × Y0..Y1 (columns X0 to X1 − 1, rows Y0 to Y1 − 1, given
    /// as X0,Y0,X1,Y1), written like a --tile part.
    #[arg(long, value_parser = parse_crop)]
    pub crop: Option<Crop>,
    /// Do not print the progress bar or the summary line.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Parses `I/N` with 0 ≤ I < N (`--tile`, `regress --shard`).
pub fn parse_tile(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("`{s}`: expected I/N, the part I (from 0) of N, e.g. 3/8");
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if n == 0 || i >= n {
        return Err(format!("`{s}`: part {i} of {n} does not exist (0 ≤ I < N)"));
    }
    Ok((i, n))
}

/// Parses `X0,Y0,X1,Y1` (checked against the image once the scene is loaded).
fn parse_crop(s: &str) -> Result<Crop, String> {
    let v: Vec<usize> = s
        .split(',')
        .map(|t| t.trim().parse())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("`{s}`: expected X0,Y0,X1,Y1 (pixels, X1 and Y1 excluded)"))?;
    match v[..] {
        [x0, y0, x1, y1] => Ok(Crop { x0, y0, x1, y1 }),
        _ => Err(format!("`{s}`: expected four numbers X0,Y0,X1,Y1")),
    }
}

/// The frames `--frames` asks for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Frames {
    /// Every frame of the path.
    All,
    /// Frames A to B, both included.
    Range(i64, i64),
}

/// Parses `A..B` (both included, A ≤ B) or `all`.
pub fn parse_frames(s: &str) -> Result<Frames, String> {
    if s == "all" {
        return Ok(Frames::All);
    }
    let bad = || format!("frames `{s}` is not A..B (both included) or all");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let b = b.strip_prefix('=').unwrap_or(b);
    let (a, b): (i64, i64) = (
        a.trim().parse().map_err(|_| bad())?,
        b.trim().parse().map_err(|_| bad())?,
    );
    if a > b {
        return Err(format!("frames `{s}`: the first frame is after the last"));
    }
    Ok(Frames::Range(a, b))
}

/// The name of frame `n`'s file for output `path`: its last run of `#` replaced by `n`
/// zero-padded to the run's length, or `_NNNN` inserted before the extension.
pub fn numbered(path: &std::path::Path, n: i64) -> PathBuf {
    let name = path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let new = match name.rfind('#') {
        Some(end) => {
            let start = name[..end].trim_end_matches('#').len();
            let width = end + 1 - start;
            format!("{}{n:0width$}{}", &name[..start], &name[end + 1..])
        }
        None => match name.rfind('.') {
            Some(dot) if dot > 0 => format!("{}_{n:04}{}", &name[..dot], &name[dot..]),
            _ => format!("{name}_{n:04}"),
        },
    };
    path.with_file_name(new)
}

/// Parses a field of view in degrees, within (0, 180).
fn parse_fov(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(f) if f > 0.0 && f < 180.0 => Ok(f),
        _ => Err(format!("fov `{s}` must be a number of degrees in (0, 180)")),
    }
}

/// Parses a sky radiance: R,G,B or one grey value, each finite and ≥ 0.
fn parse_sky(s: &str) -> Result<Vec3, String> {
    let v = match s.parse::<f32>() {
        Ok(g) => Vec3::splat(g),
        Err(_) => crate::atlas::parse_vec3(s)?,
    };
    if v.is_finite() && v.min_element() >= 0.0 {
        Ok(v)
    } else {
        Err(format!("sky `{s}` must be finite and non-negative"))
    }
}

/// Parses a level-of-detail bias: a number of levels within ±16.
pub fn parse_lod_bias(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(b) if b.abs() <= 16.0 => Ok(b),
        _ => Err(format!(
            "lod bias `{s}` must be a number of levels within ±16"
        )),
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s
        .split_once(['x', 'X'])
        .ok_or_else(|| format!("size `{s}` is not WIDTHxHEIGHT"))?;
    let parse = |v: &str| -> Result<u32, String> {
        let n: u32 = v
            .trim()
            .parse()
            .map_err(|_| format!("size `{s}` is not WIDTHxHEIGHT"))?;
        if n == 0 || n > MAX_SIDE {
            return Err(format!("size `{s}`: each side must be in 1..={MAX_SIDE}"));
        }
        Ok(n)
    };
    Ok((parse(w)?, parse(h)?))
}

/// Runs `weft render`.
pub fn run_render(a: &RenderArgs) -> Result<(), Error> {
    use weft_render::io::output::{format_of, Format};
    for (i, o) in a.output.iter().enumerate() {
        let format = format_of(o)?;
        crate::check_output(o)?;
        if a.output[..i].contains(o) {
            return Err(Error::file(o, "given twice as an output"));
        }
        if (a.tile.is_some() || a.crop.is_some()) && format != Format::Exr {
            return Err(Error::Usage(format!(
                "{}: a part (--tile, --crop) is written as .exr, for `weft merge`",
                o.display()
            )));
        }
        if a.aov.is_some_and(|x| x != Aovs::default()) && format != Format::Exr {
            return Err(Error::Usage(format!(
                "{}: --aov needs an .exr output",
                o.display()
            )));
        }
    }
    let overrides = Overrides {
        spp: a.spp,
        size: a.size,
        seed: a.seed,
        filter: a.filter,
        pixel_filter: a.pixel_filter,
        sampler: a.sampler,
        lod_bias: a.lod_bias,
        default_filter: a.default_filter,
        camera: CameraOverrides {
            index: a.camera,
            eye: a.eye,
            target: a.target,
            up: a.up,
            fov: a.fov,
        },
        sky: match (&a.sky, &a.envmap) {
            (Some(c), _) => Some(Sky::Color(*c)),
            (None, Some(p)) => Some(Sky::EnvMap(p.clone())),
            (None, None) => None,
        },
    };
    let mut scene = Scene::load_with(&a.scene, &overrides)?;
    if !a.quiet {
        for n in &scene.notes {
            eprintln!("note: {n}");
        }
    }
    let frames: Option<Vec<i64>> = match (a.frame, a.frames, &scene.camera_path) {
        (None, None, _) => None,
        (_, _, None) => {
            return Err(Error::file(
                &a.scene,
                "--frame/--frames: the scene has no camera path ([[camera.keys]], see scenes/README.md)",
            ))
        }
        (Some(n), _, Some(_)) => Some(vec![n]),
        (None, Some(Frames::All), Some(p)) => Some(p.frames().collect()),
        (None, Some(Frames::Range(x, y)), Some(_)) => Some((x..=y).collect()),
    };
    if let (None, Some(p)) = (&frames, &scene.camera_path) {
        if !a.quiet {
            eprintln!(
                "note: {}: rendering the camera path's first frame ({}); --frames renders the path",
                a.scene.display(),
                p.frames().start()
            );
        }
    }
    if let Some(fr) = &frames {
        for &n in fr {
            scene
                .set_frame(n)
                .map_err(|e| Error::file(&a.scene, e.to_string()))?;
            for o in &a.output {
                crate::check_output(&numbered(o, n))?;
            }
        }
    }
    weft_render::render::check_memory(&scene, a.aov.unwrap_or_default())
        .map_err(|e| Error::file(&a.scene, e.to_string()))?;
    let accel = Accel::build_with(&scene, a.bvh.into());
    let (w, h) = (scene.film.width as usize, scene.film.height as usize);
    let crop = match (a.tile, a.crop) {
        (Some((i, n)), _) if n > h => {
            return Err(Error::Usage(format!(
                "--tile {i}/{n}: the image has only {h} rows"
            )))
        }
        (Some((i, n)), _) => Some(Crop::tile(i, n, w, h)),
        (None, Some(c)) => {
            if let Some(why) = c.check(w, h) {
                return Err(Error::Usage(format!("--crop: {why}")));
            }
            Some(c)
        }
        (None, None) => None,
    };
    let opts = RenderOptions {
        crop,
        threads: a.threads.map(|t| t as usize),
        aovs: a.aov.unwrap_or_default(),
        progress: terminal_progress(!a.quiet),
    };
    let Some(frames) = frames else {
        return render_one(a, &scene, &accel, &opts, None);
    };
    for n in frames {
        scene
            .set_frame(n)
            .map_err(|e| Error::file(&a.scene, e.to_string()))?;
        render_one(a, &scene, &accel, &opts, Some(n))?;
    }
    Ok(())
}

/// Renders `scene` once to every output (numbered for `frame`), with the summary and stats.
fn render_one(
    a: &RenderArgs,
    scene: &Scene,
    accel: &Accel,
    opts: &RenderOptions,
    frame: Option<i64>,
) -> Result<(), Error> {
    let out = render(scene, accel, opts);
    let mut meta = metadata(scene, &a.scene);
    let outputs: Vec<PathBuf> = match frame {
        Some(n) => {
            meta.push(("frame".into(), n.to_string()));
            if let Some(p) = &scene.camera_path {
                meta.push(("time".into(), format!("{}", n as f64 / p.fps())));
            }
            a.output.iter().map(|o| numbered(o, n)).collect()
        }
        None => a.output.clone(),
    };
    for o in &outputs {
        weft_render::io::output::write_with_metadata(&out, o, &meta)?;
    }
    if !a.quiet {
        let s = out.stats;
        let secs = s.wall.as_secs_f64().max(1e-9);
        eprintln!(
            "{}: {}x{} at {} spp in {:.2} s, {:.3} M samples/s, {:.3} M rays/s{}",
            outputs
                .iter()
                .map(|o| o.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            out.width,
            out.height,
            scene.film.spp,
            secs,
            s.samples as f64 / secs / 1e6,
            s.rays as f64 / secs / 1e6,
            if s.invalid_samples > 0 {
                format!(", {} NaN/inf samples dropped", s.invalid_samples)
            } else {
                String::new()
            }
        );
    }
    if a.stats {
        eprint!("{}", stats_table(scene, &out.stats.filters));
        let [lookups, evals, pairs] = out.stats.btf;
        if lookups > 0 {
            eprintln!(
                "btf: {lookups} lookups, {:.2} evaluations per lookup, {:.2} stored pairs (PAF evaluations) per evaluation, {:.2} texels per lookup ({} map lookups)",
                evals as f64 / lookups as f64,
                pairs as f64 / evals.max(1) as f64,
                out.stats.btf_maps.texels as f64 / lookups as f64,
                out.stats.btf_maps.lookups
            );
        }
    }
    Ok(())
}

/// The settings a render was made with, for its EXR header (read back by `weft compare`).
pub fn metadata(scene: &Scene, path: &std::path::Path) -> weft_render::io::output::Metadata {
    let f = &scene.film;
    let integrator = match scene.integrator.kind {
        weft_render::scene::IntegratorKind::Albedo => "albedo",
        weft_render::scene::IntegratorKind::Direct => "direct",
        weft_render::scene::IntegratorKind::Path => "path",
    };
    let filter = match scene.filter_override {
        Some(k) => k.name().to_owned(),
        None => {
            let mut names: Vec<&str> = scene.textures.iter().map(|t| t.filter.name()).collect();
            names.sort_unstable();
            names.dedup();
            if names.is_empty() {
                "none".to_owned()
            } else {
                names.join(",")
            }
        }
    };
    [
        ("version", env!("CARGO_PKG_VERSION").to_owned()),
        ("scene", path.display().to_string()),
        ("spp", f.spp.to_string()),
        ("seed", f.seed.to_string()),
        ("sampler", f.sampler.name().to_owned()),
        ("integrator", integrator.to_owned()),
        ("max_depth", scene.integrator.max_depth.to_string()),
        ("filter", filter),
        (
            "pixel_filter",
            match f.pixel_filter {
                PixelFilter::Box => "box",
                PixelFilter::Gaussian => "gaussian",
            }
            .to_owned(),
        ),
    ]
    .into_iter()
    .map(|(k, v)| (k.to_owned(), v))
    .collect()
}

/// The `--stats` table: one row per filter that made lookups, plus pyramid memory.
pub fn stats_table(
    scene: &Scene,
    filters: &[weft_render::texture::FilterStats; FilterKind::COUNT],
) -> String {
    let mut s = String::from(
        "filter      lookups  texels/lookup  max texels  probes/lookup  clamped  pyramid memory\n",
    );
    for (kind, f) in FilterKind::ALL.into_iter().zip(filters) {
        if f.lookups == 0 {
            continue;
        }
        let name = kind.name();
        let mem: usize = scene
            .textures
            .iter()
            .filter(|t| scene.filter_override.unwrap_or(t.filter) == kind)
            .map(|t| t.pyramid_bytes())
            .sum();
        s += &format!(
            "{name:<10} {:>8} {:>14.2} {:>11} {:>14.2} {:>7.2}% {:>12.2} MiB\n",
            f.lookups,
            f.texels_per_lookup(),
            f.max_texels,
            f.probes as f64 / f.lookups as f64,
            100.0 * f.clamped as f64 / f.lookups as f64,
            mem as f64 / (1024.0 * 1024.0)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    #[test]
    fn frame_numbers_go_into_hashes_or_before_the_extension() {
        let n = |p: &str, k: i64| numbered(Path::new(p), k).display().to_string();
        assert_eq!(n("out/shot_###.exr", 24), "out/shot_024.exr");
        assert_eq!(n("shot_#.png", 124), "shot_124.png");
        assert_eq!(n("a#b_##.exr", 7), "a#b_07.exr");
        assert_eq!(n("out.exr", 24), "out_0024.exr");
        assert_eq!(n("dir.v2/out", 3), "dir.v2/out_0003");
    }

    #[test]
    fn frame_ranges_include_both_ends() {
        assert_eq!(parse_frames("0..47"), Ok(Frames::Range(0, 47)));
        assert_eq!(parse_frames("-2..=2"), Ok(Frames::Range(-2, 2)));
        assert_eq!(parse_frames("all"), Ok(Frames::All));
        assert!(parse_frames("5..2").is_err());
        assert!(parse_frames("5").is_err());
    }
}
