//! Scene textures of type `volume`: a solid synthesized from a 2D exemplar when the scene loads
//! (Kopf et al. 2007, weft-synth's `solid`; cached by content hash like `synth` textures), or a
//! `.wvol` file, made into a [`VolumeTexture`] that the integrator samples at the hit point.

use super::synth_texture::fnv1a;
use crate::texture::image::ColorSpace;
use crate::texture::volume::VolumeTexture;
use std::path::PathBuf;
use weft_synth::solid::Solid;
use weft_synth::volume::Volume;
use weft_synth::Options;

/// Where a `volume` texture comes from.
pub enum VolumeSource {
    /// Synthesize from this exemplar at this size.
    Exemplar {
        /// The 2D exemplar.
        path: PathBuf,
        /// Voxels along x, y and z.
        size: [usize; 3],
        /// Seed.
        seed: u64,
        /// Solid synthesis parameters.
        solid: Solid,
    },
    /// Read this `.wvol` file.
    File(PathBuf),
}

/// Builds the volume texture; `cache` is the scene's cache folder.
pub fn volume(
    source: &VolumeSource,
    color_space: Option<ColorSpace>,
    cache: &std::path::Path,
) -> weft_synth::Result<VolumeTexture> {
    let (vol, space) = match source {
        VolumeSource::File(path) => (
            Volume::load(path)?,
            color_space.unwrap_or(ColorSpace::Linear),
        ),
        VolumeSource::Exemplar {
            path,
            size,
            seed,
            solid,
        } => {
            let bytes = weft_synth::io::read_input(path).map_err(|e| weft_synth::Error::File {
                file: path.clone(),
                msg: format!("cannot read exemplar: {e}"),
            })?;
            let float = path
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("exr") || e.eq_ignore_ascii_case("hdr"));
            let space = color_space.unwrap_or(if float {
                ColorSpace::Linear
            } else {
                ColorSpace::Srgb
            });
            let params = format!("solid {solid:?} {size:?} {seed}");
            let key = fnv1a(&[
                &bytes,
                params.as_bytes(),
                super::synth_texture::build_id().as_bytes(),
            ]);
            let cached = cache.join(format!("solid-{key:016x}.wvol"));
            let vol = match Volume::load(&cached) {
                Ok(v) => v,
                Err(_) => {
                    let ex = weft_synth::Image::load(path)?;
                    let o = Options {
                        seed: *seed,
                        tileable: true,
                        progress: None,
                    };
                    let v = solid.synthesize(&[ex], *size, &o)?;
                    if std::fs::create_dir_all(cache).is_ok() {
                        let _ = v.save(&cached);
                    }
                    v
                }
            };
            (vol, space)
        }
    };
    let texels = super::synth_texture::to_linear_rgba(&vol.data, vol.channels, space);
    Ok(VolumeTexture::new(
        [vol.width, vol.height, vol.depth],
        texels,
    ))
}
