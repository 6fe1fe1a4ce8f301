//! The `weft` command line.

use crate::accel::{Accel, BvhLayout};
use crate::error::Error;
use crate::film::Aovs;
use crate::render::{render, RenderOptions};
use crate::scene::toml::{MAX_SIDE, MAX_SPP};
use crate::scene::{Overrides, PixelFilter, Scene};
use crate::texture::FilterKind;
use clap::{Parser, Subcommand};
use std::io::IsTerminal;
use std::path::PathBuf;

/// weft: an offline CPU ray tracer with a texture-sampling focus.
#[derive(Parser, Debug)]
#[command(name = "weft", version, about, long_about = None)]
pub struct Cli {
    /// What to do.
    #[command(subcommand)]
    pub command: Command,
}

/// weft's subcommands.
#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene (weft TOML, OBJ, or glTF 2.0 .gltf/.glb) to EXR or PNG.
    Render(RenderArgs),
    /// Evaluate texture filters against a ground truth: images, FLIP maps, report.json and
    /// report.html (RMSE, PSNR, SSIM, FLIP, time, texels per lookup, flicker).
    Filters(FiltersArgs),
    /// Filter a list of footprints on one texture, for side-by-side comparisons with other
    /// texture systems: reads CSV rows `u,v,dudx,dvdx,dudy,dvdy`, writes `r,g,b,texels`.
    Lookup(LookupArgs),
    /// Export a scene for another renderer: `weft export mitsuba SCENE DIR` writes
    /// DIR/scene.xml for Mitsuba 3 with its meshes (OBJ) and textures (EXR).
    Export(ExportArgs),
    /// Compare two EXR renders: RMSE, PSNR, SSIM and FLIP always; with variances (from
    /// `--var-a/--var-b` files or `variance.R/G/B` layers) the per-pixel Welch t-test,
    /// Šidák-corrected, passing when ≥ 99.75% of pixels pass. Exits 1 when that test fails.
    Compare(CompareArgs),
    /// Render every scene in the reference manifest (reference/references.toml), compare each
    /// with its reference by the Welch test, write an HTML report; exits 1 when any fails.
    /// `--update` re-renders the references instead.
    Regress(RegressArgs),
    /// Synthesize a texture from an exemplar (weft-synth): `weft synth quilt EXEMPLAR -o OUT
    /// --size WxH [--seed S] [--tileable] [method options]`.
    #[command(subcommand)]
    Synth(crate::synth_cli::Method),
    /// Measure a synthesized texture against its exemplar: coherence and completeness (mean,
    /// p95, p99), exact copies, histogram and spectrum distances, seam energy.
    SynthEval(crate::synth_cli::EvalArgs),
    /// Make a procedural texture (weft-synth): Perlin noise, fBm, turbulence, marble, wood,
    /// Worley cells or a diamond-square heightmap, seeded, tileable on request.
    Procedural(crate::synth_cli::ProceduralArgs),
}

/// Arguments of `weft regress`.
#[derive(clap::Args, Debug)]
pub struct RegressArgs {
    /// Folder the manifest's scene paths are relative to.
    #[arg(long, default_value = "scenes")]
    pub scenes: PathBuf,
    /// Folder with references.toml and the references (NAME.exr, NAME.var.exr, NAME.json).
    #[arg(long, default_value = "reference")]
    pub reference: PathBuf,
    /// Folder for the report (index.html, report.json, images); created if missing.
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
    /// Samples per pixel behind A (sets the Welch degrees of freedom).
    #[arg(long, default_value_t = 1024)]
    pub spp_a: u32,
    /// Samples per pixel behind B.
    #[arg(long, default_value_t = 1024)]
    pub spp_b: u32,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

fn variance_of(image: &std::path::Path, file: &Option<PathBuf>) -> Result<Option<Vec<f32>>, Error> {
    use crate::evaluate::{read_exr_channels, read_rgb_exr};
    Ok(match file {
        Some(f) => Some(read_rgb_exr(f)?.2),
        None => read_exr_channels(image, ["variance.R", "variance.G", "variance.B"])?.map(|x| x.2),
    })
}

/// Runs `weft compare`; returns whether the statistical test (if any) passed.
pub fn run_compare(a: &CompareArgs) -> Result<bool, Error> {
    use crate::evaluate::read_rgb_exr;
    let (wa, ha, pa) = read_rgb_exr(&a.a)?;
    let (wb, hb, pb) = read_rgb_exr(&a.b)?;
    if (wa, ha) != (wb, hb) {
        return Err(Error::Usage(format!(
            "{} is {wa}x{ha} but {} is {wb}x{hb}",
            a.a.display(),
            a.b.display()
        )));
    }
    let fl = crate::metrics::flip(&pb, &pa, wa, ha);
    let mut j = serde_json::json!({
        "a": a.a.display().to_string(), "b": a.b.display().to_string(),
        "rmse": crate::metrics::rmse(&pa, &pb), "psnr": crate::metrics::psnr(&pa, &pb),
        "ssim": crate::metrics::ssim(&pa, &pb, wa, ha), "flip_mean": fl.mean, "flip_p95": fl.p95,
    });
    let (va, vb) = (variance_of(&a.a, &a.var_a)?, variance_of(&a.b, &a.var_b)?);
    let mut passed = true;
    if let (Some(va), Some(vb)) = (&va, &vb) {
        if va.len() != pa.len() || vb.len() != pb.len() {
            return Err(Error::Usage(
                "variance images differ in size from their renders".into(),
            ));
        }
        let w = crate::metrics::welch::welch(&pa, va, a.spp_a as f64, &pb, vb, a.spp_b as f64);
        passed = w.passed;
        j["welch"] = serde_json::to_value(&w).unwrap_or_default();
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&j).unwrap_or_default());
    } else {
        println!(
            "RMSE {:.6}  PSNR {:.2} dB  SSIM {:.4}  FLIP {:.4} (p95 {:.4})",
            j["rmse"].as_f64().unwrap_or(0.0),
            j["psnr"].as_f64().unwrap_or(0.0),
            j["ssim"].as_f64().unwrap_or(0.0),
            fl.mean,
            fl.p95
        );
        match j.get("welch") {
            Some(w) => println!(
                "Welch t-test: {:.2}% of pixels pass (need 99.75%), mean relative error {:.4}: {}\n\
                 image-mean z {:+.2} (informative here; `weft regress` also fails beyond ±{})",
                100.0 * w["pass_rate"].as_f64().unwrap_or(0.0),
                w["mean_rel_error"].as_f64().unwrap_or(0.0),
                if passed { "PASS" } else { "FAIL" },
                w["mean_z"].as_f64().unwrap_or(0.0),
                crate::metrics::welch::MEAN_Z_LIMIT
            ),
            None => println!("no variances given: statistical test skipped"),
        }
    }
    Ok(passed)
}

