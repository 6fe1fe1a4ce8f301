//! Wavefront OBJ (with its MTL) through `tobj`: meshes, normals, uvs, and diffuse materials
//! (`Kd`, `map_Kd`, and `Ke` as area emission). OBJ's `vt` v = 0 is the image's bottom row,
//! which is weft's convention, so uvs are kept as they are.

use super::description::Description;
use super::{Material, Mesh, Spectrum};
use crate::error::{Error, Result};
use crate::texture::{Image, ImageTexture, Wrap};
use glam::{Vec2, Vec3};
use std::path::Path;
use std::sync::Arc;

/// Loads `path` into `d`; every mesh gets `material` if given, else its MTL material.
pub fn load_into(path: &Path, d: &mut Description, material: Option<usize>) -> Result<()> {
    let opts = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let latin1 = std::cell::RefCell::new(Vec::new());
    let read = |file: &Path| -> Result<String> {
        let (text, encoding) =
            weft_synth::io::read_text_any(file).map_err(|e| Error::file(file, e))?;
        if let Some(enc) = encoding {
            latin1.borrow_mut().push((file.to_owned(), enc));
        }
        Ok(text)
    };
    let text = name_blanks(read(path)?, "usemtl");
    let dir = path.parent().unwrap_or(Path::new("."));
    let mtl_problem: std::cell::RefCell<Option<Error>> = Default::default();
    let missing: std::cell::RefCell<Vec<std::path::PathBuf>> = Default::default();
    let (models, mtls) = super::contain::contain(path, "the tobj crate", || {
        tobj::load_obj_buf(&mut text.as_bytes(), &opts, |lib| {
            let file = dir.join(lib);
            if !file.exists() {
                // A missing library is common in OBJ practice: the default material, noted.
                missing.borrow_mut().push(file.clone());
                return Err(tobj::LoadError::OpenFileFailed);
            }
            let checked = read(&file)
                .map(|t| name_blanks(t, "newmtl"))
                .and_then(|t| fix_mtl(&file, t));
            match checked {
                Ok(t) => tobj::load_mtl_buf(&mut t.as_bytes()),
                Err(e) => {
                    *mtl_problem.borrow_mut() = Some(e);
                    Err(tobj::LoadError::OpenFileFailed)
                }
            }
        })
        .map_err(|e| match first_bad_number(&text) {
            Some((line, word)) => {
                Error::file(path, format!("line {line}: `{word}` is not a number ({e})"))
            }
            None => Error::file(path, format!("cannot load OBJ: {e}")),
        })
    })?;
    if let Some(e) = mtl_problem.into_inner() {
        return Err(e);
    }
    for (f, enc) in latin1.into_inner() {
        d.notes
            .push(format!("{}: not UTF-8; read as {enc}", f.display()));
    }
    // MTL problems are not fatal in OBJ practice, but say so.
    let missing = missing.into_inner();
    let mtls = mtls.unwrap_or_else(|e| {
        d.notes.push(format!(
            "{}: material library not loaded ({}); using the default material",
            path.display(),
            match missing.first() {
                Some(m) => format!("`{}` does not exist", m.display()),
                None => e.to_string(),
            }
        ));
        Vec::new()
    });
    let mut mtl_index = Vec::with_capacity(mtls.len());
    let mut mtl_emission = Vec::with_capacity(mtls.len());
    if material.is_none() {
        for m in &mtls {
            let albedo = match &m.diffuse_texture {
                Some(tex) => {
                    let image = Image::load(&dir.join(tex.replace('\\', "/")), None)?;
                    d.defaulted_filters.push(d.textures.len());
                    d.textures.push(ImageTexture {
                        image: Arc::new(image),
                        wrap: Wrap::default(),
                        filter: d.default_filter,
                        max_anisotropy: 16.0,
                        lod_bias: 0.0,
                        ewa_alpha: crate::texture::ewa::DEFAULT_ALPHA,
                        mip: None,
                        rip: None,
                    });
                    Spectrum::Texture(d.textures.len() - 1)
                }
                None => {
                    let kd = Vec3::from(m.diffuse.unwrap_or([0.5; 3]));
                    if !kd.is_finite() {
                        return Err(Error::file(
                            path,
                            format!("material `{}`: Kd is not finite", m.name),
                        ));
                    }
                    Spectrum::Constant(kd)
                }
            };
            mtl_index.push(d.materials.len());
            d.materials.push(Material::Diffuse { albedo });
            // tobj 4 reads `Ke` itself; older versions left it among the unknown parameters.
            let ke = m
                .emissive
                .map(Vec3::from)
                .or_else(|| m.unknown_param.get("Ke").and_then(|s| parse_rgb(s)))
                .filter(|e| e.is_finite() && e.max_element() > 0.0);
            mtl_emission.push(ke);
        }
    }
    // Created on first use for objects without a material of their own.
    let mut default_material: Option<usize> = None;
    for model in models {
        let mesh = &model.mesh;
        let n = mesh.positions.len() / 3;
        let positions: Vec<Vec3> = mesh
            .positions
            .chunks_exact(3)
            .map(|p| Vec3::new(p[0], p[1], p[2]))
            .collect();
        let normals: Vec<Vec3> = if mesh.normals.len() == n * 3 {
            mesh.normals
                .chunks_exact(3)
                .map(|p| Vec3::new(p[0], p[1], p[2]).normalize_or_zero())
                .collect()
        } else {
            Vec::new()
        };
        let uvs: Vec<Vec2> = if mesh.texcoords.len() == n * 2 {
            mesh.texcoords
                .chunks_exact(2)
                .map(|p| Vec2::new(p[0], p[1]))
                .collect()
        } else {
            Vec::new()
        };
        let indices: Vec<[u32; 3]> = mesh
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        if let Some(bad) = mesh.indices.iter().find(|&&i| i as usize >= n) {
            return Err(Error::file(
                path,
                format!(
                    "object `{}` indexes vertex {} but has {n}",
                    model.name,
                    bad + 1
                ),
            ));
        }
        let (mat, emission) = match (material, mesh.material_id) {
            (Some(m), _) => (m, None),
            (None, Some(id)) if id < mtl_index.len() => (mtl_index[id], mtl_emission[id]),
            (None, _) => {
                let m = *default_material.get_or_insert_with(|| {
                    d.materials.push(Material::default());
                    d.materials.len() - 1
                });
                (m, None)
            }
        };
        d.meshes.push(Mesh {
            name: format!("{}:{}", path.display(), model.name),
            positions,
            normals,
            uvs,
            indices,
            material: mat,
            emission,
            emission_texture: None,
            normal_map: None,
            world_to_object: glam::Mat4::IDENTITY,
        });
    }
    if d.meshes.iter().all(|m| m.indices.is_empty()) {
        return Err(Error::file(
            path,
            "OBJ has no faces (points and lines are not rendered)",
        ));
    }
    d.meshes.retain(|m| !m.indices.is_empty());
    Ok(())
}

