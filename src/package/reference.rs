//! The FMUs' reference page, `docs/fmu.md`: its variable, enumeration and log-category
//! tables are generated here from `modelDescription/variables.json` (the estimator FMU)
//! and `modelDescription/plant.json` (the plant FMU), so they cannot drift from what the
//! FMUs declare.
//!
//! The page is hand-written prose with generated blocks between the markers
//! `<!-- generated: NAME -->` and `<!-- end generated: NAME -->`; [`update`] rewrites the
//! blocks and keeps everything else. `tests/docs.rs` fails when the page differs from
//! [`update`]'s result and rewrites it with `TOWERWSE_BLESS=1`.
//!
//! The ranges are the sentences the FMUs' setters answer with (the tables build.rs
//! generates, [`crate::fmu::variables::VARIABLES`]); the starts that come from the
//! calibration are given for each shipped default calibration ([`crate::defaults`]).

use crate::defaults;
use crate::fmu::plant::variables as plant_vars;
use crate::fmu::variables as est_vars;
use serde_json::Value;

/// The estimator FMU's variable source, as compiled in.
pub const ESTIMATOR_JSON: &str = include_str!("../../modelDescription/variables.json");

/// The plant FMU's variable source, as compiled in.
pub const PLANT_JSON: &str = include_str!("../../modelDescription/plant.json");

/// The names of the generated blocks, in the order the page holds them.
pub const BLOCKS: [&str; 5] = [
    "estimator-variables",
    "estimator-enumerations",
    "estimator-log-categories",
    "plant-variables",
    "plant-log-categories",
];

/// Why the page cannot be updated.
#[derive(Debug, thiserror::Error)]
pub enum ReferenceError {
    /// A block's start or end marker is missing, or the end comes before the start.
    #[error("docs/fmu.md: the block `{block}` needs the lines `<!-- generated: {block} -->` and `<!-- end generated: {block} -->`, in that order")]
    MissingBlock {
        /// The block's name.
        block: &'static str,
    },
    /// A variable source is not the JSON build.rs reads.
    #[error("{file}: {why}")]
    Source {
        /// The file (`modelDescription/…`).
        file: &'static str,
        /// What is wrong.
        why: String,
    },
}

/// The page `doc` with every generated block rewritten from the variable sources.
pub fn update(doc: &str) -> Result<String, ReferenceError> {
    let mut out = doc.to_string();
    for block in BLOCKS {
        let begin = format!("<!-- generated: {block} -->\n");
        let end = format!("<!-- end generated: {block} -->");
        let b = out
            .find(&begin)
            .ok_or(ReferenceError::MissingBlock { block })?
            + begin.len();
        let e = out[b..]
            .find(&end)
            .ok_or(ReferenceError::MissingBlock { block })?
            + b;
        let text = generate(block)?;
        out.replace_range(b..e, &text);
    }
    Ok(out)
}

/// The text of one generated block (each line ends with a newline).
pub fn generate(block: &str) -> Result<String, ReferenceError> {
    let est = parse("modelDescription/variables.json", ESTIMATOR_JSON)?;
    let plant = parse("modelDescription/plant.json", PLANT_JSON)?;
    match block {
        "estimator-variables" => estimator_variables(&est),
        "estimator-enumerations" => Ok(enumerations(&est)),
        "estimator-log-categories" => Ok(log_categories(&est)),
        "plant-variables" => plant_variables(&plant),
        "plant-log-categories" => Ok(log_categories(&plant)),
        _ => Err(ReferenceError::Source {
            file: "docs/fmu.md",
            why: format!("unknown generated block `{block}`"),
        }),
    }
}

fn parse(file: &'static str, text: &str) -> Result<Value, ReferenceError> {
    let v: Value = serde_json::from_str(text).map_err(|e| ReferenceError::Source {
        file,
        why: e.to_string(),
    })?;
    if !v["variables"].is_array() {
        return Err(ReferenceError::Source {
            file,
            why: "no `variables` array".into(),
        });
    }
    Ok(v)
}

/// A JSON string field, or "".
fn s<'a>(v: &'a Value, key: &str) -> &'a str {
    v[key].as_str().unwrap_or("")
}

/// A table cell: pipes escaped, no line breaks.
fn cell(text: &str) -> String {
    text.replace('|', "\\|").replace('\n', " ")
}

/// The unit column: `unit` (display `displayUnit`), or "–".
fn unit(v: &Value) -> String {
    match (s(v, "unit"), s(v, "displayUnit")) {
        ("", _) => "–".into(),
        (u, "") => u.into(),
        (u, d) => format!("{u} (display {d})"),
    }
}

