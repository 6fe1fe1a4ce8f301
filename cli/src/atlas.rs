//! `weft atlas` (a mesh with a texture atlas: its own uvs when they form one, else a generated one)
//! and `weft synth atlas` (synthesis on the surface, into that atlas), over weft-synth's
//! `surface` module; meshes are read with the renderer's OBJ and glTF loaders.

use crate::synth::{output_error, synth_error};
use clap::{Args, ValueEnum};
use glam::Vec3;
use std::path::{Path, PathBuf};
use weft_render::error::Error;
use weft_synth::surface::atlas::{self, AtlasOptions};
use weft_synth::surface::field::Field;
use weft_synth::surface::graphcut::{Indirection, Surface, SurfaceGraphcut};
use weft_synth::surface::mcgim::Mcgim;
use weft_synth::surface::mesh::SurfaceMesh;
use weft_synth::surface::pixel::SurfacePixel;
use weft_synth::{Image, Options};

/// `weft atlas`'s arguments.
#[derive(Args, Debug)]
pub struct AtlasArgs {
    /// The mesh (OBJ, or glTF 2.0 .gltf/.glb; every mesh in the file, in world space).
    pub mesh: PathBuf,
    /// Output OBJ with the atlas as its `vt` coordinates.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Texels along each side of the atlas the charts are packed for.
    #[arg(long, default_value_t = AtlasOptions::default().resolution)]
    pub resolution: usize,
    /// Empty texels between charts.
    #[arg(long, default_value_t = AtlasOptions::default().padding)]
    pub padding: usize,
    /// Generate a new atlas even when the mesh's own uvs form one.
    #[arg(long)]
    pub regenerate: bool,
    /// Do not print the summary.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Reads every mesh of an OBJ or glTF file as one surface (uvs kept only if all meshes have
/// them).
pub fn load_surface(path: &Path) -> Result<SurfaceMesh, Error> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    let d = match ext.as_deref() {
        Some("obj") => weft_render::scene::obj::load_as_scene(path)?,
        Some("gltf") | Some("glb") => weft_render::scene::gltf::load_as_scene(path)?,
        _ => {
            return Err(Error::file(
                path,
                "unknown mesh type: expected .obj, .gltf or .glb",
            ))
        }
    };
    let s = weft_render::scene::surface_texture::surface_mesh(&d.meshes);
    s.check("the mesh")
        .map_err(|e| Error::file(path, e.to_string()))?;
    Ok(s)
}

/// The mesh with an atlas: its own uvs when they form one at `o.resolution` (and not
/// `regenerate`), else a generated one. The text says which and why.
pub fn with_atlas(
    mesh: SurfaceMesh,
    o: &AtlasOptions,
    regenerate: bool,
    path: &Path,
) -> Result<(SurfaceMesh, String), Error> {
    let problem = if regenerate {
        Some("--regenerate".to_string())
    } else {
        atlas::atlas_problem(&mesh, o.resolution)
    };
    match problem {
        None => Ok((mesh, "the mesh's own uvs".into())),
        Some(why) => {
            let m = atlas::generate(&mesh, o).map_err(|e| Error::file(path, e.to_string()))?;
            Ok((m, format!("a generated atlas ({why})")))
        }
    }
}

/// A painting mesh's own atlas, refused (naming the mesh) when its uvs do not form one at
/// `n` texels: painting reads a target drawn in that atlas, so it cannot make its own.
pub(crate) fn painted_mesh(path: &Path, n: usize) -> Result<SurfaceMesh, Error> {
    let mesh = load_surface(path)?;
    if let Some(why) = atlas::atlas_problem(&mesh, n) {
        return Err(Error::file(
            path,
            format!("its uvs are not an atlas ({why}); give it one with `weft atlas`"),
        ));
    }
    Ok(mesh)
}

