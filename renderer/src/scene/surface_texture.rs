//! `type = "synth"` textures with `surface = "SHAPE"`: synthesized on a named `obj` or `gltf`
//! shape's surface, into its texture atlas, by weft-synth's surface graphcut (Zhou et al. 2005),
//! and cached by content hash like every synth texture. The shape is then rendered with that
//! atlas — its own uvs when they form one, else the atlas weft generates for it (deterministic,
//! so it is rebuilt on every load and always agrees with the cached texture).
//!
//! The synthesis runs in the mesh file's own coordinates (every mesh of the file, in order, as
//! one surface), so `texel_size` is in file units and the shape's transform does not change
//! the texture. A generated atlas splits vertices along chart seams and drops the file's
//! shading normals (the split vertices have none to carry).

use crate::shape::Mesh;
use crate::texture::image::{ColorSpace, Image};
use glam::{Vec2, Vec3};
use std::path::{Path, PathBuf};
use weft_synth::surface::atlas::{self, AtlasOptions};
use weft_synth::surface::field::Field;
use weft_synth::surface::graphcut::{Surface, SurfaceGraphcut};
use weft_synth::surface::mcgim::Mcgim;
use weft_synth::surface::mesh::SurfaceMesh;
use weft_synth::{Error, Options, Result};

/// Every mesh of a loaded file as one surface mesh (uvs kept only if every mesh has them).
pub fn surface_mesh(meshes: &[Mesh]) -> SurfaceMesh {
    let all_uvs = meshes.iter().all(|m| m.uvs.len() == m.positions.len());
    let mut s = SurfaceMesh::default();
    for m in meshes {
        let base = s.positions.len() as u32;
        s.positions
            .extend(m.positions.iter().map(|p| Vec3::new(p.x, p.y, p.z)));
        if all_uvs {
            s.uvs.extend(m.uvs.iter().map(|t| Vec2::new(t.x, t.y)));
        }
        s.faces
            .extend(m.indices.iter().map(|t| t.map(|i| i + base)));
    }
    s
}

/// A mesh file's surface with an atlas at `o.resolution`: its own uvs when they form one
/// (`None` beside it), else a generated atlas and why the own uvs were not used.
pub fn with_atlas(mesh: SurfaceMesh, o: &AtlasOptions) -> Result<(SurfaceMesh, Option<String>)> {
    match atlas::atlas_problem(&mesh, o.resolution) {
        None => Ok((mesh, None)),
        Some(why) => Ok((atlas::generate(&mesh, o)?, Some(why))),
    }
}

/// The loaded meshes of a shape replaced by one mesh with the generated atlas (material,
/// emission and name from the first).
pub fn replace_with_atlas(meshes: &mut Vec<Mesh>, from: usize, atlas: &SurfaceMesh) {
    let Some(first) = meshes.get(from).cloned() else {
        return;
    };
    meshes.truncate(from);
    meshes.push(Mesh {
        name: first.name,
        positions: atlas.positions.clone(),
        normals: Vec::new(),
        uvs: atlas.uvs.clone(),
        indices: atlas.faces.clone(),
        material: first.material,
        emission: first.emission,
        emission_texture: first.emission_texture,
        normal_map: first.normal_map,
        world_to_object: first.world_to_object,
    });
}

/// What a surface `synth` texture asks for.
pub struct SurfaceSpec {
    /// The exemplar file.
    pub exemplar: PathBuf,
    /// The named shape's mesh file, and its surface as loaded.
    pub mesh_file: PathBuf,
    /// Its surface, every mesh of the file in order.
    pub mesh: SurfaceMesh,
    /// The method's parameters.
    pub method: SurfaceGraphcut,
    /// Every given key as text, for the cache key.
    pub params: String,
    /// Atlas texels per side, and padding between generated charts.
    pub atlas: AtlasOptions,
    /// File units per exemplar texel (`None`: the mean atlas texel size).
    pub texel_size: Option<f32>,
    /// The direction the exemplar's up follows (`None`: weft-synth's default field).
    pub up: Option<Vec3>,
    /// Seed.
    pub seed: u64,
    /// The exemplar's encoding (sRGB for 8/16-bit files unless `color_space = "linear"`).
    pub color_space: Option<ColorSpace>,
    /// Folder of cached results.
    pub cache: PathBuf,
}

/// The atlas texture of a surface `synth` texture (from the cache or synthesized) and, when
/// the mesh's own uvs are not an atlas, the generated atlas the shape must be rendered with.
pub fn synthesized(spec: &SurfaceSpec) -> Result<(Image, Option<SurfaceMesh>)> {
    let file_err = |file: &Path, msg: String| Error::File {
        file: file.to_owned(),
        msg,
    };
    let (mesh, generated) = with_atlas(spec.mesh.clone(), &spec.atlas)
        .map_err(|e| file_err(&spec.mesh_file, e.to_string()))?;
    let bytes = weft_synth::io::read_input(&spec.exemplar)
        .map_err(|e| file_err(&spec.exemplar, format!("cannot read exemplar: {e}")))?;
    let mesh_bytes = weft_synth::io::read_input(&spec.mesh_file).unwrap_or_default();
    let space = super::synth_texture::exemplar_space(&spec.exemplar, spec.color_space);
    let params = format!(
        "surface graphcut {} {:?} {} {} {:?} {:?} {}",
        spec.params,
        spec.method,
        spec.atlas.resolution,
        spec.atlas.padding,
        spec.texel_size,
        spec.up,
        spec.seed
    );
    let key = super::synth_texture::fnv1a(&[
        &bytes,
        &mesh_bytes,
        params.as_bytes(),
        super::synth_texture::build_id().as_bytes(),
    ]);
    let cached = spec.cache.join(format!("surface-{key:016x}.exr"));
    let generated = generated.map(|_| mesh.clone());
    if let Ok(img) = weft_synth::Image::load(&cached) {
        return Ok((super::synth_texture::to_texture(&img, space), generated));
    }
    let ex = weft_synth::Image::load(&spec.exemplar)?;
    let n = spec.atlas.resolution;
    let field = match spec.up {
        Some(up) => Field::up(up)?,
        None => Field::default(),
    };
    let g = Mcgim::new(&mesh, n, &field);
    if g.is_empty() {
        return Err(file_err(
            &spec.mesh_file,
            format!("no atlas texel of {n}² lies inside a chart"),
        ));
    }
    let texel_size = spec.texel_size.unwrap_or(g.texel_world);
    let opts = Options {
        seed: spec.seed,
        tileable: false,
        progress: None,
    };
    let surface = Surface::new(&g, texel_size);
    let ind = spec.method.synthesize(&surface, &ex, &opts)?;
    let values = ind.values(&ex);
    let out = weft_synth::surface::gutter::fill(&mesh, &g, &values, ex.channels);
    if out.channels <= 4 && std::fs::create_dir_all(&spec.cache).is_ok() {
        let _ = out.save(&cached, false);
    }
    Ok((super::synth_texture::to_texture(&out, space), generated))
}
