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

pub fn init_font() {
    FONT.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT_BYTES);
    });
}

type DrawResult = Result<(), String>;

fn err<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

/// Colour of void cells on a field slice: neutral grey, not a value of the colour map (the
/// material map's void is white, VOID_COLOUR).
pub const FIELD_VOID_COLOUR: RGBColor = RGBColor(0xd9, 0xd9, 0xd9);

/// Percentiles the colour limits of a slice span (of the cells holding material): a few
/// sliver or splash cells with extreme values must not turn the rest into one colour.
pub const RANGE_PERCENTILES: (f64, f64) = (0.01, 0.99);

/// Colour limits of `v` over the cells `mask` marks (all if None): the RANGE_PERCENTILES,
/// and the full range of those cells. Finite values only.
pub fn robust_range(v: &[f64], mask: Option<&[bool]>) -> ((f64, f64), (f64, f64)) {
    let mut w: Vec<f64> = v
        .iter()
        .enumerate()
        .filter(|(k, x)| x.is_finite() && mask.is_none_or(|m| m[*k]))
        .map(|(_, x)| *x)
        .collect();
    if w.is_empty() {
        let r = range_of(v);
        return (r, r);
    }
    w.sort_by(|a, b| a.total_cmp(b));
    let at = |q: f64| w[((q * (w.len() - 1) as f64).round() as usize).min(w.len() - 1)];
    let full = range_of(&[w[0], w[w.len() - 1]]);
    let (lo, hi) = (at(RANGE_PERCENTILES.0), at(RANGE_PERCENTILES.1));
    let robust = if hi > lo { (lo, hi) } else { full };
    (robust, full)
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

/// Categorical colours for material maps (Tableau 10); void is drawn white.
pub const MATERIAL_COLOURS: [(u8, u8, u8); 10] = [
    (0x1f, 0x77, 0xb4),
    (0xff, 0x7f, 0x0e),
    (0x2c, 0xa0, 0x2c),
    (0xd6, 0x27, 0x28),
    (0x94, 0x67, 0xbd),
    (0x8c, 0x56, 0x4b),
    (0xe3, 0x77, 0xc2),
    (0x7f, 0x7f, 0x7f),
    (0xbc, 0xbd, 0x22),
    (0x17, 0xbe, 0xcf),
];
pub const VOID_COLOUR: RGBColor = RGBColor(255, 255, 255);
/// Material boundaries are drawn in this colour over any field.
pub const CONTOUR_COLOUR: RGBColor = RGBColor(255, 255, 255);
/// The boundary of a material is its volume fraction's contour at this level.
pub const CONTOUR_LEVEL: f64 = 0.5;

pub fn material_colour(m: usize) -> RGBColor {
    let (r, g, b) = MATERIAL_COLOURS[m % MATERIAL_COLOURS.len()];
    RGBColor(r, g, b)
}

/// What a slice shows: a field on a colour bar, or categories with a legend.
pub enum SliceKind<'a> {
    Field {
        unit: &'a str,
        values: &'a [f64],
        /// Colour limits (values beyond them take the end colours).
        range: (f64, f64),
        /// Cells holding material (false: void, drawn in FIELD_VOID_COLOUR); None: all.
        mask: Option<&'a [bool]>,
        /// Lines printed under the colour bar (how the limits were chosen, the full range).
        note: &'a [String],
    },
    /// Category per cell (an index into the legend).
    Categories {
        index: &'a [usize],
        legend: &'a [(String, RGBColor)],
    },
}

/// The grid of a slice: extent [x0, x1, y0, y1], cells, axis labels, image width, and
/// per-material volume fractions (row-major nx × ny) whose 0.5 contours are drawn on top.
pub struct SliceGrid<'a> {
    pub extent: [f64; 4],
    pub nx: usize,
    pub ny: usize,
    pub axes: (&'a str, &'a str),
    pub width: u32,
    pub contours: &'a [Vec<f64>],
    /// The contours' pixels, found once for all the slices of an output time (they share
    /// the grid, the fractions and the plotting area).
    pub edges: &'a ContourPixels,
}