/// The direction field of `--up` (the tangent towards it), else the default field.
pub(crate) fn up_field(up: Option<Vec3>) -> Result<Field, Error> {
    match up {
        Some(up) => Field::up(up).map_err(synth_error),
        None => Ok(Field::default()),
    }
}

/// What every surface command builds before synthesizing: the `n` × `n` geometry image of
/// `mesh` (at `path`) under `field`, in `pool`, and the world size of one synthesized texel
/// (`texel_size`, else the image's own mean). Refuses an image with no texel inside a chart
/// and a texel size that is not positive.
pub(crate) fn geometry_image(
    pool: &rayon::ThreadPool,
    mesh: &SurfaceMesh,
    path: &Path,
    n: usize,
    field: &Field,
    texel_size: Option<f32>,
) -> Result<(Mcgim, f32), Error> {
    let g = pool.install(|| Mcgim::new(mesh, n, field));
    if g.is_empty() {
        return Err(Error::file(
            path,
            format!("no atlas texel of {n}² lies inside a chart"),
        ));
    }
    let texel_size = texel_size.unwrap_or(g.texel_world);
    if !(texel_size > 0.0 && texel_size.is_finite()) {
        return Err(Error::Usage(format!(
            "--texel-size {texel_size} must be > 0"
        )));
    }
    Ok((g, texel_size))
}

/// Runs `weft atlas`.
pub fn run_atlas(a: &AtlasArgs) -> Result<(), Error> {
    if a.output.extension().and_then(|e| e.to_str()) != Some("obj") {
        return Err(Error::file(&a.output, "the atlas is written as .obj"));
    }
    crate::check_output(&a.output)?;
    let mesh = load_surface(&a.mesh)?;
    let o = AtlasOptions {
        resolution: a.resolution,
        padding: a.padding,
    };
    let (m, how) = with_atlas(mesh, &o, a.regenerate, &a.mesh)?;
    let g = Mcgim::new(&m, a.resolution, &Field::default());
    let text = m.to_obj(&format!(
        "weft atlas of {}: {how}, {} charts at {}²",
        a.mesh.display(),
        g.charts,
        a.resolution
    ));
    weft_synth::io::write_bytes_atomic(&a.output, text.as_bytes())
        .map_err(|e| Error::file(&a.output, e))?;
    if !a.quiet {
        let used = g.len() as f64 / (a.resolution * a.resolution) as f64;
        eprintln!(
            "{}: {} faces, {how}: {} charts, {:.1}% of {}² texels inside charts",
            a.output.display(),
            m.faces.len(),
            g.charts,
            100.0 * used,
            a.resolution
        );
    }
    Ok(())
}

/// Surface synthesis methods.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum SurfaceMethod {
    /// Zhou et al. 2005: graphcut surface quilting of work patches on the geometry image.
    Graphcut,
    /// A solid texture (.wvol from `weft synth solid`) read at every surface point.
    Solid,
    /// Wei & Levoy 2001: per-texel neighbourhood matching on the surface, coarse to fine (the
    /// baseline surface quilting is compared with).
    Pixel,
}

