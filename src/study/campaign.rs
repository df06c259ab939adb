//! Running a campaign: on the cores of one machine (`--jobs N`), or as independent batch
//! jobs (`study plan`, `study run --shard i/N`, `study collect`), with the same results.
//!
//! A run depends only on its case and variant (the turbulent field is generated from the
//! case's seed, the estimator and the controller start afresh), so the order in which
//! runs are made and which process makes them changes nothing: results are sorted by
//! (case index, variant) before anything is written. Shard `i` of `N` (1-based) takes the
//! cases whose index `k` (0-based, in the case table's order) has `k mod N = i − 1`.
//!
//! Workers are threads; each has its own copy of the controller library
//! ([`worker_libraries`]), since a DISCON library keeps its state in module variables and
//! two runs in one process on the same file would share it.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::metrics::RunMetrics;
use super::variant::Variant;
use super::{Case, Run, Study, StudyError};
use crate::sim::discon::PinnedLibrary;

/// A slice of a campaign: shard `index` (1-based) of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1 ..= count.
    pub index: usize,
    /// Number of shards, ≥ 1.
    pub count: usize,
}

impl Shard {
    /// The whole campaign.
    pub const ALL: Shard = Shard { index: 1, count: 1 };

    /// `"i/N"`, 1 ≤ i ≤ N.
    pub fn parse(s: &str) -> Result<Shard, String> {
        let bad = || format!("--shard {s:?}: expected i/N with 1 <= i <= N (e.g. 3/8)");
        let (i, n) = s.split_once('/').ok_or_else(bad)?;
        let index: usize = i.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether case `k` (0-based) belongs to this shard.
    pub fn holds(&self, k: usize) -> bool {
        k % self.count == self.index - 1
    }

    /// The file name of this shard's results.
    pub fn file_name(&self) -> String {
        format!("shard-{:04}-of-{:04}.csv", self.index, self.count)
    }
}

/// The results of one run that a campaign keeps: its case index, variant and metrics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunResult {
    /// Index of the case in the case table (0-based).
    pub case_index: usize,
    /// The case.
    pub case: Case,
    /// The variant.
    pub variant: Variant,
    /// Its metrics.
    pub metrics: RunMetrics,
}

/// Copies of `library` for `jobs` workers in `dir`, and the original held loaded (never
/// called) so that the copies find its dependencies wherever they are.
pub fn worker_libraries(
    library: &Path,
    dir: &Path,
    jobs: usize,
) -> Result<(Vec<PathBuf>, PinnedLibrary), StudyError> {
    let pinned = PinnedLibrary::load(library)?;
    let mut out = Vec::new();
    for k in 0..jobs.max(1) {
        let name = library
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "libdiscon.so".into());
        let path = dir.join(format!("worker{k}-{name}"));
        std::fs::copy(library, &path).map_err(|source| StudyError::Io {
            path: path.clone(),
            source,
        })?;
        out.push(path);
    }
    Ok((out, pinned))
}

/// Runs the cases of `cases` that `shard` holds, each in every variant of `variants`, on
/// `jobs` worker threads; `each` sees every finished run (in no fixed order; it writes
/// the series and drops them) and returns what is kept of it. Results come back sorted
/// by (case index, variant). `progress` is told each finished run.
pub fn run_cases<T: Send>(
    study: &Study,
    cases: &[Case],
    variants: &[Variant],
    shard: Shard,
    jobs: usize,
    each: &(dyn Fn(usize, Run) -> Result<T, StudyError> + Sync),
    progress: &(dyn Fn(&Case, Variant) + Sync),
) -> Result<Vec<(usize, Variant, T)>, StudyError> {
    let todo: Vec<usize> = (0..cases.len()).filter(|&k| shard.holds(k)).collect();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<(usize, Variant, T)>> = Mutex::new(Vec::new());
    let failure: Mutex<Option<StudyError>> = Mutex::new(None);
    let jobs = jobs.clamp(1, todo.len().max(1));
    std::thread::scope(|scope| {
        for worker in 0..jobs {
            let (next, results, failure, todo) = (&next, &results, &failure, &todo);
            scope.spawn(move || loop {
                if failure.lock().map(|f| f.is_some()).unwrap_or(true) {
                    return;
                }
                let j = next.fetch_add(1, Ordering::SeqCst);
                let Some(&k) = todo.get(j) else { return };
                let case = &cases[k];
                let outcome = (|| -> Result<(), StudyError> {
                    let wind = study.wind(case)?;
                    for &v in variants {
                        let run = study.run(case, v, &wind, worker)?;
                        let kept = each(k, run)?;
                        progress(case, v);
                        if let Ok(mut r) = results.lock() {
                            r.push((k, v, kept));
                        }
                    }
                    Ok(())
                })();
                if let Err(e) = outcome {
                    if let Ok(mut f) = failure.lock() {
                        f.get_or_insert(e);
                    }
                    return;
                }
            });
        }
    });
    if let Some(e) = failure.into_inner().ok().flatten() {
        return Err(e);
    }
    let mut r = results.into_inner().map_err(|_| StudyError::Campaign {
        path: PathBuf::new(),
        why: "a worker panicked".into(),
    })?;
    r.sort_by_key(|(k, v, _)| (*k, *v));
    Ok(r)
}

