//! glTF 2.0 (`.gltf` / `.glb`) through the `gltf` crate: meshes under their node transforms,
//! cameras, baseColor factors and textures with their samplers, KHR_texture_transform,
//! emissive factors, and KHR_lights_punctual.
//!
//! Decisions: glTF's uv origin is the image's top-left, weft's the bottom-left, so v becomes
//! 1 − v after KHR_texture_transform is applied. The base colour factor is multiplied into a
//! copy of its texture. Punctual light intensities are read as radiometric (point and spot:
//! W/sr; directional: W/m²), spot cones are ignored (said in a note), and only the first
//! camera found in the node tree is used.

use super::description::{CameraSpec, Description};
use super::{Material, Mesh, Spectrum};
use crate::bsdf::CoatingLut;
use crate::camera::FovAxis;
use crate::color::srgb_to_linear;
use crate::error::{Error, Result};
use crate::light::{DirectionalLight, Light, PointLight};
use crate::texture::{FilterKind, Image, ImageTexture, Wrap, WrapMode};
use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

fn wrap_mode(w: gltf::texture::WrappingMode) -> WrapMode {
    match w {
        gltf::texture::WrappingMode::ClampToEdge => WrapMode::Clamp,
        gltf::texture::WrappingMode::MirroredRepeat => WrapMode::Mirror,
        gltf::texture::WrappingMode::Repeat => WrapMode::Repeat,
    }
}

fn to_image(data: &gltf::image::Data, factor: Vec4, srgb: bool, path: &Path) -> Result<Image> {
    use gltf::image::Format::*;
    let (w, h) = (data.width as usize, data.height as usize);
    let px = &data.pixels;
    let ch = match data.format {
        R8 => 1,
        R8G8 => 2,
        R8G8B8 => 3,
        R8G8B8A8 => 4,
        other => {
            return Err(Error::file(
                path,
                format!("unsupported glTF image format {other:?}"),
            ))
        }
    };
    if px.len() != w * h * ch || w == 0 || h == 0 {
        return Err(Error::file(
            path,
            "glTF image has the wrong number of bytes",
        ));
    }
    let texels = px
        .chunks_exact(ch)
        .map(|c| {
            let g = |i: usize| {
                let v = c[i.min(ch - 1)] as f32 / 255.0;
                if srgb {
                    srgb_to_linear(v)
                } else {
                    v
                }
            };
            let rgb = if ch <= 2 {
                Vec3::splat(g(0))
            } else {
                Vec3::new(g(0), g(1), g(2))
            };
            let a = if ch == 4 {
                c[3] as f32 / 255.0
            } else if ch == 2 {
                c[1] as f32 / 255.0
            } else {
                1.0
            };
            Vec4::new(rgb.x, rgb.y, rgb.z, a) * factor
        })
        .collect();
    Ok(Image {
        width: w,
        height: h,
        channels: ch,
        texels,
    })
}

