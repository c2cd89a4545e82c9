//! The assembly's motion as an animated GIF: a view from behind and a view from the side.

use std::ops::Range;
use std::path::Path;

use plotters::chart::SeriesLabelPosition;
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use super::figure::{Sizes, text_width};
use super::text::FixedText;
use super::ticks::{LinearFormat, linear_ticks};
use super::{
    FONT, Frame, PALETTE, PlotError, backend_error, check_size, create_parent, drawing_error,
    ensure_font, extension,
};

/// An animated GIF: each frame shows the assembly seen from behind (y-z projection, left half)
/// and from the side (x-z projection, right half), axes in metres, the time in the corner;
/// `delay_ms` between frames.
///
/// Both views have equal scales on their two axes, so nothing is exaggerated. The view from
/// behind looks forward along the travel direction: the world's y axis (to the left) points to
/// the viewer's left. The side view is seen from the right of the assembly, x forward to the
/// right. An axis stays fixed over the animation when the bodies' motion along it is small
/// compared with their size; otherwise it follows the bodies (the ticks move).
///
/// In the side view both ground profiles are drawn. In the view from behind the ground is the
/// cross-section under the first body: the left and right profiles' heights at that body's
/// centre x, placed at its lateral extremes.
///
/// The GIF format counts delays in hundredths of a second: `delay_ms` is rounded up to them.
/// The animation loops forever.
///
/// Errors: an extension other than `.gif`, no frames, a size below 32 x 32 or above 65535,
/// or writing and encoding. Non-finite points are skipped.
pub fn animation(
    path: &Path,
    frames: &[Frame],
    size: (u32, u32),
    delay_ms: u32,
) -> Result<(), PlotError> {
    animation_until(path, frames, size, delay_ms, || false)
}

/// [`animation`] that asks `stop` before each frame and, when it answers `true`, removes the
/// unfinished file and returns [`PlotError::Stopped`]: how a long command acts on Ctrl-C while
/// it draws.
pub fn animation_until(
    path: &Path,
    frames: &[Frame],
    size: (u32, u32),
    delay_ms: u32,
    mut stop: impl FnMut() -> bool,
) -> Result<(), PlotError> {
    if extension(path).as_deref() != Some("gif") {
        return Err(PlotError::UnsupportedExtension {
            path: path.to_path_buf(),
            expected: ".gif",
        });
    }
    check_size(size)?;
    if frames.is_empty() {
        return Err(PlotError::NoFrames {
            path: path.to_path_buf(),
        });
    }
    if size.0 > u32::from(u16::MAX) || size.1 > u32::from(u16::MAX) {
        return Err(PlotError::InvalidSize {
            width: size.0,
            height: size.1,
            min: super::MIN_SIZE,
        });
    }
    ensure_font()?;
    create_parent(path)?;
    let io = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let (w, h) = (size.0 as u16, size.1 as u16);
    let file = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
    let mut encoder = gif::Encoder::new(file, w, h, &[]).map_err(|e| backend_error(path, e))?;
    encoder
        .set_repeat(gif::Repeat::Infinite)
        .map_err(|e| backend_error(path, e))?;
    let delay = u16::try_from(delay_ms.div_ceil(10)).unwrap_or(u16::MAX);

    let mut buffer = vec![255u8; size.0 as usize * size.1 as usize * 3];
    let plan = {
        let root = FixedText(BitMapBackend::with_buffer(&mut buffer, size)).into_drawing_area();
        Plan::new(&root, frames).map_err(|e| drawing_error(path, e))?
    };
    for frame in frames {
        if stop() {
            drop(encoder);
            // Best effort: a file that cannot be removed is still a truncated GIF, not data.
            let _ = std::fs::remove_file(path);
            return Err(PlotError::Stopped {
                path: path.to_path_buf(),
                t: frame.t,
            });
        }
        {
            let root = FixedText(BitMapBackend::with_buffer(&mut buffer, size)).into_drawing_area();
            plan.draw(&root, frame)
                .map_err(|e| drawing_error(path, e))?;
            root.present().map_err(|e| drawing_error(path, e))?;
        }
        // The fastest quantiser: these pictures have few colours.
        let mut gif_frame = gif::Frame::from_rgb_speed(w, h, &buffer, 30);
        gif_frame.delay = delay;
        encoder
            .write_frame(&gif_frame)
            .map_err(|e| backend_error(path, e))?;
    }
    encoder
        .into_inner()
        .map_err(io)?
        .into_inner()
        .map_err(|e| io(e.into_error()))?;
    Ok(())
}

