//! ROSCO's `Cp_Ct_Cq` rotor-performance text format, and a long-format CSV of a table.
//!
//! ROSCO layout (as its toolbox writes it and its controller reads it, line by line):
//!
//! ```text
//! # ----- Rotor performance tables for the <name> wind turbine -----
//! # ------------ Written on ... ------------
//! <blank>
//! # Pitch angle vector, <n> entries - x axis (matrix columns) (deg)
//! <n pitch angles, deg>
//! # TSR vector, <m> entries - y axis (matrix rows) (-)
//! <m tip-speed ratios>
//! # Wind speed vector - z axis (m/s)
//! <wind speed>
//! <blank>
//! # Power coefficient
//! <blank>
//! <m rows of n values>
//! <blank>
//! <blank>
//! #  Thrust coefficient
//! ... likewise, then "# Torque coefficient"
//! ```
//!
//! Pitch is in degrees in the file and in radians in [`RotorTable`]; rows are TSR in the
//! file, and the table stores `[i_pitch][i_tsr]`.

use std::fmt::Write as _;
use std::path::Path;

use super::error::AeroError;
use super::rotor_table::RotorTable;

/// A ROSCO performance file's contents.
#[derive(Debug, Clone, PartialEq)]
pub struct RoscoTable {
    /// The coefficient surfaces.
    pub table: RotorTable,
    /// The wind speed recorded in the file, if any [m/s].
    pub wind_speed_m_s: Option<f64>,
}

fn bad(origin: &str, reason: String) -> AeroError {
    AeroError::BadTable {
        file: origin.to_string(),
        reason,
    }
}

fn numbers(origin: &str, line: &str, what: &str, lineno: usize) -> Result<Vec<f64>, AeroError> {
    line.split_whitespace()
        .map(|t| {
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| {
                    bad(
                        origin,
                        format!("{what}, line {lineno}: `{t}` is not a number"),
                    )
                })
        })
        .collect()
}

/// Parse ROSCO `Cp_Ct_Cq` text; `origin` names the file in errors.
pub fn parse_rosco(text: &str, origin: &str) -> Result<RoscoTable, AeroError> {
    let lines: Vec<&str> = text.lines().collect();
    let find = |key: &str| -> Result<usize, AeroError> {
        lines
            .iter()
            .position(|l| l.trim_start().starts_with('#') && l.contains(key))
            .ok_or_else(|| bad(origin, format!("no `# ... {key}` header")))
    };
    // Data lines after header line `h`: skip blanks, stop at the next comment.
    let data_after =
        |h: usize, count: usize, what: &str| -> Result<Vec<(usize, &str)>, AeroError> {
            let rows: Vec<(usize, &str)> = lines[h + 1..]
                .iter()
                .enumerate()
                .map(|(k, l)| (h + 2 + k, *l))
                .take_while(|(_, l)| !l.trim_start().starts_with('#'))
                .filter(|(_, l)| !l.trim().is_empty())
                .collect();
            if rows.len() != count {
                return Err(bad(
                    origin,
                    format!("{what}: {} data lines, expected {count}", rows.len()),
                ));
            }
            Ok(rows)
        };
    let hp = find("Pitch angle vector")?;
    let (ln, l) = data_after(hp, 1, "pitch vector")?[0];
    let pitch_deg = numbers(origin, l, "pitch vector", ln)?;
    let ht = find("TSR vector")?;
    let (ln, l) = data_after(ht, 1, "TSR vector")?[0];
    let tsr = numbers(origin, l, "TSR vector", ln)?;
    let wind_speed_m_s = match find("Wind speed vector") {
        Ok(h) => {
            let (ln, l) = data_after(h, 1, "wind speed vector")?[0];
            numbers(origin, l, "wind speed vector", ln)?
                .first()
                .copied()
        }
        Err(_) => None,
    };
    let (np, nt) = (pitch_deg.len(), tsr.len());
    if np == 0 || nt == 0 {
        return Err(bad(origin, "empty pitch or TSR vector".into()));
    }
    if pitch_deg.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad(origin, "pitch vector must increase".into()));
    }
    if tsr.windows(2).any(|w| w[1] <= w[0]) {
        return Err(bad(origin, "TSR vector must increase".into()));
    }
    let block = |key: &str| -> Result<Vec<f64>, AeroError> {
        let h = find(key)?;
        let rows = data_after(h, nt, key)?;
        let mut out = vec![0.0; np * nt];
        for (i_tsr, (ln, l)) in rows.iter().enumerate() {
            let v = numbers(origin, l, key, *ln)?;
            if v.len() != np {
                return Err(bad(
                    origin,
                    format!(
                        "{key}, line {ln}: {} values, expected {np} (one per pitch)",
                        v.len()
                    ),
                ));
            }
            for (i_p, x) in v.into_iter().enumerate() {
                out[i_p * nt + i_tsr] = x;
            }
        }
        Ok(out)
    };
    let table = RotorTable {
        pitch_rad: pitch_deg.iter().map(|d| d.to_radians()).collect(),
        tsr,
        cp: block("Power coefficient")?,
        ct: block("Thrust coefficient")?,
        cq: block("Torque coefficient")?,
    };
    Ok(RoscoTable {
        table,
        wind_speed_m_s,
    })
}

