//! Scenes: what is rendered, loaded from weft's TOML, from OBJ or from glTF 2.0.

pub mod camera_path;
pub mod contain;
pub mod description;
pub mod frame;
pub mod gltf;
mod gltf_check;
mod gltf_material;
pub mod material;
pub mod obj;
mod overrides;
mod params;
pub mod surface_texture;
pub mod synth_texture;
pub mod tile;
pub mod toml;
mod toml_btf;
mod toml_camera;
mod toml_material;
mod toml_schema;
mod toml_shape;
mod toml_surface;
mod toml_texture;
pub mod transform;
pub mod volume_texture;

pub use crate::film::PixelFilter;
pub use crate::shape::{Mesh, ShapeRef, Sphere};
pub use material::{Material, Spectrum};

use crate::camera::Camera;
use crate::error::{Error, Result};
use crate::light::Light;
use crate::texture::{FilterKind, ImageTexture};
use glam::Vec3;
use std::path::{Path, PathBuf};

/// Which light transport estimator runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum IntegratorKind {
    /// Surface albedo at the first hit; black on a miss.
    Albedo,
    /// Emission plus direct lighting (next-event estimation and BSDF sampling, MIS).
    Direct,
    /// Unidirectional path tracing with NEE, MIS and Russian roulette.
    #[default]
    Path,
}

/// Image settings.
#[derive(Clone, Debug)]
pub struct Film {
    /// Pixels across.
    pub width: u32,
    /// Pixels down.
    pub height: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Reconstruction filter.
    pub pixel_filter: PixelFilter,
    /// Seed of every pixel's sample streams.
    pub seed: u64,
    /// Where samples go in the pixel and along the path (`[film] sampler`).
    pub sampler: crate::sampler::SamplerKind,
}

impl Default for Film {
    fn default() -> Self {
        Film {
            width: 256,
            height: 144,
            spp: 16,
            pixel_filter: PixelFilter::Box,
            seed: 0,
            sampler: crate::sampler::SamplerKind::default(),
        }
    }
}

/// The integrator's settings.
#[derive(Clone, Copy, Debug)]
pub struct IntegratorSettings {
    /// Estimator.
    pub kind: IntegratorKind,
    /// Longest path, counted as Mitsuba does (1 = emitters seen directly; −1 = unlimited).
    pub max_depth: i32,
}

/// Camera settings given on the command line: each replaces the file's (or the default
/// framing's) value alone.
#[derive(Clone, Copy, Debug, Default)]
pub struct CameraOverrides {
    /// glTF camera number (as in the file's `cameras`); 0 for a TOML scene's own camera.
    pub index: Option<usize>,
    /// Eye position.
    pub eye: Option<Vec3>,
    /// Point looked at.
    pub target: Option<Vec3>,
    /// Up vector.
    pub up: Option<Vec3>,
    /// Horizontal field of view in degrees (makes the camera perspective).
    pub fov: Option<f32>,
}

/// Environment lighting given on the command line, replacing the file's (and the default).
#[derive(Clone, Debug)]
pub enum Sky {
    /// A constant sky of this radiance.
    Color(Vec3),
    /// An equirectangular environment map (scale 1).
    EnvMap(PathBuf),
}

/// Settings given on the command line that take precedence over the file's.
#[derive(Clone, Debug, Default)]
pub struct Overrides {
    /// Samples per pixel.
    pub spp: Option<u32>,
    /// Image size (width, height).
    pub size: Option<(u32, u32)>,
    /// Seed.
    pub seed: Option<u64>,
    /// Texture filter forced on every texture.
    pub filter: Option<FilterKind>,
    /// Pixel filter forced on the film (references use `box`: per-pixel variance needs
    /// pixels that share no samples).
    pub pixel_filter: Option<PixelFilter>,
    /// Sampler forced on the film (references use `independent`: only independent samples give
    /// unbiased per-pixel variances).
    pub sampler: Option<crate::sampler::SamplerKind>,
    /// Level-of-detail bias forced on every texture (`weft render --lod-bias`).
    pub lod_bias: Option<f32>,
    /// Filter of the file textures that choose none (`weft render --default-filter`).
    pub default_filter: Option<FilterKind>,
    /// Camera settings.
    pub camera: CameraOverrides,
    /// Environment lighting.
    pub sky: Option<Sky>,
}

