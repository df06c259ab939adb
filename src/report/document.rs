//! A report: a title and sections of paragraphs, tables and figures.
//!
//! Within a section the paragraphs come first, then the tables, then the figures.
//! Before anything is written the report is checked: every table row has as many cells
//! as its header, and every figure is a relative path (relative to the folder of the
//! report file) to a file that exists.

use std::path::{Component, Path, PathBuf};

use super::error::ReportError;

/// A whole report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Report {
    /// Document title.
    pub title: String,
    /// Sections in order.
    pub sections: Vec<Section>,
}

/// One section under a heading.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Section {
    /// Section heading.
    pub heading: String,
    /// Paragraphs of plain text (written as is in Markdown, escaped in HTML).
    pub paragraphs: Vec<String>,
    /// Tables, after the paragraphs.
    pub tables: Vec<Table>,
    /// Figures, after the tables.
    pub figures: Vec<Figure>,
}

/// A table of text cells. Columns whose cells are all numbers are right-aligned.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column headers (with units, e.g. `"Frequency [Hz]"`).
    pub headers: Vec<String>,
    /// Rows, each with exactly `headers.len()` cells.
    pub rows: Vec<Vec<String>>,
}

/// An image shown in the report.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Figure {
    /// Image file, relative to the folder holding the report file.
    pub path: PathBuf,
    /// Caption under the image.
    pub caption: String,
}

impl Section {
    /// An empty section with a heading.
    pub fn new(heading: impl Into<String>) -> Section {
        Section {
            heading: heading.into(),
            ..Section::default()
        }
    }
}

impl Report {
    /// Checks tables and figures against the report file `path` that is about to be written.
    pub(crate) fn validate(&self, path: &Path) -> Result<(), ReportError> {
        let dir = path.parent().unwrap_or(Path::new(""));
        for s in &self.sections {
            for (t, table) in s.tables.iter().enumerate() {
                if let Some((r, row)) = table
                    .rows
                    .iter()
                    .enumerate()
                    .find(|(_, row)| row.len() != table.headers.len())
                {
                    return Err(ReportError::TableShape {
                        path: path.to_path_buf(),
                        section: s.heading.clone(),
                        table: t,
                        row: r,
                        expected: table.headers.len(),
                        found: row.len(),
                    });
                }
            }
            for f in &s.figures {
                let bad = |message: &str| ReportError::BadFigure {
                    path: path.to_path_buf(),
                    section: s.heading.clone(),
                    figure: f.path.clone(),
                    message: message.into(),
                };
                if f.path.as_os_str().is_empty() {
                    return Err(bad("the path is empty"));
                }
                if !f.path.components().all(|c| {
                    matches!(
                        c,
                        Component::Normal(_) | Component::CurDir | Component::ParentDir
                    )
                }) {
                    return Err(bad("must be relative to the report's folder"));
                }
                if !dir.join(&f.path).is_file() {
                    return Err(bad("no such file next to the report (write figures first)"));
                }
            }
        }
        Ok(())
    }
}

/// `true` if every cell of column `c` parses as a number (and there is at least one row).
pub(crate) fn numeric_column(table: &Table, c: usize) -> bool {
    !table.rows.is_empty()
        && table.rows.iter().all(|r| {
            let v = r[c].trim().replace('\u{2212}', "-");
            !v.is_empty() && v.parse::<f64>().is_ok()
        })
}

/// The figure path as a URL path: `/` separators, unsafe bytes percent-encoded.
pub(crate) fn url_path(p: &Path) -> String {
    let parts: Vec<String> = p
        .components()
        .map(|c| match c {
            Component::ParentDir => "..".to_string(),
            Component::CurDir => ".".to_string(),
            other => other.as_os_str().to_string_lossy().into_owned(),
        })
        .collect();
    let joined = parts.join("/");
    let mut out = String::with_capacity(joined.len());
    for b in joined.bytes() {
        if b.is_ascii_alphanumeric() || b"-._~/".contains(&b) {
            out.push(b as char);
        } else {
            out.push_str(&format!("%{b:02X}"));
        }
    }
    out
}

/// Writes `text` to `path`, naming the path in an error.
pub(crate) fn write_file(path: &Path, text: &str) -> Result<(), ReportError> {
    std::fs::write(path, text).map_err(|source| ReportError::Io {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn url_path_encodes_spaces_and_keeps_separators() {
        assert_eq!(url_path(Path::new("figs/a b+c.png")), "figs/a%20b%2Bc.png");
        assert_eq!(url_path(Path::new("../x/λ.png")), "../x/%CE%BB.png");
    }

    #[test]
    fn numeric_columns_are_detected() {
        let t = Table {
            headers: vec!["Mode".into(), "f [Hz]".into()],
            rows: vec![
                vec!["1st fore-aft".into(), "0.32".into()],
                vec!["2nd".into(), "\u{2212}2.9e0".into()],
            ],
        };
        assert!(!numeric_column(&t, 0));
        assert!(numeric_column(&t, 1));
    }
}
