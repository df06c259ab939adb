//! Reading OpenFAST's line-oriented input files.
//!
//! Two layouts occur:
//! - module inputs (`.fst`, ElastoDyn, AeroDyn, ServoDyn, AirfoilInfo): `value  Keyword  - text`
//!   (the value may be a quoted string, possibly prefixed with `@`);
//! - ROSCO's `DISCON.IN`: `v1 v2 ...  ! Keyword - text`.
//!
//! Lookups name the file and the keyword in their errors.

use std::path::{Path, PathBuf};

use crate::aero::error::AeroError;

/// One input file held as lines.
#[derive(Debug, Clone)]
pub struct DeckFile {
    /// Where it was read from.
    pub path: PathBuf,
    /// Path shown in provenance (relative to the `.fst` directory).
    pub display: String,
    /// The lines, without line endings.
    pub lines: Vec<String>,
}

/// Split the value token off a module-input line: `(value, rest)`.
fn split_value(line: &str) -> Option<(&str, &str)> {
    let s = line.trim_start();
    if s.is_empty() {
        return None;
    }
    let q = s.strip_prefix('@').unwrap_or(s);
    if let Some(body) = q.strip_prefix('"') {
        let end = body.find('"')?;
        let value = &body[..end];
        Some((value, &body[end + 1..]))
    } else {
        let end = s.find(char::is_whitespace).unwrap_or(s.len());
        Some((&s[..end], &s[end..]))
    }
}

/// Keyword after the value on a module-input line.
fn keyword_of(line: &str) -> Option<(&str, &str)> {
    let (value, rest) = split_value(line)?;
    let key = rest.split_whitespace().next()?;
    Some((value, key))
}

/// Parse a Fortran-style real (accepts `D` exponents).
pub fn parse_f64(s: &str) -> Option<f64> {
    let t = s.trim().trim_end_matches(',');
    t.parse::<f64>()
        .ok()
        .or_else(|| t.replace(['D', 'd'], "E").parse::<f64>().ok())
        .filter(|v| v.is_finite())
}