/// Everything a render needs except the acceleration structure.
#[derive(Debug)]
pub struct Scene {
    /// Image settings.
    pub film: Film,
    /// The camera (built for `film`'s size).
    pub camera: Camera,
    /// The camera as described, for rebuilding it (other sizes, dolly moves).
    pub camera_spec: description::CameraSpec,
    /// The camera's keyframed path, if the scene has one (`weft render --frame`).
    pub camera_path: Option<camera_path::CameraPath>,
    /// Integrator settings.
    pub integrator: IntegratorSettings,
    /// Image textures, by index.
    pub textures: Vec<ImageTexture>,
    /// Solid (3D procedural) textures, by index.
    pub solids: Vec<synth_texture::SolidTexture>,
    /// Materials, by index.
    pub materials: Vec<Material>,
    /// Triangle meshes in world space.
    pub meshes: Vec<Mesh>,
    /// Analytic spheres in world space.
    pub spheres: Vec<Sphere>,
    /// All lights, area lights included.
    pub lights: Vec<Light>,
    /// For each mesh, the index of its area light in `lights`.
    pub mesh_lights: Vec<Option<usize>>,
    /// For each sphere, the index of its area light in `lights`.
    pub sphere_lights: Vec<Option<usize>>,
    /// Index in `lights` of the environment (constant or map), if any.
    pub environment: Option<usize>,
    /// A filter forced on every texture (`weft render --filter`).
    pub filter_override: Option<FilterKind>,
    /// One-line notes for the user (defaults that were filled in).
    pub notes: Vec<String>,
}

impl Scene {
    /// Loads a scene by extension: `.toml`, `.obj`, `.gltf` or `.glb`.
    pub fn load(path: &Path) -> Result<Scene> {
        Self::load_with(path, &Overrides::default())
    }

    /// Loads a scene and applies command-line overrides before the camera is built.
    pub fn load_with(path: &Path, o: &Overrides) -> Result<Scene> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase());
        let desc = match ext.as_deref() {
            Some("toml") => toml::load(path)?,
            Some("obj") => obj::load_as_scene(path)?,
            Some("gltf") | Some("glb") => gltf::load_as_scene_with(
                path,
                o.camera
                    .index
                    .map_or(gltf::Cameras::First, gltf::Cameras::Index),
            )?,
            _ => {
                return Err(Error::file(
                    path,
                    "unknown scene type: expected .toml, .obj, .gltf or .glb",
                ))
            }
        };
        let mut desc = desc;
        if let Some(spp) = o.spp {
            desc.film.spp = spp;
        }
        if let Some((w, h)) = o.size {
            desc.film.width = w;
            desc.film.height = h;
        }
        if let Some(seed) = o.seed {
            desc.film.seed = seed;
        }
        if let Some(f) = o.pixel_filter {
            desc.film.pixel_filter = f;
        }
        if let Some(k) = o.sampler {
            desc.film.sampler = k;
        }
        if let Some(f) = o.default_filter {
            desc.set_default_filter(f);
        }
        overrides::apply_camera(&mut desc, &o.camera)?;
        if let Some(sky) = &o.sky {
            overrides::apply_sky(&mut desc, sky)?;
        }
        let mut scene = desc.build()?;
        scene.filter_override = o.filter;
        if let Some(b) = o.lod_bias {
            for t in &mut scene.textures {
                t.lod_bias = b;
            }
        }
        let pyramids: u64 = scene
            .textures
            .iter()
            .map(|t| {
                let kind = o.filter.unwrap_or(t.filter);
                ImageTexture::memory_estimate(t.image.width, t.image.height, kind)
            })
            .fold(0, u64::saturating_add);
        weft_synth::memory::check(
            &format!(
                "the scene's {} textures with their pyramids",
                scene.textures.len()
            ),
            pyramids,
        )
        .map_err(|m| Error::file(path, m))?;
        scene.prepare_textures();
        Ok(scene)
    }

    /// Builds, in parallel, the pyramids each texture's effective filter needs (once; a
    /// texture's pyramids are shared by every material that uses it).
    pub fn prepare_textures(&mut self) {
        use rayon::prelude::*;
        let o = self.filter_override;
        self.textures.par_iter_mut().for_each(|t| {
            let kind = o.unwrap_or(t.filter);
            t.prepare(kind);
        });
    }

    /// Rebuilds the camera from `camera_spec` (after changing it or the film size).
    pub fn rebuild_camera(&mut self) {
        self.camera = self.camera_spec.camera(self.film.width, self.film.height);
    }

    /// Moves the camera to frame `n` of the scene's camera path; the error says why not (no
    /// path, a frame outside it, or a degenerate camera there).
    pub fn set_frame(&mut self, n: i64) -> Result<()> {
        let Some(path) = &self.camera_path else {
            return Err(Error::Usage(
                "the scene has no camera path ([[camera.keys]] in a TOML scene)".into(),
            ));
        };
        let c = path.frame(n).map_err(Error::Usage)?;
        if let Some(why) = c.degenerate() {
            return Err(Error::Usage(format!("camera path at frame {n}: {why}")));
        }
        self.camera_spec = c;
        self.rebuild_camera();
        Ok(())
    }

    /// Total triangle count.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len()).sum()
    }

    /// Whether any material reads a texture through its footprint: without one, integrators
    /// need neither ray differentials nor footprints.
    pub fn reads_footprints(&self) -> bool {
        self.materials.iter().any(|m| m.reads_footprint())
    }
}
