//! `report.html` of `weft filters`: the images side by side with their FLIP maps, the table,
//! and plots of error against cost (plotters SVG), from the evaluator's [`Report`].

use plotters::prelude::*;
use std::path::Path;
use weft_render::error::Result;
use weft_render::evaluate::{FilterResult, Report};

/// An SVG scatter plot of `y` against `x`, one labelled point per filter.
fn plot(
    r: &Report,
    x_label: &str,
    y_label: &str,
    x: impl Fn(&FilterResult) -> f64,
    y: impl Fn(&FilterResult) -> f64,
) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (520, 360)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let xs: Vec<f64> = r.results.iter().map(&x).collect();
        let ys: Vec<f64> = r.results.iter().map(&y).collect();
        // Axes span the finite values only: a run identical to the ground truth has an
        // infinite PSNR, and an infinite range never ends plotters' tick search. Such a point
        // is left out of the plot (the table beside it shows it).
        let finite = |v: &[f64]| {
            v.iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect::<Vec<_>>()
        };
        let (fx, fy) = (finite(&xs), finite(&ys));
        let span = |v: &[f64]| {
            let hi = v.iter().copied().fold(0.0, f64::max);
            (v.iter().copied().fold(hi, f64::min), hi)
        };
        let ((x0, x1), (y0, y1)) = (span(&fx), span(&fy));
        let pad = |a: f64, b: f64| {
            let d = (b - a).abs().max(1e-9) * 0.15;
            ((a - d).max(0.0), b + d)
        };
        let ((x0, x1), (y0, y1)) = (pad(x0, x1), pad(y0, y1));
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
        {
            let _ = chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .draw();
            let samplers = samplers_of(r);
            for (i, res) in r.results.iter().enumerate() {
                if !(xs[i].is_finite() && ys[i].is_finite()) {
                    continue;
                }
                let k = samplers.iter().position(|s| *s == res.sampler).unwrap_or(0);
                let c = Palette99::pick(k).to_rgba();
                let _ =
                    chart.draw_series(std::iter::once(Circle::new((xs[i], ys[i]), 5, c.filled())));
                let _ = chart.draw_series(std::iter::once(Text::new(
                    format!("{} ({})", res.filter, res.sampler),
                    (xs[i], ys[i]),
                    ("sans-serif", 14).into_font(),
                )));
            }
        }
        let _ = root.present();
    }
    svg
}

/// An SVG line plot of each result's flicker per frame pair (pair k − 1 → k at x = k).
fn flicker_plot(r: &Report) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (640, 360)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let top = r
            .results
            .iter()
            .flat_map(|x| x.flicker_per_frame.iter().copied())
            .fold(0.0, f64::max)
            .max(1e-9)
            * 1.1;
        // Half a frame either side: with two frames the one pair would be an empty range,
        // on which plotters' tick search does not end.
        let last = r.frames.max(2) as f64 - 0.5;
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.5..last, 0.0..top)
        {
            let _ = chart
                .configure_mesh()
                .x_desc("frame (pair with the frame before)")
                .y_desc("flicker")
                .draw();
            for (i, x) in r.results.iter().enumerate() {
                let c = Palette99::pick(i).to_rgba();
                let pts = x
                    .flicker_per_frame
                    .iter()
                    .enumerate()
                    .map(|(k, &v)| ((k + 1) as f64, v));
                if let Ok(series) = chart.draw_series(LineSeries::new(pts, c.stroke_width(2))) {
                    let label = format!("{} ({})", x.filter, x.sampler);
                    series.label(label).legend(move |(a, b)| {
                        PathElement::new(vec![(a, b), (a + 16, b)], c.stroke_width(2))
                    });
                }
            }
            let _ = chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw();
        }
        let _ = root.present();
    }
    svg
}

/// The flicker section: its definition, the per-frame plot and the animated frames.
fn flicker_section(r: &Report) -> String {
    let mut h = format!(
        "<h2>Flicker along the camera move</h2><p>{} frames of {}. <b>Flicker</b> is the mean, over pixels, channels and consecutive frame pairs, of |Δt(filter) − Δt(ground truth)|, where Δt is a pixel's change from one frame to the next (linear values): the ground truth changes only because the texture moves under the pixels, so whatever a filter changes beyond that is temporal aliasing and popping. 0 is no flicker beyond the motion itself.</p>",
        r.frames,
        esc(&r.motion_description)
    );
    h += &flicker_plot(r);
    h += "<p>Every frame, looping at 10 frames per second (GIF: 256 colours per frame, for viewing; the EXRs of the ground truth's frames are beside the report).</p><div class=\"grid\">";
    h += "<figure><img src=\"ground_truth_frames.gif\" alt=\"ground truth frames\"><figcaption>ground truth</figcaption></figure>";
    for x in &r.results {
        let stem = format!("{}_{}", x.filter, x.sampler);
        h += &format!(
            "<figure><img src=\"{stem}_frames.gif\" alt=\"{stem} frames\"><figcaption><b>{}</b> under {}: flicker {:.5}</figcaption></figure>",
            x.filter,
            x.sampler,
            x.flicker.unwrap_or(0.0)
        );
    }
    h + "</div>"
}