/// The type column; `fmi3` adds the FMI 3.0 type where its name differs.
fn kind(v: &Value, fmi3: bool) -> String {
    match (s(v, "type"), fmi3) {
        ("Enumeration", _) => format!("Enumeration `{}`", s(v, "declaredType")),
        ("Real", true) => "Real (FMI 3.0: Float64)".into(),
        ("Integer", true) => "Integer (FMI 3.0: Int64)".into(),
        (t, _) => t.into(),
    }
}

/// The range column from the setter's sentence ("must be in [0, 1]" -> "[0, 1]").
fn range(sentence: &str) -> String {
    let r = sentence.strip_prefix("expected ").unwrap_or(sentence);
    let r = r.strip_prefix("must be ").unwrap_or(r);
    let r = r.strip_prefix("in ").unwrap_or(r);
    if r.is_empty() {
        "–".into()
    } else {
        cell(r)
    }
}

/// A calibration value by dotted path, as the table shows it.
fn calibration_value(cal: &Value, path: &str) -> String {
    let mut v = cal;
    for part in path.split('.') {
        v = &v[part];
    }
    match v {
        Value::Null => "absent".into(),
        Value::String(t) => format!("`{t}`"),
        Value::Number(n) => n.as_f64().map_or_else(|| n.to_string(), short),
        other => other.to_string(),
    }
}

