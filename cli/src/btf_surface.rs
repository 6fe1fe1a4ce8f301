//! `weft btf synth SAMPLE --mesh MESH`: a BTF sample quilted over a mesh's atlas by surface
//! graphcut (Zhou et al. 2005, §III), matched on the sample's leading principal coordinates
//! with rotated copies of them, written as the indirection the `btf` material's `atlas` key
//! reads ([`weft_render::btf::atlas`]).
//!
//! Colour and BTF share the synthesis: the features are an image like any exemplar, and
//! `weft synth atlas` runs the same [`SurfaceGraphcut`]. Only the conventions differ — a BTF's
//! tile y follows v, so the features are given to the synthesis with their rows reversed
//! (colour images have row 0 at the top), which turns the synthesis's rotation θ into −θ in the
//! sample's frame, and each texel's azimuth is then measured against the frame the renderer
//! builds there (x along ∂p/∂u).

use crate::atlas::{geometry_image, load_surface, up_field, with_atlas};
use crate::btf_synth::{PlaneMethod, SynthArgs};
use crate::synth::output_error;
use glam::{Vec2, Vec3};
use std::path::{Path, PathBuf};
use weft_render::btf::atlas::{AtlasBtf, Indirection};
use weft_render::btf::{self, synthesis, Btf, InterpolationKind};
use weft_render::error::{Error, Result};
use weft_synth::surface::atlas::AtlasOptions;
use weft_synth::surface::graphcut::{Surface, SurfaceGraphcut};
use weft_synth::surface::mcgim::Mcgim;
use weft_synth::surface::mesh::SurfaceMesh;
use weft_synth::{Image, Options};

/// Rotated copies of the sample matched per patch on a surface (Zhou et al. 2005 use 72).
pub const ROTATIONS: usize = 72;

/// Atlas side when `--size` is not given.
pub const ATLAS_SIZE: usize = 512;

/// The options of `weft btf synth` that apply only on a mesh.
#[derive(clap::Args, Debug, Default)]
pub struct SurfaceArgs {
    /// Synthesize over this mesh's atlas (OBJ or glTF; its uvs when they form an atlas, else a
    /// generated one) instead of the plane; OUT is then the indirection EXR the `btf`
    /// material's `atlas` key reads (R, G = source texel, B = azimuth in radians).
    #[arg(long)]
    pub mesh: Option<PathBuf>,
    /// Write the mesh with the atlas used (OBJ), to render the result on (mesh).
    #[arg(long)]
    pub uv_out: Option<PathBuf>,
    /// Rotated copies of the sample matched per patch (mesh; 1 follows the field only).
    #[arg(long)]
    pub rotations: Option<usize>,
    /// World units per sample texel (mesh; default: the atlas's mean texel size).
    #[arg(long)]
    pub texel_size: Option<f32>,
    /// The orientation field's direction as X,Y,Z, projected on the surface: the tangent the
    /// sample's x axis follows before any rotation (mesh; default: weft-synth's default field).
    #[arg(long, value_parser = crate::atlas::parse_vec3)]
    pub up: Option<Vec3>,
    /// Smallest work patch before a piece is kept whatever its seam (mesh).
    #[arg(long)]
    pub min_patch: Option<usize>,
    /// Mean seam cost per cut pair above which a piece is refused and its patch shrunk (mesh).
    #[arg(long)]
    pub max_seam: Option<f32>,
}

impl SurfaceArgs {
    /// The first mesh-only option given, if any.
    pub fn given(&self) -> Option<&'static str> {
        [
            ("uv-out", self.uv_out.is_some()),
            ("rotations", self.rotations.is_some()),
            ("texel-size", self.texel_size.is_some()),
            ("up", self.up.is_some()),
            ("min-patch", self.min_patch.is_some()),
            ("max-seam", self.max_seam.is_some()),
        ]
        .into_iter()
        .find(|(_, g)| *g)
        .map(|(f, _)| f)
    }
}

/// `features` (or a mask) with its rows reversed: tile rows (y along v) as an image's rows (y down).
pub fn flipped(features: &Image) -> Image {
    let (w, h, c) = (features.width, features.height, features.channels);
    let mut out = Image::new(w, h, c);
    for y in 0..h {
        out.data[y * w * c..(y + 1) * w * c]
            .copy_from_slice(&features.data[(h - 1 - y) * w * c..(h - y) * w * c]);
    }
    out
}

/// Per face, ∂p/∂u and ∂p/∂v of its atlas parametrization.
fn uv_derivatives(mesh: &SurfaceMesh, f: usize) -> (Vec3, Vec3) {
    let [p0, p1, p2] = mesh.triangle(f);
    let [t0, t1, t2] = mesh.uv_triangle(f);
    let (e1, e2) = (p1 - p0, p2 - p0);
    let (d1, d2) = (t1 - t0, t2 - t0);
    let det = d1.x * d2.y - d2.x * d1.y;
    if det.abs() < 1e-20 {
        return (Vec3::ZERO, Vec3::ZERO);
    }
    ((e1 * d2.y - e2 * d1.y) / det, (e2 * d1.x - e1 * d2.x) / det)
}

