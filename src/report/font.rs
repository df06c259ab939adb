//! The font used for bitmap output, compiled into the binary.
//!
//! PNG output needs glyph outlines and the target machine may have no system fonts, so
//! DejaVu Sans (regular and bold, from the `dejavu` crate, Bitstream Vera licence with
//! DejaVu changes in the public domain) is registered with plotters' `ab_glyph` text
//! renderer under the family name `sans-serif`. SVG output names the same family and
//! lets the viewer pick its own sans-serif face. DejaVu Sans is also matplotlib's default
//! face and covers Greek and super/subscripts (λ, β, m/s², 10⁻³).

use std::sync::OnceLock;

use plotters::style::FontStyle;

/// Family name under which the embedded face is registered.
pub(crate) const FAMILY: &str = "sans-serif";

/// Registers the embedded faces once; `false` if the font data was rejected.
pub(crate) fn ensure_registered() -> bool {
    static DONE: OnceLock<bool> = OnceLock::new();
    *DONE.get_or_init(|| {
        let regular =
            plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular());
        let bold = plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold());
        regular.is_ok() && bold.is_ok()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::style::IntoFont;

    #[test]
    fn embedded_font_registers_and_measures_text() {
        assert!(ensure_registered());
        let font = (FAMILY, 20).into_font();
        let (w_short, h) = font.box_size("λ").expect("layout");
        let (w_long, _) = font.box_size("λλλλ").expect("layout");
        assert!(h >= 10, "height {h}");
        assert!(w_short > 0 && w_long >= 3 * w_short, "{w_short} {w_long}");
    }
}