/// `text` with every `key` statement that has no name (`usemtl` alone, `newmtl` alone, as
/// Blender writes for a nameless material) given the name `(unnamed)`, which `tobj` refuses
/// otherwise; the two then still match.
fn name_blanks(text: String, key: &str) -> String {
    let blank = |l: &str| l.trim() == key;
    if !text.lines().any(blank) {
        return text;
    }
    text.lines()
        .map(|l| {
            if blank(l) {
                format!("{key} (unnamed)")
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The first `v`, `vt` or `vn` statement holding a word that is not a number: (line number
/// from 1, the word), to say where `tobj`'s "parse error" is.
fn first_bad_number(text: &str) -> Option<(usize, String)> {
    text.lines().enumerate().find_map(|(i, l)| {
        let mut w = l.split_whitespace();
        match w.next() {
            Some("v") | Some("vt") | Some("vn") => w
                .find(|t| t.parse::<f32>().is_err())
                .map(|t| (i + 1, t.to_owned())),
            _ => None,
        }
    })
}

/// An MTL file's colour statements made readable by `tobj` (which panics on fewer than three
/// numbers): one number is a grey and is written out three times (`Ks 0`, as Blender writes);
/// none or two are refused at their line.
fn fix_mtl(file: &Path, text: String) -> Result<String> {
    let mut changed = false;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let mut tokens = line.split_whitespace();
        let key = tokens.next().unwrap_or("");
        let rest: Vec<&str> = tokens.collect();
        if matches!(key, "Ka" | "Kd" | "Ks" | "Ke" | "Kt" | "Tf") && rest.len() < 3 {
            if let [g] = rest[..] {
                out.push(format!("{key} {g} {g} {g}"));
                changed = true;
                continue;
            }
            return Err(Error::At {
                file: file.to_owned(),
                line: k + 1,
                col: 1,
                msg: format!(
                    "`{}` needs three numbers (r g b) or one (a grey)",
                    crate::error::escape(key)
                ),
            });
        }
        out.push(line.to_owned());
    }
    Ok(if changed { out.join("\n") } else { text })
}

fn parse_rgb(s: &str) -> Option<Vec3> {
    let v: Vec<f32> = s
        .split_whitespace()
        .filter_map(|t| t.parse().ok())
        .collect();
    match v.as_slice() {
        [r, g, b] => Some(Vec3::new(*r, *g, *b)),
        [g] => Some(Vec3::splat(*g)),
        _ => None,
    }
}

/// A whole scene from one OBJ: its meshes, a framing camera and a sky if it has no light.
pub fn load_as_scene(path: &Path) -> Result<Description> {
    let mut d = Description::new(path.to_owned());
    load_into(path, &mut d, None)?;
    Ok(d)
}