/// The azimuth α of the sample in the renderer's frame at sample `s`. With the rows reversed,
/// a step δ in the field's tangent frame moves R(−θ)·δ in tile coordinates; the renderer's x
/// axis (∂p/∂u projected on the surface) lies at angle β in that frame, so it reads the tile
/// along β − θ, i.e. the sample lies turned by α = θ − β. Also whether the chart is mirrored
/// there (its ∂p/∂v on the other side of n × ∂p/∂u), which no azimuth can turn into the sample.
fn azimuth(g: &Mcgim, mesh: &SurfaceMesh, s: usize, theta: f32) -> (f32, bool) {
    let n = g.normal[s];
    let (dpdu, dpdv) = uv_derivatives(mesh, g.face[s] as usize);
    let x = dpdu - n * n.dot(dpdu);
    if x.length_squared() < 1e-20 {
        return (theta, false);
    }
    let x = x.normalize();
    let beta = x.dot(g.bitangent[s]).atan2(x.dot(g.tangent[s]));
    (theta - beta, n.cross(x).dot(dpdv) < 0.0)
}

/// The synthesis's per-sample indirection (sources in the rows-reversed features, rotations
/// against the field) as the renderer's atlas indirection: sources in tile coordinates,
/// azimuths in the renderer's frame, gutters filled from across the seams. Also how many
/// samples lie on mirrored charts.
pub fn to_render(
    mesh: &SurfaceMesh,
    g: &Mcgim,
    sample: &Btf,
    ind: &weft_synth::surface::indirection::Indirection,
) -> (Indirection, usize) {
    let h = sample.height as f32;
    let mut mirrored = 0usize;
    let values: Vec<f32> = (0..g.len())
        .flat_map(|s| {
            let src = ind.src[s];
            let (alpha, m) = azimuth(g, mesh, s, ind.angle[s]);
            mirrored += m as usize;
            [src.x, h - 1.0 - src.y, alpha]
        })
        .collect();
    let img = weft_synth::surface::gutter::fill(mesh, g, &values, 3);
    let out = Indirection {
        width: g.n,
        height: g.n,
        src: img
            .data
            .chunks_exact(3)
            .map(|v| Vec2::new(v[0], v[1]))
            .collect(),
        azimuth: img.data.chunks_exact(3).map(|v| v[2]).collect(),
    };
    (out, mirrored)
}