/// `weft synth atlas`'s arguments.
#[derive(Args, Debug)]
pub struct SynthAtlasArgs {
    /// The mesh (OBJ or glTF); its uvs are used when they form an atlas, else one is generated.
    pub mesh: PathBuf,
    /// The exemplar (PNG, JPEG or EXR), or comma-separated maps synthesized jointly (written
    /// as OUT, then OUT's stem + `_1`, `_2`, …); for `--method solid`, a .wvol volume.
    #[arg(value_delimiter = ',', required = true)]
    pub exemplar: Vec<PathBuf>,
    /// Output atlas image: .png or .exr.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Atlas texels per side.
    #[arg(long, default_value_t = AtlasOptions::default().resolution)]
    pub size: usize,
    /// The method.
    #[arg(long, value_enum, default_value_t = SurfaceMethod::Graphcut)]
    pub method: SurfaceMethod,
    /// Write the mesh with the atlas used (OBJ), for rendering the result.
    #[arg(long)]
    pub uv_out: Option<PathBuf>,
    /// World units per exemplar texel (default: the mesh's mean atlas texel size).
    #[arg(long)]
    pub texel_size: Option<f32>,
    /// Orientation keys: lines `FACE DX DY DZ`, interpolated over the surface by radial basis
    /// functions.
    #[arg(long, conflicts_with = "up")]
    pub field: Option<PathBuf>,
    /// The direction the exemplar's up follows, projected on the surface, as X,Y,Z
    /// (default: weft-synth's default field, +y).
    #[arg(long, value_parser = parse_vec3)]
    pub up: Option<Vec3>,
    /// Write, instead of colours, each texel's source in the exemplar: EXR channels R = x and
    /// G = y in exemplar pixels (pixel centres at integers), B = rotation in radians.
    #[arg(long)]
    pub coords: bool,
    /// Empty texels between charts when an atlas is generated.
    #[arg(long, default_value_t = AtlasOptions::default().padding)]
    pub padding: usize,
    #[command(flatten)]
    pub graphcut: GraphcutArgs,
    /// Rotated copies of the exemplar matched per patch (graphcut; 1 follows the field only).
    #[arg(long, default_value_t = SurfaceGraphcut::default().rotations)]
    pub rotations: usize,
    /// Neighbourhood side in exemplar pixels, odd (pixel).
    #[arg(long, default_value_t = SurfacePixel::default().window)]
    pub window: usize,
    /// Pyramid levels, coarse to fine (pixel).
    #[arg(long, default_value_t = SurfacePixel::default().levels)]
    pub levels: usize,
    /// Passes per level, the first causal (pixel).
    #[arg(long, default_value_t = SurfacePixel::default().passes)]
    pub passes: usize,
    /// Seed of every random choice: the same seed gives bit-identical output on any thread count.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write 16-bit PNG instead of 8-bit.
    #[arg(long = "16bit")]
    pub sixteen_bit: bool,
    /// Worker threads (default: one per core); the output does not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    pub threads: Option<u32>,
    /// Do not draw the progress bar or print the summary.
    #[arg(short, long)]
    pub quiet: bool,
}

/// Surface graphcut's options, shared by `weft synth atlas` and `weft synth paint`.
#[derive(Args, Debug)]
pub struct GraphcutArgs {
    /// Work patch side in exemplar pixels (graphcut).
    #[arg(long, default_value_t = SurfaceGraphcut::default().patch)]
    pub patch: usize,
    /// Smallest patch side before a piece is kept whatever its seam (graphcut).
    #[arg(long, default_value_t = SurfaceGraphcut::default().min_patch)]
    pub min_patch: usize,
    /// Matching temperature: translations drawn ∝ exp(−C / (k σ²)) (graphcut).
    #[arg(long, default_value_t = SurfaceGraphcut::default().k)]
    pub k: f32,
    /// Mean seam cost per cut pair above which a piece is refused and its patch shrunk by 0.8
    /// (graphcut).
    #[arg(long, default_value_t = SurfaceGraphcut::default().max_seam)]
    pub max_seam: f32,
}

impl GraphcutArgs {
    /// These options with `rotations` rotated copies of the exemplar.
    pub fn options(&self, rotations: usize) -> SurfaceGraphcut {
        SurfaceGraphcut {
            patch: self.patch,
            min_patch: self.min_patch,
            k: self.k,
            max_seam: self.max_seam,
            rotations,
        }
    }
}

pub(crate) fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|t| t.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("`{s}` is not X,Y,Z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("`{s}` is not three finite numbers X,Y,Z")),
    }
}

