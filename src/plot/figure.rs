//! Figures of panels of curves, as PNG or SVG.

use std::path::Path;

use plotters::chart::SeriesLabelPosition;
use plotters::coord::Shift;
use plotters::coord::ranged1d::{Ranged, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::text::FixedText;
use super::ticks::{
    LinearFormat, LogAxis, finite_range, format_log, linear_range, linear_ticks, log_range,
    log_ticks,
};
use super::{
    FONT, PALETTE, Panel, PlotError, check_size, create_parent, drawing_error, ensure_font,
    extension,
};

/// Draws panels stacked vertically (or in a grid when more than 2) into `path`; PNG or SVG by
/// the file extension (`.png`, `.svg`; anything else is an error). Width x height in pixels.
///
/// With more than two panels they are laid out in two columns, row by row. Each panel's axes
/// are named by its labels; a legend is drawn when a panel has more than one series, in the
/// corner with the fewest points. Missing parent directories of `path` are created.
pub fn figure(
    path: &Path,
    title: &str,
    panels: &[Panel],
    size: (u32, u32),
) -> Result<(), PlotError> {
    let svg = match extension(path).as_deref() {
        Some("png") => false,
        Some("svg") => true,
        _ => {
            return Err(PlotError::UnsupportedExtension {
                path: path.to_path_buf(),
                expected: ".png or .svg",
            });
        }
    };
    check_size(size)?;
    ensure_font()?;
    create_parent(path)?;
    if svg {
        let root = SVGBackend::new(path, size).into_drawing_area();
        draw_figure(&root, title, panels).map_err(|e| drawing_error(path, e))?;
        root.present().map_err(|e| drawing_error(path, e))
    } else {
        let root = FixedText(BitMapBackend::new(path, size)).into_drawing_area();
        draw_figure(&root, title, panels).map_err(|e| drawing_error(path, e))?;
        root.present().map_err(|e| drawing_error(path, e))
    }
}

type DrawResult<DB> = Result<(), DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Font sizes and line widths, pixels, for one figure.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sizes {
    pub(crate) title: f64,
    pub(crate) caption: f64,
    pub(crate) desc: f64,
    pub(crate) tick: f64,
    pub(crate) legend: f64,
    pub(crate) line: u32,
    pub(crate) margin: f64,
}

impl Sizes {
    /// Sizes for a picture of `w` x `h` pixels: readable at 800 x 600 and scaled with the
    /// smaller side.
    pub(crate) fn for_picture(w: u32, h: u32) -> Self {
        let s = (f64::from(w.min(h)) / 700.0).clamp(0.8, 2.5);
        Self {
            title: 24.0 * s,
            caption: 19.0 * s,
            desc: 17.0 * s,
            tick: 15.0 * s,
            legend: 15.0 * s,
            line: (1.6 * s).round().max(1.0) as u32,
            margin: 12.0 * s,
        }
    }
}

/// The width of `text` in pixels at `size`, measured with the embedded font.
pub(crate) fn text_width(text: &str, size: f64) -> f64 {
    match (FONT, size).into_font().box_size(text) {
        Ok((w, _)) => f64::from(w),
        Err(_) => 0.6 * size * text.chars().count() as f64,
    }
}

fn draw_figure<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    panels: &[Panel],
) -> DrawResult<DB> {
    root.fill(&WHITE)?;
    let (w, h) = root.dim_in_pixel();
    let sizes = Sizes::for_picture(w, h);
    let area = if title.is_empty() {
        root.clone()
    } else {
        let m = sizes.margin.round() as i32;
        root.margin(m, 0, 0, 0)
            .titled(title, (FONT, sizes.title).into_font())?
    };
    let n = panels.len();
    if n == 0 {
        return Ok(());
    }
    let (rows, cols) = if n <= 2 { (n, 1) } else { (n.div_ceil(2), 2) };
    let cells = area.split_evenly((rows, cols));
    for (panel, cell) in panels.iter().zip(cells.iter()) {
        draw_panel(cell, panel, &sizes)?;
    }
    Ok(())
}

