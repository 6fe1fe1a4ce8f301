//! glTF 2.0 (`.gltf` / `.glb`) through the `gltf` crate: meshes under their node transforms,
//! cameras, baseColor factors and textures with their samplers, KHR_texture_transform,
//! emissive factors, and KHR_lights_punctual.
//!
//! Decisions: glTF's uv origin is the image's top-left, weft's the bottom-left, so v becomes
//! 1 − v after KHR_texture_transform is applied. Punctual light intensities are read as
//! radiometric (point and spot: W/sr; directional: W/m²), spot cones are ignored (said in a
//! note). Cameras, perspective or orthographic, are numbered as in the file's `cameras`; the
//! lowest-numbered one a node places is used unless `--camera N` picks another. What weft does
//! not render (skins, morph targets, animations, unsupported extensions) gets one note each.

use super::description::{CameraSpec, Description};
use super::gltf_material::{gltf_material, GltfMaterial};
use super::Mesh;
use crate::camera::FovAxis;
use crate::error::{Error, Result};
use crate::light::{DirectionalLight, Light, PointLight};
use glam::{Mat3, Mat4, Vec2, Vec3};
use std::collections::{BTreeMap, HashMap};
use std::path::Path;

/// The extensions weft reads that a file may list as required.
const SUPPORTED_REQUIRED: &[&str] = &[
    "KHR_texture_transform",
    "KHR_lights_punctual",
    "KHR_materials_emissive_strength",
];

/// Which of a glTF file's cameras a load takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Cameras {
    /// None (a file included in a TOML scene, which has its own camera).
    Ignore,
    /// The lowest-numbered camera a node places, if any.
    First,
    /// Camera `N` of the file's `cameras` (an error if no node places it).
    Index(usize),
}

/// The camera `cam` placed by a node with world transform `xf`; may set the film's height
/// from the camera's aspect ratio.
fn camera_spec(cam: &gltf::Camera, xf: Mat4, d: &mut Description) -> CameraSpec {
    let eye = xf.transform_point3(Vec3::ZERO);
    let fwd = xf.transform_vector3(-Vec3::Z).normalize();
    let up = xf.transform_vector3(Vec3::Y).normalize();
    let mut set_aspect = |aspect: f32| {
        if aspect > 0.0 && aspect.is_finite() {
            d.film.height = ((d.film.width as f32 / aspect).round() as u32).clamp(1, 16384);
        }
    };
    let (fov, ortho) = match cam.projection() {
        gltf::camera::Projection::Perspective(p) => {
            if let Some(a) = p.aspect_ratio() {
                set_aspect(a);
            }
            (p.yfov().to_degrees(), None)
        }
        gltf::camera::Projection::Orthographic(o) => {
            set_aspect(o.xmag() / o.ymag());
            (45.0, Some(o.ymag().abs()))
        }
    };
    CameraSpec {
        eye,
        target: eye + fwd,
        up,
        fov,
        fov_axis: FovAxis::Y,
        ortho,
    }
}

/// One note per glTF feature weft does not render, for the features `doc` uses.
fn unrendered_features(doc: &gltf::Document, path: &Path, d: &mut Description) {
    let mut notes: Vec<String> = Vec::new();
    for e in doc.extensions_used() {
        if !SUPPORTED_REQUIRED.contains(&e) {
            notes.push(format!("extension {e} is not rendered"));
        }
    }
    if doc.skins().next().is_some() {
        notes.push("skins are not applied (meshes are rendered in their bind pose)".into());
    }
    if doc
        .meshes()
        .flat_map(|m| m.primitives())
        .any(|p| p.morph_targets().next().is_some())
    {
        notes.push("morph targets are not applied (the base shapes are rendered)".into());
    }
    if doc.animations().next().is_some() {
        notes.push("animations are not played (the scene is rendered at rest)".into());
    }
    if doc.materials().any(|m| m.occlusion_texture().is_some()) {
        notes.push("occlusion textures are not used (the path tracer finds occlusion)".into());
    }
    for n in notes {
        d.notes.push(format!("{}: {n}", path.display()));
    }
}

