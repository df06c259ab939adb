//! `towerwse study`: the estimate in the controller's loop (see [`crate::study`]).
//!
//! `towerwse study [setup]` runs the whole campaign on `--jobs` threads. For a batch
//! scheduler: `study plan [setup]` writes `plan.json` and `cases.csv` into `--out-dir`;
//! `study run --plan DIR/plan.json --shard i/N` runs one slice (one Slurm array task
//! each) into `DIR/shards/`; `study collect --plan DIR/plan.json` merges the shards into
//! `metrics.csv` and the report. One process and N shards give the same files.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::calibration::Calibration;
use crate::estimator::controller_signals::SignalSettings;
use crate::study::campaign::{
    merge, parse_shard, run_cases, shard_text, worker_libraries, RunResult, Shard,
};
use crate::study::metrics::WindClass;
use crate::study::outputs::{metrics_csv, write_series};
use crate::study::report::{write_report, ReportContext};
use crate::study::variant::Variant;
use crate::study::{
    discon_inputs, discon_value, steady_pitch_curve, Case, Run, Study, StudySettings,
};
use crate::wind::IecTurbulenceClass;

/// Arguments of `study`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<StudyCommand>,
    #[command(flatten)]
    setup: Option<Setup>,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long)]
    jobs: Option<usize>,
}

#[derive(Debug, clap::Subcommand)]
enum StudyCommand {
    /// Write the campaign's plan (plan.json: the settings; cases.csv: the case table) into
    /// --out-dir, for `study run --shard` jobs.
    Plan(Box<Setup>),
    /// Run one shard of a planned campaign into <plan's folder>/shards/.
    Run {
        /// The plan.json `study plan` wrote.
        #[arg(long)]
        plan: PathBuf,
        /// The slice: i/N runs the cases whose index k has k mod N = i - 1.
        #[arg(long, default_value = "1/1")]
        shard: String,
        /// Worker threads (default: all cores).
        #[arg(long)]
        jobs: Option<usize>,
    },
    /// Merge the shards of a planned campaign into metrics.csv and the report.
    Collect {
        /// The plan.json `study plan` wrote.
        #[arg(long)]
        plan: PathBuf,
    },
}

/// The campaign's settings (what plan.json holds).
#[derive(Debug, Clone, clap::Args, Serialize, Deserialize)]
pub struct Setup {
    /// The DISCON controller library (e.g. ROSCO's libdiscon.so).
    #[arg(long)]
    controller: PathBuf,
    /// Its input file (ROSCO's DISCON.IN); one copy per ROSCO variant goes to --out-dir.
    #[arg(long)]
    controller_input: PathBuf,
    /// The towerwse calibration of the estimator (from `towerwse calibrate`; default: the
    /// shipped default calibration of `--turbine`, `calibrations/<turbine>.json`).
    #[arg(long)]
    calibration: Option<PathBuf>,
    /// Built-in turbine name or turbine file.
    #[arg(long, default_value = "nrel-5mw")]
    turbine: String,
    /// Mean wind speeds of the cases [m/s].
    #[arg(long, value_delimiter = ',', default_value = "6,9,12,15,18,22")]
    wind_speeds: Vec<f64>,
    /// Number of turbulence seeds per wind speed (seeds 1..=N).
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// Simulated time per run [s].
    #[arg(long, default_value_t = 600.0)]
    duration: f64,
    /// Start-up left out of the metrics [s].
    #[arg(long, default_value_t = 60.0)]
    skip_start: f64,
    /// Simulator time step [s].
    #[arg(long, default_value_t = 0.0125)]
    dt: f64,
    /// IEC turbulence category (A, B, C).
    #[arg(long, default_value = "B")]
    iec_class: String,
    /// IEC wind class of the lifetime-weighted DEL (I, II, III: Rayleigh mean 10, 8.5,
    /// 7.5 m/s).
    #[arg(long, default_value = "I")]
    wind_class: String,
    /// Grid points per side of the turbulent fields.
    #[arg(long, default_value_t = 11)]
    grid: usize,
    /// Variants to run (names as in docs/controller-study.md; default: the main ones).
    #[arg(long, value_delimiter = ',')]
    variants: Vec<String>,
    /// Gain of the pitch feed-forwards.
    #[arg(long, default_value_t = 1.0)]
    feed_forward_gain: f64,
    /// Corner of the LiDAR-style feed-forward, the estimate's coherence bandwidth [rad/s].
    #[arg(long, default_value_t = 0.6)]
    ff_corner: f64,
    /// Corner of the estimate's low-passed signal (the FMU's wind_filter_corner_frequency)
    /// [rad/s].
    #[arg(long, default_value_t = 0.20944)]
    filter_corner: f64,
    /// Centre of the tower notch [Hz] (default: the turbine's first fore-aft frequency).
    #[arg(long)]
    tower_frequency: Option<f64>,
    /// Damping ratio of the tower notch.
    #[arg(long, default_value_t = 0.25)]
    notch_damping: f64,
    /// Write no per-run time series (series/<case>_<variant>.out).
    #[arg(long)]
    no_series: bool,
    /// Output folder (plan.json, cases.csv, shards/, series/, metrics.csv, report).
    #[arg(long, default_value = "study")]
    out_dir: PathBuf,
}