/// The finite runs of a series: the points broken where a coordinate is not finite (or, on a
/// logarithmic axis, where `y <= 0`).
fn runs(x: &[f64], y: &[f64], log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (&x, &y) in x.iter().zip(y) {
        if x.is_finite() && y.is_finite() && (!log_y || y > 0.0) {
            cur.push((x, y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    sizes: &Sizes,
) -> DrawResult<DB> {
    let curves: Vec<Vec<Vec<(f64, f64)>>> = panel
        .series
        .iter()
        .map(|s| runs(&s.x, &s.y, panel.log_y))
        .collect();
    let all = || curves.iter().flatten().flatten();
    let x_range = linear_range(finite_range(all().map(|p| p.0)), 0.0);
    let y_data = finite_range(all().map(|p| p.1));

    let (w, h) = area.dim_in_pixel();
    let scale = sizes.tick / 15.0;
    let nx = (f64::from(w) / (100.0 * scale)).round().clamp(3.0, 12.0) as usize;
    let ny = (f64::from(h) / (40.0 * scale)).round().clamp(3.0, 10.0) as usize;
    let x_fmt = LinearFormat::for_ticks(&linear_ticks(&x_range, nx));
    let x_formatter = |v: &f64| x_fmt.format(*v);

    let builder_for = |y_labels: &[String]| {
        let widest = y_labels
            .iter()
            .map(|l| text_width(l, sizes.tick))
            .fold(0.0, f64::max);
        let mut b = ChartBuilder::on(area);
        b.margin(sizes.margin)
            .margin_right(sizes.margin * 2.0)
            .x_label_area_size(sizes.tick + sizes.desc + 14.0 * scale)
            .y_label_area_size(widest + sizes.desc + 22.0 * scale);
        if !panel.title.is_empty() {
            b.caption(&panel.title, (FONT, sizes.caption).into_font());
        }
        b
    };

    if panel.log_y {
        let y_range = log_range(y_data, 0.05);
        let labels: Vec<String> = log_ticks(&y_range, ny)
            .into_iter()
            .map(format_log)
            .collect();
        let mut chart = builder_for(&labels).build_cartesian_2d(x_range, LogAxis::new(y_range))?;
        let y_formatter = |v: &f64| format_log(*v);
        fill(
            &mut chart,
            panel,
            &curves,
            sizes,
            (nx, ny),
            (&x_formatter, &y_formatter),
        )
    } else {
        let y_range = linear_range(y_data, 0.05);
        let y_ticks = linear_ticks(&y_range, ny);
        let y_fmt = LinearFormat::for_ticks(&y_ticks);
        let labels: Vec<String> = y_ticks.iter().map(|v| y_fmt.format(*v)).collect();
        let mut chart = builder_for(&labels).build_cartesian_2d(x_range, y_range)?;
        let y_formatter = |v: &f64| y_fmt.format(*v);
        fill(
            &mut chart,
            panel,
            &curves,
            sizes,
            (nx, ny),
            (&x_formatter, &y_formatter),
        )
    }
}

type Formatter<'a> = &'a dyn Fn(&f64) -> String;

fn fill<'a, DB, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    panel: &Panel,
    curves: &[Vec<Vec<(f64, f64)>>],
    sizes: &Sizes,
    (nx, ny): (usize, usize),
    (x_formatter, y_formatter): (Formatter<'_>, Formatter<'_>),
) -> DrawResult<DB>
where
    DB: DrawingBackend + 'a,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    chart
        .configure_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .x_label_formatter(x_formatter)
        .y_label_formatter(y_formatter)
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style((FONT, sizes.tick).into_font())
        .axis_desc_style((FONT, sizes.desc).into_font())
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(242, 242, 242))
        .max_light_lines(4)
        .axis_style(RGBColor(60, 60, 60))
        .draw()?;

    let legend = panel.series.len() > 1;
    for (i, (series, runs)) in panel.series.iter().zip(curves).enumerate() {
        let style = PALETTE[i % PALETTE.len()].stroke_width(sizes.line);
        let (first, rest) = match runs.split_first() {
            Some((first, rest)) => (first.clone(), rest),
            None => (Vec::new(), &runs[..0]),
        };
        let drawn = chart.draw_series(LineSeries::new(first, style))?;
        if legend {
            let len = (2.0 * sizes.legend) as i32;
            drawn
                .label(series.label.as_str())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + len, y)], style));
        }
        for run in rest {
            chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
        }
        // A lone point between gaps (or a run that stays at one point) draws no line: mark it.
        let dot = (sizes.line + 1).max(2);
        chart.draw_series(
            runs.iter()
                .filter(|r| r.iter().all(|p| *p == r[0]))
                .map(|r| Circle::new(r[0], dot, style.filled())),
        )?;
    }
    if legend {
        let corner = emptiest_corner(chart, curves);
        chart
            .configure_series_labels()
            .position(corner)
            .margin(sizes.margin)
            .legend_area_size((2.5 * sizes.legend) as u32)
            .label_font((FONT, sizes.legend).into_font())
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(150, 150, 150))
            .draw()?;
    }
    Ok(())
}

/// The corner of the plotting area with the fewest points, for the legend.
fn emptiest_corner<DB, Y>(
    chart: &ChartContext<'_, DB, Cartesian2d<RangedCoordf64, Y>>,
    curves: &[Vec<Vec<(f64, f64)>>],
) -> SeriesLabelPosition
where
    DB: DrawingBackend,
    Y: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    let area = chart.plotting_area();
    let (w, h) = area.dim_in_pixel();
    let (x0, y0) = area.get_base_pixel();
    let (w, h) = (f64::from(w.max(1)), f64::from(h.max(1)));
    // upper right, upper left, lower right, lower left
    let mut counts = [0usize; 4];
    for &p in curves.iter().flatten().flatten() {
        let (px, py) = chart.backend_coord(&p);
        let u = f64::from(px - x0) / w;
        let v = f64::from(py - y0) / h;
        let right = u > 0.55;
        let left = u < 0.45;
        let upper = v < 0.4;
        let lower = v > 0.6;
        if upper && right {
            counts[0] += 1;
        }
        if upper && left {
            counts[1] += 1;
        }
        if lower && right {
            counts[2] += 1;
        }
        if lower && left {
            counts[3] += 1;
        }
    }
    let best = (0..4).min_by_key(|&i| counts[i]).unwrap_or(0);
    match best {
        0 => SeriesLabelPosition::UpperRight,
        1 => SeriesLabelPosition::UpperLeft,
        2 => SeriesLabelPosition::LowerRight,
        _ => SeriesLabelPosition::LowerLeft,
    }
}