/// Loads the default scene of `path` into `d`. `material` overrides every primitive's;
/// `with_camera` takes the file's first camera (when `d` has none yet).
pub fn load_into(
    path: &Path,
    d: &mut Description,
    material: Option<usize>,
    with_camera: bool,
) -> Result<()> {
    let (doc, buffers, images) = read(path)?;
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| Error::file(path, "glTF file has no scene"))?;
    let mut materials: HashMap<Option<usize>, GltfMaterial> = HashMap::new();
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
    let mut skipped = 0usize;
    let mut spots = 0usize;
    while let Some((node, parent)) = stack.pop() {
        let xf = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for c in node.children() {
            stack.push((c, xf));
        }
        if let (Some(cam), true, None) = (node.camera(), with_camera, d.camera) {
            if let gltf::camera::Projection::Perspective(p) = cam.projection() {
                if let Some(aspect) = p.aspect_ratio().filter(|a| *a > 0.0 && a.is_finite()) {
                    d.film.height = ((d.film.width as f32 / aspect).round() as u32).clamp(1, 16384);
                }
                let eye = xf.transform_point3(Vec3::ZERO);
                let fwd = xf.transform_vector3(-Vec3::Z).normalize();
                let up = xf.transform_vector3(Vec3::Y).normalize();
                d.camera = Some(CameraSpec {
                    eye,
                    target: eye + fwd,
                    up,
                    fov: p.yfov().to_degrees(),
                    fov_axis: FovAxis::Y,
                });
            }
        }
        if let Some(light) = node.light() {
            let color = Vec3::from(light.color()) * light.intensity();
            let pos = xf.transform_point3(Vec3::ZERO);
            match light.kind() {
                gltf::khr_lights_punctual::Kind::Directional => {
                    let dir = xf.transform_vector3(-Vec3::Z).normalize();
                    d.lights.push(Light::Directional(DirectionalLight {
                        direction: dir,
                        irradiance: color,
                    }));
                }
                gltf::khr_lights_punctual::Kind::Point => {
                    d.lights.push(Light::Point(PointLight {
                        position: pos,
                        intensity: color,
                    }));
                }
                gltf::khr_lights_punctual::Kind::Spot { .. } => {
                    spots += 1;
                    d.lights.push(Light::Point(PointLight {
                        position: pos,
                        intensity: color,
                    }));
                }
            }
        }
        let Some(mesh) = node.mesh() else { continue };
        let nm = Mat3::from_mat4(xf).inverse().transpose();
        for prim in mesh.primitives() {
            if prim.mode() != gltf::mesh::Mode::Triangles {
                skipped += 1;
                continue;
            }
            let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let positions: Vec<Vec3> = reader
                .read_positions()
                .ok_or_else(|| {
                    Error::file(
                        path,
                        format!(
                            "mesh `{}` has a primitive without positions",
                            mesh.name().unwrap_or("?")
                        ),
                    )
                })?
                .map(|p| xf.transform_point3(Vec3::from(p)))
                .collect();
            let normals: Vec<Vec3> = reader
                .read_normals()
                .map(|it| {
                    it.map(|n| (nm * Vec3::from(n)).normalize_or_zero())
                        .collect()
                })
                .unwrap_or_default();
            let indices: Vec<u32> = match reader.read_indices() {
                Some(i) => i.into_u32().collect(),
                None => (0..positions.len() as u32).collect(),
            };
            if !indices.len().is_multiple_of(3) {
                return Err(Error::file(
                    path,
                    "glTF triangle primitive's index count is not a multiple of 3",
                ));
            }
            let mat = prim.material();
            let key = mat.index();
            let entry = match materials.get(&key) {
                Some(e) => *e,
                None => {
                    let e = gltf_material(&mat, &images, d, path)?;
                    materials.insert(key, e);
                    e
                }
            };
            let (mat_index, uv_xf, emission) = entry;
            let tex_coord_set = mat
                .pbr_metallic_roughness()
                .base_color_texture()
                .map_or(0, |t| {
                    t.texture_transform()
                        .and_then(|x| x.tex_coord())
                        .unwrap_or(t.tex_coord())
                });
            let uvs: Vec<Vec2> = reader
                .read_tex_coords(tex_coord_set)
                .map(|it| {
                    it.into_f32()
                        .map(|uv| {
                            let uv = Vec2::from(uv);
                            let uv = match uv_xf {
                                Some([ox, oy, r, sx, sy, _]) => {
                                    let (s, c) = r.sin_cos();
                                    let p = Vec2::new(uv.x * sx, uv.y * sy);
                                    // The spec's GLSL: columns (cos, sin) and (−sin, cos).
                                    Vec2::new(c * p.x - s * p.y + ox, s * p.x + c * p.y + oy)
                                }
                                None => uv,
                            };
                            Vec2::new(uv.x, 1.0 - uv.y)
                        })
                        .collect()
                })
                .unwrap_or_default();
            let n = positions.len() as u32;
            if let Some(bad) = indices.iter().find(|&&i| i >= n) {
                return Err(Error::file(
                    path,
                    format!("glTF index {bad} is out of range for {n} vertices"),
                ));
            }
            d.meshes.push(Mesh {
                name: format!("{}:{}", path.display(), mesh.name().unwrap_or("mesh")),
                normals: if normals.len() == positions.len() {
                    normals
                } else {
                    Vec::new()
                },
                uvs: if uvs.len() == positions.len() {
                    uvs
                } else {
                    Vec::new()
                },
                positions,
                indices: indices
                    .chunks_exact(3)
                    .map(|t| [t[0], t[1], t[2]])
                    .collect(),
                material: material.unwrap_or(mat_index),
                emission,
                world_to_object: glam::Mat4::IDENTITY,
            });
        }
    }
    if skipped > 0 {
        d.notes.push(format!(
            "{}: skipped {skipped} non-triangle primitives",
            path.display()
        ));
    }
    if spots > 0 {
        d.notes.push(format!(
            "{}: {spots} spot lights rendered as point lights (cones ignored)",
            path.display()
        ));
    }
    if d.meshes.is_empty() {
        return Err(Error::file(path, "glTF scene has no triangle meshes"));
    }
    Ok(())
}

