//! `weft export mitsuba`: writes a Mitsuba 3 scene (`scene.xml`) and every asset it needs,
//! keeping weft's conventions where Mitsuba's defaults differ:
//!
//! - meshes are written as OBJ with weft's uvs; Mitsuba's OBJ loader flips v
//!   (`flip_tex_coords`, default true), which maps OBJ's bottom-row v = 0 onto its top-row
//!   image convention, so both renderers see the same texel;
//! - textures are baked to linear float EXR (`raw` is irrelevant for float images), so sRGB
//!   decoding and everything weft computed are identical; filters other than `point` export as
//!   `bilinear`, which is what ground truths are made with;
//! - the film is `hdrfilm` with `float32` components (Mitsuba's default is float16) and the
//!   scene's pixel filter (Mitsuba's default is Gaussian);
//! - `fov_axis` is written explicitly; diffuse and mirror are wrapped in `twosided` (weft's are
//!   two-sided, Mitsuba's one-sided); dielectrics get `ext_ior` = 1 (vacuum, weft's outside);
//! - area emitters stay one-sided, on the counter-clockwise side, as in both renderers;
//! - `direct` exports as `path` with `max_depth` 2 (the same estimator), `albedo` as the `aov`
//!   integrator's `albedo`; `path` writes `rr_depth` (weft's Russian roulette starts where
//!   Mitsuba's default does, at depth 5, with the same survival rule);
//! - spheres are Mitsuba's analytic `sphere`, whose uv weft reproduces (image top row at +z).

use crate::error::{Error, Result};
use crate::io::output;
use crate::light::Light;
use crate::scene::{IntegratorKind, Material, Mesh, PixelFilter, Scene, Spectrum};
use crate::texture::{FilterKind, Image};
use glam::Vec3;
use std::fmt::Write as _;
use std::path::Path;

fn rgb(v: Vec3) -> String {
    format!("{}, {}, {}", v.x, v.y, v.z)
}

fn vec_attrs(v: Vec3) -> String {
    format!("x=\"{}\" y=\"{}\" z=\"{}\"", v.x, v.y, v.z)
}

/// Writes `img` (linear RGB) as a float EXR at `path`.
fn write_exr(img: &Image, path: &Path) -> Result<()> {
    let rgb = img.texels.iter().flat_map(|t| [t.x, t.y, t.z]).collect();
    output::write_rgb(img.width, img.height, rgb, path)
}

/// Writes `mesh` as an OBJ at `path` (positions, uvs and normals when present).
fn write_obj(mesh: &Mesh, path: &Path) -> Result<()> {
    let mut s = String::with_capacity(mesh.positions.len() * 40);
    for p in &mesh.positions {
        let _ = writeln!(s, "v {} {} {}", p.x, p.y, p.z);
    }
    for t in &mesh.uvs {
        let _ = writeln!(s, "vt {} {}", t.x, t.y);
    }
    for n in &mesh.normals {
        let _ = writeln!(s, "vn {} {} {}", n.x, n.y, n.z);
    }
    let (has_t, has_n) = (!mesh.uvs.is_empty(), !mesh.normals.is_empty());
    for tri in &mesh.indices {
        s.push('f');
        for &i in tri {
            let i = i + 1;
            let _ = match (has_t, has_n) {
                (true, true) => write!(s, " {i}/{i}/{i}"),
                (true, false) => write!(s, " {i}/{i}"),
                (false, true) => write!(s, " {i}//{i}"),
                (false, false) => write!(s, " {i}"),
            };
        }
        s.push('\n');
    }
    crate::io::write_bytes(path, s.as_bytes())
}

/// A reflectance property named `name`: an RGB value, or a bitmap of texture `i` (baked to
/// `textureI.exr`) with the texture's filter and wrap mode.
fn reflectance_xml(scene: &Scene, name: &str, s: &Spectrum) -> String {
    match s {
        Spectrum::Constant(c) => format!("<rgb name=\"{name}\" value=\"{}\"/>", rgb(*c)),
        Spectrum::Texture(i) => {
            let t = &scene.textures[*i];
            let kind = scene.filter_override.unwrap_or(t.filter);
            let filter = if kind == FilterKind::Point {
                "nearest"
            } else {
                "bilinear"
            };
            let wrap = match t.wrap.u {
                crate::texture::WrapMode::Repeat => "repeat",
                crate::texture::WrapMode::Clamp => "clamp",
                crate::texture::WrapMode::Mirror => "mirror",
            };
            format!(
                "<texture type=\"bitmap\" name=\"{name}\"><string name=\"filename\" value=\"texture{i}.exr\"/>\
                 <string name=\"filter_type\" value=\"{filter}\"/><string name=\"wrap_mode\" value=\"{wrap}\"/></texture>"
            )
        }
        // Refused before anything is written (see `export`).
        Spectrum::Solid(_) => String::new(),
    }
}