type Res<T> = Result<T, super::CliError>;

impl Setup {
    fn variants(&self) -> Res<Vec<Variant>> {
        if self.variants.is_empty() {
            return Ok(Variant::DEFAULT.to_vec());
        }
        let mut out = Vec::new();
        for n in &self.variants {
            let v = Variant::from_name(n.trim()).ok_or_else(|| {
                let all: Vec<&str> = Variant::ALL.iter().map(|v| v.name()).collect();
                format!(
                    "--variants {n:?}: no such variant (one of {})",
                    all.join(", ")
                )
            })?;
            if !out.contains(&v) {
                out.push(v);
            }
        }
        Ok(out)
    }

    fn cases(&self) -> Vec<Case> {
        let mut cases = Vec::new();
        for &v in &self.wind_speeds {
            for seed in 1..=self.seeds {
                cases.push(Case { wind_m_s: v, seed });
            }
        }
        cases
    }

    fn classes(&self) -> Res<(IecTurbulenceClass, WindClass)> {
        let class = match self.iec_class.to_ascii_uppercase().as_str() {
            "A" => IecTurbulenceClass::A,
            "B" => IecTurbulenceClass::B,
            "C" => IecTurbulenceClass::C,
            other => return Err(format!("--iec-class {other}: expected A, B or C").into()),
        };
        let wind = WindClass::parse(&self.wind_class)
            .ok_or_else(|| format!("--wind-class {}: expected I, II or III", self.wind_class))?;
        Ok((class, wind))
    }

    /// Checks and makes the paths absolute (plan.json is read from anywhere).
    fn checked(mut self) -> Res<Setup> {
        let a = &self;
        if a.duration.is_nan() || a.duration <= a.skip_start + 10.0 || a.dt <= 0.0 || a.seeds == 0 {
            return Err(format!(
                "--duration {} must exceed --skip-start {} by at least 10 s, --dt {} be positive and --seeds {} at least 1",
                a.duration, a.skip_start, a.dt, a.seeds
            )
            .into());
        }
        if a.wind_speeds.is_empty() || a.wind_speeds.iter().any(|v| !(v.is_finite() && *v > 0.0)) {
            return Err(format!(
                "--wind-speeds {:?}: positive numbers expected",
                a.wind_speeds
            )
            .into());
        }
        self.classes()?;
        self.variants()?;
        let abs = |p: &Path, what: &str| -> Res<PathBuf> {
            std::fs::canonicalize(p).map_err(|e| format!("{what} {}: {e}", p.display()).into())
        };
        self.controller = abs(&self.controller, "controller library")?;
        self.controller_input = abs(&self.controller_input, "controller input")?;
        if let Some(c) = &self.calibration {
            self.calibration = Some(abs(c, "calibration")?);
        }
        std::fs::create_dir_all(&self.out_dir)?;
        self.out_dir = abs(&self.out_dir, "output folder")?;
        Ok(self)
    }
}