type DrawResult<T, DB> = Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

/// Which view.
#[derive(Debug, Clone, Copy, PartialEq)]
enum View {
    /// y-z, seen from behind: horizontal coordinate `-y`.
    Behind,
    /// x-z, seen from the right.
    Side,
}

impl View {
    fn project(self, p: &[f64; 3]) -> Option<(f64, f64)> {
        let q = match self {
            View::Behind => (-p[1], p[2]),
            View::Side => (p[0], p[2]),
        };
        (q.0.is_finite() && q.1.is_finite()).then_some(q)
    }

    fn caption(self) -> &'static str {
        match self {
            View::Behind => "seen from behind",
            View::Side => "seen from the side",
        }
    }

    fn x_desc(self) -> &'static str {
        match self {
            View::Behind => "y, m (positive to the left)",
            View::Side => "x, m",
        }
    }

    /// The tick label of horizontal coordinate `h`.
    fn h_value(self, h: f64) -> f64 {
        match self {
            View::Behind => -h,
            View::Side => h,
        }
    }
}

/// Extents of the bodies (and the ground near them) in one view, per frame.
#[derive(Debug, Clone, Copy)]
struct Extent {
    h: Option<(f64, f64)>,
    v: Option<(f64, f64)>,
}

fn grow(r: &mut Option<(f64, f64)>, v: f64) {
    if v.is_finite() {
        *r = Some(match *r {
            None => (v, v),
            Some((lo, hi)) => (lo.min(v), hi.max(v)),
        });
    }
}

/// Height of a profile at `x`, interpolated linearly (flat beyond its ends).
fn ground_at(profile: &[[f64; 2]], x: f64) -> Option<f64> {
    let pts: Vec<[f64; 2]> = profile
        .iter()
        .copied()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
        .collect();
    let first = pts.first()?;
    if x <= first[0] {
        return Some(first[1]);
    }
    for w in pts.windows(2) {
        let ([x0, z0], [x1, z1]) = (w[0], w[1]);
        if x >= x0 && x <= x1 {
            return Some(if x1 > x0 {
                z0 + (z1 - z0) * (x - x0) / (x1 - x0)
            } else {
                z1
            });
        }
    }
    pts.last().map(|p| p[1])
}

/// The first body's centre x and lateral extent (y_min, y_max), if it has finite points.
fn first_body(frame: &Frame) -> Option<(f64, (f64, f64))> {
    let body = frame
        .bodies
        .iter()
        .find(|b| b.iter().any(|p| p.iter().all(|c| c.is_finite())))?;
    let (mut x, mut y) = (None, None);
    for p in body.iter().filter(|p| p.iter().all(|c| c.is_finite())) {
        grow(&mut x, p[0]);
        grow(&mut y, p[1]);
    }
    let (x0, x1) = x?;
    Some((0.5 * (x0 + x1), y?))
}

/// The ground line of the view from behind, in (h, v) = (-y, z).
fn behind_ground(frame: &Frame) -> Vec<(f64, f64)> {
    let Some((xc, (y_min, y_max))) = first_body(frame) else {
        return Vec::new();
    };
    let left = ground_at(&frame.ground_left, xc);
    let right = ground_at(&frame.ground_right, xc);
    let mut out = Vec::new();
    if let Some(z) = left {
        out.push((-y_max, z));
    }
    if let Some(z) = right {
        out.push((-y_min, z));
    }
    if out.len() == 1 {
        // One profile only: a level line across the body.
        let z = out[0].1;
        out = vec![(-y_max, z), (-y_min, z)];
    }
    out
}

fn extent(view: View, frame: &Frame) -> Extent {
    let mut e = Extent { h: None, v: None };
    for p in frame.bodies.iter().flatten() {
        if let Some((h, v)) = view.project(p) {
            grow(&mut e.h, h);
            grow(&mut e.v, v);
        }
    }
    match view {
        View::Behind => {
            for (_, v) in behind_ground(frame) {
                grow(&mut e.v, v);
            }
        }
        View::Side => {
            if let Some((lo, hi)) = e.h {
                for p in frame.ground_left.iter().chain(&frame.ground_right) {
                    if p[0] >= lo && p[0] <= hi {
                        grow(&mut e.v, p[1]);
                    }
                }
                for x in [lo, hi] {
                    for g in [&frame.ground_left, &frame.ground_right] {
                        if let Some(z) = ground_at(g, x) {
                            grow(&mut e.v, z);
                        }
                    }
                }
            }
        }
    }
    e
}

