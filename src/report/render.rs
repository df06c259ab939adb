//! Choosing the backend from the file name and running a figure's drawing code on it.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::error::ReportError;
use super::font::{self, FAMILY};

/// Drawing code that works on any plotters backend. Errors are the backend's message.
pub(crate) trait Painter {
    /// Draws the whole figure on `root` (already filled white); `bitmap` is true for PNG.
    fn paint<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
        bitmap: bool,
    ) -> Result<(), String>;
}

/// Output formats, chosen by the path's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Png,
    Svg,
}

fn format_of(path: &Path) -> Result<Format, ReportError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("png") => Ok(Format::Png),
        Some("svg") => Ok(Format::Svg),
        _ => Err(ReportError::UnsupportedFormat {
            path: path.to_path_buf(),
        }),
    }
}

/// Checks the size and the extension (cheap; done before any data work).
pub(crate) fn check_target(path: &Path, (width, height): (u32, u32)) -> Result<(), ReportError> {
    format_of(path)?;
    if !(200..=8000).contains(&width) || !(150..=8000).contains(&height) {
        return Err(ReportError::InvalidSize {
            path: path.to_path_buf(),
            width,
            height,
        });
    }
    if !font::ensure_registered() {
        return Err(ReportError::Font {
            path: path.to_path_buf(),
        });
    }
    Ok(())
}

/// Draws `painter` into `path` (`.png` or `.svg`) of `size` pixels.
pub(crate) fn render(
    path: &Path,
    size: (u32, u32),
    painter: &impl Painter,
) -> Result<(), ReportError> {
    check_target(path, size)?;
    let fail = |message: String| ReportError::Draw {
        path: path.to_path_buf(),
        message,
    };
    match format_of(path)? {
        Format::Png => {
            let root = BitMapBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
            painter.paint(&root, true).map_err(fail)?;
            root.present().map_err(|e| fail(e.to_string()))?;
        }
        Format::Svg => {
            let root = SVGBackend::new(path, size).into_drawing_area();
            root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
            painter.paint(&root, false).map_err(fail)?;
            root.present().map_err(|e| fail(e.to_string()))?;
        }
    }
    Ok(())
}

/// Font sizes \[px\].
pub(crate) const TITLE_SIZE: u32 = 24;
/// Panel title size in a stacked figure \[px\].
pub(crate) const PANEL_TITLE_SIZE: u32 = 19;
/// Axis description size \[px\].
pub(crate) const DESC_SIZE: u32 = 18;
/// Tick label and legend size \[px\].
pub(crate) const TICK_SIZE: u32 = 15;

/// Width and height of `text` at `size` px \[px\].
pub(crate) fn text_size(text: &str, size: u32) -> (u32, u32) {
    if text.is_empty() {
        return (0, 0);
    }
    (FAMILY, size)
        .into_font()
        .box_size(text)
        .unwrap_or(((text.chars().count() as u32 * size * 3) / 5, size))
}

/// Draws `text` centred at `(x, y)` of `area`.
pub(crate) fn centred_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: u32,
    bold: bool,
    (x, y): (i32, i32),
) -> Result<(), String> {
    if text.is_empty() {
        return Ok(());
    }
    // `FontDesc::style` keeps the regular glyphs in plotters 0.3.7: build the face anew.
    let style = if bold {
        FontStyle::Bold
    } else {
        FontStyle::Normal
    };
    let font = FontDesc::new(FontFamily::Name(FAMILY), f64::from(size), style);
    let style = font.color(&BLACK).pos(Pos::new(HPos::Center, VPos::Center));
    area.draw_text(text, &style, (x, y))
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn target_checks_name_the_path() {
        let e = check_target(Path::new("out/fig.jpg"), (800, 600)).unwrap_err();
        assert!(matches!(e, ReportError::UnsupportedFormat { .. }));
        assert!(e.to_string().contains("out/fig.jpg"), "{e}");
        let e = check_target(Path::new("fig.PNG"), (10, 600)).unwrap_err();
        assert!(
            matches!(e, ReportError::InvalidSize { width: 10, .. }),
            "{e}"
        );
        assert!(check_target(Path::new("fig.svg"), (800, 600)).is_ok());
    }
}
