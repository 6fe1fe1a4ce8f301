//! Scene textures made by weft-synth: `type = "synth"` (an exemplar-based method, synthesized
//! when the scene loads and cached by content hash) and `type = "procedural"` (a 2D pattern
//! rendered at the given resolution). Both become ordinary image textures, so every filter,
//! the pyramids and the Mitsuba exporter (which bakes them to EXR) treat them alike.

use crate::color::srgb_to_linear;
use crate::texture::image::{ColorSpace, Image};
use glam::Vec4;
use std::path::{Path, PathBuf};
use weft_synth::procedural::Procedural;
use weft_synth::{Options, Synthesizer};

/// FNV-1a's 64-bit offset basis.
const FNV_OFFSET: u64 = 0xcbf2_9ce4_8422_2325;

/// FNV-1a, 64-bit, of `bytes` continuing from state `h`.
fn fnv1a_extend(mut h: u64, bytes: &[u8]) -> u64 {
    for &b in bytes {
        h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// FNV-1a, 64-bit, of `parts`, each followed by a 0xff separator (so part boundaries count):
/// a stable content hash for cache names (std's hasher may change between Rust releases, which
/// would orphan every cache entry). Hand-written: a few lines, no crate needed.
pub(crate) fn fnv1a(parts: &[&[u8]]) -> u64 {
    parts
        .iter()
        .fold(FNV_OFFSET, |h, p| fnv1a_extend(fnv1a_extend(h, p), &[0xff]))
}

/// What identifies this build of weft in cache keys: its version and its executable's size and
/// modification time, so a rebuilt weft (whose methods may have changed) never reads what an
/// older one cached.
pub(super) fn build_id() -> String {
    let exe = std::env::current_exe()
        .and_then(|p| p.metadata())
        .map(|m| {
            let t = m
                .modified()
                .ok()
                .and_then(|t| t.duration_since(std::time::UNIX_EPOCH).ok())
                .map_or(0, |d| d.as_nanos());
            format!("{} {t}", m.len())
        })
        .unwrap_or_default();
    format!("{} {exe}", env!("CARGO_PKG_VERSION"))
}

/// Interleaved values in `space` (1–4 or more channels: grey, grey + alpha, RGB, RGBA) as
/// linear RGBA texels; shared by image and volume textures.
pub(super) fn to_linear_rgba(data: &[f32], channels: usize, space: ColorSpace) -> Vec<Vec4> {
    let dec = |v: f32| {
        if space == ColorSpace::Srgb {
            srgb_to_linear(v)
        } else {
            v
        }
    };
    data.chunks_exact(channels)
        .map(|p| match channels {
            1 => Vec4::new(dec(p[0]), dec(p[0]), dec(p[0]), 1.0),
            2 => Vec4::new(dec(p[0]), dec(p[0]), dec(p[0]), p[1]),
            3 => Vec4::new(dec(p[0]), dec(p[1]), dec(p[2]), 1.0),
            _ => Vec4::new(dec(p[0]), dec(p[1]), dec(p[2]), p[3]),
        })
        .collect()
}

/// A weft-synth image (values in the exemplar's encoding) as a linear texture image.
pub(super) fn to_texture(img: &weft_synth::Image, space: ColorSpace) -> Image {
    let c = img.channels;
    let texels = to_linear_rgba(&img.data, c, space);
    Image {
        width: img.width,
        height: img.height,
        channels: c.min(4),
        texels,
    }
}

/// What a `synth` texture asks for.
pub struct SynthSpec {
    /// The exemplar file.
    pub exemplar: PathBuf,
    /// The method, with its parameters.
    pub method: Box<dyn Synthesizer>,
    /// The method's parameters as text, for the cache key.
    pub params: String,
    /// Output size.
    pub resolution: (usize, usize),
    /// Seed.
    pub seed: u64,
    /// Wrap without a seam.
    pub tileable: bool,
    /// The exemplar's encoding (sRGB for 8/16-bit files unless `color_space = "linear"`).
    pub color_space: Option<ColorSpace>,
    /// Folder of cached results (created on demand; a failure to write it is not an error).
    pub cache: PathBuf,
}

/// An exemplar's encoding: `given`, else linear for EXR and HDR files and sRGB for the rest.
pub(super) fn exemplar_space(exemplar: &Path, given: Option<ColorSpace>) -> ColorSpace {
    let float = exemplar
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr") || e.eq_ignore_ascii_case("hdr"));
    given.unwrap_or(if float {
        ColorSpace::Linear
    } else {
        ColorSpace::Srgb
    })
}

/// Synthesizes (or reads from the cache) a `synth` texture.
pub fn synthesized(spec: &SynthSpec) -> weft_synth::Result<Image> {
    let bytes =
        weft_synth::io::read_input(&spec.exemplar).map_err(|e| weft_synth::Error::File {
            file: spec.exemplar.clone(),
            msg: format!("cannot read exemplar: {e}"),
        })?;
    let space = exemplar_space(&spec.exemplar, spec.color_space);
    let method = &spec.method;
    let params = format!(
        "{} {} {:?} {} {}",
        method.name(),
        spec.params,
        spec.resolution,
        spec.seed,
        spec.tileable
    );
    let key = fnv1a(&[&bytes, params.as_bytes(), build_id().as_bytes()]);
    let cached = spec.cache.join(format!("synth-{key:016x}.exr"));
    if let Ok(img) = weft_synth::Image::load(&cached) {
        return Ok(to_texture(&img, space));
    }
    let ex = weft_synth::Image::load(&spec.exemplar)?;
    let opts = Options {
        seed: spec.seed,
        tileable: spec.tileable,
        progress: None,
    };
    weft_synth::method::check_memory(spec.resolution.0, spec.resolution.1, ex.channels)?;
    let out = method.synthesize(&ex, spec.resolution.0, spec.resolution.1, &opts)?;
    if out.channels <= 4 && std::fs::create_dir_all(&spec.cache).is_ok() {
        let _ = out.save(&cached, false);
    }
    Ok(to_texture(&out, space))
}

/// A `procedural` texture's image (values linear, grey).
pub fn procedural(p: &Procedural, resolution: (usize, usize)) -> weft_synth::Result<Image> {
    let img = p.image(resolution.0, resolution.1)?;
    Ok(to_texture(&img, ColorSpace::Linear))
}

/// A solid (3D) texture, evaluated at the hit point in the shape's own coordinates × `scale`: a procedure, whose
/// octaves a footprint could not resolve are left out (faded, not cut), or a volume (a solid
/// synthesized from an exemplar, or read from a .wvol file) filtered over its 3D mip pyramid —
/// either way distant or grazing surfaces do not alias.
#[derive(Clone, Debug)]
pub struct SolidTexture {
    kind: SolidKind,
    scale: f32,
}

#[derive(Clone, Debug)]
enum SolidKind {
    Procedural {
        procedural: Box<Procedural>,
        perlin: Box<weft_synth::noise::Perlin>,
    },
    Volume(Box<crate::texture::volume::VolumeTexture>),
}

impl SolidTexture {
    /// The texture of `p` at object point × `scale`.
    pub fn new(p: Procedural, scale: f32) -> Self {
        SolidTexture {
            kind: SolidKind::Procedural {
                perlin: Box::new(weft_synth::noise::Perlin::new(p.seed)),
                procedural: Box::new(p),
            },
            scale,
        }
    }

    /// The volume `v`, one period per 1 / `scale` object units.
    pub fn volume(v: crate::texture::volume::VolumeTexture, scale: f32) -> Self {
        SolidTexture {
            kind: SolidKind::Volume(Box::new(v)),
            scale,
        }
    }

    /// Albedo at object point `p` for a footprint `width` object units wide.
    pub fn eval(&self, p: glam::Vec3, width: f32) -> glam::Vec3 {
        match &self.kind {
            SolidKind::Procedural { procedural, perlin } => {
                let s = self.scale as f64;
                let octaves = procedural.octaves_for_footprint(width as f64 * s);
                let q = [p.x as f64 * s, p.y as f64 * s, p.z as f64 * s];
                glam::Vec3::splat(procedural.eval3(perlin, q, octaves) as f32)
            }
            SolidKind::Volume(v) => v.lookup(p * self.scale, width * self.scale).truncate(),
        }
    }
}

/// The cache folder of the scene in `dir`.
pub fn cache_dir(dir: &Path) -> PathBuf {
    dir.join(".weft-cache")
}

#[cfg(test)]
mod tests {
    use super::*;
    use weft_synth::procedural::Kind;

    #[test]
    fn wide_footprints_drop_octaves() {
        let mut p = Procedural::new(Kind::Fbm, 2);
        p.octaves = 6;
        let t = SolidTexture::new(p.clone(), 2.0);
        let mut one = p;
        one.octaves = 1;
        let t1 = SolidTexture::new(one, 2.0);
        let x = glam::Vec3::new(0.31, 0.77, -0.2);
        // A footprint of a whole unit resolves only the first octave.
        assert_eq!(t.eval(x, 1.0), t1.eval(x, 0.0));
        assert_ne!(t.eval(x, 0.0), t1.eval(x, 0.0));
    }

    #[test]
    fn fnv_is_stable() {
        // Published FNV-1a 64 test vectors, through the function the cache uses.
        assert_eq!(fnv1a_extend(FNV_OFFSET, b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a_extend(FNV_OFFSET, b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a_extend(FNV_OFFSET, b"foobar"), 0x8594_4171_f739_67e8);
        // A part is its bytes and then the separator.
        let sep = fnv1a_extend(fnv1a_extend(FNV_OFFSET, b"a"), &[0xff]);
        assert_eq!(fnv1a(&[b"a"]), sep);
        assert_ne!(fnv1a(&[b"ab", b"c"]), fnv1a(&[b"a", b"bc"]));
    }
}
