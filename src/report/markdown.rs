//! Markdown output of a [`Report`] (CommonMark with GitHub-style tables). Text is written
//! as given (so `*emphasis*` works) except that `&`, `<` and `>` become entities and `|`
//! in table cells is escaped.

use std::fmt::Write as _;
use std::path::Path;

use super::document::{numeric_column, url_path, write_file, Report, Table};
use super::error::ReportError;

impl Report {
    /// Writes the report as Markdown to `path`; figures are linked relative to its folder.
    pub fn write_markdown(&self, path: &Path) -> Result<(), ReportError> {
        self.validate(path)?;
        write_file(path, &self.to_markdown())
    }

    /// The report as Markdown text (not validated).
    pub(crate) fn to_markdown(&self) -> String {
        let mut out = String::new();
        let _ = writeln!(out, "# {}\n", text(&one_line(&self.title)));
        for s in &self.sections {
            let _ = writeln!(out, "## {}\n", text(&one_line(&s.heading)));
            for p in &s.paragraphs {
                let _ = writeln!(out, "{}\n", text(p.trim()));
            }
            for t in &s.tables {
                table(&mut out, t);
            }
            for f in &s.figures {
                let caption = text(&one_line(&f.caption));
                let alt = caption.replace(['[', ']'], "");
                let _ = writeln!(out, "![{alt}]({})\n", url_path(&f.path));
                if !f.caption.is_empty() {
                    let _ = writeln!(out, "*{}*\n", caption.replace('*', "\\*"));
                }
            }
        }
        out
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Text with `&`, `<`, `>` written as entities, so that nothing is taken for HTML.
fn text(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn cell(s: &str) -> String {
    text(&one_line(s)).replace('|', "\\|")
}

fn table(out: &mut String, t: &Table) {
    let header: Vec<String> = t.headers.iter().map(|h| cell(h)).collect();
    let _ = writeln!(out, "| {} |", header.join(" | "));
    let rule: Vec<&str> = (0..t.headers.len())
        .map(|c| if numeric_column(t, c) { "---:" } else { "---" })
        .collect();
    let _ = writeln!(out, "| {} |", rule.join(" | "));
    for r in &t.rows {
        let cells: Vec<String> = r.iter().map(|c| cell(c)).collect();
        let _ = writeln!(out, "| {} |", cells.join(" | "));
    }
    out.push('\n');
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{Section, Table};

    #[test]
    fn markdown_table_has_aligned_columns_and_escaped_pipes() {
        let mut s = Section::new("Inverter");
        s.tables.push(Table {
            headers: vec!["Region".into(), "Max error [m/s]".into()],
            rows: vec![
                vec!["below | rated".into(), "0.12".into()],
                vec!["above rated".into(), "0.40".into()],
            ],
        });
        let md = Report {
            title: "Calibration <draft>".into(),
            sections: vec![s],
        }
        .to_markdown();
        let lines: Vec<&str> = md.lines().filter(|l| l.starts_with('|')).collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[1], "| --- | ---: |");
        assert_eq!(lines[2], "| below \\| rated | 0.12 |");
        // Every table line has the same number of unescaped separators.
        for l in &lines {
            assert_eq!(l.replace("\\|", "").matches('|').count(), 3, "{l}");
        }
        assert!(md.starts_with("# Calibration &lt;draft&gt;\n\n## Inverter\n"));
    }
}
