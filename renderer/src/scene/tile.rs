//! BTF tile files: the scene format's `[textures.*]`, `[materials.*]` and `[[shapes]]` describing
//! one period of microgeometry over x, y ∈ [0, 1), z up, plus a `[btf]` table of capture
//! settings. `weft btf capture` reads them.
//!
//! `[btf]` keys (every one optional):
//! - `texels` (integer, default 64, 1‥1024): texels per side of the captured tile.
//! - `dome` (string, default `ubo2014`): `ubo2014`, `coarse`, or a file of `θ φ` lines in
//!   degrees (relative to the tile file), used for both view and light directions.
//! - `spp` (integer, default 16, 1‥65536): camera paths per texel and view, stratified over
//!   the texel's footprint on the reference plane.
//! - `max_depth` (integer, default 8; −1 unlimited): the path tracer's depth (Mitsuba's
//!   counting: 2 is direct lighting only).
//! - `terms` (integer, 1‥4096): compress the capture into this many SVD terms; without it the
//!   full matrix is stored.
//!
//! A tile has no camera, film, integrator or lights — views and lights come from the dome — and
//! no emitters; saying otherwise is an error. The geometry is repeated periodically: it may
//! overhang the tile by up to one period on each side (x, y ∈ [−1, 2)), and must be finite in z.

use super::description::{CameraSpec, Description};
use super::params::Table;
use super::toml::{convert, deserialize, Ctx};
use super::Scene;
use crate::btf::Dome;
use crate::camera::FovAxis;
use crate::error::{Error, Result};
use glam::{Mat4, Vec3};
use std::path::Path;

/// Default texels per side.
pub const DEFAULT_TEXELS: usize = 64;
/// Default camera paths per texel and view.
pub const DEFAULT_SPP: u32 = 16;
/// Default path depth.
pub const DEFAULT_MAX_DEPTH: i32 = 8;
/// Largest texels per side.
pub const MAX_TEXELS: usize = 1024;

/// The `[btf]` table of a tile file.
#[derive(Clone, Debug, PartialEq)]
pub struct TileSettings {
    /// Texels per side.
    pub texels: usize,
    /// View and light directions.
    pub dome: Dome,
    /// Camera paths per texel and view.
    pub spp: u32,
    /// Path depth (−1 unlimited).
    pub max_depth: i32,
    /// SVD terms to compress into, or `None` for the full matrix.
    pub terms: Option<usize>,
}

/// A loaded tile: the scene holding the central period and its eight neighbours (so that
/// overhanging geometry is found from inside the central column), the settings, and the
/// geometry's z range.
pub struct Tile {
    /// The 3 × 3 periods of geometry, ready for [`crate::accel::Accel::build`].
    pub scene: Scene,
    /// The `[btf]` settings.
    pub settings: TileSettings,
    /// Lowest and highest z of the geometry.
    pub z_range: (f32, f32),
}

/// Loads a tile file.
pub fn load_tile(path: &Path) -> Result<Tile> {
    let src = crate::io::read_text(path)
        .map_err(|e| Error::file(path, format!("cannot read tile: {e}")))?;
    let mut parsed = deserialize(path, &src)?;
    let at = |table: &str| {
        let offset = src.find(table).unwrap_or(0);
        Error::at_offset(
            path,
            &src,
            offset,
            format!("{table} does not belong in a BTF tile file: views and lights come from the [btf] dome"),
        )
    };
    if parsed.film.is_some() {
        return Err(at("[film]"));
    }
    if parsed.camera.is_some() {
        return Err(at("[camera]"));
    }
    if parsed.integrator.is_some() {
        return Err(at("[integrator]"));
    }
    if !parsed.lights.is_empty() {
        return Err(at("[[lights]]"));
    }
    let btf = parsed.btf.take();
    let dir = path.parent().map(Path::to_owned).unwrap_or_default();
    let ctx = Ctx {
        file: path,
        src: &src,
        dir,
    };
    let settings = match &btf {
        Some(raw) => read_settings(&mut Table::new(&ctx, "[btf]".into(), raw))?,
        None => TileSettings {
            texels: DEFAULT_TEXELS,
            dome: Dome::ubo2014(),
            spp: DEFAULT_SPP,
            max_depth: DEFAULT_MAX_DEPTH,
            terms: None,
        },
    };
    let mut d = convert(&ctx, parsed)?;
    let z_range = periodic_copies(&mut d, path)?;
    // The camera is never used; giving one keeps the scene builder from framing and noting.
    d.camera = Some(CameraSpec {
        eye: Vec3::new(0.5, 0.5, 10.0),
        target: Vec3::new(0.5, 0.5, 0.0),
        up: Vec3::Y,
        fov: 30.0,
        fov_axis: FovAxis::X,
        ortho: None,
    });
    let mut scene = d.build()?;
    scene.notes.clear();
    scene.prepare_textures();
    Ok(Tile {
        scene,
        settings,
        z_range,
    })
}