/// Read a ROSCO `Cp_Ct_Cq` file.
pub fn read_rosco(path: &Path) -> Result<RoscoTable, AeroError> {
    let text = std::fs::read_to_string(path).map_err(|source| AeroError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    parse_rosco(&text, &path.display().to_string())
}

/// Shortest decimal form of `x` rounded to 10 decimals, with a decimal point (`-5.0`).
fn short(x: f64) -> String {
    let r = (x * 1e10).round() / 1e10;
    let s = format!("{r}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}

/// Check the table's dimensions before writing.
fn check(table: &RotorTable) -> Result<(), AeroError> {
    let n = table.tsr.len() * table.pitch_rad.len();
    if n == 0 || table.cp.len() != n || table.ct.len() != n || table.cq.len() != n {
        return Err(bad(
            "<memory>",
            format!(
                "tsr {} x pitch {} needs {n} values, have cp {}, ct {}, cq {}",
                table.tsr.len(),
                table.pitch_rad.len(),
                table.cp.len(),
                table.ct.len(),
                table.cq.len()
            ),
        ));
    }
    Ok(())
}

/// ROSCO `Cp_Ct_Cq` text for `table`; `wind_speed_m_s` fills the informative wind-speed line.
pub fn format_rosco(
    table: &RotorTable,
    turbine_name: &str,
    wind_speed_m_s: f64,
) -> Result<String, AeroError> {
    check(table)?;
    let (np, nt) = (table.pitch_rad.len(), table.tsr.len());
    let mut s = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(
        s,
        "# ----- Rotor performance tables for the {turbine_name} wind turbine ----- "
    );
    let _ = writeln!(
        s,
        "# ------------ Written by towerwse (BEM, aero::rotor) ------------ "
    );
    s.push('\n');
    let _ = writeln!(
        s,
        "# Pitch angle vector, {np} entries - x axis (matrix columns) (deg)"
    );
    for p in &table.pitch_rad {
        let _ = write!(s, "{}   ", short(p.to_degrees()));
    }
    let _ = writeln!(s, "\n# TSR vector, {nt} entries - y axis (matrix rows) (-)");
    for l in &table.tsr {
        let _ = write!(s, "{}    ", short(*l));
    }
    let _ = writeln!(s, "\n# Wind speed vector - z axis (m/s)");
    let _ = writeln!(s, "{}    ", short(wind_speed_m_s));
    for (title, v) in [
        ("# Power coefficient", &table.cp),
        ("#  Thrust coefficient", &table.ct),
        ("# Torque coefficient", &table.cq),
    ] {
        let _ = writeln!(s, "\n{title}\n");
        for i_t in 0..nt {
            for i_p in 0..np {
                let _ = write!(s, "{:.6}   ", v[i_p * nt + i_t]);
            }
            s.push('\n');
        }
        s.push('\n');
    }
    Ok(s)
}

/// Write a ROSCO `Cp_Ct_Cq` file.
pub fn write_rosco(
    table: &RotorTable,
    turbine_name: &str,
    wind_speed_m_s: f64,
    path: &Path,
) -> Result<(), AeroError> {
    let s = format_rosco(table, turbine_name, wind_speed_m_s)?;
    std::fs::write(path, s).map_err(|source| AeroError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Long-format CSV: header `tsr,pitch_deg,cp,ct,cq`, one row per (pitch, tsr), pitch-major.
pub fn format_csv(table: &RotorTable) -> Result<String, AeroError> {
    check(table)?;
    let mut s = String::from("tsr,pitch_deg,cp,ct,cq\n");
    for (i_p, p) in table.pitch_rad.iter().enumerate() {
        for (i_t, l) in table.tsr.iter().enumerate() {
            let k = table.index(i_p, i_t);
            let _ = writeln!(
                s,
                "{l},{},{},{},{}",
                short(p.to_degrees()),
                table.cp[k],
                table.ct[k],
                table.cq[k]
            );
        }
    }
    Ok(s)
}

/// Write the long-format CSV.
pub fn write_csv(table: &RotorTable, path: &Path) -> Result<(), AeroError> {
    let s = format_csv(table)?;
    std::fs::write(path, s).map_err(|source| AeroError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rosco_5mw() -> std::path::PathBuf {
        crate::aero::shared_path("reference/rosco/Cp_Ct_Cq.NREL5MW.txt")
    }

    #[test]
    fn reads_published_5mw_table() {
        let r = read_rosco(&rosco_5mw()).expect("read");
        let t = &r.table;
        assert_eq!(t.pitch_rad.len(), 36);
        assert_eq!(t.tsr.len(), 26);
        assert!((t.pitch_rad[0] + 5f64.to_radians()).abs() < 1e-15);
        assert_eq!(r.wind_speed_m_s, Some(11.4));
        // First value of each block, first row of the file (TSR 2, pitch -5 deg).
        assert_eq!(t.cp[t.index(0, 0)], 0.006673);
        assert_eq!(t.ct[t.index(0, 0)], 0.128717);
        assert_eq!(t.cq[t.index(0, 0)], 0.003340);
        // Peak Cp per the reference README: 0.4659 at TSR 7.5, pitch 0.
        let (k, &cp) =
            t.cp.iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .expect("max");
        let (ip, it) = (k / t.tsr.len(), k % t.tsr.len());
        assert!((cp - 0.4659).abs() < 5e-5, "{cp}");
        assert_eq!(t.tsr[it], 7.5);
        assert!(t.pitch_rad[ip].abs() < 1e-12);
    }

    #[test]
    fn read_write_read_roundtrip() {
        let a = read_rosco(&rosco_5mw()).expect("read");
        let text = format_rosco(&a.table, "NREL-5MW", 11.4).expect("format");
        let b = parse_rosco(&text, "roundtrip").expect("reparse");
        assert_eq!(a.table.tsr, b.table.tsr);
        assert_eq!(a.table.cp, b.table.cp);
        assert_eq!(a.table.ct, b.table.ct);
        assert_eq!(a.table.cq, b.table.cq);
        for (x, y) in a.table.pitch_rad.iter().zip(&b.table.pitch_rad) {
            assert!((x - y).abs() < 1e-14);
        }
        // Same line layout as the published file (ROSCO reads it by position).
        let orig = std::fs::read_to_string(rosco_5mw()).expect("orig");
        assert_eq!(orig.lines().count(), text.lines().count());
        for (i, (x, y)) in orig.lines().zip(text.lines()).enumerate().skip(2) {
            assert_eq!(x.trim().is_empty(), y.trim().is_empty(), "line {}", i + 1);
            assert_eq!(x.starts_with('#'), y.starts_with('#'), "line {}", i + 1);
        }
    }

    #[test]
    fn malformed_tables_are_refused_with_place() {
        let a = read_rosco(&rosco_5mw()).expect("read");
        let text = format_rosco(&a.table, "x", 11.4).expect("format");
        let broken = text.replacen("0.006673", "0.00x673", 1);
        let e = parse_rosco(&broken, "b.txt").unwrap_err().to_string();
        assert!(
            e.contains("b.txt") && e.contains("Power coefficient") && e.contains("0.00x673"),
            "{e}"
        );
        let mut lines: Vec<&str> = text.lines().collect();
        lines.remove(14);
        let e = parse_rosco(&lines.join("\n"), "c.txt")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("Power coefficient") && e.contains("expected 26"),
            "{e}"
        );
    }

    #[test]
    fn csv_long_format() {
        let t = RotorTable {
            tsr: vec![5.0, 6.0],
            pitch_rad: vec![0.0, 1f64.to_radians()],
            cp: vec![0.1, 0.2, 0.3, 0.4],
            ct: vec![0.5, 0.6, 0.7, 0.8],
            cq: vec![0.02, 0.0333, 0.06, 0.0666],
        };
        let s = format_csv(&t).expect("csv");
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], "tsr,pitch_deg,cp,ct,cq");
        assert_eq!(lines[3], "5,1.0,0.3,0.7,0.06");
        assert_eq!(lines.len(), 5);
    }
}