/// The pixels of a plotting area that the material boundaries cross, computed on first use
/// for an area size and shared by every slice of that size: one per output time (it knows
/// the fractions of the first grid it is asked for, not of later ones).
#[derive(Default)]
pub struct ContourPixels(std::sync::Mutex<Option<AreaPixels>>);

/// A plotting area's size (width, height) and which of its pixels a boundary crosses.
type AreaPixels = ((usize, usize), std::sync::Arc<Vec<bool>>);

impl ContourPixels {
    fn get(&self, grid: &SliceGrid, pw: usize, ph: usize) -> std::sync::Arc<Vec<bool>> {
        let mut slot = self.0.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((size, px)) = slot.as_ref() {
            if *size == (pw, ph) {
                return px.clone();
            }
        }
        let px = std::sync::Arc::new(contour_pixels(grid, pw, ph));
        *slot = Some(((pw, ph), px.clone()));
        px
    }
}

/// Fractional cell coordinates of pixel (a, b) of a pw × ph plotting area (b down).
fn cell_xy(grid: &SliceGrid, pw: usize, ph: usize, a: usize, b: usize) -> (f64, f64) {
    (
        (a as f64 + 0.5) / pw as f64 * grid.nx as f64,
        (1.0 - (b as f64 + 0.5) / ph as f64) * grid.ny as f64,
    )
}

/// Material boundaries: pixels where the interpolated fraction crosses the level between a
/// pixel and its right or lower neighbour.
fn contour_pixels(grid: &SliceGrid, pw: usize, ph: usize) -> Vec<bool> {
    let (nx, ny) = (grid.nx, grid.ny);
    let mut on = vec![false; pw * ph];
    for vf in grid.contours {
        let side: Vec<bool> = (0..ph * pw)
            .map(|k| {
                let (fx, fy) = cell_xy(grid, pw, ph, k % pw, k / pw);
                bilinear(vf, nx, ny, fx, fy) >= CONTOUR_LEVEL
            })
            .collect();
        for b in 0..ph {
            for a in 0..pw {
                let here = side[a + pw * b];
                let right = a + 1 < pw && side[a + 1 + pw * b] != here;
                let down = b + 1 < ph && side[a + pw * (b + 1)] != here;
                on[a + pw * b] |= right || down;
            }
        }
    }
    on
}

/// Bilinear interpolation of cell-centred values at fractional cell coordinates (fx, fy)
/// in [0, nx] × [0, ny], constant beyond the outer cell centres.
fn bilinear(v: &[f64], nx: usize, ny: usize, fx: f64, fy: f64) -> f64 {
    let x = (fx - 0.5).clamp(0.0, (nx - 1) as f64);
    let y = (fy - 0.5).clamp(0.0, (ny - 1) as f64);
    let (i, j) = (
        (x as usize).min(nx.saturating_sub(2)),
        (y as usize).min(ny.saturating_sub(2)),
    );
    let (i1, j1) = ((i + 1).min(nx - 1), (j + 1).min(ny - 1));
    let (sx, sy) = (x - i as f64, y - j as f64);
    let at = |a: usize, b: usize| v[a + nx * b];
    (1.0 - sy) * ((1.0 - sx) * at(i, j) + sx * at(i1, j))
        + sy * ((1.0 - sx) * at(i, j1) + sx * at(i1, j1))
}