fn read_settings(t: &mut Table) -> Result<TileSettings> {
    let texels: i64 = t.or("texels", DEFAULT_TEXELS as i64)?;
    if !(1..=MAX_TEXELS as i64).contains(&texels) {
        return Err(t.err_at(
            "texels",
            format!("`texels` must be in 1..={MAX_TEXELS}, got {texels}"),
        ));
    }
    let dome_name: String = t.or("dome", "ubo2014".to_owned())?;
    let dome = Dome::by_name(&dome_name, &t.resolve(""))
        .map_err(|e| t.err_at("dome", format!("`dome`: {e}")))?;
    let spp: i64 = t.or("spp", DEFAULT_SPP as i64)?;
    if !(1..=65536).contains(&spp) {
        return Err(t.err_at("spp", format!("`spp` must be in 1..=65536, got {spp}")));
    }
    let max_depth: i64 = t.or("max_depth", DEFAULT_MAX_DEPTH as i64)?;
    if max_depth == 0 || !(-1..=1 << 16).contains(&max_depth) {
        return Err(t.err_at(
            "max_depth",
            format!("`max_depth` must be -1 (unlimited) or in 1..=65536, got {max_depth}"),
        ));
    }
    let terms: Option<i64> = t.get("terms")?;
    if let Some(k) = terms {
        if !(1..=4096).contains(&k) {
            return Err(t.err_at("terms", format!("`terms` must be in 1..=4096, got {k}")));
        }
    }
    t.finish("btf")?;
    Ok(TileSettings {
        texels: texels as usize,
        dome,
        spp: spp as u32,
        max_depth: max_depth as i32,
        terms: terms.map(|k| k as usize),
    })
}

/// Checks the geometry fits the periodic tile and adds its eight translated neighbours;
/// returns the z range.
fn periodic_copies(d: &mut Description, path: &Path) -> Result<(f32, f32)> {
    if d.meshes.iter().any(|m| m.emission.is_some())
        || d.spheres.iter().any(|s| s.emission.is_some())
    {
        return Err(Error::file(
            path,
            "a BTF tile has no emitters: its light comes from the dome",
        ));
    }
    let Some((lo, hi)) = super::frame::world_bounds(&d.meshes, &d.spheres) else {
        return Err(Error::file(path, "a BTF tile needs geometry ([[shapes]])"));
    };
    if lo.x < -1.0 || lo.y < -1.0 || hi.x > 2.0 || hi.y > 2.0 {
        return Err(Error::file(
            path,
            format!(
                "tile geometry spans x {}‥{}, y {}‥{}: one period is [0, 1) and it may overhang by at most one period",
                lo.x, hi.x, lo.y, hi.y
            ),
        ));
    }
    let (meshes, spheres) = (d.meshes.clone(), d.spheres.clone());
    for dy in -1..=1 {
        for dx in -1..=1 {
            if dx == 0 && dy == 0 {
                continue;
            }
            let off = Vec3::new(dx as f32, dy as f32, 0.0);
            let back = Mat4::from_translation(-off);
            for m in &meshes {
                let mut c = m.clone();
                c.name = format!("{} ({dx:+},{dy:+})", m.name);
                c.positions.iter_mut().for_each(|p| *p += off);
                c.world_to_object = m.world_to_object * back;
                d.meshes.push(c);
            }
            for s in &spheres {
                let mut c = s.clone();
                c.center += off;
                c.world_to_object = s.world_to_object * back;
                d.spheres.push(c);
            }
        }
    }
    Ok((lo.z, hi.z))
}
