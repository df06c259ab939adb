//! Helpers for the figure tests: decode a written PNG and look at its pixels.

use std::collections::HashSet;
use std::path::Path;

/// A decoded PNG.
pub(crate) struct Png {
    pub img: image::RgbImage,
}

impl Png {
    /// Reads `path`, checking the PNG signature first.
    pub fn read(path: &Path) -> Png {
        let bytes = std::fs::read(path).expect("figure written");
        assert!(
            bytes.len() > 1000,
            "{} is only {} bytes",
            path.display(),
            bytes.len()
        );
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "PNG signature");
        let img = image::load_from_memory(&bytes).expect("decodes").to_rgb8();
        Png { img }
    }

    /// Number of distinct colours.
    pub fn distinct_colours(&self) -> usize {
        self.img.pixels().map(|p| p.0).collect::<HashSet<_>>().len()
    }

    /// Number of pixels of exactly `rgb`.
    pub fn count(&self, rgb: (u8, u8, u8)) -> usize {
        self.img
            .pixels()
            .filter(|p| p.0 == [rgb.0, rgb.1, rgb.2])
            .count()
    }

    /// Fraction of pixels that are not white.
    pub fn ink(&self) -> f64 {
        let n = self.img.pixels().filter(|p| p.0 != [255, 255, 255]).count();
        n as f64 / f64::from(self.img.width() * self.img.height())
    }
}