/// The reflectance a material reads from a texture or a solid, if any.
fn textured(m: &Material) -> Option<Spectrum> {
    match m {
        Material::Diffuse { albedo } => Some(*albedo),
        Material::RoughPlastic {
            diffuse_reflectance,
            ..
        } => Some(*diffuse_reflectance),
        Material::RoughConductor {
            specular_reflectance,
            ..
        } => Some(*specular_reflectance),
        Material::MetalRough { base, .. } => Some(*base),
        _ => None,
    }
}

fn bsdf_xml(scene: &Scene, m: &Material) -> String {
    match m {
        Material::Btf { .. } => unreachable!("export refuses BTF materials before writing"),
        Material::Diffuse { albedo } => format!(
            "<bsdf type=\"twosided\"><bsdf type=\"diffuse\">{}</bsdf></bsdf>",
            reflectance_xml(scene, "reflectance", albedo)
        ),
        Material::Mirror { reflectance } => format!(
            "<bsdf type=\"twosided\"><bsdf type=\"conductor\"><string name=\"material\" value=\"none\"/>\
             <rgb name=\"specular_reflectance\" value=\"{}\"/></bsdf></bsdf>",
            rgb(*reflectance)
        ),
        Material::Dielectric { ior } => format!(
            "<bsdf type=\"dielectric\"><float name=\"int_ior\" value=\"{ior}\"/><float name=\"ext_ior\" value=\"1\"/></bsdf>"
        ),
        Material::RoughConductor {
            alpha,
            eta,
            k,
            specular_reflectance,
        } => format!(
            "<bsdf type=\"twosided\"><bsdf type=\"roughconductor\"><string name=\"distribution\" value=\"ggx\"/>\
             <float name=\"alpha\" value=\"{alpha}\"/><boolean name=\"sample_visible\" value=\"true\"/>\
             <rgb name=\"eta\" value=\"{}\"/><rgb name=\"k\" value=\"{}\"/>\
             {}</bsdf></bsdf>",
            rgb(*eta),
            rgb(*k),
            reflectance_xml(scene, "specular_reflectance", specular_reflectance)
        ),
        // Refused before anything is written (see `export`).
        Material::MetalRough { .. } => String::new(),
        Material::RoughPlastic {
            diffuse_reflectance,
            alpha,
            int_ior,
            ext_ior,
            specular_reflectance,
            nonlinear,
            ..
        } => format!(
            "<bsdf type=\"twosided\"><bsdf type=\"roughplastic\"><string name=\"distribution\" value=\"ggx\"/>\
             <float name=\"alpha\" value=\"{alpha}\"/><boolean name=\"sample_visible\" value=\"true\"/>\
             <float name=\"int_ior\" value=\"{int_ior}\"/><float name=\"ext_ior\" value=\"{ext_ior}\"/>\
             <boolean name=\"nonlinear\" value=\"{nonlinear}\"/>{}<rgb name=\"specular_reflectance\" value=\"{}\"/></bsdf></bsdf>",
            reflectance_xml(scene, "diffuse_reflectance", diffuse_reflectance),
            rgb(*specular_reflectance)
        ),
    }
}