/// The columns of a shard file and of `metrics.csv`'s numbers, in order.
pub const METRIC_COLUMNS: [(&str, &str); 8] = [
    ("rotor_speed_std", "rpm"),
    ("max_overspeed", "%"),
    ("pitch_travel", "deg/s"),
    ("power_mean", "kW"),
    ("power_std", "kW"),
    ("tower_base_del_m4", "kN m"),
    ("blade_root_del_m10", "kN m"),
    ("estimate_rmse", "m/s"),
];

/// The metrics in [`METRIC_COLUMNS`]' order.
pub fn metric_values(m: &RunMetrics) -> [f64; 8] {
    [
        m.rotor_speed_std_rpm,
        m.max_overspeed_pct,
        m.pitch_travel_deg_s,
        m.power_mean_kw,
        m.power_std_kw,
        m.tower_del_knm,
        m.blade_del_knm,
        m.estimate_rmse_m_s,
    ]
}

fn metrics_from(v: &[f64; 8]) -> RunMetrics {
    RunMetrics {
        rotor_speed_std_rpm: v[0],
        max_overspeed_pct: v[1],
        pitch_travel_deg_s: v[2],
        power_mean_kw: v[3],
        power_std_kw: v[4],
        tower_del_knm: v[5],
        blade_del_knm: v[6],
        estimate_rmse_m_s: v[7],
    }
}

/// A shard's results as text: a header, then one line per run, numbers in Rust's
/// shortest round-trip form (so that collecting reproduces them bit for bit).
pub fn shard_text(results: &[RunResult]) -> String {
    let mut s = String::from("case_index,wind_m_s,seed,variant");
    for (n, _) in METRIC_COLUMNS {
        s.push(',');
        s.push_str(n);
    }
    s.push('\n');
    for r in results {
        s.push_str(&format!(
            "{},{},{},{}",
            r.case_index,
            r.case.wind_m_s,
            r.case.seed,
            r.variant.name()
        ));
        for x in metric_values(&r.metrics) {
            s.push_str(&format!(",{x}"));
        }
        s.push('\n');
    }
    s
}

/// Parses [`shard_text`]; errors name the file, the line and the field.
pub fn parse_shard(text: &str, path: &Path) -> Result<Vec<RunResult>, StudyError> {
    let bad = |line: usize, why: String| StudyError::Campaign {
        path: path.into(),
        why: format!("line {line}: {why}"),
    };
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let f: Vec<&str> = line.split(',').collect();
        if f.len() != 4 + METRIC_COLUMNS.len() {
            return Err(bad(
                i + 1,
                format!("{} fields, expected {}", f.len(), 4 + METRIC_COLUMNS.len()),
            ));
        }
        let num = |k: usize, name: &str| -> Result<f64, StudyError> {
            f[k].parse::<f64>()
                .map_err(|_| bad(i + 1, format!("`{name}` = {:?} is not a number", f[k])))
        };
        let case_index = f[0]
            .parse::<usize>()
            .map_err(|_| bad(i + 1, format!("`case_index` = {:?}", f[0])))?;
        let seed = f[2]
            .parse::<u64>()
            .map_err(|_| bad(i + 1, format!("`seed` = {:?}", f[2])))?;
        let variant = Variant::from_name(f[3])
            .ok_or_else(|| bad(i + 1, format!("`variant` = {:?} is no variant", f[3])))?;
        let mut v = [0.0; 8];
        for (k, (name, _)) in METRIC_COLUMNS.iter().enumerate() {
            v[k] = num(4 + k, name)?;
        }
        out.push(RunResult {
            case_index,
            case: Case {
                wind_m_s: num(1, "wind_m_s")?,
                seed,
            },
            variant,
            metrics: metrics_from(&v),
        });
    }
    Ok(out)
}

