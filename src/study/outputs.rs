//! What a load study reads from a campaign: per-run time series as OpenFAST text output
//! (`.out`, the channel names and units of [`crate::sim::run::to_record`], which pCrunch
//! and the OpenFAST toolbox read), and `metrics.csv` (RFC 4180: fields quoted where they
//! hold a comma, a quote or a line break, quotes doubled).

use std::path::{Path, PathBuf};

use super::campaign::{metric_values, RunResult, METRIC_COLUMNS};
use super::{Run, StudyError};
use crate::io::Channel;

/// One CSV field, quoted if it must be.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// `metrics.csv`: one row per run, the variant by name and label, metrics in SI-derived
/// units named in the header (`rotor_speed_std [rpm]`), NaN as an empty field.
pub fn metrics_csv(results: &[RunResult]) -> String {
    let mut csv = String::from("case,wind_m_s,seed,variant,variant_label");
    for (n, u) in METRIC_COLUMNS {
        csv.push(',');
        csv.push_str(&csv_field(&format!("{n} [{u}]")));
    }
    csv.push('\n');
    for r in results {
        let fields = [
            r.case.name(),
            r.case.wind_m_s.to_string(),
            r.case.seed.to_string(),
            r.variant.name().to_string(),
            r.variant.label().to_string(),
        ];
        let row: Vec<String> = fields.iter().map(|f| csv_field(f)).collect();
        csv.push_str(&row.join(","));
        for x in metric_values(&r.metrics) {
            if x.is_finite() {
                csv.push_str(&format!(",{x}"));
            } else {
                csv.push(',');
            }
        }
        csv.push('\n');
    }
    csv
}

/// The `.out` file of `run` in `dir`: `<case>_<variant>.out`.
pub fn series_path(dir: &Path, run: &Run) -> PathBuf {
    dir.join(format!("{}_{}.out", run.case.name(), run.variant.name()))
}

/// Writes `run`'s time series as OpenFAST text output into `dir` (the simulator's
/// channels, plus `WSEVw` the raw towerwse estimate and `WSEFed` the signal fed, in m/s,
/// where the run feeds one).
pub fn write_series(dir: &Path, run: &Run) -> Result<PathBuf, StudyError> {
    let mut record = crate::sim::run::to_record(&run.samples);
    record.path = PathBuf::from(format!("{} {}", run.case.name(), run.variant.name()));
    for (name, v) in [("WSEVw", &run.estimates_m_s), ("WSEFed", &run.fed_m_s)] {
        if v.len() == run.samples.len() && !v.is_empty() {
            record.channels.push(Channel {
                name: name.into(),
                unit: "m/s".into(),
                values: v.clone(),
            });
        }
    }
    let path = series_path(dir, run);
    crate::io::write_out(&record, &path).map_err(|e| StudyError::Campaign {
        path: path.clone(),
        why: e.to_string(),
    })?;
    Ok(path)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::study::metrics::RunMetrics;
    use crate::study::variant::Variant;
    use crate::study::Case;

    #[test]
    fn csv_fields_are_quoted_where_needed() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
        let r = RunResult {
            case_index: 0,
            case: Case {
                wind_m_s: 9.0,
                seed: 2,
            },
            variant: Variant::BuiltinFfLidar,
            metrics: RunMetrics {
                estimate_rmse_m_s: f64::NAN,
                ..RunMetrics::default()
            },
        };
        let text = metrics_csv(&[r]);
        let lines: Vec<&str> = text.lines().collect();
        // The label holds commas: quoted, so the row has as many fields as the header.
        assert!(lines[1].contains(
            "\"built-in + feed-forward (LiDAR-style: notched, coherence bandwidth, rate form)\""
        ));
        assert!(lines[1].ends_with(','), "{}", lines[1]);
    }
}