/// How one axis of a view is laid out over the animation.
#[derive(Debug, Clone, Copy)]
struct Axis {
    /// Follow the bodies (centre per frame) rather than stay fixed.
    follow: bool,
    /// Centre when fixed.
    centre: f64,
    /// Width of the window, m.
    width: f64,
    /// Width needed by the data, m (`width` may be larger for equal scales).
    data_width: f64,
    /// Share of the extra width (`width - data_width`) placed below the data.
    low_share: f64,
}

impl Axis {
    fn new(per_frame: impl Iterator<Item = Option<(f64, f64)>>) -> Self {
        let mut global: Option<(f64, f64)> = None;
        let mut widest = 0.0f64;
        for (lo, hi) in per_frame.flatten() {
            grow(&mut global, lo);
            grow(&mut global, hi);
            widest = widest.max(hi - lo);
        }
        let Some((lo, hi)) = global else {
            return Self {
                follow: false,
                centre: 0.0,
                width: 1.0,
                data_width: 1.0,
                low_share: 0.5,
            };
        };
        let span = hi - lo;
        let follow = span > 2.0 * widest && span > 1e-9;
        let width = (1.15 * if follow { widest } else { span }).max(0.5);
        Self {
            follow,
            centre: 0.5 * (lo + hi),
            width,
            data_width: width,
            low_share: 0.5,
        }
    }

    fn range(&self, frame: Option<(f64, f64)>) -> Range<f64> {
        let c = match (self.follow, frame) {
            (true, Some((lo, hi))) => 0.5 * (lo + hi),
            _ => self.centre,
        };
        let start = c - 0.5 * self.data_width - self.low_share * (self.width - self.data_width);
        start..(start + self.width)
    }
}

/// Layout of one view: its axes, with equal scales.
#[derive(Debug, Clone, Copy)]
struct ViewPlan {
    view: View,
    h: Axis,
    v: Axis,
    y_area: f64,
}

/// Layout of the whole animation.
struct Plan {
    views: [ViewPlan; 2],
    sizes: Sizes,
    n_labels: (usize, usize),
}

impl Plan {
    fn new<DB: DrawingBackend>(
        root: &DrawingArea<DB, Shift>,
        frames: &[Frame],
    ) -> DrawResult<Self, DB> {
        let (w, h) = root.dim_in_pixel();
        let sizes = Sizes::for_picture(w, h);
        let scale = sizes.tick / 15.0;
        let n_labels = (
            (f64::from(w / 2) / (100.0 * scale)).round().clamp(3.0, 8.0) as usize,
            (f64::from(h) / (55.0 * scale)).round().clamp(3.0, 10.0) as usize,
        );
        let halves = root.split_evenly((1, 2));
        let mut views = [View::Behind, View::Side].map(|view| {
            let extents: Vec<Extent> = frames.iter().map(|f| extent(view, f)).collect();
            let h = Axis::new(extents.iter().map(|e| e.h));
            let mut v = Axis::new(extents.iter().map(|e| e.v));
            // Spare height mostly above the bodies, the ground low in the picture.
            v.low_share = 0.2;
            // Room for the widest vertical tick label of any frame.
            let mut widest = text_width("-0.00", sizes.tick);
            for e in &extents {
                let r = v.range(e.v);
                let ticks = linear_ticks(&r, n_labels.1);
                let fmt = LinearFormat::for_ticks(&ticks);
                for t in ticks {
                    widest = widest.max(text_width(&fmt.format(t), sizes.tick));
                }
            }
            ViewPlan {
                view,
                h,
                v,
                y_area: widest + sizes.desc + 22.0 * scale,
            }
        });
        // Equal scales: widen the axis that has metres to spare.
        for (plan, half) in views.iter_mut().zip(&halves) {
            let chart = plan.chart(half, &sizes, plan.h.range(None), plan.v.range(None))?;
            let (pw, ph) = chart.plotting_area().dim_in_pixel();
            let (pw, ph) = (f64::from(pw.max(1)), f64::from(ph.max(1)));
            let m_per_px = (plan.h.width / pw).max(plan.v.width / ph);
            plan.h.width = m_per_px * pw;
            plan.v.width = m_per_px * ph;
        }
        Ok(Self {
            views,
            sizes,
            n_labels,
        })
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        frame: &Frame,
    ) -> DrawResult<(), DB> {
        root.fill(&WHITE)?;
        let halves = root.split_evenly((1, 2));
        for (plan, half) in self.views.iter().zip(&halves) {
            plan.draw(half, frame, &self.sizes, self.n_labels)?;
        }
        let t = if frame.t.is_finite() {
            format!("t = {:.2} s", frame.t)
        } else {
            "t = ?".to_string()
        };
        let m = self.sizes.margin as i32;
        root.draw(&Text::new(
            t,
            (m, m),
            (FONT, self.sizes.caption).into_font().color(&BLACK),
        ))?;
        Ok(())
    }
}

