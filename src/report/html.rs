//! Self-contained HTML output of a [`Report`]: one file, inline CSS, figures referenced
//! relatively, all text escaped.

use std::fmt::Write as _;
use std::path::Path;

use super::document::{numeric_column, url_path, write_file, Report};
use super::error::ReportError;

const CSS: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:72rem;\
margin:2rem auto;padding:0 1rem;color:#222;line-height:1.45}\
h1{border-bottom:2px solid #ccc;padding-bottom:.3rem}h2{margin-top:2.2rem}\
table{border-collapse:collapse;margin:1rem 0}th,td{border:1px solid #bbb;padding:.3rem .7rem}\
th{background:#f0f0f0;text-align:left}td.num{text-align:right;font-variant-numeric:tabular-nums}\
figure{margin:1.2rem 0}img{max-width:100%;height:auto;border:1px solid #ddd}\
figcaption{color:#555;font-size:.92rem;margin-top:.3rem}";

impl Report {
    /// Writes the report as one HTML file to `path`; figures are referenced relative to its folder.
    pub fn write_html(&self, path: &Path) -> Result<(), ReportError> {
        self.validate(path)?;
        write_file(path, &self.to_html())
    }

    /// The report as HTML text (not validated).
    pub(crate) fn to_html(&self) -> String {
        let mut o = String::new();
        let title = escape(&self.title);
        let _ = write!(
            o,
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
             <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
             <title>{title}</title>\n<style>{CSS}</style>\n</head>\n<body>\n<h1>{title}</h1>\n"
        );
        for s in &self.sections {
            let _ = writeln!(o, "<section>\n<h2>{}</h2>", escape(&s.heading));
            for p in &s.paragraphs {
                let _ = writeln!(o, "<p>{}</p>", escape(p.trim()));
            }
            for t in &s.tables {
                o.push_str("<table>\n<thead><tr>");
                for h in &t.headers {
                    let _ = write!(o, "<th>{}</th>", escape(h));
                }
                o.push_str("</tr></thead>\n<tbody>\n");
                let numeric: Vec<bool> =
                    (0..t.headers.len()).map(|c| numeric_column(t, c)).collect();
                for r in &t.rows {
                    o.push_str("<tr>");
                    for (c, v) in r.iter().enumerate() {
                        let class = if numeric.get(c).copied().unwrap_or(false) {
                            " class=\"num\""
                        } else {
                            ""
                        };
                        let _ = write!(o, "<td{class}>{}</td>", escape(v));
                    }
                    o.push_str("</tr>\n");
                }
                o.push_str("</tbody>\n</table>\n");
            }
            for f in &s.figures {
                let cap = escape(&f.caption);
                let _ = writeln!(
                    o,
                    "<figure>\n<img src=\"{}\" alt=\"{cap}\">\n<figcaption>{cap}</figcaption>\n</figure>",
                    escape(&url_path(&f.path))
                );
            }
            o.push_str("</section>\n");
        }
        o.push_str("</body>\n</html>\n");
        o
    }
}

/// Escapes text for HTML element content and quoted attribute values.
pub(crate) fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::report::{Figure, Section, Table};

    fn sample(dir: &Path) -> Report {
        std::fs::create_dir_all(dir.join("fig")).unwrap();
        std::fs::write(dir.join("fig/psd a.png"), b"x").unwrap();
        let mut s = Section::new("Modes <identified>");
        s.paragraphs.push("Fit: R² > 0.99 & \"good\"".into());
        s.tables.push(Table {
            headers: vec!["Mode".into(), "Frequency [Hz]".into()],
            rows: vec![
                vec!["1st <fore-aft>".into(), "0.32".into()],
                vec!["2nd".into(), "2.9".into()],
            ],
        });
        s.figures.push(Figure {
            path: "fig/psd a.png".into(),
            caption: "Spectrum of <x>".into(),
        });
        Report {
            title: "Identification".into(),
            sections: vec![s],
        }
    }

    #[test]
    fn html_escapes_text_and_counts_cells() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("report.html");
        sample(dir.path()).write_html(&path).unwrap();
        let html = std::fs::read_to_string(&path).unwrap();
        assert!(html.contains("<h2>Modes &lt;identified&gt;</h2>"));
        assert!(html.contains("R² &gt; 0.99 &amp; &quot;good&quot;"));
        assert!(html.contains("<td>1st &lt;fore-aft&gt;</td>"));
        assert!(!html.contains("<identified>") && !html.contains("<x>"));
        assert_eq!(html.matches("<th>").count(), 2);
        assert_eq!(html.matches("<td").count(), 4);
        assert_eq!(html.matches("<td class=\"num\">").count(), 2);
        assert!(html.contains("src=\"fig/psd%20a.png\""));
        assert!(html.starts_with("<!DOCTYPE html>") && html.trim_end().ends_with("</html>"));
    }

    #[test]
    fn bad_table_row_and_missing_figure_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("report.html");
        let mut r = sample(dir.path());
        r.sections[0].tables[0].rows[1].push("extra".into());
        let e = r.write_html(&path).unwrap_err();
        assert!(
            matches!(
                e,
                ReportError::TableShape {
                    table: 0,
                    row: 1,
                    expected: 2,
                    found: 3,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("Modes <identified>"), "{e}");
        assert!(!path.exists());

        let mut r = sample(dir.path());
        r.sections[0].figures[0].path = "fig/nope.png".into();
        let e = r.write_html(&path).unwrap_err();
        assert!(matches!(e, ReportError::BadFigure { .. }) && e.to_string().contains("nope.png"));
        let mut r = sample(dir.path());
        r.sections[0].figures[0].path = dir.path().join("fig/psd a.png");
        let e = r.write_markdown(&path).unwrap_err();
        assert!(e.to_string().contains("relative"), "{e}");
    }
}