/// Refuses an output that is not .png or .exr (.exr only when writing `coords`).
pub(crate) fn check_image_output(output: &Path, coords: bool) -> Result<(), Error> {
    let ext = output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if !matches!(ext.as_deref(), Some("png") | Some("exr"))
        || (coords && ext.as_deref() != Some("exr"))
    {
        return Err(Error::file(
            output,
            "unknown output type: expected .png or .exr (.exr for --coords)",
        ));
    }
    Ok(())
}

/// Runs `weft synth atlas`.
pub fn run_synth_atlas(a: &SynthAtlasArgs) -> Result<(), Error> {
    check_image_output(&a.output, a.coords)?;
    if !(16..=16384).contains(&a.size) {
        return Err(Error::Usage(format!(
            "--size {} must be within 16–16384",
            a.size
        )));
    }
    crate::check_output(&a.output)?;
    if let Some(u) = &a.uv_out {
        crate::check_output(u)?;
    }
    let mesh = load_surface(&a.mesh)?;
    let ao = AtlasOptions {
        resolution: a.size,
        padding: a.padding,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(a.threads.unwrap_or(0) as usize)
        .build()
        .map_err(|e| Error::Usage(format!("cannot start threads: {e}")))?;
    let start = std::time::Instant::now();
    let (mesh, how) = with_atlas(mesh, &ao, false, &a.mesh)?;
    let field = match &a.field {
        Some(f) => {
            let text = weft_synth::io::read_text(f).map_err(|e| Error::file(f, e))?;
            Field::parse_keys(&text, &mesh, &f.display().to_string()).map_err(synth_error)?
        }
        None => up_field(a.up)?,
    };
    let (g, texel_size) = geometry_image(&pool, &mesh, &a.mesh, a.size, &field, a.texel_size)?;
    let bar = crate::progress::bar(!a.quiet, 1000);
    let progress = |f: f32| bar.set_position((f * 1000.0) as u64);
    let opts = Options {
        seed: a.seed,
        tileable: false,
        progress: Some(&progress),
    };
    let (values, channels, widths) = match a.method {
        SurfaceMethod::Solid => {
            let [p] = &a.exemplar[..] else {
                return Err(Error::Usage("--method solid takes one .wvol volume".into()));
            };
            let v = weft_synth::volume::Volume::load(p).map_err(synth_error)?;
            let values = weft_synth::surface::solid::bake(&g, &v, texel_size);
            (values, v.channels, vec![v.channels])
        }
        SurfaceMethod::Graphcut | SurfaceMethod::Pixel => {
            let maps: Vec<Image> = a
                .exemplar
                .iter()
                .map(|p| Image::load(p).map_err(synth_error))
                .collect::<Result<_, _>>()?;
            let widths: Vec<usize> = maps.iter().map(|m| m.channels).collect();
            let ex = Image::stack(&maps).map_err(synth_error)?;
            let gc = a.graphcut.options(a.rotations);
            let surface = Surface::new(&g, texel_size);
            let px = SurfacePixel {
                window: a.window,
                levels: a.levels,
                passes: a.passes,
                random: SurfacePixel::default().random,
            };
            let ind = pool
                .install(|| match a.method {
                    SurfaceMethod::Pixel => px.synthesize(&mesh, &field, &surface, &ex, &opts),
                    _ => gc.synthesize(&surface, &ex, &opts),
                })
                .map_err(|e| output_error(e, &a.output))?;
            if a.coords {
                (coords(&ind), 3, vec![3])
            } else {
                (ind.values(&ex), ex.channels, widths)
            }
        }
    };
    bar.finish_and_clear();
    let img = pool.install(|| weft_synth::surface::gutter::fill(&mesh, &g, &values, channels));
    let written = crate::stack::save_stack(&img, &widths, &a.output, a.sixteen_bit)?;
    if let Some(u) = &a.uv_out {
        let text = mesh.to_obj(&format!("weft synth atlas of {}: {how}", a.mesh.display()));
        weft_synth::io::write_bytes_atomic(u, text.as_bytes()).map_err(|e| Error::file(u, e))?;
    }
    if !a.quiet {
        eprintln!(
            "{written}: {}² atlas ({how}, {} charts, {} samples) by {:?} in {:.2} s",
            a.size,
            g.charts,
            g.len(),
            a.method,
            start.elapsed().as_secs_f64()
        );
    }
    Ok(())
}

pub(crate) fn coords(ind: &Indirection) -> Vec<f32> {
    ind.src
        .iter()
        .zip(&ind.angle)
        .flat_map(|(s, &a)| [s.x, s.y, a])
        .collect()
}

/// Work images `synth-eval --mesh` measures coherence and completeness on, and their side.
const WORK_IMAGES: usize = 128;
const WORK_SIDE: usize = 32;

/// `weft synth-eval EXEMPLAR ATLAS --mesh MESH`: the seam visibility, mip bleed, coherence and
/// completeness (on work images) of an atlas texture.
pub fn eval(
    ex: &Image,
    img: &Image,
    path: &Path,
    mesh_path: &Path,
    json: bool,
) -> Result<(), Error> {
    if img.width != img.height {
        return Err(Error::file(
            path,
            format!(
                "an atlas texture is square; this one is {}x{}",
                img.width, img.height
            ),
        ));
    }
    if ex.channels != img.channels {
        return Err(Error::file(
            path,
            format!(
                "{} channels, but the exemplar has {}",
                img.channels, ex.channels
            ),
        ));
    }
    let mesh = load_surface(mesh_path)?;
    if let Some(why) = atlas::atlas_problem(&mesh, img.width) {
        return Err(Error::file(
            mesh_path,
            format!("its uvs are not an atlas: {why}"),
        ));
    }
    let g = Mcgim::new(&mesh, img.width, &Field::default());
    let v = weft_synth::surface::seams::visibility(&mesh, &g, img);
    let values: Vec<f32> = g
        .texel
        .iter()
        .flat_map(|&t| img.pixel(t as usize % g.n, t as usize / g.n).to_vec())
        .collect();
    let surface = Surface::new(&g, g.texel_world);
    let bleed = weft_synth::surface::bleed::mip_bleed(&surface, img);
    let sim =
        weft_synth::surface::similarity::similarity(&surface, &values, ex, WORK_IMAGES, WORK_SIDE);
    if json {
        let mut j = serde_json::to_value(v).unwrap_or_default();
        if let Some(o) = j.as_object_mut() {
            o.insert(
                "mip_bleed".into(),
                serde_json::to_value(&bleed).unwrap_or_default(),
            );
            o.insert(
                "coherence".into(),
                serde_json::to_value(sim.coherence).unwrap_or_default(),
            );
            o.insert(
                "completeness".into(),
                serde_json::to_value(sim.completeness).unwrap_or_default(),
            );
            o.insert("work_images".into(), sim.images.into());
        }
        outln!("{}", serde_json::to_string_pretty(&j).unwrap_or_default());
        return Ok(());
    }
    outln!(
        "seam visibility  across {:.3}  matching {:.3}  (1 = as visible as no seam)",
        v.across,
        v.matching
    );
    outln!(
        "                 {} seam edges, {} points; interior difference {:.4}; {} charts",
        v.seam_edges,
        v.seam_points,
        v.interior,
        g.charts
    );
    outln!(
        "on {} work images of {WORK_SIDE}²: coherence mean {:.4} p95 {:.4}  completeness mean {:.4} p95 {:.4}",
        sim.images, sim.coherence.mean, sim.coherence.p95, sim.completeness.mean, sim.completeness.p95
    );
    let levels: Vec<String> = bleed
        .iter()
        .map(|b| format!("L{} {:.2}%", b.level, 100.0 * b.fraction))
        .collect();
    outln!(
        "mip bleed (border texels leaving the surface's range): {}",
        levels.join("  ")
    );
    Ok(())
}
