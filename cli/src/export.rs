//! `weft export`: a scene for another renderer (Mitsuba 3).

use crate::render::parse_pixel_filter;
use std::path::PathBuf;
use weft_render::error::Error;
use weft_render::scene::{Overrides, PixelFilter, Scene};
use weft_render::texture::FilterKind;

/// Arguments of `weft export`.
#[derive(clap::Args, Debug)]
pub struct ExportArgs {
    /// Target renderer: mitsuba (Mitsuba 3.x).
    #[arg(value_parser = ["mitsuba"])]
    pub format: String,
    /// Scene file (as for `weft render`).
    pub scene: PathBuf,
    /// Folder to write scene.xml and its assets into (created if missing).
    pub dir: PathBuf,
    /// Texture filter to export for every texture (as `weft render --filter`).
    #[arg(long, value_parser = |s: &str| s.parse::<FilterKind>())]
    pub filter: Option<FilterKind>,
    /// Pixel filter to export, overriding [film] pixel_filter (as `weft render --pixel-filter`).
    #[arg(long, value_parser = parse_pixel_filter)]
    pub pixel_filter: Option<PixelFilter>,
}

/// Runs `weft export`.
pub fn run(a: &ExportArgs) -> Result<(), Error> {
    let scene = Scene::load_with(
        &a.scene,
        &Overrides {
            filter: a.filter,
            pixel_filter: a.pixel_filter,
            ..Default::default()
        },
    )?;
    for n in scene
        .notes
        .iter()
        .cloned()
        .chain(weft_render::export::mitsuba::export_notes(&scene))
    {
        eprintln!("note: {n}");
    }
    weft_render::export::mitsuba::export(&scene, &a.dir)
}
