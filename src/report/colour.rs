//! Colours: the series palette and the heat-map colour maps.

use plotters::style::RGBColor;

/// Series colours by index: 0 is black (for a reference or "truth" line), 1..=10 are the
/// "tab10" colours of matplotlib (blue, orange, green, red, purple, brown, pink, grey,
/// olive, cyan). Indices wrap around.
pub const PALETTE: [(u8, u8, u8); 11] = [
    (0, 0, 0),
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
];

/// Colour of palette index `i` (wrapping).
pub(crate) fn palette(i: usize) -> RGBColor {
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b)
}

/// Colour of cells whose value is NaN.
pub(crate) const MISSING: RGBColor = RGBColor(160, 160, 160);

/// A colour map for heat maps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Colormap {
    /// Perceptually uniform dark-blue → green → yellow (matplotlib "viridis"), for
    /// magnitudes such as an error map.
    #[default]
    Viridis,
    /// Blue → white → red (ColorBrewer "RdBu", reversed), for signed quantities such as
    /// correlations; by default its range is made symmetric about zero.
    Diverging,
}

const VIRIDIS: [(u8, u8, u8); 11] = [
    (0x44, 0x01, 0x54),
    (0x48, 0x24, 0x75),
    (0x41, 0x44, 0x87),
    (0x35, 0x5f, 0x8d),
    (0x2a, 0x78, 0x8e),
    (0x21, 0x91, 0x8c),
    (0x22, 0xa8, 0x84),
    (0x44, 0xbf, 0x70),
    (0x7a, 0xd1, 0x51),
    (0xbd, 0xdf, 0x26),
    (0xfd, 0xe7, 0x25),
];

const RDBU_R: [(u8, u8, u8); 11] = [
    (0x05, 0x30, 0x61),
    (0x21, 0x66, 0xac),
    (0x43, 0x93, 0xc3),
    (0x92, 0xc5, 0xde),
    (0xd1, 0xe5, 0xf0),
    (0xf7, 0xf7, 0xf7),
    (0xfd, 0xdb, 0xc7),
    (0xf4, 0xa5, 0x82),
    (0xd6, 0x60, 0x4d),
    (0xb2, 0x18, 0x2b),
    (0x67, 0x00, 0x1f),
];

impl Colormap {
    /// Colour at `t ∈ [0, 1]` (clamped), linearly interpolated between 11 stops.
    pub(crate) fn at(self, t: f64) -> RGBColor {
        let stops = match self {
            Colormap::Viridis => &VIRIDIS,
            Colormap::Diverging => &RDBU_R,
        };
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.0
        };
        let x = t * (stops.len() - 1) as f64;
        let i = (x.floor() as usize).min(stops.len() - 2);
        let f = x - i as f64;
        let mix = |a: u8, b: u8| (f64::from(a) + f * (f64::from(b) - f64::from(a))).round() as u8;
        let (a, b) = (stops[i], stops[i + 1]);
        RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colormap_ends_and_middle() {
        let v = Colormap::Viridis;
        assert_eq!(v.at(0.0), RGBColor(0x44, 0x01, 0x54));
        assert_eq!(v.at(1.0), RGBColor(0xfd, 0xe7, 0x25));
        assert_eq!(v.at(7.0), v.at(1.0));
        assert_eq!(Colormap::Diverging.at(0.5), RGBColor(0xf7, 0xf7, 0xf7));
        // Halfway between stops 0 and 1 of viridis.
        assert_eq!(v.at(0.05), RGBColor(0x46, 0x13, 0x65));
        // The NaN grey is in neither map.
        for i in 0..=100 {
            let t = f64::from(i) / 100.0;
            assert_ne!(v.at(t), MISSING);
            assert_ne!(Colormap::Diverging.at(t), MISSING);
        }
    }
}
