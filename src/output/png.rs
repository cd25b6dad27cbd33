//! PNG output: 2D slices as colour maps with a labelled colour bar (field, units, time), 1D
//! runs as line plots. Drawn with plotters on an RGB buffer; labels use the bundled
//! DejaVu Sans (Bitstream Vera licence).

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

/// Perceptually uniform colour map: matplotlib's viridis at 8 evenly spaced stops
/// (#440154 … #fde725), interpolated linearly in sRGB.
const VIRIDIS: [(u8, u8, u8); 8] = [
    (0x44, 0x01, 0x54),
    (0x46, 0x32, 0x7e),
    (0x36, 0x5c, 0x8d),
    (0x27, 0x7f, 0x8e),
    (0x1f, 0xa1, 0x87),
    (0x4a, 0xc1, 0x6d),
    (0xa0, 0xda, 0x39),
    (0xfd, 0xe7, 0x25),
];

pub fn viridis(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let x = t * (VIRIDIS.len() - 1) as f64;
    let k = (x.floor() as usize).min(VIRIDIS.len() - 2);
    let s = x - k as f64;
    let (a, b) = (VIRIDIS[k], VIRIDIS[k + 1]);
    let mix = |p: u8, q: u8| (p as f64 + s * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

static FONT: Once = Once::new();
const FONT_BYTES: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

fn init_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn range_of(v: &[f64]) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for x in v.iter().filter(|x| x.is_finite()) {
        lo = lo.min(*x);
        hi = hi.max(*x);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo <= 1e-12 * (lo.abs() + hi.abs()).max(1e-30) {
        let pad = (lo.abs() * 1e-3).max(1e-12);
        return (lo - pad, hi + pad);
    }
    (lo, hi)
}

/// A 1D line plot of `y(x)` (optionally with a reference curve on the same x).
pub fn line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    x: &[f64],
    y: &[f64],
    reference: Option<(&str, &[f64])>,
) -> DrawResult {
    let mut series = vec![("simulation".to_string(), x.to_vec(), y.to_vec())];
    if let Some((name, r)) = reference {
        series.push((name.to_string(), x.to_vec(), r.to_vec()));
    }
    multi_line_plot(path, title, x_label, y_label, &series)
}

/// A 2D colour map of `values` (row-major, nx × ny, y up) over [x0,x1]×[y0,y1].
#[allow(clippy::too_many_arguments)]
pub fn slice_plot(
    path: &Path,
    title: &str,
    unit: &str,
    axes: (&str, &str),
    extent: [f64; 4],
    nx: usize,
    ny: usize,
    values: &[f64],
    width: u32,
) -> DrawResult {
    init_font();
    let [x0, x1, y0, y1] = extent;
    let aspect = (y1 - y0) / (x1 - x0);
    let plot_w = width.saturating_sub(230).max(64) as f64;
    let plot_h = (plot_w * aspect).clamp(120.0, 1800.0);
    let (w, h) = (width, (plot_h as u32 + 120).max(300));
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let (main, bar) = root.split_horizontally(w - 140);
        let (lo, hi) = range_of(values);
        let mut chart = ChartBuilder::on(&main)
            .caption(title, ("sans-serif", 20))
            .margin(10)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(axes.0)
            .y_desc(axes.1)
            .label_style(("sans-serif", 13))
            .x_label_formatter(&|v| format!("{v:.2e}"))
            .y_label_formatter(&|v| format!("{v:.2e}"))
            .draw()
            .map_err(err)?;
        let area = chart.plotting_area();
        let (px, py) = area.get_pixel_range();
        for yy in py.clone() {
            for xx in px.clone() {
                let fx = (xx - px.start) as f64 / (px.end - px.start) as f64;
                let fy = 1.0 - (yy - py.start) as f64 / (py.end - py.start) as f64;
                let i = ((fx * nx as f64) as usize).min(nx - 1);
                let j = ((fy * ny as f64) as usize).min(ny - 1);
                let v = values[i + nx * j];
                root.draw_pixel((xx, yy), &viridis((v - lo) / (hi - lo)))
                    .map_err(err)?;
            }
        }
        // Colour bar with its value scale and unit.
        let mut cb = ChartBuilder::on(&bar)
            .margin_top(40)
            .margin_bottom(55)
            .margin_right(10)
            .y_label_area_size(85)
            .caption(unit, ("sans-serif", 15))
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .map_err(err)?;
        cb.configure_mesh()
            .disable_mesh()
            .disable_x_axis()
            .label_style(("sans-serif", 12))
            .y_label_formatter(&|v| format!("{v:.3e}"))
            .draw()
            .map_err(err)?;
        let cba = cb.plotting_area();
        let (bx, by) = cba.get_pixel_range();
        for yy in by.clone() {
            let f = 1.0 - (yy - by.start) as f64 / (by.end - by.start) as f64;
            for xx in bx.clone() {
                root.draw_pixel((xx, yy), &viridis(f)).map_err(err)?;
            }
        }
        root.present().map_err(err)?;
    }
    image::save_buffer(path, &buf, w, h, image::ColorType::Rgb8).map_err(err)?;
    Ok(())
}

/// Several named curves y(x) on one set of axes (each with its own x).
pub fn multi_line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
) -> DrawResult {
    init_font();
    let (w, h) = (900u32, 560u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let xs: Vec<f64> = series.iter().flat_map(|s| s.1.iter().cloned()).collect();
        let ys: Vec<f64> = series.iter().flat_map(|s| s.2.iter().cloned()).collect();
        let (x0, x1) = range_of(&xs);
        let (y0, y1) = range_of(&ys);
        let pad = 0.05 * (y1 - y0);
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
            .map_err(err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style(("sans-serif", 14))
            .y_label_formatter(&|v| format!("{v:.3e}"))
            .x_label_formatter(&|v| format!("{v:.3e}"))
            .draw()
            .map_err(err)?;
        let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
        for (k, (name, x, y)) in series.iter().enumerate() {
            let c = colors[k % colors.len()];
            chart
                .draw_series(LineSeries::new(
                    x.iter().cloned().zip(y.iter().cloned()),
                    c.stroke_width(2),
                ))
                .map_err(err)?
                .label(name.as_str())
                .legend(move |(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], c));
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(err)?;
        root.present().map_err(err)?;
    }
    image::save_buffer(path, &buf, w, h, image::ColorType::Rgb8).map_err(err)?;
    Ok(())
}
