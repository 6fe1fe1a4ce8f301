//! `weft tonemap`: an EXR render (or one of its layers) to a PNG for looking at, with an
//! exposure and a tone-mapping curve.

use std::path::PathBuf;
use weft_render::error::Error;
use weft_render::io::read_exr_channels;
use weft_render::tonemap::{tonemap, Operator};

/// Arguments of `weft tonemap`.
#[derive(clap::Args, Debug)]
pub struct TonemapArgs {
    /// The EXR to show (e.g. `weft render`'s output).
    pub input: PathBuf,
    /// The PNG to write (8-bit sRGB).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Exposure in stops: values are multiplied by 2^EV before the curve.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub exposure: f32,
    /// Tone-mapping curve: clamp (clip to [0, 1]), reinhard (L / (1 + L) on luminance) or aces
    /// (Narkowicz's fit of the ACES transform).
    #[arg(long, default_value = "clamp", value_parser = |s: &str| s.parse::<Operator>())]
    pub operator: Operator,
    /// The layer to show instead of the beauty image's R, G, B: albedo, normal (shown as
    /// (n + 1) / 2), depth (divided by its largest value, near is dark), variance, or any
    /// layer with channels NAME.R/G/B, NAME.X/Y/Z or NAME.Z.
    #[arg(long)]
    pub layer: Option<String>,
}

/// Runs `weft tonemap`.
pub fn run(a: &TonemapArgs) -> Result<(), Error> {
    let ext = a
        .output
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("png") {
        return Err(Error::file(&a.output, "unknown output type: expected .png"));
    }
    if !a.exposure.is_finite() || a.exposure.abs() > 64.0 {
        return Err(Error::Usage(format!(
            "--exposure {} must be within ±64 stops",
            a.exposure
        )));
    }
    crate::check_output(&a.output)?;
    let (w, h, mut px) = match &a.layer {
        None => weft_render::io::read_rgb_exr(&a.input)?,
        Some(l) => {
            let tries = [
                [format!("{l}.R"), format!("{l}.G"), format!("{l}.B")],
                [format!("{l}.X"), format!("{l}.Y"), format!("{l}.Z")],
                [format!("{l}.Z"), format!("{l}.Z"), format!("{l}.Z")],
            ];
            let mut found = None;
            for t in &tries {
                found = read_exr_channels(&a.input, [&t[0], &t[1], &t[2]])?;
                if found.is_some() {
                    break;
                }
            }
            let Some((w, h, mut px)) = found else {
                return Err(Error::file(
                    &a.input,
                    format!("has no layer `{l}` (channels {l}.R/G/B, {l}.X/Y/Z or {l}.Z)"),
                ));
            };
            if l == "normal" {
                px.iter_mut().for_each(|v| *v = 0.5 * (*v + 1.0));
            } else if l == "depth" {
                let far = px
                    .iter()
                    .copied()
                    .filter(|v| v.is_finite())
                    .fold(0.0f32, f32::max);
                if far > 0.0 {
                    px.iter_mut().for_each(|v| *v /= far);
                }
            }
            (w, h, px)
        }
    };
    for c in px.chunks_exact_mut(3) {
        let t = tonemap(glam::Vec3::new(c[0], c[1], c[2]), a.exposure, a.operator);
        c.copy_from_slice(&t.to_array());
    }
    weft_render::io::output::write_rgb(w, h, px, &a.output)
}