impl DeckFile {
    /// Read a file; `display` is its provenance path.
    pub fn read(path: &Path, display: String) -> Result<DeckFile, AeroError> {
        let text = std::fs::read_to_string(path).map_err(|source| AeroError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(DeckFile {
            path: path.to_path_buf(),
            display,
            lines: text.lines().map(str::to_string).collect(),
        })
    }

    /// Error for a missing keyword.
    pub fn missing(&self, field: &str) -> AeroError {
        AeroError::MissingField {
            file: self.path.clone(),
            field: field.to_string(),
        }
    }

    /// Error for a bad value (the file only: see [`DeckFile::bad_at`] for one with its line).
    pub fn bad(&self, field: &str, value: &str, reason: &str) -> AeroError {
        AeroError::BadValue {
            file: self.path.clone(),
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// `path:line` (1-based) of line index `i`, as compilers print it.
    pub fn at(&self, i: usize) -> PathBuf {
        PathBuf::from(format!("{}:{}", self.path.display(), i + 1))
    }

    /// `display:line` (1-based) of line index `i`: where a warning points, in provenance.
    pub fn at_display(&self, i: usize) -> String {
        format!("{}:{}", self.display, i + 1)
    }

    /// Error for a bad value on line index `i`.
    pub fn bad_at(&self, i: usize, field: &str, value: &str, reason: &str) -> AeroError {
        AeroError::BadValue {
            file: self.at(i),
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// Error for a switch value this importer does not support, on line index `i`.
    pub fn unsupported_at(&self, i: usize, field: &str, value: &str, reason: &str) -> AeroError {
        AeroError::Unsupported {
            file: self.at(i),
            field: field.to_string(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// The first of `keys` the file has (the same input under the names of different
    /// OpenFAST generations, e.g. `BldFile(1)` (v4/v5) and `BldFile1` (v3)): its name,
    /// line index and raw value. The error names the newest spelling (the first).
    pub fn find_any<'k>(&self, keys: &[&'k str]) -> Result<(&'k str, usize, String), AeroError> {
        keys.iter()
            .find_map(|k| self.find(k).ok().map(|(i, v)| (*k, i, v)))
            .ok_or_else(|| self.missing(&keys.join("` or `")))
    }

    /// Real value of the first of `keys` the file has (see [`DeckFile::find_any`]).
    pub fn f64_any(&self, keys: &[&str]) -> Result<f64, AeroError> {
        let (k, _, _) = self.find_any(keys)?;
        self.f64(k)
    }

    /// Flag value (`True`/`False`, as Fortran reads it) of `key`; `None` when absent.
    pub fn flag(&self, key: &str) -> Result<Option<bool>, AeroError> {
        let Ok((i, v)) = self.find(key) else {
            return Ok(None);
        };
        match v.to_ascii_lowercase().trim_matches('.') {
            "true" | "t" => Ok(Some(true)),
            "false" | "f" => Ok(Some(false)),
            _ => Err(self.bad_at(i, key, &v, "not a flag (True or False)")),
        }
    }

    /// Line index and raw value of keyword `key` (first occurrence).
    pub fn find(&self, key: &str) -> Result<(usize, String), AeroError> {
        self.lines
            .iter()
            .enumerate()
            .find_map(|(i, l)| match keyword_of(l) {
                Some((v, k)) if k == key => Some((i, v.to_string())),
                _ => None,
            })
            .ok_or_else(|| self.missing(key))
    }

    /// Raw value text of `key`.
    pub fn string(&self, key: &str) -> Result<String, AeroError> {
        Ok(self.find(key)?.1)
    }

    /// Real value of `key`.
    pub fn f64(&self, key: &str) -> Result<f64, AeroError> {
        let (i, v) = self.find(key)?;
        parse_f64(&v).ok_or_else(|| self.bad_at(i, key, &v, "not a number"))
    }

    /// Real value of `key`, or `default` when it reads `default` (any case).
    pub fn f64_or_default(&self, key: &str, default: f64) -> Result<f64, AeroError> {
        let (i, v) = self.find(key)?;
        if v.eq_ignore_ascii_case("default") {
            return Ok(default);
        }
        parse_f64(&v).ok_or_else(|| self.bad_at(i, key, &v, "not a number or \"default\""))
    }

    /// Non-negative integer value of `key`.
    pub fn usize(&self, key: &str) -> Result<usize, AeroError> {
        let (i, v) = self.find(key)?;
        v.parse::<usize>()
            .map_err(|_| self.bad_at(i, key, &v, "not a non-negative integer"))
    }

    /// Integer value of `key`.
    pub fn i64(&self, key: &str) -> Result<i64, AeroError> {
        let (i, v) = self.find(key)?;
        v.parse::<i64>()
            .map_err(|_| self.bad_at(i, key, &v, "not an integer"))
    }

    /// Numeric table of `rows` rows starting after line `after`, skipping `skip` header
    /// lines and any blank or `!` comment lines. Returns rows of numbers (at least
    /// `min_cols` each); `field` names the table in errors.
    pub fn table(
        &self,
        after: usize,
        skip: usize,
        rows: usize,
        min_cols: usize,
        field: &str,
    ) -> Result<Vec<Vec<f64>>, AeroError> {
        let mut out = Vec::with_capacity(rows);
        let mut i = after + 1 + skip;
        while out.len() < rows {
            let line = self.lines.get(i).ok_or_else(|| {
                self.bad_at(
                    self.lines.len().saturating_sub(1),
                    field,
                    &format!("{} rows", out.len()),
                    &format!("file ends before the {rows} rows the table declares"),
                )
            })?;
            i += 1;
            let t = line.trim();
            if t.is_empty() || t.starts_with('!') {
                continue;
            }
            let nums: Option<Vec<f64>> = t.split_whitespace().map(parse_f64).collect();
            match nums {
                Some(v) if v.len() >= min_cols => out.push(v),
                _ => {
                    return Err(self.bad_at(
                        i - 1,
                        &format!("{field} row {}", out.len() + 1),
                        t,
                        &format!("expected at least {min_cols} numbers"),
                    ))
                }
            }
        }
        Ok(out)
    }

    /// Index of the first line containing `text`.
    pub fn line_containing(&self, text: &str) -> Result<usize, AeroError> {
        self.lines
            .iter()
            .position(|l| l.contains(text))
            .ok_or_else(|| self.missing(text))
    }

    /// Line index and values of a DISCON-style line `v1 v2 ... ! key`.
    pub fn discon_find(&self, key: &str) -> Result<(usize, Vec<String>), AeroError> {
        for (i, l) in self.lines.iter().enumerate() {
            if let Some((vals, comment)) = l.split_once('!') {
                if comment.split_whitespace().next() == Some(key) {
                    return Ok((i, vals.split_whitespace().map(str::to_string).collect()));
                }
            }
        }
        Err(self.missing(key))
    }

    /// Values of a DISCON-style line `v1 v2 ... ! key`.
    pub fn discon_values(&self, key: &str) -> Result<Vec<String>, AeroError> {
        Ok(self.discon_find(key)?.1)
    }

    /// Real vector of a DISCON-style line.
    pub fn discon_f64s(&self, key: &str) -> Result<Vec<f64>, AeroError> {
        let (i, vals) = self.discon_find(key)?;
        if vals.is_empty() {
            return Err(self.bad_at(i, key, "", "no value"));
        }
        vals.iter()
            .map(|v| parse_f64(v).ok_or_else(|| self.bad_at(i, key, v, "not a number")))
            .collect()
    }

    /// Single real of a DISCON-style line.
    pub fn discon_f64(&self, key: &str) -> Result<f64, AeroError> {
        let v = self.discon_f64s(key)?;
        Ok(v[0])
    }
}

/// Lexically join a provenance directory and a relative file name (`a/b` + `../c` = `a/c`).
pub fn join_display(dir: &str, name: &str) -> String {
    let mut parts: Vec<&str> = Vec::new();
    for p in dir.split('/').chain(name.split('/')) {
        match p {
            "" | "." => {}
            ".." => {
                if matches!(parts.last(), Some(&l) if l != "..") {
                    parts.pop();
                } else {
                    parts.push("..");
                }
            }
            _ => parts.push(p),
        }
    }
    parts.join("/")
}

/// Directory part of a provenance path (`""` for a bare name).
pub fn display_dir(display: &str) -> String {
    match display.rsplit_once('/') {
        Some((d, _)) => d.to_string(),
        None => String::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn deck(text: &str) -> DeckFile {
        DeckFile {
            path: PathBuf::from("mem.dat"),
            display: "mem.dat".into(),
            lines: text.lines().map(str::to_string).collect(),
        }
    }

    #[test]
    fn reads_values_quoted_and_plain() {
        let d = deck(
            "header\n   63   TipRad   - tip (m)\n\"../c/x.dat\"  EDFile - ed\n@\"co.txt\" NumCoords ! n\n\"DEFAULT\" DT - s\n 1.0D-2 Eps - e",
        );
        assert_eq!(d.f64("TipRad").expect("TipRad"), 63.0);
        assert_eq!(d.string("EDFile").expect("EDFile"), "../c/x.dat");
        assert_eq!(d.string("NumCoords").expect("NumCoords"), "co.txt");
        assert_eq!(d.f64_or_default("DT", 0.5).expect("DT"), 0.5);
        assert!((d.f64("Eps").expect("Eps") - 0.01).abs() < 1e-15);
        let e = d.f64("HubRad").unwrap_err().to_string();
        assert!(e.contains("mem.dat") && e.contains("HubRad"), "{e}");
        let e = d.f64("EDFile").unwrap_err().to_string();
        assert!(e.contains("EDFile") && e.contains("not a number"), "{e}");
    }

    #[test]
    fn tables_and_discon() {
        let d = deck("3 NumAlf ! n\n! a b\n1 2 3\n\n4 5 6\n! c\n7 8 9\n1.5 2.5 ! PC_GS_angles - x");
        let (i, _) = d.find("NumAlf").expect("NumAlf");
        let t = d.table(i, 0, 3, 3, "polar").expect("table");
        assert_eq!(t[2], vec![7.0, 8.0, 9.0]);
        let e = d.table(i, 0, 5, 3, "polar").unwrap_err().to_string();
        assert!(e.contains("polar"), "{e}");
        assert_eq!(d.discon_f64s("PC_GS_angles").expect("gs"), vec![1.5, 2.5]);
    }

    #[test]
    fn display_paths_join_lexically() {
        assert_eq!(join_display("", "../common/a.dat"), "../common/a.dat");
        assert_eq!(
            join_display("../common", "Airfoils/x.dat"),
            "../common/Airfoils/x.dat"
        );
        assert_eq!(join_display("../common", "../U08/p.ipt"), "../U08/p.ipt");
        assert_eq!(display_dir("../common/a.dat"), "../common");
        assert_eq!(display_dir("a.dat"), "");
    }
}