/// A number to four significant digits: `0.2143`, `35`, `2.436e8`.
fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if x.abs() >= 1e4 || x.abs() < 1e-3 {
        return format!("{x:.3e}");
    }
    let decimals = (3 - x.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{x:.decimals$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// The default of Real parameter `name` that the calibration of `turbine` computes (a
/// `calibration` entry `method()`), read through the FMU's own getter.
fn computed_start(turbine: &str, name: &str) -> Result<String, ReferenceError> {
    use est_vars::{Accessors, Table, View};
    let cal = defaults::calibration(turbine).map_err(|e| ReferenceError::Source {
        file: "calibrations/",
        why: e.to_string(),
    })?;
    let (inputs, estimates, overrides) = Default::default();
    let view = View {
        inputs: &inputs,
        estimates: &estimates,
        overrides: &overrides,
        calibration: &cal,
    };
    let x = est_vars::by_name(name)
        .and_then(|v| Table::get_real(&view, v.vr))
        .ok_or(ReferenceError::Source {
            file: "modelDescription/variables.json",
            why: format!("`{name}`: a computed calibration default needs a Real getter"),
        })?;
    Ok(short(x))
}

/// The start column of an estimator variable.
fn estimator_start(v: &Value) -> Result<String, ReferenceError> {
    let field = s(v, "calibration");
    if s(v, "start") == "from-calibration" || (!field.is_empty() && s(v, "start").is_empty()) {
        let mut parts = Vec::new();
        for t in defaults::TURBINES {
            let json = defaults::json(t).map_err(|e| ReferenceError::Source {
                file: "calibrations/",
                why: e.to_string(),
            })?;
            let cal: Value = serde_json::from_str(json).map_err(|e| ReferenceError::Source {
                file: "calibrations/",
                why: format!("{t}: {e}"),
            })?;
            let value = if field.ends_with("()") {
                computed_start(t, s(v, "name"))?
            } else {
                calibration_value(&cal, field)
            };
            parts.push(format!("{t}: {value}"));
        }
        Ok(format!("calibration `{field}` ({})", parts.join("; ")))
    } else if s(v, "start").is_empty() {
        Ok("–".into())
    } else {
        Ok(format!("`{}`", s(v, "start")))
    }
}

const HEADER: &str = "| variable | vr | causality | type | unit | range | start / default | meaning |\n|---|---:|---|---|---|---|---|---|\n";

fn estimator_variables(spec: &Value) -> Result<String, ReferenceError> {
    let mut out = String::from(HEADER);
    for v in spec["variables"].as_array().into_iter().flatten() {
        let name = s(v, "name");
        let generated = est_vars::by_name(name).ok_or_else(|| ReferenceError::Source {
            file: "modelDescription/variables.json",
            why: format!("`{name}` is not in the compiled table (rebuild)"),
        })?;
        out += &format!(
            "| `{name}` | {} | {} | {} | {} | {} | {} | {} |\n",
            v["vr"],
            s(v, "causality"),
            kind(v, true),
            unit(v),
            range(generated.range),
            cell(&estimator_start(v)?),
            cell(s(v, "description")),
        );
    }
    Ok(out)
}

fn plant_variables(spec: &Value) -> Result<String, ReferenceError> {
    let mut out = String::from(HEADER);
    for v in spec["variables"].as_array().into_iter().flatten() {
        let name = s(v, "name");
        let generated = plant_vars::VARIABLES
            .iter()
            .find(|g| g.name == name)
            .ok_or_else(|| ReferenceError::Source {
                file: "modelDescription/plant.json",
                why: format!("`{name}` is not in the compiled table (rebuild)"),
            })?;
        let start = match s(v, "start") {
            "" => "–".to_string(),
            x => format!("`{x}`"),
        };
        out += &format!(
            "| `{name}` | {} | {} | {} | {} | {} | {start} | {} |\n",
            v["vr"],
            s(v, "causality"),
            kind(v, false),
            unit(v),
            range(generated.range),
            cell(s(v, "description")),
        );
    }
    Ok(out)
}

fn enumerations(spec: &Value) -> String {
    let mut out = String::new();
    let Some(enums) = spec["enumerations"].as_object() else {
        return "(none)\n".into();
    };
    for (name, e) in enums {
        let users: Vec<String> = spec["variables"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|v| s(v, "declaredType") == name)
            .map(|v| format!("`{}`", s(v, "name")))
            .collect();
        out += &format!("`{name}` (used by {}):\n\n", users.join(", "));
        out += "| value | item | meaning |\n|---:|---|---|\n";
        for it in e["items"].as_array().into_iter().flatten() {
            out += &format!(
                "| {} | `{}` | {} |\n",
                it["value"],
                s(it, "name"),
                cell(s(it, "description"))
            );
        }
    }
    out
}

fn log_categories(spec: &Value) -> String {
    let mut out = String::from("| category | what it carries |\n|---|---|\n");
    for c in spec["logCategories"].as_array().into_iter().flatten() {
        out += &format!("| `{}` | {} |\n", s(c, "name"), cell(s(c, "description")));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_variable_of_both_sources_has_a_row_and_its_range() {
        let est = generate("estimator-variables").unwrap();
        for v in est_vars::VARIABLES {
            let row = est
                .lines()
                .find(|l| l.starts_with(&format!("| `{}` |", v.name)))
                .unwrap_or_else(|| panic!("no row for {}", v.name));
            assert!(row.contains(&format!("| {} |", v.vr)), "{row}");
        }
        let row = est
            .lines()
            .find(|l| l.starts_with("| `forgetting_factor` |"))
            .unwrap();
        // The range is the setter's own sentence (build.rs), without "must be".
        let ff = est_vars::by_name("forgetting_factor").unwrap();
        assert!(!ff.range.is_empty());
        assert!(row.contains(&format!("| {} |", range(ff.range))), "{row}");
        assert!(row.contains("at most 1"), "{row}");
        assert!(row.contains("windpact-1.5mw: "), "{row}");
        let plant = generate("plant-variables").unwrap();
        assert_eq!(
            plant.lines().count(),
            plant_vars::VARIABLES.len() + 2,
            "{plant}"
        );
        assert!(
            plant.contains("| `step_size` | 107 | parameter |"),
            "{plant}"
        );
    }

    #[test]
    fn numbers_are_shown_to_four_significant_digits() {
        assert_eq!(short(0.21428573195876288), "0.2143");
        assert_eq!(short(35.0), "35");
        assert_eq!(short(0.0125), "0.0125");
        assert_eq!(short(0.97), "0.97");
        assert_eq!(short(243552428.20055345), "2.436e8");
        assert_eq!(short(0.0), "0");
    }

    #[test]
    fn update_keeps_the_prose_and_refuses_a_missing_marker() {
        let mut doc = String::from("intro\n");
        for b in BLOCKS {
            doc += &format!(
                "<!-- generated: {b} -->\nstale\n<!-- end generated: {b} -->\nprose {b}\n"
            );
        }
        let new = update(&doc).unwrap();
        assert!(!new.contains("stale"));
        assert!(new.starts_with("intro\n"));
        for b in BLOCKS {
            assert!(new.contains(&format!("prose {b}\n")));
        }
        assert_eq!(update(&new).unwrap(), new, "update is idempotent");
        let broken = doc.replace("<!-- end generated: plant-variables -->", "");
        let e = update(&broken).unwrap_err().to_string();
        assert!(e.contains("plant-variables"), "{e}");
    }
}