impl ViewPlan {
    fn chart<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
        sizes: &Sizes,
        h: Range<f64>,
        v: Range<f64>,
    ) -> DrawResult<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>, DB> {
        let scale = sizes.tick / 15.0;
        ChartBuilder::on(area)
            .margin(sizes.margin)
            .margin_right(sizes.margin * 2.0)
            // Leave the top-left corner to the time.
            .margin_top(sizes.margin + sizes.caption * 1.6)
            .caption(self.view.caption(), (FONT, sizes.caption).into_font())
            .x_label_area_size(sizes.tick + sizes.desc + 20.0 * scale)
            .y_label_area_size(self.y_area)
            .build_cartesian_2d(h, v)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        frame: &Frame,
        sizes: &Sizes,
        (nx, ny): (usize, usize),
    ) -> DrawResult<(), DB> {
        let e = extent(self.view, frame);
        let (h, v) = (self.h.range(e.h), self.v.range(e.v));
        let h_fmt = LinearFormat::for_ticks(&linear_ticks(&h, nx));
        let v_fmt = LinearFormat::for_ticks(&linear_ticks(&v, ny));
        let view = self.view;
        let h_label = |x: &f64| h_fmt.format(view.h_value(*x));
        let v_label = |x: &f64| v_fmt.format(*x);
        let rect = (h.clone(), v.clone());
        let mut chart = self.chart(area, sizes, h, v)?;
        chart
            .configure_mesh()
            .x_labels(nx)
            .y_labels(ny)
            .x_label_formatter(&h_label)
            .y_label_formatter(&v_label)
            .x_desc(view.x_desc())
            .y_desc("z, m")
            .label_style((FONT, sizes.tick).into_font())
            .axis_desc_style((FONT, sizes.desc).into_font())
            .bold_line_style(RGBColor(220, 220, 220))
            .light_line_style(RGBColor(245, 245, 245))
            .max_light_lines(4)
            .axis_style(RGBColor(60, 60, 60))
            .draw()?;

        // Ground first, bodies over it.
        let ground_fill = RGBColor(222, 205, 180).mix(0.6).filled();
        let left_style = RGBColor(120, 72, 30).stroke_width(sizes.line + 1);
        let right_style = RGBColor(200, 150, 90).stroke_width(sizes.line + 1);
        match view {
            View::Behind => {
                let line = behind_ground(frame);
                draw_ground(&mut chart, &rect, &line, ground_fill, left_style)?;
            }
            View::Side => {
                let profile = |g: &[[f64; 2]]| -> Vec<(f64, f64)> {
                    g.iter()
                        .filter(|p| p[0].is_finite() && p[1].is_finite())
                        .map(|p| (p[0], p[1]))
                        .collect()
                };
                let left = profile(&frame.ground_left);
                let right = profile(&frame.ground_right);
                draw_ground(&mut chart, &rect, &left, ground_fill, left_style)?;
                for piece in clip_polyline(&right, &rect) {
                    chart.draw_series(LineSeries::new(piece, right_style))?;
                }
                // A legend telling the two profiles apart (drawn after the bodies).
                let len = (2.0 * sizes.legend) as i32;
                for (name, style, line) in [
                    ("ground, left track", left_style, &left),
                    ("ground, right track", right_style, &right),
                ] {
                    if !line.is_empty() {
                        chart
                            .draw_series(LineSeries::new(Vec::<(f64, f64)>::new(), style))?
                            .label(name)
                            .legend(move |(x, y)| {
                                PathElement::new(vec![(x, y), (x + len, y)], style)
                            });
                    }
                }
            }
        }
        for (i, body) in frame.bodies.iter().enumerate() {
            let pts: Vec<(f64, f64)> = body.iter().filter_map(|p| view.project(p)).collect();
            if pts.is_empty() {
                continue;
            }
            let colour = PALETTE[i % PALETTE.len()];
            chart.draw_series(std::iter::once(Polygon::new(
                pts.clone(),
                colour.mix(0.35).filled(),
            )))?;
            let mut outline = pts;
            outline.push(outline[0]);
            chart.draw_series(LineSeries::new(outline, colour.stroke_width(sizes.line)))?;
        }
        if view == View::Side && !(frame.ground_left.is_empty() && frame.ground_right.is_empty()) {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::LowerRight)
                .margin(sizes.margin * 0.5)
                .legend_area_size((2.5 * sizes.legend) as u32)
                .label_font((FONT, sizes.legend).into_font())
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(150, 150, 150))
                .draw()?;
        }
        Ok(())
    }
}