/// Runs `weft btf synth --mesh`.
pub fn run(a: &SynthArgs) -> Result<()> {
    let sa = &a.surface;
    let mesh_path = sa.mesh.as_deref().expect("run with --mesh");
    if let Some(m) = a.method.filter(|&m| m != PlaneMethod::Graphcut) {
        return Err(Error::Usage(format!(
            "--method {} does not apply with --mesh (surface synthesis is graphcut)",
            m.name()
        )));
    }
    for (flag, given) in [
        ("overlap", a.overlap.is_some()),
        ("tolerance", a.tolerance.is_some()),
        ("refine", a.refine.is_some()),
        ("window", a.window.is_some()),
        ("tileable", a.tileable),
        ("no-mean-match", a.no_mean_match),
    ] {
        if given {
            return Err(Error::Usage(format!("--{flag} does not apply with --mesh")));
        }
    }
    let size = match &a.size {
        None => ATLAS_SIZE,
        Some(t) => t
            .parse::<usize>()
            .ok()
            .filter(|n| (16..=16384).contains(n))
            .ok_or_else(|| {
                Error::Usage(format!("--size `{t}` must be the atlas side, 16–16384"))
            })?,
    };
    if a.output.extension().and_then(|e| e.to_str()) != Some("exr") {
        return Err(Error::file(
            &a.output,
            "the indirection is written as EXR: name the output .exr",
        ));
    }
    crate::check_output(&a.output)?;
    if let Some(u) = &sa.uv_out {
        crate::check_output(u)?;
    }
    let sample = btf::file::read_any(&a.sample)?;
    let features = synthesis::geometry_features(&sample, a.terms as usize)
        .map_err(|e| Error::file(&a.sample, e))?;
    let mesh = load_surface(mesh_path)?;
    let ao = AtlasOptions {
        resolution: size,
        ..AtlasOptions::default()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start threads: {e}")))?;
    let start = std::time::Instant::now();
    let (mesh, how) = with_atlas(mesh, &ao, false, mesh_path)?;
    let field = up_field(sa.up)?;
    let (g, texel_size) = geometry_image(&pool, &mesh, mesh_path, size, &field, sa.texel_size)?;
    let d = SurfaceGraphcut::default();
    let gc = SurfaceGraphcut {
        patch: a.patch.unwrap_or(d.patch),
        min_patch: sa.min_patch.unwrap_or(d.min_patch),
        k: a.k.unwrap_or(d.k),
        max_seam: sa.max_seam.unwrap_or(d.max_seam),
        rotations: sa.rotations.unwrap_or(ROTATIONS),
    };
    let bar = crate::progress::bar(!a.quiet, 1000);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let opts = Options {
        seed: a.seed,
        tileable: false,
        progress: Some(&progress),
    };
    let ex = flipped(&features);
    let surface = Surface::new(&g, texel_size);
    let ind = pool
        .install(|| gc.synthesize(&surface, &ex, &opts))
        .map_err(|e| output_error(e, &a.output))?;
    bar.finish_and_clear();
    let (indirection, mirrored) = pool.install(|| to_render(&mesh, &g, &sample, &ind));
    let seconds = start.elapsed().as_secs_f64();
    let report = match &a.report {
        Some(dir) => Some(measure(&mesh, &g, &sample, &indirection, dir)?),
        None => None,
    };
    weft_render::io::output::write_rgb(size, size, indirection.to_rgb(), &a.output)?;
    if let Some(u) = &sa.uv_out {
        let text = mesh.to_obj(&format!(
            "weft btf synth of {} on {}: {how}",
            a.sample.display(),
            mesh_path.display()
        ));
        weft_synth::io::write_bytes_atomic(u, text.as_bytes()).map_err(|e| Error::file(u, e))?;
    }
    if !a.quiet {
        outln!(
        "{}: {size}² atlas of {} ({how}, {} charts, {} samples) from the {}×{} sample on {} terms, {} rotations, in {seconds:.1} s{}",
        a.output.display(),
        mesh_path.display(),
        g.charts,
        g.len(),
        sample.width,
        sample.height,
        features.channels,
        gc.rotations,
        if mirrored > 0 {
            format!("; {mirrored} samples lie on mirrored charts, whose angular frame the azimuth cannot turn into the sample's")
        } else {
            String::new()
        }
    );
    }
    if let (Some(dir), Some(r)) = (&a.report, report) {
        if !a.quiet {
            outln!(
            "seam visibility {:.3} across, {:.3} matching, on the slice seen and lit along the normal",
            r.across,
            r.matching
        );
        }
        write_report(dir, a, &sample, size, &r, seconds)?;
    }
    Ok(())
}

/// The seam visibility of the synthesized BTF's front-lit slice, whose PNG goes into `dir`.
fn measure(
    mesh: &SurfaceMesh,
    g: &Mcgim,
    sample: &Btf,
    ind: &Indirection,
    dir: &Path,
) -> Result<weft_synth::surface::seams::SeamVisibility> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    let baked = AtlasBtf::bake(sample, ind).map_err(Error::Usage)?;
    let interp = InterpolationKind::Barycentric.build(&sample.views, &sample.lights);
    // Seen and lit along the normal: the one slice independent of each texel's frame (any
    // other light would come from a different world direction on either side of a seam
    // between charts whose ∂p/∂u differ).
    let rgb = baked.slice(Vec3::Z, Vec3::Z, interp.as_ref());
    let img = Image {
        width: ind.width,
        height: ind.height,
        channels: 3,
        data: rgb.clone(),
    };
    weft_render::io::output::write_rgb(ind.width, ind.height, rgb, &dir.join("slice.png"))?;
    Ok(weft_synth::surface::seams::visibility(mesh, g, &img))
}

fn write_report(
    dir: &Path,
    a: &SynthArgs,
    sample: &Btf,
    size: usize,
    v: &weft_synth::surface::seams::SeamVisibility,
    seconds: f64,
) -> Result<()> {
    let json = serde_json::json!({
        "sample": a.sample.display().to_string(),
        "mesh": a.surface.mesh.as_ref().map(|m| m.display().to_string()),
        "output": a.output.display().to_string(),
        "atlas_size": size,
        "sample_size": [sample.width, sample.height],
        "seed": a.seed,
        "seconds": seconds,
        "seams": v,
    });
    let esc = |s: String| s.replace('&', "&amp;").replace('<', "&lt;");
    let html = format!(
        "<!doctype html><meta charset=utf-8><title>BTF surface synthesis</title>\
         <style>body{{font-family:sans-serif;margin:2em}}td,th{{padding:2px 10px;text-align:right}}\
         img{{image-rendering:pixelated;width:512px}}</style>\
         <h1>BTF surface synthesis: {}</h1><p>A {size}² atlas of {} from the {}×{} sample {}, \
         seed {}, {seconds:.1} s. The atlas seen and lit along the normal:</p><img src=slice.png>\
         <table><tr><td>seam visibility across seams (1: invisible)</td><td>{:.3}</td></tr>\
         <tr><td>seam visibility, matching points</td><td>{:.3}</td></tr>\
         <tr><td>seam edges / points measured</td><td>{} / {}</td></tr></table>",
        esc(a.output.display().to_string()),
        esc(a
            .surface
            .mesh
            .as_ref()
            .map(|m| m.display().to_string())
            .unwrap_or_default()),
        sample.width,
        sample.height,
        esc(a.sample.display().to_string()),
        a.seed,
        v.across,
        v.matching,
        v.seam_edges,
        v.seam_points,
    );
    crate::btf::write_files(
        dir,
        &[
            (
                "report.json",
                serde_json::to_vec_pretty(&json).unwrap_or_default(),
            ),
            ("report.html", html.into_bytes()),
        ],
    )
}