/// Loads the default scene of `path` into `d`. `material` overrides every primitive's;
/// `cameras` says which of the file's cameras to take (when `d` has none yet).
pub fn load_into(
    path: &Path,
    d: &mut Description,
    material: Option<usize>,
    cameras: Cameras,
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
    // Camera index → the world transform of the first node that places it.
    let mut placed: BTreeMap<usize, Mat4> = BTreeMap::new();
    while let Some((node, parent)) = stack.pop() {
        let xf = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for c in node.children() {
            stack.push((c, xf));
        }
        if let Some(cam) = node.camera() {
            placed.entry(cam.index()).or_insert(xf);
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
            let (mat_index, uv_xf, emission, emission_texture, normal_map) = entry;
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
                                    // Rows (cos, sin) and (−sin, cos): the extension's
                                    // example and Khronos's TextureTransformTest model (its
                                    // README's GLSL, read as rows, turns the other way).
                                    Vec2::new(c * p.x + s * p.y + ox, -s * p.x + c * p.y + oy)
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
                emission_texture: if material.is_some() {
                    None
                } else {
                    emission_texture
                },
                normal_map: if material.is_some() { None } else { normal_map },
                world_to_object: glam::Mat4::IDENTITY,
            });
        }
    }
    if d.camera.is_none() {
        let cams: Vec<gltf::Camera> = doc.cameras().collect();
        let chosen = match cameras {
            Cameras::Ignore => None,
            Cameras::First => placed.keys().next().copied(),
            Cameras::Index(i) if placed.contains_key(&i) => Some(i),
            Cameras::Index(i) => {
                return Err(Error::file(
                    path,
                    format!(
                        "--camera {i}: the file has {} cameras{}",
                        cams.len(),
                        match placed.keys().map(|k| k.to_string()).collect::<Vec<_>>() {
                            k if k.is_empty() => String::from(", none placed by a node"),
                            k => format!(" (placed: {})", k.join(", ")),
                        }
                    ),
                ))
            }
        };
        if let Some(i) = chosen {
            d.camera = Some(camera_spec(&cams[i], placed[&i], d));
            if cameras == Cameras::First && placed.len() > 1 {
                d.notes.push(format!(
                    "{}: {} cameras; using camera {i}{} (pick another with --camera N)",
                    path.display(),
                    placed.len(),
                    cams[i].name().map_or(String::new(), |n| format!(" `{n}`"))
                ));
            }
        }
    }
    unrendered_features(&doc, path, d);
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
        return Err(Error::file(
            path,
            if skipped > 0 {
                format!(
                    "glTF scene has no triangle meshes ({skipped} point or line primitives, \
                     which weft does not render)"
                )
            } else {
                "glTF scene has no triangle meshes".to_owned()
            },
        ));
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
        let g = gltf::Gltf::from_slice(&bytes).map_err(|e| {
            // A required extension weft does not read (Draco compression, most often) makes
            // the crate report dozens of "Missing data" lines: state the cause instead.
            let required: Vec<String> = gltf::Gltf::from_slice_without_validation(&bytes)
                .map(|g| {
                    g.document
                        .extensions_required()
                        .filter(|x| !SUPPORTED_REQUIRED.contains(x))
                        .map(str::to_owned)
                        .collect()
                })
                .unwrap_or_default();
            match required.first() {
                Some(x) if x == "KHR_draco_mesh_compression" => Error::file(
                    path,
                    "its meshes are Draco-compressed (KHR_draco_mesh_compression), which weft \
                     does not decode; re-export it uncompressed (e.g. `gltf-transform copy`)",
                ),
                Some(_) => Error::file(
                    path,
                    format!(
                        "requires the extension{} {}, which weft does not read",
                        if required.len() > 1 { "s" } else { "" },
                        required.join(", ")
                    ),
                ),
                None => cannot(e),
            }
        })?;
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

/// A whole scene from one glTF file: its meshes, camera and lights, with defaults if missing.
pub fn load_as_scene(path: &Path) -> Result<Description> {
    load_as_scene_with(path, Cameras::First)
}

/// A whole scene from one glTF file, with the camera `cameras` picks.
pub fn load_as_scene_with(path: &Path, cameras: Cameras) -> Result<Description> {
    let mut d = Description::new(path.to_owned());
    d.emitters_are_lights = false;
    load_into(path, &mut d, None, cameras)?;
    Ok(d)
}
