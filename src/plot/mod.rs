//! Figures and animations: time series panels as PNG or SVG, and the assembly's motion as an
//! animated GIF.
//!
//! Text is drawn with the DejaVu Sans font embedded in the binary (plotters' `ab_glyph`
//! feature), so figures render identically on any machine without system fonts or fontconfig.
//! The font's licence is `assets/fonts/LICENSE-DejaVu.txt`.
//!
//! Nothing here panics on empty or non-finite data: non-finite points are skipped (a curve is
//! broken where they were), points with `y <= 0` are skipped on a logarithmic axis, and a panel
//! without data draws its axes only.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::drawing::DrawingAreaErrorKind;
use plotters::style::{FontStyle, RGBColor};
use plotters_backend::{DrawingBackend, DrawingErrorKind};

mod animation;
mod figure;
mod text;
mod ticks;

pub use animation::{animation, animation_until};
pub use figure::figure;

/// One curve.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Series {
    /// Name shown in the legend (legends are drawn when a panel has more than one series).
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates; paired with `x` up to the shorter of the two.
    pub y: Vec<f64>,
}

/// One panel (subplot) of a figure.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Panel {
    /// Caption above the panel (may be empty).
    pub title: String,
    /// Name of the horizontal axis with its unit, such as `"t, s"`.
    pub x_label: String,
    /// Name of the vertical axis with its unit, such as `"roll, rad"`.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
    /// Logarithmic vertical axis (points with `y <= 0` are skipped).
    pub log_y: bool,
}

/// A frame of the animation: the outline of each body as a closed polygon (world x, y, z
/// points), and the ground profile under the tracks.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Frame {
    /// Time, s (shown in the corner of the frame).
    pub t: f64,
    /// Outline of each body: a closed polygon of world points (x, y, z), m.
    pub bodies: Vec<Vec<[f64; 3]>>,
    /// Ground profile under the left track: points (x, z), m, in increasing x.
    pub ground_left: Vec<[f64; 2]>,
    /// Ground profile under the right track: points (x, z), m, in increasing x.
    pub ground_right: Vec<[f64; 2]>,
}

/// Errors of drawing a figure or an animation.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlotError {
    /// The file's extension does not name a supported format.
    #[error("cannot draw {}: unsupported file extension (expected {expected})", path.display())]
    UnsupportedExtension {
        /// The file asked for.
        path: PathBuf,
        /// The extensions accepted, such as `".png or .svg"`.
        expected: &'static str,
    },
    /// The picture's size is too small to draw anything.
    #[error("cannot draw a {width} x {height} pixel picture: at least {min} x {min} is needed")]
    InvalidSize {
        /// Width asked for, pixels.
        width: u32,
        /// Height asked for, pixels.
        height: u32,
        /// Smallest accepted width and height, pixels.
        min: u32,
    },
    /// An animation was asked for without frames.
    #[error("cannot draw the animation {}: no frames", path.display())]
    NoFrames {
        /// The file asked for.
        path: PathBuf,
    },
    /// The directory of the output file could not be created.
    #[error("cannot create the directory of {}: {source}", path.display())]
    Io {
        /// The file asked for.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The embedded font could not be registered with plotters.
    #[error("the embedded font (DejaVu Sans) could not be loaded")]
    Font,
    /// Drawing was stopped on request ([`animation_until`]) before the frame at time `t`; the
    /// unfinished file was removed.
    #[error("stopped drawing {} at the frame of t = {t} s", path.display())]
    Stopped {
        /// The file asked for.
        path: PathBuf,
        /// Time of the first frame not drawn, s.
        t: f64,
    },
    /// The drawing backend failed (encoding or writing the file, among others).
    #[error("cannot draw {}: {message}", path.display())]
    Backend {
        /// The file asked for.
        path: PathBuf,
        /// The backend's error, as text (the backends' error types differ).
        message: String,
    },
}

/// Smallest width and height accepted, pixels.
pub(crate) const MIN_SIZE: u32 = 32;

/// The font family every text of this module is drawn with.
pub(crate) const FONT: &str = "sans-serif";

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Registers the embedded font with plotters (once per process).
pub(crate) fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

pub(crate) fn check_size(size: (u32, u32)) -> Result<(), PlotError> {
    if size.0 < MIN_SIZE || size.1 < MIN_SIZE {
        return Err(PlotError::InvalidSize {
            width: size.0,
            height: size.1,
            min: MIN_SIZE,
        });
    }
    Ok(())
}

/// Creates the parent directory of `path` if it is missing.
pub(crate) fn create_parent(path: &Path) -> Result<(), PlotError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => {
            std::fs::create_dir_all(dir).map_err(|source| PlotError::Io {
                path: path.to_path_buf(),
                source,
            })
        }
        _ => Ok(()),
    }
}

/// The lower-cased extension of `path`, if any.
pub(crate) fn extension(path: &Path) -> Option<String> {
    path.extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase())
}

pub(crate) fn backend_error(path: &Path, e: impl std::fmt::Display) -> PlotError {
    PlotError::Backend {
        path: path.to_path_buf(),
        message: e.to_string(),
    }
}

/// The error of the bitmap backend (plotters does not re-export its type).
type BitmapError = <plotters::backend::BitMapBackend<'static> as DrawingBackend>::ErrorType;

/// [`backend_error`] for an error of plotters' drawing: the text of the error underneath
/// (the operating system's, the PNG encoder's), not plotters' wrapping of it: the bitmap
/// backend prints its errors in Debug form (`ImageError(IoError(Os { code: 2, kind:
/// NotFound, ... }))`).
pub(crate) fn drawing_error<E>(path: &Path, e: DrawingAreaErrorKind<E>) -> PlotError
where
    E: std::error::Error + Send + Sync + 'static,
{
    let message = match &e {
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::DrawingError(inner)) => {
            let inner: &(dyn std::error::Error + 'static) = inner;
            match inner.downcast_ref::<BitmapError>() {
                Some(BitmapError::IOError(io)) => io.to_string(),
                Some(BitmapError::ImageError(image)) => image.to_string(),
                Some(BitmapError::GifEncodingError(gif)) => gif.to_string(),
                Some(BitmapError::InvalidBuffer) => "invalid pixel buffer".to_string(),
                None => inner.to_string(),
            }
        }
        DrawingAreaErrorKind::BackendError(DrawingErrorKind::FontError(font)) => {
            format!("font error: {font}")
        }
        other => other.to_string(),
    };
    backend_error(path, message)
}

/// Colours of the curves, in order: the "tab10" palette, well distinguishable on white and
/// for the common colour-vision deficiencies in its first few entries.
pub(crate) const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];