/// A 2D slice (y up) with a colour bar or a legend, and the material boundaries.
pub fn slice_plot(path: &Path, title: &str, grid: &SliceGrid, kind: SliceKind) -> DrawResult {
    init_font();
    let [x0, x1, y0, y1] = grid.extent;
    let (nx, ny) = (grid.nx, grid.ny);
    let aspect = (y1 - y0) / (x1 - x0);
    let plot_w = grid.width.saturating_sub(230).max(64) as f64;
    let plot_h = (plot_w * aspect).clamp(120.0, 1800.0);
    let (w, h) = (grid.width, (plot_h as u32 + 120).max(300));
    let mut buf = vec![255u8; (w * h * 3) as usize];
    // The frame, axes and caption first; then the cells straight into the buffer (a
    // drawing call per pixel cost ~500 instructions each); then the colour bar or legend.
    let (px, py) = {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let (main, _) = root.split_horizontally(w - 140);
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
            .x_desc(grid.axes.0)
            .y_desc(grid.axes.1)
            .label_style(("sans-serif", 13))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(err)?;
        let ranges = chart.plotting_area().get_pixel_range();
        root.present().map_err(err)?;
        ranges
    };
    let (pw, ph) = ((px.end - px.start) as usize, (py.end - py.start) as usize);
    let (lo, hi) = match &kind {
        SliceKind::Field { range, .. } => *range,
        SliceKind::Categories { .. } => (0.0, 1.0),
    };
    let edges = if grid.contours.is_empty() {
        None
    } else {
        Some(grid.edges.get(grid, pw, ph))
    };
    for b in 0..ph {
        for a in 0..pw {
            // Clipped to the image as the drawing calls clipped.
            let (xx, yy) = (px.start + a as i32, py.start + b as i32);
            if xx < 0 || yy < 0 || xx >= w as i32 || yy >= h as i32 {
                continue;
            }
            let (xx, yy) = (xx as usize, yy as usize);
            let colour = if edges.as_ref().is_some_and(|e| e[a + pw * b]) {
                CONTOUR_COLOUR
            } else {
                let (fx, fy) = cell_xy(grid, pw, ph, a, b);
                let i = (fx as usize).min(nx - 1);
                let j = (fy as usize).min(ny - 1);
                match &kind {
                    SliceKind::Field { values, mask, .. } => {
                        if mask.is_some_and(|m| !m[i + nx * j]) {
                            FIELD_VOID_COLOUR
                        } else {
                            viridis((values[i + nx * j] - lo) / (hi - lo))
                        }
                    }
                    SliceKind::Categories { index, legend } => legend[index[i + nx * j]].1,
                }
            };
            let k = 3 * (xx + w as usize * yy);
            buf[k..k + 3].copy_from_slice(&[colour.0, colour.1, colour.2]);
        }
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        let (_, bar) = root.split_horizontally(w - 140);
        match kind {
            SliceKind::Field { unit, note, .. } => {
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
                    .y_label_formatter(&|v| tick(*v))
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
                let (_, bh) = bar.dim_in_pixel();
                for (k, line) in note.iter().enumerate() {
                    let y = bh as i32 - 48 + 15 * k as i32;
                    bar.draw(&Text::new(line.clone(), (4, y), ("sans-serif", 11)))
                        .map_err(err)?;
                }
            }
            SliceKind::Categories { legend, .. } => {
                for (k, (name, colour)) in legend.iter().enumerate() {
                    let y = 50 + 28 * k as i32;
                    bar.draw(&Rectangle::new([(8, y), (26, y + 18)], colour.filled()))
                        .map_err(err)?;
                    bar.draw(&Rectangle::new([(8, y), (26, y + 18)], BLACK))
                        .map_err(err)?;
                    bar.draw(&Text::new(name.clone(), (32, y + 2), ("sans-serif", 14)))
                        .map_err(err)?;
                }
            }
        }
        root.present().map_err(err)?;
    }
    super::write_png_rgb(path, &buf, w, h)
}

/// Several named curves y(x) on one set of axes (each with its own x).
pub fn multi_line_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(String, Vec<f64>, Vec<f64>)],
) -> DrawResult {
    let lines: Vec<Series> = series
        .iter()
        .map(|(n, x, y)| Series::line(n, x.clone(), y.clone()))
        .collect();
    xy_plot(path, title, x_label, y_label, &lines, false)
}

/// An axis tick: plain where the number reads well so (mm axes), else in e-notation.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || (1e-2..1e4).contains(&a) {
        let t = format!("{v:.3}");
        let t = t.trim_end_matches('0').trim_end_matches('.');
        if t == "-0" {
            "0".into()
        } else {
            t.to_string()
        }
    } else {
        format!("{v:.2e}")
    }
}

