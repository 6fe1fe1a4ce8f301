//! Fuzz seeds and readers for BTF files (weft's own, Bonn DFMF) and captured tiles.

use crate::targets::files_with;
use std::path::Path;

/// A small analytic BTF on the coarse dome: 2 × 2 texels, its value a function of the pair.
pub(crate) fn small_btf() -> weft_render::btf::Btf {
    use weft_render::btf::{Btf, BtfData, Dome};
    let dome = Dome::coarse();
    let v = dome.vectors();
    let n = v.len();
    let data = (0..4 * n * n)
        .flat_map(|i| {
            let (t, p) = (i / (n * n), i % (n * n));
            let (a, b) = (v[p / n], v[p % n]);
            let x = 0.1 + 0.05 * t as f32 + 0.3 * a.dot(b).max(0.0);
            [x * b.z, 0.8 * x * b.z, 0.5 * x * b.z]
        })
        .collect();
    Btf {
        views: dome.clone(),
        lights: dome,
        width: 2,
        height: 2,
        data: BtfData::Full(data),
        error: None,
    }
}

pub(crate) fn btf_seeds(_: &Path) -> Vec<Vec<u8>> {
    let b = small_btf();
    let Ok((c, _)) = b.compress(3, 1) else {
        return Vec::new();
    };
    [b, c]
        .iter()
        .filter_map(|b| weft_render::btf::file::encode(b).ok())
        .collect()
}

pub(crate) fn dfmf_seeds(_: &Path) -> Vec<Vec<u8>> {
    let b = small_btf();
    [(1, 4), (11, 2), (12, 4), (0, 2)]
        .into_iter()
        .filter_map(|(m, s)| weft_render::btf::dfmf::encode(&b, m, s, true).ok())
        .collect()
}

/// Indirections over a 3 × 2 atlas: sources inside the 2 × 2 sample, some turned.
pub(crate) fn atlas_seeds(_: &Path) -> Vec<Vec<u8>> {
    let rgb: Vec<f32> = (0..6)
        .flat_map(|i| [(i % 2) as f32 * 0.7, (i / 3) as f32, i as f32 * 0.5])
        .collect();
    weft_render::io::output::encode_rgb_exr(3, 2, rgb)
        .into_iter()
        .collect()
}

pub(crate) fn run_atlas(file: &Path) -> Result<(), String> {
    use weft_render::btf::atlas::{AtlasBtf, Indirection};
    let ind = Indirection::read(file).map_err(|e| e.to_string())?;
    let (sample, _) = small_btf().compress(3, 1)?;
    let baked = AtlasBtf::bake(&sample, &ind)?;
    let t = weft_render::btf::BtfTexture::atlas(
        &baked,
        weft_render::texture::FilterKind::Trilinear,
        8.0,
        Default::default(),
    )?;
    let uv = glam::Vec2::new(0.4, 0.6);
    let a = t.azimuth_at(uv);
    let dir = weft_render::btf::rotation::turn(glam::Vec3::new(0.3, 0.1, 0.9).normalize(), -a);
    evaluate_finite(
        &t,
        uv,
        weft_render::texture::FilterKind::Trilinear,
        dir,
        "an atlas BTF",
    );
    Ok(())
}

/// Looks `t` up at `uv` with a small footprint and `kind`, evaluates it towards `dir` under a
/// zenith light, and panics (a fuzz failure naming `what`) if the value is not finite.
fn evaluate_finite(
    t: &weft_render::btf::BtfTexture,
    uv: glam::Vec2,
    kind: weft_render::texture::FilterKind,
    dir: glam::Vec3,
    what: &str,
) {
    let s = t.lookup(
        uv,
        glam::Vec2::new(0.01, 0.0),
        glam::Vec2::new(0.0, 0.02),
        kind,
        glam::Vec4::splat(0.5),
        &mut Default::default(),
    );
    let v = t.eval(&s, dir, glam::Vec3::Z);
    if !v.is_finite() {
        panic!("{what} evaluation is not finite: {v}");
    }
}

pub(crate) fn tile_seeds(root: &Path) -> Vec<Vec<u8>> {
    // The work folder holds scenes/btf/ as btf/; the seeds are written at its top.
    files_with(&root.join("scenes/btf"), "toml")
        .into_iter()
        .filter(|s| String::from_utf8_lossy(s).contains("[btf]"))
        .map(|s| {
            String::from_utf8_lossy(&s)
                .replace("path = \"", "path = \"btf/")
                .into_bytes()
        })
        .collect()
}

pub(crate) fn run_btf(file: &Path) -> Result<(), String> {
    let b = weft_render::btf::file::read_any(file).map_err(|e| e.to_string())?;
    if b.terms()
        .is_some_and(|k| k <= weft_render::btf::MAX_RENDER_TERMS)
    {
        let t = weft_render::btf::BtfTexture::new(
            &b,
            weft_render::texture::FilterKind::Ewa,
            16.0,
            Default::default(),
        )?;
        evaluate_finite(
            &t,
            glam::Vec2::new(0.3, 0.7),
            weft_render::texture::FilterKind::Ewa,
            glam::Vec3::new(0.3, 0.1, 0.9).normalize(),
            "a BTF",
        );
    }
    Ok(())
}

pub(crate) fn run_tile(file: &Path) -> Result<(), String> {
    let tile = weft_render::scene::tile::load_tile(file).map_err(|e| e.to_string())?;
    let dome = weft_render::btf::Dome::coarse();
    let o = weft_render::capture::CaptureOptions {
        texels: tile.settings.texels.min(2),
        views: dome.clone(),
        lights: dome,
        spp: 1,
        max_depth: tile.settings.max_depth.clamp(1, 4),
        seed: 1,
        shared_paths: true,
        progress: None,
    };
    let (b, _) = weft_render::capture::capture(&tile, &o);
    b.validate()?;
    Ok(())
}