/// Draws a ground line with a light fill below it, clipped to the view.
fn draw_ground<DB: DrawingBackend>(
    chart: &mut ChartContext<'_, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    rect: &(Range<f64>, Range<f64>),
    line: &[(f64, f64)],
    fill: ShapeStyle,
    stroke: ShapeStyle,
) -> DrawResult<(), DB> {
    if line.is_empty() {
        return Ok(());
    }
    let (h, v) = rect;
    // Extend level beyond the line's ends to the view's edges, clamp into the view.
    let mut ext = Vec::with_capacity(line.len() + 2);
    let first = line[0];
    let last = line[line.len() - 1];
    if first.0 > h.start {
        ext.push((h.start, first.1));
    }
    ext.extend_from_slice(line);
    if last.0 < h.end {
        ext.push((h.end, last.1));
    }
    let clamp = |p: (f64, f64)| (p.0.clamp(h.start, h.end), p.1.clamp(v.start, v.end));
    let mut poly: Vec<(f64, f64)> = ext.iter().copied().map(clamp).collect();
    poly.push((h.end, v.start));
    poly.push((h.start, v.start));
    chart.draw_series(std::iter::once(Polygon::new(poly, fill)))?;
    for piece in clip_polyline(&ext, rect) {
        chart.draw_series(LineSeries::new(piece, stroke))?;
    }
    Ok(())
}

/// The parts of a polyline inside a rectangle (Liang-Barsky on each segment).
fn clip_polyline(line: &[(f64, f64)], rect: &(Range<f64>, Range<f64>)) -> Vec<Vec<(f64, f64)>> {
    let (h, v) = rect;
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut cur: Vec<(f64, f64)> = Vec::new();
    for w in line.windows(2) {
        let (p0, p1) = (w[0], w[1]);
        let (dx, dy) = (p1.0 - p0.0, p1.1 - p0.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let mut visible = true;
        for (p, q) in [
            (-dx, p0.0 - h.start),
            (dx, h.end - p0.0),
            (-dy, p0.1 - v.start),
            (dy, v.end - p0.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    visible = false;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
            }
        }
        if !visible || t0 > t1 {
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
            continue;
        }
        let a = (p0.0 + t0 * dx, p0.1 + t0 * dy);
        let b = (p0.0 + t1 * dx, p0.1 + t1 * dy);
        if cur.is_empty() {
            cur.push(a);
        }
        cur.push(b);
        if t1 < 1.0 {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clipping() {
        let rect = (0.0..1.0, 0.0..1.0);
        let pieces = clip_polyline(&[(-1.0, 0.5), (0.5, 0.5), (2.0, 0.5)], &rect);
        assert_eq!(pieces, vec![vec![(0.0, 0.5), (0.5, 0.5), (1.0, 0.5)]]);
        let pieces = clip_polyline(&[(0.5, 0.5), (0.5, 2.0), (0.6, 2.0), (0.6, 0.5)], &rect);
        assert_eq!(pieces.len(), 2);
        assert!(clip_polyline(&[(2.0, 2.0), (3.0, 3.0)], &rect).is_empty());
    }

    #[test]
    fn ground_interpolation() {
        let g = [[0.0, 0.0], [1.0, 1.0], [f64::NAN, 5.0], [2.0, 1.0]];
        assert_eq!(ground_at(&g, 0.5), Some(0.5));
        assert_eq!(ground_at(&g, -1.0), Some(0.0));
        assert_eq!(ground_at(&g, 3.0), Some(1.0));
        assert_eq!(ground_at(&[], 3.0), None);
    }

    #[test]
    fn axes_fixed_or_following() {
        let fixed = Axis::new([Some((0.0, 1.0)), Some((0.1, 1.1))].into_iter());
        assert!(!fixed.follow);
        let moving = Axis::new([Some((0.0, 1.0)), Some((10.0, 11.0))].into_iter());
        assert!(moving.follow);
        let r = moving.range(Some((10.0, 11.0)));
        assert!(r.start < 10.0 && r.end > 11.0);
    }
}
