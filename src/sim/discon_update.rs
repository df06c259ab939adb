//! Bringing a ROSCO `DISCON.IN` written for an older ROSCO 2.x up to the installed one.
//!
//! The installed library itself says what it requires: at initialisation ROSCO prints
//! `ROSCO Warning: Did not find X in input file.  Using default value of V` for an entry
//! it has a default for, and fails with `Missing or default values are not allowed for X`
//! for one it requires. [`parse_probe`] reads that output; [`fill`] supplies each required
//! entry by a [`Rule`] and writes it into the file. The rules follow ROSCO's own
//! `rosco.toolbox.tune.update_discon_version` (2.10.6) and the defaults of its
//! `toolbox_schema.yaml`; an entry without a rule is an error naming it, never a guess.
//!
//! ROSCO refuses a second initialisation in one process ("This ROSCO dynamic library has
//! already been loaded"), so each probe runs in its own process (`towerwse discon-update`).

use std::fmt;

/// What one initialisation of the library said.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Probe {
    /// The version the library announces (`Running ROSCO-2.10.6`).
    pub version: Option<String>,
    /// The entry it refused to run without.
    pub required: Option<String>,
    /// The entries it took its defaults for, with the default it printed.
    pub defaulted: Vec<(String, String)>,
    /// Its failure message, when it failed for another reason.
    pub failure: Option<String>,
}

/// Read the library's output of one initialisation (standard output and the message).
pub fn parse_probe(output: &str) -> Probe {
    let mut p = Probe::default();
    for line in output.lines() {
        let l = line.trim();
        if let Some(v) = l.strip_prefix("Running ROSCO-") {
            p.version = Some(v.split_whitespace().next().unwrap_or(v).to_string());
        } else if let Some(rest) = l.split("not allowed for ").nth(1) {
            let key: String = rest
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            p.required.get_or_insert(key);
        } else if let Some(rest) = l.strip_prefix("ROSCO Warning: Did not find ") {
            let rest = rest.strip_prefix("correct size ").unwrap_or(rest);
            let key = rest.split_whitespace().next().unwrap_or("").to_string();
            let value = rest
                .split("default value of")
                .nth(1)
                .map(|v| v.trim().to_string())
                .unwrap_or_default();
            p.defaulted.push((key, value));
        } else if l.contains("ROSCO:") && l.contains("ERROR") && p.failure.is_none() {
            p.failure = Some(l.to_string());
        }
    }
    p
}

/// Where a filled value comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum Source {
    /// Derived from other entries of the file, as ROSCO's `update_discon_version` does.
    Derived(String),
    /// ROSCO's documented default (`toolbox_schema.yaml`).
    Default(String),
}

impl fmt::Display for Source {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Source::Derived(s) => write!(f, "derived: {s}"),
            Source::Default(s) => write!(f, "ROSCO default: {s}"),
        }
    }
}

/// One entry written into the file.
#[derive(Debug, Clone, PartialEq)]
pub struct Filled {
    /// The entry.
    pub key: String,
    /// Its value as written.
    pub value: String,
    /// Where the value comes from.
    pub source: Source,
}

/// A required entry the rules cannot supply, or a file without what a rule needs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: ROSCO {version} requires `{key}`: {reason}")]
pub struct UpdateError {
    /// The input file.
    pub file: String,
    /// The installed ROSCO version.
    pub version: String,
    /// The entry.
    pub key: String,
    /// Why it cannot be filled.
    pub reason: String,
}

/// The first value of DISCON entry `key` in `text` (`v1 v2 ... ! key - text`).
pub fn value_of(text: &str, key: &str) -> Option<String> {
    text.lines().find_map(|l| {
        let (vals, comment) = l.split_once('!')?;
        (comment.split_whitespace().next() == Some(key))
            .then(|| vals.split_whitespace().next().map(str::to_string))
            .flatten()
    })
}

/// ROSCO 2.10.6 `toolbox_schema.yaml`: `f_vs_refspd_cornerfreq` default [rad/s].
const F_VSREFSPD_CORNERFREQ_DEFAULT: &str = "0.20944";

/// The value of required entry `key` for the file `text`.
fn rule(text: &str, key: &str) -> Result<(String, Source), String> {
    match key {
        // ROSCO 2.10 filters the generator-speed reference of the TSR tracking instead of
        // the wind estimate; update_discon_version: F_VSRefSpdCornerFreq = F_WECornerFreq.
        "F_VSRefSpdCornerFreq" => Ok(match value_of(text, "F_WECornerFreq") {
            Some(v) => (
                v.clone(),
                Source::Derived(format!(
                    "F_WECornerFreq = {v} rad/s (ROSCO 2.10 update_discon_version: the speed \
                     reference is filtered where the wind estimate was)"
                )),
            ),
            None => (
                F_VSREFSPD_CORNERFREQ_DEFAULT.into(),
                Source::Default(
                    "f_vs_refspd_cornerfreq = 0.20944 rad/s (toolbox_schema.yaml, 2.10.6)".into(),
                ),
            ),
        }),
        // Split out of VS_ControlMode in ROSCO 2.9 (modes 1 and 3 were constant power).
        "VS_ConstPower" => {
            let m = value_of(text, "VS_ControlMode").ok_or("the file has no VS_ControlMode")?;
            let c = if m == "1" || m == "3" { "1" } else { "0" };
            Ok((
                c.into(),
                Source::Derived(format!(
                    "VS_ControlMode = {m} (before ROSCO 2.9, modes 1 and 3 held constant power)"
                )),
            ))
        }
        // ROSCO 2.9's notch list; update_discon_version: one notch when F_NotchType > 0.
        "F_NumNotchFilts" => {
            let t = value_of(text, "F_NotchType").ok_or("the file has no F_NotchType")?;
            let n = if t == "0" { "0" } else { "1" };
            Ok((
                n.into(),
                Source::Derived(format!("F_NotchType = {t} (update_discon_version)")),
            ))
        }
        _ => Err(
            "towerwse has no rule for this entry: add it by hand from ROSCO's \
                  documentation of its DISCON.IN for this version"
                .into(),
        ),
    }
}