/// Run `study`.
pub fn run(a: Args) -> Res<()> {
    match a.command {
        Some(StudyCommand::Plan(setup)) => {
            let setup = (*setup).checked()?;
            let plan = write_plan(&setup)?;
            println!("wrote {} ({} cases)", plan.display(), setup.cases().len());
            Ok(())
        }
        Some(StudyCommand::Run { plan, shard, jobs }) => {
            let setup = read_plan(&plan)?;
            run_shard(&setup, Shard::parse(&shard)?, jobs)
        }
        Some(StudyCommand::Collect { plan }) => collect(&read_plan(&plan)?),
        None => {
            let setup = a
                .setup
                .ok_or("study: --controller and --controller-input are required")?;
            let setup = setup.checked()?;
            write_plan(&setup)?;
            // A whole run replaces earlier shards.
            let shards = setup.out_dir.join("shards");
            if shards.is_dir() {
                for e in std::fs::read_dir(&shards)?.flatten() {
                    if e.file_name().to_string_lossy().starts_with("shard-") {
                        std::fs::remove_file(e.path())?;
                    }
                }
            }
            run_shard(&setup, Shard::ALL, a.jobs)?;
            collect(&setup)
        }
    }
}

fn write_plan(setup: &Setup) -> Res<PathBuf> {
    let path = setup.out_dir.join("plan.json");
    std::fs::write(&path, serde_json::to_string_pretty(setup)?)?;
    let mut csv = String::from("case_index,case,wind_m_s,seed\n");
    for (k, c) in setup.cases().iter().enumerate() {
        csv.push_str(&format!("{k},{},{},{}\n", c.name(), c.wind_m_s, c.seed));
    }
    std::fs::write(setup.out_dir.join("cases.csv"), csv)?;
    Ok(path)
}

fn read_plan(path: &Path) -> Res<Setup> {
    let text =
        std::fs::read_to_string(path).map_err(|e| format!("plan {}: {e}", path.display()))?;
    let setup: Setup =
        serde_json::from_str(&text).map_err(|e| format!("plan {}: {e}", path.display()))?;
    setup.checked()
}