/// One named data set of an `xy_plot`: drawn as a line, as markers, or both.
pub struct Series {
    pub name: String,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub line: bool,
    pub markers: bool,
}

impl Series {
    pub fn line(name: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            line: true,
            markers: false,
        }
    }
    pub fn points(name: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            line: false,
            markers: true,
        }
    }
    pub fn line_points(name: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            name: name.into(),
            x,
            y,
            line: true,
            markers: true,
        }
    }
}

/// Several series on one set of axes, linear or log-log (`log`: points with x or y ≤ 0 are
/// left out, since they have no place on log axes).
pub fn xy_plot(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log: bool,
) -> DrawResult {
    init_font();
    let (w, h) = (900u32, 560u32);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    let keep = |x: f64, y: f64| x.is_finite() && y.is_finite() && (!log || (x > 0.0 && y > 0.0));
    let pts: Vec<Vec<(f64, f64)>> = series
        .iter()
        .map(|s| {
            s.x.iter()
                .zip(&s.y)
                .map(|(&x, &y)| (x, y))
                .filter(|&(x, y)| keep(x, y))
                .collect()
        })
        .collect();
    let xs: Vec<f64> = pts.iter().flatten().map(|p| p.0).collect();
    let ys: Vec<f64> = pts.iter().flatten().map(|p| p.1).collect();
    let colors = [BLUE, RED, GREEN, MAGENTA, CYAN, BLACK];
    // The same axes, series and legend on linear or on log coordinates (their types differ).
    macro_rules! draw_on {
        ($root:expr, $xr:expr, $yr:expr) => {{
            let mut chart = ChartBuilder::on($root)
                .caption(title, ("sans-serif", 20))
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(90)
                .build_cartesian_2d($xr, $yr)
                .map_err(err)?;
            chart
                .configure_mesh()
                .x_desc(x_label)
                .y_desc(y_label)
                .label_style(("sans-serif", 14))
                .y_label_formatter(&|v| tick(*v))
                .x_label_formatter(&|v| tick(*v))
                .draw()
                .map_err(err)?;
            for (k, (s, p)) in series.iter().zip(&pts).enumerate() {
                let c = colors[k % colors.len()];
                if s.line {
                    chart
                        .draw_series(LineSeries::new(p.iter().cloned(), c.stroke_width(2)))
                        .map_err(err)?
                        .label(s.name.as_str())
                        .legend(move |(a, b)| PathElement::new(vec![(a, b), (a + 20, b)], c));
                }
                if s.markers {
                    let a = chart
                        .draw_series(p.iter().map(|&q| Circle::new(q, 5, c.filled())))
                        .map_err(err)?;
                    if !s.line {
                        a.label(s.name.as_str())
                            .legend(move |(a, b)| Circle::new((a + 10, b), 5, c.filled()));
                    }
                }
            }
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .label_font(("sans-serif", 14))
                .draw()
                .map_err(err)?;
        }};
    }
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        if log {
            let lr = |v: &[f64]| {
                let lo = v.iter().cloned().fold(f64::INFINITY, f64::min);
                let hi = v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
                if lo.is_finite() && hi.is_finite() {
                    (lo / 1.5, hi * 1.5)
                } else {
                    (1e-3, 1.0)
                }
            };
            let ((x0, x1), (y0, y1)) = (lr(&xs), lr(&ys));
            draw_on!(&root, (x0..x1).log_scale(), (y0..y1).log_scale());
        } else {
            let (x0, x1) = range_of(&xs);
            let (y0, y1) = range_of(&ys);
            let (px, py) = (0.05 * (x1 - x0), 0.08 * (y1 - y0));
            draw_on!(&root, (x0 - px)..(x1 + px), (y0 - py)..(y1 + py));
        }
        root.present().map_err(err)?;
    }
    super::write_png_rgb(path, &buf, w, h)
}
