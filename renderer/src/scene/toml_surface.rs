//! `[textures.NAME]` of `type = "synth"` with `surface = "SHAPE"`: a texture synthesized on a
//! named `obj`/`gltf` shape's surface into its atlas ([`super::surface_texture`]). Keys:
//! `surface` (the shape's `name`), `exemplar`, `method` (`graphcut`, the default), `resolution`
//! (`[n, n]`, the atlas's texels per side, default 512), `padding` (texels between generated
//! charts, default weft-synth's), `texel_size` (file units per exemplar texel, default the mean
//! atlas texel), `up` (`[x, y, z]`, the direction the exemplar's up follows, default +y),
//! `seed`, `color_space`, surface graphcut's `patch`, `min_patch`, `k`, `max_seam` and
//! `rotations` (read by weft-synth), and the lookup keys of image textures, with `wrap`
//! defaulting to `clamp` (an atlas does not tile).

use super::params::Table;
use super::surface_texture::{self, SurfaceSpec};
use super::synth_texture;
use super::toml_texture::sampling_or;
use crate::error::Result;
use crate::texture::{ColorSpace, ImageTexture, Wrap, WrapMode};
use glam::Vec3;
use std::collections::BTreeMap;
use std::path::PathBuf;
use weft_synth::surface::atlas::AtlasOptions;
use weft_synth::surface::graphcut::SurfaceGraphcut;
use weft_synth::surface::mesh::SurfaceMesh;

/// Default atlas side of a surface texture, in texels.
const RESOLUTION: u32 = 512;

/// The shapes a surface texture may name: `name` → (shape type, file for obj/gltf).
pub(crate) type NamedShapes = BTreeMap<String, (String, Option<PathBuf>)>;

/// Atlases generated for named shapes: `name` → (resolution, the atlas mesh).
pub(crate) type Atlases = BTreeMap<String, (usize, SurfaceMesh)>;

/// Reads and synthesizes one surface texture; a generated atlas is recorded for its shape.
pub(super) fn surface_synth(
    t: &mut Table,
    shapes: &NamedShapes,
    atlases: &mut Atlases,
) -> Result<(ImageTexture, String)> {
    let shape: String = t.require("surface")?;
    let file = match shapes.get(&shape) {
        Some((_, Some(file))) => file.clone(),
        Some((kind, None)) => {
            return Err(t.err_at(
                "surface",
                format!("shape `{shape}` is a {kind}; surface textures need an obj or gltf shape"),
            ))
        }
        None => {
            return Err(t.err_at(
                "surface",
                format!("no shape is named `{shape}` (give it `name = \"{shape}\"`)"),
            ))
        }
    };
    let method: String = t.or("method", "graphcut".to_string())?;
    if method != "graphcut" {
        return Err(t.err_at(
            "method",
            format!("unknown surface synthesis method `{method}`, expected graphcut"),
        ));
    }
    let exemplar: String = t.require("exemplar")?;
    let r: Vec<u32> = t.or("resolution", vec![RESOLUTION, RESOLUTION])?;
    let n = match r[..] {
        [w, h] if w == h && (16..=16384).contains(&w) => w as usize,
        _ => {
            return Err(t.err_at(
                "resolution",
                "an atlas is square: resolution = [n, n] with n in 16..=16384",
            ))
        }
    };
    let padding: u32 = t.or("padding", AtlasOptions::default().padding as u32)?;
    let texel_size: Option<f32> = t.get("texel_size")?;
    if texel_size.is_some_and(|s| s.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater)) {
        return Err(t.err_at("texel_size", "texel_size must be > 0"));
    }
    let up: Option<[f32; 3]> = t.get("up")?;
    let seed: u64 = t.or("seed", 0)?;
    let color_space: Option<ColorSpace> = t.get("color_space")?;
    let graphcut = t.synth(SurfaceGraphcut::from_params)?;
    let d = match file.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("obj") => super::obj::load_as_scene(&file)?,
        _ => super::gltf::load_as_scene(&file)?,
    };
    let mesh = surface_texture::surface_mesh(&d.meshes);
    mesh.check("the mesh")
        .map_err(|e| crate::error::Error::file(&file, e.to_string()))?;
    let mut params: Vec<String> = t.taken.iter().map(|(k, v)| format!("{k}={v}")).collect();
    params.push(format!("{:?}", t.name));
    let spec = SurfaceSpec {
        exemplar: t.resolve(&exemplar),
        mesh_file: file,
        mesh,
        method: graphcut,
        params: params.join(" "),
        atlas: AtlasOptions {
            resolution: n,
            padding: padding as usize,
        },
        texel_size,
        up: up.map(Vec3::from),
        seed,
        color_space,
        cache: synth_texture::cache_dir(&t.resolve("")),
    };
    let (image, generated) = surface_texture::synthesized(&spec).map_err(|e| t.synth_error(e))?;
    if let Some(atlas) = generated {
        if let Some((m, _)) = atlases.get(&shape).filter(|(m, _)| *m != n) {
            return Err(t.err_at(
                "resolution",
                format!(
                    "shape `{shape}` already has a generated {m}² atlas; its surface textures \
                     must share one resolution"
                ),
            ));
        }
        atlases.insert(shape.clone(), (n, atlas));
    }
    let tex = sampling_or(t, Wrap::both(WrapMode::Clamp))?.texture(image);
    Ok((tex, format!("synth (surface graphcut on `{shape}`)")))
}