/// Write `key` = `value` into `text`, at the end (ROSCO finds its entries by name), with a
/// comment saying where the value comes from.
fn insert(text: &str, key: &str, value: &str, source: &Source) -> String {
    let mut out = text.trim_end_matches('\n').to_string();
    out.push_str(&format!(
        "\n{value:<19} ! {key:<20} - added by towerwse discon-update ({source})\n"
    ));
    out
}

/// Fill the entry `probe` says is required into `text` (from `file`, for errors).
pub fn fill(
    text: &str,
    probe: &Probe,
    file: &str,
) -> Result<Option<(String, Filled)>, UpdateError> {
    let Some(key) = &probe.required else {
        return Ok(None);
    };
    let version = probe
        .version
        .clone()
        .unwrap_or_else(|| "(unknown version)".into());
    if value_of(text, key).is_some() {
        return Err(UpdateError {
            file: file.into(),
            version,
            key: key.clone(),
            reason: "the file has it, and ROSCO refuses its value (check the control modes)".into(),
        });
    }
    let (value, source) = rule(text, key).map_err(|reason| UpdateError {
        file: file.into(),
        version,
        key: key.clone(),
        reason,
    })?;
    let new = insert(text, key, &value, &source);
    Ok(Some((
        new,
        Filled {
            key: key.clone(),
            value,
            source,
        },
    )))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ROSCO 2.10.6's own output on the IEA-3.4 DISCON.IN (ROSCO 2.7), trimmed.
    const OUTPUT: &str = "\
------------------------------------------------------------------------------
Running ROSCO-2.10.6
 ROSCO Warning: Did not find VS_ConstPower in input file.  Using default value of            0
 ROSCO Warning: Did not find correct size F_NotchBetaDen in input file.  Using default value of [   0.0000000000000000      ]
 ROSCO:SetParameters:ParseInput_Dbl_Opt:Missing or default values are not allowed for F_VSRefSpdCornerFreq. Please check control modes.
";

    #[test]
    fn reads_roscos_output() {
        let p = parse_probe(OUTPUT);
        assert_eq!(p.version.as_deref(), Some("2.10.6"));
        assert_eq!(p.required.as_deref(), Some("F_VSRefSpdCornerFreq"));
        assert_eq!(p.defaulted[0], ("VS_ConstPower".into(), "0".into()));
        assert_eq!(p.defaulted[1].0, "F_NotchBetaDen");
        assert!(p.failure.is_none());
    }

    #[test]
    fn fills_the_required_entry_from_the_file() {
        let text = "2 ! VS_ControlMode - x\n0.31416 ! F_WECornerFreq - y\n";
        let p = parse_probe(OUTPUT);
        let (new, f) = fill(text, &p, "in.IN").unwrap().unwrap();
        assert_eq!(f.value, "0.31416");
        assert!(matches!(f.source, Source::Derived(_)));
        assert_eq!(
            value_of(&new, "F_VSRefSpdCornerFreq").as_deref(),
            Some("0.31416")
        );
        // Everything else as it was.
        assert!(new.starts_with(text));
        // Without F_WECornerFreq: ROSCO's documented default.
        let (_, f) = fill("2 ! VS_ControlMode\n", &p, "in.IN").unwrap().unwrap();
        assert_eq!(
            (f.value.as_str(), matches!(f.source, Source::Default(_))),
            ("0.20944", true)
        );
        // An entry without a rule: an error naming file, version and entry.
        let q = Probe {
            required: Some("Xyz_Mode".into()),
            ..p.clone()
        };
        let e = fill(text, &q, "in.IN").unwrap_err().to_string();
        assert!(
            e.contains("in.IN") && e.contains("2.10.6") && e.contains("Xyz_Mode"),
            "{e}"
        );
        // Nothing required: nothing to do.
        assert!(fill(text, &Probe::default(), "in.IN").unwrap().is_none());
    }

    #[test]
    fn constant_power_from_the_old_control_mode() {
        for (mode, c) in [("0", "0"), ("1", "1"), ("2", "0"), ("3", "1")] {
            let text = format!("{mode} ! VS_ControlMode - x\n");
            assert_eq!(rule(&text, "VS_ConstPower").unwrap().0, c, "mode {mode}");
        }
    }
}