/// Reads the document, its buffers and its images: the file through weft's reader (regular
/// files, memory limit), the JSON checked by [`super::gltf_check`], external files named when
/// missing, and the `gltf` crate's own panics contained.
fn read(
    path: &Path,
) -> Result<(
    gltf::Document,
    Vec<gltf::buffer::Data>,
    Vec<gltf::image::Data>,
)> {
    let bytes = crate::io::read_input(path).map_err(|e| Error::file(path, e))?;
    let cannot = |e: gltf::Error| Error::file(path, format!("cannot load glTF: {e}"));
    super::contain::contain(path, "the gltf crate", || {
        let g = gltf::Gltf::from_slice(&bytes).map_err(cannot)?;
        super::gltf_check::check(g.document.as_json(), path)?;
        check_external_files(&g.document, path)?;
        let dir = path.parent().unwrap_or(Path::new("."));
        let buffers = gltf::import_buffers(&g.document, Some(dir), g.blob).map_err(cannot)?;
        let images = gltf::import_images(&g.document, Some(dir), &buffers).map_err(cannot)?;
        Ok((g.document, buffers, images))
    })
}

/// Names a missing external buffer or image (which the crate reports without its name) and
/// refuses ones that are not regular files (a FIFO would block) or exceed the memory limit.
fn check_external_files(doc: &gltf::Document, path: &Path) -> Result<()> {
    let dir = path.parent().unwrap_or(Path::new("."));
    let uris = doc
        .buffers()
        .filter_map(|b| match b.source() {
            gltf::buffer::Source::Uri(u) => Some(u.to_owned()),
            _ => None,
        })
        .chain(doc.images().filter_map(|i| match i.source() {
            gltf::image::Source::Uri { uri, .. } => Some(uri.to_owned()),
            _ => None,
        }));
    for uri in uris {
        if uri.starts_with("data:") {
            continue;
        }
        let file = dir.join(uri.replace("%20", " "));
        let Ok(meta) = std::fs::metadata(&file) else {
            return Err(Error::file(
                path,
                format!(
                    "refers to `{uri}`, which does not exist ({})",
                    file.display()
                ),
            ));
        };
        if !meta.is_file() {
            return Err(Error::file(
                path,
                format!("refers to `{uri}`, which is not a regular file"),
            ));
        }
        weft_synth::memory::check(&format!("reading `{uri}`"), meta.len())
            .map_err(|e| Error::file(path, e))?;
    }
    Ok(())
}

/// Adds glTF texture `tex` (its image × `factor`, sRGB-decoded when `srgb`, with its
/// sampler's wrap modes and magnification filter) to `d`; returns its index.
fn push_texture(
    tex: &gltf::Texture,
    images: &[gltf::image::Data],
    factor: Vec4,
    srgb: bool,
    d: &mut Description,
    path: &Path,
) -> Result<usize> {
    let data = images
        .get(tex.source().index())
        .ok_or_else(|| Error::file(path, "glTF texture refers to a missing image"))?;
    let sampler = tex.sampler();
    d.textures.push(ImageTexture {
        image: Arc::new(to_image(data, factor, srgb, path)?),
        wrap: Wrap {
            u: wrap_mode(sampler.wrap_s()),
            v: wrap_mode(sampler.wrap_t()),
        },
        filter: match sampler.mag_filter() {
            Some(gltf::texture::MagFilter::Nearest) => FilterKind::Point,
            _ => FilterKind::Bilinear,
        },
        max_anisotropy: 16.0,
        lod_bias: 0.0,
        ewa_alpha: crate::texture::ewa::DEFAULT_ALPHA,
        mip: None,
        rip: None,
    });
    Ok(d.textures.len() - 1)
}

/// A converted glTF material: (material index, KHR_texture_transform as
/// [offset x, offset y, rotation, scale x, scale y, unused], emission).
type GltfMaterial = (usize, Option<[f32; 6]>, Option<Vec3>);

