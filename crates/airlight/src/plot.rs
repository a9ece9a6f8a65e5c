//! Error-against-time plots (PNG, with the `plotters` crate; text in DejaVu Sans, shipped in
//! `assets/fonts` so that no system font library is needed).
//!
//! Uses: nothing; used by: `crate`, `bench::presets`, `bench::sky_table`, `bench::sweeps`.

use plotters::prelude::*;
use std::path::Path;

/// One method's sweep: its name and (time in ms, error, knob label) per configuration.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64, String)>,
}

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

/// Writes a log-log plot of error against time to `path` (atomically).
pub fn error_vs_time(path: &Path, title: &str, x_label: &str, y_label: &str, series: &[Series]) -> Result<(), String> {
    let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    let all: Vec<(f64, f64)> = series.iter().flat_map(|s| s.points.iter().map(|p| (p.0, p.1))).collect();
    if all.is_empty() {
        return Err("nothing to plot".into());
    }
    let span = |v: Vec<f64>| {
        let lo = v.iter().cloned().fold(f64::INFINITY, f64::min).max(1e-12);
        let hi = v.iter().cloned().fold(0.0, f64::max).max(lo * 1.01);
        (lo / 1.5)..(hi * 1.5)
    };
    let xr = span(all.iter().map(|p| p.0).collect());
    let yr = span(all.iter().map(|p| p.1).collect());
    let (w, h) = (900u32, 600u32);
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let err = |e: &dyn std::fmt::Display| e.to_string();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(16)
            .x_label_area_size(48)
            .y_label_area_size(72)
            .build_cartesian_2d(xr.log_scale(), yr.log_scale())
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .x_labels(6)
            .x_label_formatter(&|x| format!("{x:.3}").trim_end_matches('0').trim_end_matches('.').to_string())
            // Errors as 3e-4, not 0.00030000000000000003.
            .y_label_formatter(&|y| format!("{y:.0e}"))
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        for (i, s) in series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            let pts: Vec<(f64, f64)> = s.points.iter().map(|p| (p.0, p.1)).collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), color.stroke_width(2)))
                .map_err(|e| err(&e))?
                .label(s.name.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
            chart.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled()))).map_err(|e| err(&e))?;
            chart
                .draw_series(s.points.iter().map(|(x, y, label)| {
                    Text::new(label.clone(), (*x, *y), ("sans-serif", 12).into_font().color(&BLACK))
                }))
                .map_err(|e| err(&e))?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .border_style(BLACK)
            .background_style(WHITE.mix(0.8))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    let img = image::RgbImage::from_raw(w, h, buf).ok_or("plot buffer size")?;
    airlight_core::image::atomic_write(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::Png).map_err(std::io::Error::other)
    })
    .map_err(|e| format!("{}: cannot write: {e}", path.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn plots_a_png_with_curves() {
        let dir = std::env::temp_dir().join(format!("airlight-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("plot.png");
        let s = |name: &str, k: f64| Series {
            name: name.into(),
            points: (1..5).map(|i| (10.0 * i as f64, k / i as f64, format!("{i}"))).collect(),
        };
        error_vs_time(&path, "test", "ms", "p99", &[s("a", 0.1), s("b", 0.5)]).unwrap();
        let img = image::open(&path).unwrap().to_rgb8();
        assert_eq!(img.dimensions(), (900, 600));
        // Curves and text put more than a few non-white pixels on the page.
        let inked = img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        assert!(inked > 5000, "{inked} non-white pixels");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