/// Arguments of `weft export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Target renderer: mitsuba (Mitsuba 3.x).
    #[arg(value_parser = ["mitsuba"])]
    pub format: String,
    /// Scene file (as for `weft render`).
    pub scene: PathBuf,
    /// Folder to write scene.xml and its assets into (created if missing).
    pub dir: PathBuf,
    /// Texture filter to export for every texture (as `weft render --filter`).
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filter: Option<FilterKind>,
    /// Pixel filter to export, overriding [film] pixel_filter (as `weft render --pixel-filter`).
    #[arg(long, value_parser = parse_pixel_filter)]
    pub pixel_filter: Option<PixelFilter>,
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
    use crate::texture::{FilterStats, Image, ImageTexture, UvFootprint, Wrap};
    let img = Image::load(&a.texture, None)?;
    let mut tex = ImageTexture::new(img, Wrap::default(), a.filter, a.max_anisotropy.max(1.0));
    tex.prepare(a.filter);
    let text = std::fs::read_to_string(&a.footprints)
        .map_err(|e| Error::file(&a.footprints, format!("cannot read: {e}")))?;
    let mut out = String::new();
    let mut rng = crate::sampling::Rng::new(0, 0);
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
    let tmp = a.output.with_extension("tmp");
    std::fs::write(&tmp, out)
        .and_then(|_| std::fs::rename(&tmp, &a.output))
        .map_err(|e| Error::file(&a.output, format!("cannot write: {e}")))
}

