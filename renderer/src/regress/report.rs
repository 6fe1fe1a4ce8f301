//! `weft regress`'s report: `report.html` (per scene the new render, which swaps to the
//! reference under the mouse as in Blender's render-test report, the reference, and a
//! difference map with the pixels that failed the Welch test in red) and `report.json`.

use super::{Outcome, Rendered};
use crate::color::linear_to_srgb;
use crate::error::{Error, Result};
use crate::metrics::welch::MEAN_Z_LIMIT;
use std::fmt::Write as _;
use std::path::Path;

/// Gain of the difference map: |new − reference| × this, shown in sRGB.
pub const DIFF_GAIN: f32 = 8.0;

use crate::io::write_bytes as write_atomic;

/// File stem of scene `name`'s images in the report folder (`filters/grazing` → `filters__grazing`).
pub fn stem(name: &str) -> String {
    name.replace(['/', '\\'], "__")
}

fn png(path: &Path, w: usize, h: usize, rgb8: &[u8]) -> Result<()> {
    crate::io::write_png_rgb8(path, w, h, rgb8)
}

fn to_srgb8(v: f32) -> u8 {
    (linear_to_srgb(v.clamp(0.0, 1.0)) * 255.0 + 0.5) as u8
}

/// Writes `STEM.new.png`, and with a reference `STEM.ref.png` and `STEM.diff.png`.
pub fn write_images(
    dir: &Path,
    name: &str,
    new: &Rendered,
    reference: Option<&[f32]>,
    failed: Option<&[bool]>,
) -> Result<()> {
    let (w, h) = (new.width, new.height);
    let s = stem(name);
    let srgb = |img: &[f32]| img.iter().map(|&v| to_srgb8(v)).collect::<Vec<u8>>();
    png(&dir.join(format!("{s}.new.png")), w, h, &srgb(&new.mean))?;
    let Some(r) = reference else {
        return Ok(());
    };
    png(&dir.join(format!("{s}.ref.png")), w, h, &srgb(r))?;
    let mut diff: Vec<u8> = new
        .mean
        .iter()
        .zip(r)
        .map(|(a, b)| to_srgb8((a - b).abs() * DIFF_GAIN))
        .collect();
    if let Some(f) = failed {
        for (p, _) in f.iter().enumerate().filter(|(_, &x)| x) {
            diff[p * 3..p * 3 + 3].copy_from_slice(&[255, 0, 0]);
        }
    }
    png(&dir.join(format!("{s}.diff.png")), w, h, &diff)
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

const STYLE: &str = r#"
body { font: 14px/1.4 system-ui, sans-serif; margin: 24px; color: #222; background: #fafafa; }
h1 { font-size: 20px; margin: 0 0 4px; }
table { border-collapse: collapse; margin: 12px 0 24px; background: #fff; }
th, td { padding: 4px 10px; border-bottom: 1px solid #ddd; text-align: right; }
th:first-child, td:first-child { text-align: left; }
.pass { color: #17692b; font-weight: 600; } .fail { color: #b3141b; font-weight: 600; }
section { background: #fff; border: 1px solid #ddd; border-radius: 6px; padding: 12px 16px; margin: 0 0 16px; }
section h2 { font-size: 16px; margin: 0 0 8px; }
.row { display: flex; gap: 16px; flex-wrap: wrap; align-items: flex-start; }
figure { margin: 0; } figcaption { font-size: 12px; color: #555; margin-top: 4px; }
img { width: 384px; image-rendering: pixelated; display: block; border: 1px solid #ccc; }
.swap { position: relative; } .swap .over { position: absolute; left: 0; top: 0; opacity: 0; }
.swap:hover .over { opacity: 1; }
.swap .which::after { content: "new render (hover: reference)"; }
.swap:hover .which::after { content: "reference (move away: new render)"; }
.problem { color: #b3141b; }
"#;

/// The images [`write_images`] leaves for one scene, by suffix.
pub const IMAGE_SUFFIXES: [&str; 3] = ["new", "ref", "diff"];

/// The outcomes in `dir`'s `report.json` (a report [`write`] wrote, e.g. one shard's), for
/// merging shards' reports; the error names the file.
pub fn read(dir: &Path) -> Result<Vec<Outcome>> {
    let path = dir.join("report.json");
    let text = crate::io::read_text(&path).map_err(|e| Error::file(&path, e))?;
    let bad = |e: String| Error::file(&path, format!("not a weft regress report: {e}"));
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
    let scenes = v
        .get("scenes")
        .cloned()
        .ok_or_else(|| bad("no `scenes`".into()))?;
    serde_json::from_value(scenes).map_err(|e| bad(e.to_string()))
}

/// Writes `report.html` and `report.json` for `outcomes` into `dir`.
pub fn write(dir: &Path, outcomes: &[Outcome]) -> Result<()> {
    let json = serde_json::json!({ "weft": env!("CARGO_PKG_VERSION"), "scenes": outcomes });
    write_atomic(
        &dir.join("report.json"),
        serde_json::to_string_pretty(&json)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    let passed = outcomes.iter().filter(|o| o.passed).count();
    let mut h = String::new();
    let _ = write!(
        h,
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>weft regress: {passed}/{} passed</title><style>{STYLE}</style></head><body>\
         <h1>weft regress: {passed} of {} scenes pass</h1>\
         <p>Each scene is rendered at its test spp with a new seed and compared with its reference by a per-pixel \
         two-sided Welch t-test on the means, Šidák-corrected over all pixel channels (family-wise α = 0.01); a scene \
         passes when at least 99.75% of its pixels pass and its image mean is within {MEAN_Z_LIMIT} standard \
         errors of the reference's (the z score Σ(new − ref) / √Σ var, each variance from the reference's samples), which catches the small global \
         biases the per-pixel rule lets through on noisy pixels. Images are clamped sRGB; the difference map is \
         |new − reference| × {DIFF_GAIN} with failing pixels in red. Hover over a new render to see its reference.</p>",
        outcomes.len(),
        outcomes.len()
    );
    h += "<table><tr><th>scene</th><th>result</th><th>pixels passing</th><th>image-mean z</th><th>mean rel. error</th><th>RMSE</th><th>FLIP</th><th>spp new / ref</th><th>seconds new / ref</th></tr>";
    for o in outcomes {
        let (rate, z, rel) =
            o.welch
                .as_ref()
                .map_or(("–".into(), "–".into(), "–".into()), |w| {
                    (
                        format!("{:.3}%", 100.0 * w.pass_rate),
                        format!("{:+.2}", o.mean_z),
                        format!("{:.4}", w.mean_rel_error),
                    )
                });
        let _ = write!(
            h,
            "<tr><td><a href=\"#{id}\">{name}</a></td><td class=\"{cls}\">{res}</td><td>{rate}</td><td>{z}</td><td>{rel}</td><td>{:.5}</td><td>{:.4}</td><td>{} / {}</td><td>{:.2} / {:.2}</td></tr>",
            o.rmse,
            o.flip_mean,
            o.spp.0,
            o.spp.1,
            o.seconds.0,
            o.seconds.1,
            id = stem(&o.name),
            name = esc(&o.name),
            cls = if o.passed { "pass" } else { "fail" },
            res = if o.passed { "pass" } else if o.problem.is_some() { "no reference" } else { "FAIL" },
        );
    }
    h += "</table>";
    for o in outcomes {
        let s = stem(&o.name);
        let _ = write!(
            h,
            "<section id=\"{s}\"><h2>{} — <span class=\"{}\">{}</span> <small>({}, {}×{})</small></h2>",
            esc(&o.name),
            if o.passed { "pass" } else { "fail" },
            if o.passed { "pass" } else { "FAIL" },
            esc(&o.scene),
            o.size.0,
            o.size.1
        );
        if let Some(p) = &o.problem {
            let _ = write!(
                h,
                "<p class=\"problem\">{}</p><div class=\"row\"><figure><img src=\"{s}.new.png\" alt=\"new render\"><figcaption>new render</figcaption></figure></div></section>",
                esc(p)
            );
            continue;
        }
        let _ = write!(
            h,
            "<div class=\"row\"><figure class=\"swap\"><img src=\"{s}.new.png\" alt=\"new render\"><img class=\"over\" src=\"{s}.ref.png\" alt=\"reference\"><figcaption class=\"which\"></figcaption></figure>\
             <figure><img src=\"{s}.ref.png\" alt=\"reference\"><figcaption>reference</figcaption></figure>\
             <figure><img src=\"{s}.diff.png\" alt=\"difference\"><figcaption>|new − reference| × {DIFF_GAIN}; red: failed the test</figcaption></figure></div></section>"
        );
    }
    h += "</body></html>\n";
    write_atomic(&dir.join("report.html"), h.as_bytes())
}