/// What an export changes: one note per texture filter that Mitsuba 3 does not have (its
/// `bitmap` reads level 0 only, so every mip or anisotropic filter becomes `bilinear`).
pub fn export_notes(scene: &Scene) -> Vec<String> {
    let mut kinds: Vec<FilterKind> = Vec::new();
    for t in &scene.textures {
        let k = scene.filter_override.unwrap_or(t.filter);
        if !matches!(k, FilterKind::Point | FilterKind::Bilinear) && !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    kinds
        .into_iter()
        .map(|k| {
            format!(
                "texture filter `{}` exported as Mitsuba's `bilinear` (Mitsuba 3's bitmap reads \
                 level 0 only; ground truths are made with bilinear)",
                k.name()
            )
        })
        .collect()
}

/// Writes `scene` for Mitsuba 3 into `dir`: `scene.xml`, `meshK.obj`, `textureK.exr`, `envmap.exr`.
pub fn export(scene: &Scene, dir: &Path) -> Result<()> {
    if scene
        .materials
        .iter()
        .any(|m| matches!(textured(m), Some(Spectrum::Solid(_))))
    {
        return Err(Error::Usage(
            "this scene has a solid (3D procedural) texture, which Mitsuba 3 cannot evaluate; it cannot be exported".into(),
        ));
    }
    if scene
        .materials
        .iter()
        .any(|m| matches!(m, Material::MetalRough { .. }))
    {
        return Err(Error::Usage(
            "this scene has a glTF material with per-texel metallic-roughness (a metal/dielectric mixture with textured roughness), which Mitsuba 3's plugins cannot express; it cannot be exported".into(),
        ));
    }
    if scene
        .materials
        .iter()
        .any(|m| matches!(m, Material::Btf { .. }))
    {
        return Err(Error::Usage(
            "this scene has a BTF material, for which Mitsuba 3 has no plugin; export the microgeometry the BTF was captured from instead".into(),
        ));
    }
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- written by weft export mitsuba -->\n<scene version=\"3.0.0\">\n");
    let integ = match scene.integrator.kind {
        IntegratorKind::Albedo => {
            "<integrator type=\"aov\"><string name=\"aovs\" value=\"albedo:albedo\"/></integrator>"
                .to_string()
        }
        IntegratorKind::Direct => {
            "<integrator type=\"path\"><integer name=\"max_depth\" value=\"2\"/></integrator>"
                .to_string()
        }
        IntegratorKind::Path => format!(
            "<integrator type=\"path\"><integer name=\"max_depth\" value=\"{}\"/><integer name=\"rr_depth\" value=\"{}\"/></integrator>",
            scene.integrator.max_depth,
            crate::integrator::path::RR_DEPTH
        ),
    };
    let _ = writeln!(x, "  {integ}");
    let c = &scene.camera_spec;
    let axis = match c.fov_axis {
        crate::camera::FovAxis::X => "x",
        crate::camera::FovAxis::Y => "y",
    };
    let rfilter = match scene.film.pixel_filter {
        PixelFilter::Box => "box",
        PixelFilter::Gaussian => "gaussian",
    };
    // Mitsuba's orthographic sensor sees [−1, 1] along x (y from the aspect) before to_world.
    let (sensor, lens, scale) = match c.ortho {
        None => (
            "perspective",
            format!(
                "<float name=\"fov\" value=\"{}\"/><string name=\"fov_axis\" value=\"{axis}\"/>",
                c.fov
            ),
            String::new(),
        ),
        Some(h) => {
            let w = h * scene.film.width as f32 / scene.film.height as f32;
            (
                "orthographic",
                String::new(),
                format!("<scale x=\"{w}\" y=\"{w}\"/>"),
            )
        }
    };
    let _ = writeln!(
        x,
        "  <sensor type=\"{sensor}\">\n    {lens}\n    \
         <transform name=\"to_world\">{scale}<lookat origin=\"{}\" target=\"{}\" up=\"{}\"/></transform>\n    \
         <sampler type=\"independent\"><integer name=\"sample_count\" value=\"{}\"/><integer name=\"seed\" value=\"{}\"/></sampler>\n    \
         <film type=\"hdrfilm\"><integer name=\"width\" value=\"{}\"/><integer name=\"height\" value=\"{}\"/>\
         <string name=\"pixel_format\" value=\"rgb\"/><string name=\"component_format\" value=\"float32\"/><rfilter type=\"{rfilter}\"/></film>\n  </sensor>",
        rgb(c.eye), rgb(c.target), rgb(c.up), scene.film.spp, scene.film.seed % (1 << 31), scene.film.width, scene.film.height
    );
    for (i, t) in scene.textures.iter().enumerate() {
        let used = scene
            .materials
            .iter()
            .any(|m| matches!(textured(m), Some(Spectrum::Texture(j)) if j == i));
        if used {
            write_exr(&t.image, &dir.join(format!("texture{i}.exr")))?;
        }
    }
    for (i, m) in scene.meshes.iter().enumerate() {
        write_obj(m, &dir.join(format!("mesh{i}.obj")))?;
        let emit = match (
            m.emission,
            m.emission_texture.and_then(|t| scene.textures.get(t)),
        ) {
            (None, _) => String::new(),
            (Some(e), None) => format!(
                "<emitter type=\"area\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                rgb(e)
            ),
            (Some(e), Some(t)) => {
                // Mitsuba multiplies no factor into a bitmap: bake it (weft reads level 0
                // bilinearly for emission, as Mitsuba's bitmap does).
                let mut img = (*t.image).clone();
                for x in &mut img.texels {
                    *x = (x.truncate() * e).extend(x.w);
                }
                write_exr(&img, &dir.join(format!("emission{i}.exr")))?;
                let wrap = match t.wrap.u {
                    crate::texture::WrapMode::Repeat => "repeat",
                    crate::texture::WrapMode::Clamp => "clamp",
                    crate::texture::WrapMode::Mirror => "mirror",
                };
                format!(
                    "<emitter type=\"area\"><texture type=\"bitmap\" name=\"radiance\">\
                     <string name=\"filename\" value=\"emission{i}.exr\"/>\
                     <string name=\"filter_type\" value=\"bilinear\"/>\
                     <string name=\"wrap_mode\" value=\"{wrap}\"/></texture></emitter>"
                )
            }
        };
        // weft shades a mesh without normals flat; Mitsuba would compute smooth ones.
        let flat = if m.normals.is_empty() {
            "<boolean name=\"face_normals\" value=\"true\"/>"
        } else {
            ""
        };
        let mut bsdf = bsdf_xml(scene, &scene.materials[m.material]);
        if let Some(t) = m
            .normal_map
            .and_then(|(t, scale)| scene.textures.get(t).map(|x| (x, scale)))
        {
            // Mitsuba's `normalmap` has no scale: bake it into the map, re-encoded.
            let (tex, scale) = t;
            let mut img = (*tex.image).clone();
            for v in &mut img.texels {
                let n = glam::Vec3::new(
                    (2.0 * v.x - 1.0) * scale,
                    (2.0 * v.y - 1.0) * scale,
                    2.0 * v.z - 1.0,
                )
                .normalize_or_zero();
                *v = (0.5 * (n + glam::Vec3::ONE)).extend(1.0);
            }
            write_exr(&img, &dir.join(format!("normal{i}.exr")))?;
            bsdf = format!(
                "<bsdf type=\"normalmap\"><texture type=\"bitmap\" name=\"normalmap\">\
                 <string name=\"filename\" value=\"normal{i}.exr\"/><boolean name=\"raw\" value=\"true\"/>\
                 <string name=\"filter_type\" value=\"bilinear\"/></texture>{bsdf}</bsdf>"
            );
        }
        let _ = writeln!(
            x,
            "  <shape type=\"obj\"><string name=\"filename\" value=\"mesh{i}.obj\"/>{flat}{bsdf}{emit}</shape>"
        );
    }
    for s in &scene.spheres {
        let emit = s.emission.map_or(String::new(), |e| {
            format!(
                "<emitter type=\"area\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                rgb(e)
            )
        });
        let _ = writeln!(
            x,
            "  <shape type=\"sphere\"><point name=\"center\" {}/><float name=\"radius\" value=\"{}\"/>{}{emit}</shape>",
            vec_attrs(s.center),
            s.radius,
            bsdf_xml(scene, &scene.materials[s.material])
        );
    }
    for l in &scene.lights {
        match l {
            Light::Point(p) => {
                let _ = writeln!(x, "  <emitter type=\"point\"><point name=\"position\" {}/><rgb name=\"intensity\" value=\"{}\"/></emitter>", vec_attrs(p.position), rgb(p.intensity));
            }
            Light::Directional(d) => {
                let _ = writeln!(x, "  <emitter type=\"directional\"><vector name=\"direction\" {}/><rgb name=\"irradiance\" value=\"{}\"/></emitter>", vec_attrs(d.direction), rgb(d.irradiance));
            }
            Light::Constant(c) => {
                let _ = writeln!(
                    x,
                    "  <emitter type=\"constant\"><rgb name=\"radiance\" value=\"{}\"/></emitter>",
                    rgb(c.radiance)
                );
            }
            Light::EnvMap(e) => {
                write_exr(e.image(), &dir.join("envmap.exr"))?;
                let _ = writeln!(x, "  <emitter type=\"envmap\"><string name=\"filename\" value=\"envmap.exr\"/><float name=\"scale\" value=\"{}\"/></emitter>", e.scale());
            }
            Light::Area(_) => {} // written with its shape
        }
    }
    x.push_str("</scene>\n");
    let path = dir.join("scene.xml");
    crate::io::write_bytes(&path, x.as_bytes())
}