/// Arguments of `weft filters`.
#[derive(clap::Args, Debug)]
pub struct FiltersArgs {
    /// Scene file (as for `weft render`); its spp is the filters' spp.
    pub scene: PathBuf,
    /// Folder for the report (created if missing; files in it are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Filters to compare, comma-separated (default: all seven).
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
    let filters = a.filters.clone().unwrap_or_else(|| {
        FilterKind::NAMES
            .iter()
            .map(|n| n.parse().unwrap())
            .collect()
    });
    let opts = crate::evaluate::EvalOptions {
        filters,
        gt_spp: a.gt_spp,
        frames: a.frames,
        threads: a.threads.map(|t| t as usize),
        progress: std::io::stderr().is_terminal(),
    };
    let r = crate::evaluate::evaluate(&a.scene, &a.out, &opts)?;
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

/// Arguments of `weft render`.
#[derive(clap::Args, Debug)]
pub struct RenderArgs {
    /// Scene file: .toml (weft's format, see scenes/README.md), .obj (with its .mtl), .gltf or .glb.
    pub scene: PathBuf,
    /// Output image; .exr writes 32-bit float RGB (plus AOV layers), .png writes clamped sRGB.
    #[arg(short, long)]
    pub output: PathBuf,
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
    /// each pixel's mean from the sample moments; box pixel filter only). EXR output only.
    #[arg(long, value_parser = Aovs::parse)]
    pub aov: Option<Aovs>,
    /// Texture filter for every texture, overriding each texture's `filter`: point, bilinear,
    /// trilinear, ripmap, aniso, ewa or stochastic.
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filter: Option<FilterKind>,
    /// Pixel filter, overriding [film] pixel_filter: box (one pixel wide) or gaussian
    /// (Mitsuba's, standard deviation 0.5 pixel).
    #[arg(long, value_parser = parse_pixel_filter)]
    pub pixel_filter: Option<PixelFilter>,
    /// BVH layout to trace with: bvh2 (binary, the default: faster on this project's
    /// benchmarks) or cwbvh (compressed 8-wide).
    #[arg(long, value_parser = ["bvh2", "cwbvh"], default_value = "bvh2")]
    pub bvh: String,
    /// After rendering, print per-filter texture statistics: lookups, texels read per lookup
    /// (mean and max), probes per lookup, how often anisotropy was clamped, pyramid memory.
    #[arg(long)]
    pub stats: bool,
    /// Do not print the progress bar or the summary line.
    #[arg(short, long)]
    pub quiet: bool,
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
    let format = crate::output::format_of(&a.output)?;
    if a.aov.is_some_and(|x| x != Aovs::default()) && format != crate::output::Format::Exr {
        return Err(Error::Usage(format!(
            "{}: --aov needs an .exr output",
            a.output.display()
        )));
    }
    let overrides = Overrides {
        spp: a.spp,
        size: a.size,
        seed: a.seed,
        filter: a.filter,
        pixel_filter: a.pixel_filter,
    };
    let scene = Scene::load_with(&a.scene, &overrides)?;
    if a.aov.is_some_and(|x| x.variance) && scene.film.pixel_filter != PixelFilter::Box {
        return Err(Error::Usage(format!(
            "{}: --aov variance needs pixel_filter = \"box\" (a Gaussian shares samples between pixels)",
            a.scene.display()
        )));
    }
    if !a.quiet {
        for n in &scene.notes {
            eprintln!("note: {n}");
        }
    }
    let layout = if a.bvh == "bvh2" {
        BvhLayout::Bvh2
    } else {
        BvhLayout::CwBvh
    };
    let accel = Accel::build_with(&scene, layout);
    let opts = RenderOptions {
        threads: a.threads.map(|t| t as usize),
        aovs: a.aov.unwrap_or_default(),
        progress: !a.quiet && std::io::stderr().is_terminal(),
    };
    let out = render(&scene, &accel, &opts);
    crate::output::write(&out, &a.output)?;
    if !a.quiet {
        let s = out.stats;
        let secs = s.wall.as_secs_f64().max(1e-9);
        eprintln!(
            "{}: {}x{} at {} spp in {:.2} s, {:.3} M samples/s, {:.3} M rays/s{}",
            a.output.display(),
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
        eprint!("{}", stats_table(&scene, &out.stats.filters));
    }
    Ok(())
}

/// The `--stats` table: one row per filter that made lookups, plus pyramid memory.
pub fn stats_table(scene: &Scene, filters: &[crate::texture::FilterStats; 7]) -> String {
    let mut s = String::from(
        "filter      lookups  texels/lookup  max texels  probes/lookup  clamped  pyramid memory\n",
    );
    for (i, f) in filters.iter().enumerate() {
        if f.lookups == 0 {
            continue;
        }
        let name = FilterKind::NAMES[i];
        let mem: usize = scene
            .textures
            .iter()
            .filter(|t| scene.filter_override.unwrap_or(t.filter) as usize == i)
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

/// Parses arguments and runs; returns the process exit code (2 for any bad input).
pub fn main() -> i32 {
    let cli = Cli::parse();
    let r = match &cli.command {
        Command::Render(a) => run_render(a),
        Command::Filters(a) => run_filters(a),
        Command::Lookup(a) => run_lookup(a),
        Command::Compare(a) => match run_compare(a) {
            Ok(true) => Ok(()),
            Ok(false) => return 1,
            Err(e) => Err(e),
        },
        Command::Synth(m) => crate::synth_cli::run_synth(m),
        Command::SynthEval(a) => crate::synth_cli::run_eval(a),
        Command::Procedural(a) => crate::synth_cli::run_procedural(a),
        Command::Regress(a) => {
            let o = crate::regress::RegressOptions {
                scenes: a.scenes.clone(),
                reference: a.reference.clone(),
                report: a.report.clone(),
                only: a.only.clone(),
                update: a.update,
                threads: a.threads.map(|t| t as usize),
                progress: std::io::stderr().is_terminal(),
            };
            match crate::regress::run(&o) {
                Ok(true) => Ok(()),
                Ok(false) => return 1,
                Err(e) => Err(e),
            }
        }
        Command::Export(a) => Scene::load_with(
            &a.scene,
            &Overrides {
                filter: a.filter,
                pixel_filter: a.pixel_filter,
                ..Default::default()
            },
        )
        .and_then(|scene| crate::export::mitsuba::export(&scene, &a.dir)),
    };
    match r {
        Ok(()) => 0,
        Err(e) => {
            eprintln!("error: {e}");
            2
        }
    }
}