/// The weft material for a glTF material: (index, KHR_texture_transform, emission).
fn gltf_material(
    mat: &gltf::Material,
    images: &[gltf::image::Data],
    d: &mut Description,
    path: &Path,
) -> Result<GltfMaterial> {
    let pbr = mat.pbr_metallic_roughness();
    let factor = Vec4::from(pbr.base_color_factor());
    let mut uv_xf = None;
    let albedo = match pbr.base_color_texture() {
        Some(info) => {
            let index = push_texture(&info.texture(), images, factor, true, d, path)?;
            if let Some(t) = info.texture_transform() {
                let (o, s) = (t.offset(), t.scale());
                uv_xf = Some([o[0], o[1], t.rotation(), s[0], s[1], 0.0]);
            }
            Spectrum::Texture(index)
        }
        None => Spectrum::Constant(factor.truncate()),
    };
    let emissive = Vec3::from(mat.emissive_factor()) * mat.emissive_strength().unwrap_or(1.0);
    let material = metallic_roughness(&pbr, albedo, images, d, path)?;
    d.materials.push(material);
    Ok((
        d.materials.len() - 1,
        uv_xf,
        (emissive.max_element() > 0.0).then_some(emissive),
    ))
}

/// Roughness values at which a per-texel material's coating tables are precomputed.
const ROUGHNESS_STEPS: usize = 17;

/// The glTF metallic-roughness model as a weft material: α = roughness² (the glTF BRDF's
/// convention). With constant factors, a dielectric (metallic 0) is a `roughplastic` whose base
/// is the base colour under a coating of index 1.5 (glTF's F0 = 0.04), a metal (metallic 1) a
/// `roughconductor` with F = 1 tinted by the base colour (glTF's F0 = base colour). With a
/// `metallicRoughnessTexture` (metal in blue, roughness in green, linear) or a metallic factor
/// in between, a `MetalRough` mixture read per texel.
fn metallic_roughness(
    pbr: &gltf::material::PbrMetallicRoughness,
    base: Spectrum,
    images: &[gltf::image::Data],
    d: &mut Description,
    path: &Path,
) -> Result<Material> {
    let (metallic, roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
    // glTF's base colour is a constant or an image, never a solid.
    let specular_weight =
        crate::bsdf::rough_plastic::specular_weight(1.0, base.mean(&d.textures).unwrap_or(0.5));
    let texture = match pbr.metallic_roughness_texture() {
        Some(info) => Some(push_texture(
            &info.texture(),
            images,
            Vec4::ONE,
            false,
            d,
            path,
        )?),
        None => None,
    };
    if texture.is_some() || (metallic > 0.0 && metallic < 1.0) {
        // The same tables for every such material: computed once per process.
        static LUTS: std::sync::OnceLock<Arc<Vec<CoatingLut>>> = std::sync::OnceLock::new();
        let luts = LUTS
            .get_or_init(|| {
                Arc::new(
                    (0..ROUGHNESS_STEPS)
                        .map(|k| {
                            let r = k as f32 / (ROUGHNESS_STEPS - 1) as f32;
                            CoatingLut::new((r * r).max(1e-3), 1.5)
                        })
                        .collect(),
                )
            })
            .clone();
        return Ok(Material::MetalRough {
            base,
            metallic,
            roughness,
            texture,
            specular_weight,
            luts,
        });
    }
    let alpha = (roughness * roughness).clamp(1e-3, 1.0);
    Ok(if metallic >= 1.0 {
        Material::RoughConductor {
            alpha,
            eta: Vec3::ZERO,
            k: Vec3::ONE,
            specular_reflectance: base,
        }
    } else {
        Material::RoughPlastic {
            diffuse_reflectance: base,
            alpha,
            int_ior: 1.5,
            ext_ior: 1.0,
            specular_reflectance: Vec3::ONE,
            nonlinear: false,
            specular_weight,
            lut: CoatingLut::shared(alpha, 1.5),
        }
    })
}

/// A whole scene from one glTF file: its meshes, camera and lights, with defaults if missing.
pub fn load_as_scene(path: &Path) -> Result<Description> {
    let mut d = Description::new(path.to_owned());
    load_into(path, &mut d, None, true)?;
    Ok(d)
}
