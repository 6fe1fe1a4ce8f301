//! `weft synth inverse --report DIR`: the energy-versus-size curve of inverse texture synthesis
//! (Wei et al. 2008) — compactions of several sizes, each with its forward (coherence) and
//! inverse (completeness) energy — as report.json, energy.svg and an report.html showing the
//! plot and the compactions.

use plotters::prelude::*;
use std::path::Path;
use weft_render::error::Error;
use weft_synth::inverse::{energies, Inverse};
use weft_synth::{Image, Options, Synthesizer};

/// One compaction size of the curve.
#[derive(serde::Serialize)]
struct Point {
    width: usize,
    height: usize,
    forward: f64,
    inverse: f64,
    seconds: f64,
    image: String,
}

fn plot(points: &[Point]) -> String {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (560, 360)).into_drawing_area();
        let _ = root.fill(&WHITE);
        let x1 = points.iter().map(|p| p.width as f64).fold(0.0, f64::max) * 1.1;
        let y1 = points
            .iter()
            .flat_map(|p| [p.forward, p.inverse])
            .fold(0.0, f64::max)
            * 1.15;
        if let Ok(mut chart) = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(64)
            .build_cartesian_2d(0.0..x1, 0.0..y1.max(1e-9))
        {
            let _ = chart
                .configure_mesh()
                .x_desc("compaction width (pixels)")
                .y_desc("energy (mean squared difference per value)")
                .draw();
            for (name, colour, get) in [
                (
                    "inverse (completeness)",
                    RED,
                    (|p: &Point| p.inverse) as fn(&Point) -> f64,
                ),
                ("forward (coherence)", BLUE, |p: &Point| p.forward),
            ] {
                let line: Vec<(f64, f64)> =
                    points.iter().map(|p| (p.width as f64, get(p))).collect();
                if let Ok(s) =
                    chart.draw_series(LineSeries::new(line.clone(), colour.stroke_width(2)))
                {
                    s.label(name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], colour.stroke_width(2))
                    });
                }
                let _ = chart.draw_series(line.iter().map(|&p| Circle::new(p, 4, colour.filled())));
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

/// Compacts `input` at four sizes up to `size` (a quarter, half, three quarters and all of it)
/// and writes the report into `dir`; `full` is the compaction at `size` already made, with its
/// seconds, which is not computed again.
pub fn report(
    inv: &Inverse,
    input: &Image,
    size: (usize, usize),
    o: &Options,
    dir: &Path,
    full: (&Image, f64),
) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::file(dir, format!("cannot create: {e}")))?;
    let mut points = Vec::new();
    for q in [1, 2, 3, 4] {
        let (w, h) = (size.0 * q / 4, size.1 * q / 4);
        if w < 16 || h < 16 {
            continue;
        }
        let start = std::time::Instant::now();
        let (z, seconds) = if q == 4 {
            (full.0.clone(), full.1)
        } else {
            let z = inv
                .synthesize(input, w, h, o)
                .map_err(|e| Error::Usage(e.to_string()))?;
            (z, start.elapsed().as_secs_f64())
        };
        let (forward, inverse) = energies(input, &z, o.tileable);
        let image = format!("compaction_{w}x{h}.png");
        let shown = if z.channels > 4 {
            z.channels_range(0, 3)
        } else {
            z
        };
        shown
            .save(&dir.join(&image), false)
            .map_err(|e| Error::Usage(e.to_string()))?;
        points.push(Point {
            width: w,
            height: h,
            forward,
            inverse,
            seconds,
            image,
        });
    }
    let write = |name: &str, bytes: &[u8]| weft_render::io::write_bytes(&dir.join(name), bytes);
    write(
        "report.json",
        serde_json::to_string_pretty(&points)
            .unwrap_or_default()
            .as_bytes(),
    )?;
    write("energy.svg", plot(&points).as_bytes())?;
    let mut h = String::from(
        "<!doctype html><html><head><meta charset=\"utf-8\"><title>weft inverse synthesis</title>\
         <style>body{font-family:system-ui,sans-serif;margin:24px}figure{display:inline-block;margin:8px}\
         img.c{image-rendering:pixelated;width:192px}td,th{padding:4px 10px;text-align:right}</style>\
         </head><body><h1>Inverse texture synthesis: energy against compaction size</h1>\
         <img src=\"energy.svg\"><table><tr><th>size</th><th>forward</th><th>inverse</th><th>seconds</th></tr>",
    );
    for p in &points {
        h += &format!(
            "<tr><td>{}×{}</td><td>{:.5}</td><td>{:.5}</td><td>{:.2}</td></tr>",
            p.width, p.height, p.forward, p.inverse, p.seconds
        );
    }
    h += "</table><div>";
    for p in &points {
        h += &format!(
            "<figure><img class=\"c\" src=\"{}\"><figcaption>{}×{}</figcaption></figure>",
            p.image, p.width, p.height
        );
    }
    h += "</div><p>Data: <a href=\"report.json\">report.json</a>.</p></body></html>\n";
    write("report.html", h.as_bytes())?;
    Ok(())
}