fn run_shard(setup: &Setup, shard: Shard, jobs: Option<usize>) -> Res<()> {
    let jobs = jobs.unwrap_or_else(|| {
        std::thread::available_parallelism()
            .map(|n| n.get())
            .unwrap_or(1)
    });
    if jobs == 0 {
        return Err("--jobs 0: at least 1 worker".into());
    }
    let turbine = super::load_turbine(&setup.turbine)?;
    let calibration = match &setup.calibration {
        Some(p) => Calibration::load(p)?,
        None => crate::defaults::calibration(&setup.turbine)?,
    };
    let (class, _) = setup.classes()?;
    let variants = setup.variants()?;
    let cases = setup.cases();
    let dir = &setup.out_dir;
    let work = dir.join(format!(
        "work-{}",
        shard.file_name().trim_end_matches(".csv")
    ));
    let log_dir = work.join("controller-logs");
    std::fs::create_dir_all(&log_dir)?;
    let series_dir = dir.join("series");
    if !setup.no_series {
        std::fs::create_dir_all(&series_dir)?;
    }
    let inputs = discon_inputs(&setup.controller_input, &work, &variants, jobs)?;
    let f_we = discon_value(&setup.controller_input, "F_WECornerFreq")?;
    let tower_frequency_hz = setup.tower_frequency.unwrap_or_else(|| {
        turbine
            .tower
            .fore_aft_mode(1, turbine.environment.gravity_m_s2)
            .frequency_hz
    });
    let (libraries, _pinned) = worker_libraries(&setup.controller, &work, jobs)?;
    let study = Study {
        turbine: &turbine,
        libraries,
        inputs,
        hub_filter_corner_rad_s: f_we / 10.0,
        calibration: &calibration,
        signals: SignalSettings {
            corner_rad_s: setup.filter_corner,
            tower_frequency_hz,
            notch_damping: setup.notch_damping,
        },
        log_dir,
        settings: StudySettings {
            cases: cases.clone(),
            duration_s: setup.duration,
            skip_s: setup.skip_start,
            dt_s: setup.dt,
            class,
            grid: setup.grid,
            feed_forward_gain: setup.feed_forward_gain,
            ff_corner_rad_s: setup.ff_corner,
        },
        pitch_curve: steady_pitch_curve(&turbine)?,
    };
    let held = (0..cases.len()).filter(|&k| shard.holds(k)).count();
    let bar = indicatif::ProgressBar::new((held * variants.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("  study {bar:40} {pos}/{len} runs {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar.set_message(format!(
        "(shard {}/{}, {jobs} jobs)",
        shard.index, shard.count
    ));
    let write = !setup.no_series;
    let each = |k: usize, run: Run| -> Result<RunResult, crate::study::StudyError> {
        if write {
            write_series(&series_dir, &run)?;
        }
        Ok(RunResult {
            case_index: k,
            case: run.case,
            variant: run.variant,
            metrics: run.metrics,
        })
    };
    let progress = |_: &Case, _: Variant| bar.inc(1);
    let results = run_cases(&study, &cases, &variants, shard, jobs, &each, &progress)?;
    bar.finish_and_clear();
    let rows: Vec<RunResult> = results.into_iter().map(|(_, _, r)| r).collect();
    let shards = dir.join("shards");
    std::fs::create_dir_all(&shards)?;
    let path = shards.join(shard.file_name());
    std::fs::write(&path, shard_text(&rows))?;
    // The worker copies of the library are not needed any more.
    for lib in &study.libraries {
        let _ = std::fs::remove_file(lib);
    }
    println!("wrote {} ({} runs)", path.display(), rows.len());
    Ok(())
}

fn collect(setup: &Setup) -> Res<()> {
    let dir = &setup.out_dir;
    let shards_dir = dir.join("shards");
    let mut shards = Vec::new();
    let mut names: Vec<PathBuf> = std::fs::read_dir(&shards_dir)
        .map_err(|e| {
            format!(
                "{}: {e} (run `study run --shard` first)",
                shards_dir.display()
            )
        })?
        .flatten()
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("shard-"))
        })
        .collect();
    names.sort();
    for p in &names {
        let text = std::fs::read_to_string(p)?;
        shards.push(parse_shard(&text, p)?);
    }
    let cases = setup.cases();
    let variants = setup.variants()?;
    let results = merge(shards, &cases, &variants, &shards_dir)?;
    std::fs::write(dir.join("metrics.csv"), metrics_csv(&results))?;
    let (_, wind_class) = setup.classes()?;
    let ctx = ReportContext {
        turbine: setup.turbine.clone(),
        summary: format!(
            "{} cases (mean winds {:?} m/s, {} seeds each, IEC turbulence {}, {} s simulated, the first {} s left out), {} variants. Controller library {}. Estimator calibration {}.",
            cases.len(),
            setup.wind_speeds,
            setup.seeds,
            setup.iec_class,
            setup.duration,
            setup.skip_start,
            variants.len(),
            setup.controller.display(),
            setup.calibration.as_ref().map_or_else(
                || format!("the shipped default of {}", setup.turbine),
                |p| p.display().to_string()
            )
        ),
        wind_class,
        skip_s: setup.skip_start,
        duration_s: setup.duration,
    };
    let series_dir = (!setup.no_series).then(|| dir.join("series"));
    write_report(
        dir,
        &ctx,
        &results,
        series_dir.as_deref(),
        &cases,
        &variants,
    )?;
    let table = crate::study::report::comparison_table(&results, wind_class);
    println!("{}", table.headers.join(" | "));
    for row in &table.rows {
        println!("{}", row.join(" | "));
    }
    println!("wrote {}", dir.join("metrics.csv").display());
    Ok(())
}