/// The samplers in the report, in order of first appearance.
fn samplers_of(r: &Report) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for x in &r.results {
        if !v.contains(&x.sampler) {
            v.push(x.sampler.clone());
        }
    }
    v
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Writes `report.html` into `dir` (the images it shows are written beside it).
pub fn write_html(r: &Report, dir: &Path) -> Result<()> {
    let mut h = String::new();
    h += "<!doctype html><html><head><meta charset=\"utf-8\"><title>weft filters: ";
    h += &esc(&r.scene);
    h += "</title><style>body{font-family:system-ui,sans-serif;margin:24px;color:#222}\
          table{border-collapse:collapse}td,th{padding:4px 10px;border-bottom:1px solid #ddd;text-align:right}\
          th:first-child,td:first-child{text-align:left}.grid{display:flex;flex-wrap:wrap;gap:16px}\
          figure{margin:0}figcaption{font-size:13px;text-align:center}img{image-rendering:pixelated;width:384px}\
          .plots{display:flex;gap:24px;flex-wrap:wrap}table.imgs td{border:none;text-align:center;font-size:13px;vertical-align:top}</style></head><body>";
    h += &format!(
        "<h1>Texture filters on {}</h1><p>{}×{} pixels; the scene's sampler is {} at {} spp; ground truth at {} spp (box pixel filter, bilinear level-0 lookups: the texture integrated over each pixel){}. Under <b>center</b> each pixel is one lookup at its centre with a one-pixel footprint: the error is the filter's own. Under a jittered sampler the error adds the sampling error of lookups at random points of the pixel. SSIM and FLIP see the images after tonemapping: {}. RMSE and PSNR (peak 1) are on linear values.</p>",
        esc(&r.scene),
        r.width,
        r.height,
        esc(&r.scene_sampler),
        r.spp,
        r.gt_spp,
        if r.frames > 1 { format!("; {} frames of {} for the flicker figure (below)", r.frames, esc(&r.motion_description)) } else { String::new() },
        esc(&r.tonemap)
    );
    // Filtering against sampling error: PSNR per filter under each sampler.
    let samplers = samplers_of(r);
    h += "<h2>Filtering and sampling error</h2><table><tr><th>filter</th>";
    for k in &samplers {
        h += &format!("<th>PSNR dB, {}</th>", esc(k));
    }
    h += "<th>texels/lookup (first)</th></tr>";
    let mut names: Vec<&str> = Vec::new();
    for x in &r.results {
        if !names.contains(&x.filter.as_str()) {
            names.push(&x.filter);
        }
    }
    for f in names {
        h += &format!("<tr><td>{f}</td>");
        let mut texels = None;
        for k in &samplers {
            match r.results.iter().find(|x| x.filter == f && &x.sampler == k) {
                Some(x) => {
                    texels.get_or_insert(x.texels_per_lookup);
                    h += &format!("<td>{:.2}</td>", x.psnr);
                }
                None => h += "<td>–</td>",
            }
        }
        h += &format!("<td>{:.1}</td></tr>", texels.unwrap_or(0.0));
    }
    h += "</table><h2>All figures</h2>";
    h += "<table><tr><th>filter</th><th>sampler</th><th>spp</th><th>RMSE</th><th>PSNR dB</th><th>SSIM</th><th>FLIP mean</th><th>FLIP p95</th><th>render s</th><th>texels/lookup</th><th>max texels</th><th>flicker</th></tr>";
    for x in &r.results {
        h += &format!(
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.5}</td><td>{:.2}</td><td>{:.4}</td><td>{:.4}</td><td>{:.4}</td><td>{:.2}</td><td>{:.2}</td><td>{}</td><td>{}</td></tr>",
            x.filter, x.sampler, x.spp, x.rmse, x.psnr, x.ssim, x.flip_mean, x.flip_p95, x.render_s, x.texels_per_lookup, x.max_texels,
            x.flicker.map_or("–".into(), |f| format!("{f:.5}"))
        );
    }
    h += "</table><h2>Error against cost</h2><div class=\"plots\">";
    h += &plot(
        r,
        "texels per lookup",
        "PSNR (dB)",
        |x| x.texels_per_lookup,
        |x| x.psnr,
    );
    h += &plot(r, "render time (s)", "RMSE", |x| x.render_s, |x| x.rmse);
    h += &plot(
        r,
        "texels per lookup",
        "FLIP mean",
        |x| x.texels_per_lookup,
        |x| x.flip_mean,
    );
    h += "</div>";
    if r.frames > 1 {
        h += &flicker_section(r);
    }
    h += "<h2>Images</h2><p>Each row: the ground truth, the filter's render, and its FLIP error map. Click an image to open it at full size.</p><table class=\"imgs\">";
    for x in &r.results {
        h += &format!(
            "<tr><td><a href=\"ground_truth.png\"><img src=\"ground_truth.png\" alt=\"ground truth\"></a><div>ground truth</div></td><td><a href=\"{0}.png\"><img src=\"{0}.png\" alt=\"{0}\"></a><div><b>{4}</b> under {5}: RMSE {2:.5}, {3:.1} texels/lookup</div></td><td><a href=\"{0}_flip.png\"><img src=\"{0}_flip.png\" alt=\"{0} FLIP error\"></a><div>FLIP (magma: black 0, yellow 1), mean {1:.4}</div></td></tr>",
            format!("{}_{}", x.filter, x.sampler), x.flip_mean, x.rmse, x.texels_per_lookup, x.filter, x.sampler
        );
    }
    h += "</table>";
    h += "</body></html>\n";
    weft_render::io::write_bytes(&dir.join("report.html"), h.as_bytes())
}