/// Merges shard results: every (case, variant) of the plan exactly once, sorted.
pub fn merge(
    shards: Vec<Vec<RunResult>>,
    cases: &[Case],
    variants: &[Variant],
    dir: &Path,
) -> Result<Vec<RunResult>, StudyError> {
    let mut all: Vec<RunResult> = shards.into_iter().flatten().collect();
    all.sort_by_key(|r| (r.case_index, r.variant));
    let bad = |why: String| StudyError::Campaign {
        path: dir.into(),
        why,
    };
    for w in all.windows(2) {
        if (w[0].case_index, w[0].variant) == (w[1].case_index, w[1].variant) {
            return Err(bad(format!(
                "case {} variant {} is in two shard files",
                w[0].case.name(),
                w[0].variant.name()
            )));
        }
    }
    for (k, c) in cases.iter().enumerate() {
        for &v in variants {
            match all.iter().find(|r| r.case_index == k && r.variant == v) {
                None => {
                    return Err(bad(format!(
                        "case {} variant {} is missing: run its shard",
                        c.name(),
                        v.name()
                    )))
                }
                Some(r) if r.case != *c => {
                    return Err(bad(format!(
                        "case {k} is {} in the shard files but {} in the plan",
                        r.case.name(),
                        c.name()
                    )))
                }
                _ => {}
            }
        }
    }
    all.retain(|r| variants.contains(&r.variant));
    Ok(all)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_partition_the_cases() {
        assert_eq!(Shard::parse("2/3"), Ok(Shard { index: 2, count: 3 }));
        for bad in ["0/3", "4/3", "1/0", "x/2", "3"] {
            let e = Shard::parse(bad).unwrap_err();
            assert!(e.contains(bad), "{e}");
        }
        for n in 1..6 {
            for k in 0..20 {
                let owners = (1..=n)
                    .filter(|&i| Shard { index: i, count: n }.holds(k))
                    .count();
                assert_eq!(owners, 1);
            }
        }
    }

    #[test]
    fn shard_files_round_trip_exactly_and_merge_checks_coverage() {
        let m = RunMetrics {
            rotor_speed_std_rpm: 0.1 + 0.2,
            max_overspeed_pct: -1.0 / 3.0,
            pitch_travel_deg_s: 1e-17,
            power_mean_kw: 4999.123456789,
            power_std_kw: 12.5,
            tower_del_knm: 15581.7,
            blade_del_knm: 7000.0,
            estimate_rmse_m_s: f64::NAN,
        };
        let cases = [
            Case {
                wind_m_s: 6.0,
                seed: 1,
            },
            Case {
                wind_m_s: 12.5,
                seed: 2,
            },
        ];
        let rs: Vec<RunResult> = cases
            .iter()
            .enumerate()
            .map(|(k, c)| RunResult {
                case_index: k,
                case: *c,
                variant: Variant::Builtin,
                metrics: m,
            })
            .collect();
        let p = Path::new("shard.csv");
        let back = parse_shard(&shard_text(&rs), p).unwrap();
        assert_eq!(back.len(), 2);
        for (a, b) in rs.iter().zip(&back) {
            assert_eq!(a.case, b.case);
            let (x, y) = (metric_values(&a.metrics), metric_values(&b.metrics));
            for (u, v) in x.iter().zip(&y) {
                assert!(u.to_bits() == v.to_bits() || (u.is_nan() && v.is_nan()));
            }
        }
        let merged = merge(
            vec![vec![back[1]], vec![back[0]]],
            &cases,
            &[Variant::Builtin],
            p,
        )
        .unwrap();
        assert_eq!(merged[0].case_index, 0);
        let e = merge(vec![vec![back[0]]], &cases, &[Variant::Builtin], p).unwrap_err();
        assert!(
            e.to_string().contains("U12.5_s2") && e.to_string().contains("missing"),
            "{e}"
        );
        let e = merge(
            vec![back.clone(), back.clone()],
            &cases,
            &[Variant::Builtin],
            p,
        )
        .unwrap_err();
        assert!(e.to_string().contains("two shard files"), "{e}");
        let e = parse_shard("h\n0,6,1,nope,1,2,3,4,5,6,7,8\n", p).unwrap_err();
        assert!(
            e.to_string().contains("line 2") && e.to_string().contains("nope"),
            "{e}"
        );
    }
}
