//! `towerwse calibrate`, `towerwse identify` and `towerwse rotor-table`.

use crate::aero::turbine::Turbine;
use crate::calibration::ThrustMethod;
use crate::io::ChannelMap;
use crate::pipeline::{self, CalibrateOptions, InverterData, Outcome, Signals};
use crate::sysid::{self, N4sidOptions};
use std::path::{Path, PathBuf};

/// Options shared by the commands that read records.
#[derive(Debug, clap::Args)]
pub struct DataArgs {
    /// Simulation record (OpenFAST .out/.outb, or CSV with `Name [unit]` headers); repeat for several.
    #[arg(long = "data", required = true)]
    data: Vec<PathBuf>,
    /// Map a signal role to a channel name, e.g. `thrust=MyThrust` (repeatable).
    #[arg(long = "channel", value_name = "ROLE=NAME")]
    channel: Vec<String>,
    /// Start-up transient dropped from every record [s].
    #[arg(long, default_value_t = 60.0)]
    skip_start: f64,
    /// Model order (automatic from the singular values when absent).
    #[arg(long)]
    order: Option<usize>,
    /// Block rows (horizon) of the subspace identification.
    #[arg(long, default_value_t = 40)]
    horizon: usize,
    /// Decimation factor before identification.
    #[arg(long, default_value_t = 1)]
    decimation: usize,
    /// Tail fraction of each record held out for validation.
    #[arg(long, default_value_t = 0.25)]
    validation_fraction: f64,
    /// What to do with an identified model that is unstable (spectral radius >= 1):
    /// refuse it, or reflect its unstable poles into the unit circle (same frequency).
    #[arg(long, value_enum, default_value = "error")]
    stability: StabilityArg,
}

/// `--stability`: see [`sysid::Stability`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StabilityArg {
    /// Refuse an unstable model.
    Error,
    /// Reflect unstable poles `z` to `z/|z|²`.
    Reflect,
}

impl From<StabilityArg> for sysid::Stability {
    fn from(s: StabilityArg) -> Self {
        match s {
            StabilityArg::Error => sysid::Stability::Error,
            StabilityArg::Reflect => sysid::Stability::Reflect,
        }
    }
}

impl DataArgs {
    fn read(&self) -> Result<Vec<Signals>, super::CliError> {
        self.read_files(&self.data)
    }

    /// Read `files` with this command's channel map and start-up skip.
    fn read_files(&self, files: &[PathBuf]) -> Result<Vec<Signals>, super::CliError> {
        let map = ChannelMap::with_overrides(&self.channel)?;
        let mut out = Vec::new();
        for p in files {
            let s = Signals::read(p, &map, self.skip_start)?;
            // The step used (a printed time column is taken at its printed precision).
            step(&format!(
                "read {}: {} samples at a step of {} s",
                p.display(),
                s.len(),
                s.dt_s
            ));
            out.push(s);
        }
        Ok(out)
    }

    fn sysid(&self) -> N4sidOptions {
        N4sidOptions {
            horizon: self.horizon,
            order: self.order,
            decimation: self.decimation,
            validation_fraction: 0.0,
            stability: self.stability.into(),
            ..N4sidOptions::default()
        }
    }
}

/// Arguments of `calibrate`.
#[derive(Debug, clap::Args)]
pub struct CalibrateArgs {
    /// Built-in turbine name (`windpact-1.5mw`, `nrel-5mw`) or a turbine file.
    #[arg(long, default_value = "windpact-1.5mw")]
    turbine: String,
    #[command(flatten)]
    data: DataArgs,
    /// Output calibration file.
    #[arg(long, default_value = "calibration.json")]
    out: PathBuf,
    /// Folder for the report and figures (default: `<out>-report` beside the output).
    #[arg(long)]
    report_dir: Option<PathBuf>,
    /// Default estimator: `akf` or `kf-rls` (two stages), `fused` (one extended Kalman
    /// filter, tower and rotor together; the records need generator torque), or `auto`:
    /// fused if every record holds generator torque, else akf (see
    /// [`pipeline::default_method`]).
    #[arg(long, default_value = "auto", value_parser = ["auto", "akf", "kf-rls", "fused"])]
    thrust_estimator: String,
    /// Thrust process noise [N²/s] (tuned on the data when absent).
    #[arg(long)]
    thrust_process_noise: Option<f64>,
    /// RLS forgetting factor (tuned on the data when absent; kf-rls).
    #[arg(long)]
    forgetting_factor: Option<f64>,
    /// Standard deviation of the deflection sensor's noise [m]: stored in the calibration
    /// and added to the deflection when tuning and validating (0: the data's own noise).
    #[arg(long, default_value_t = 0.0)]
    deflection_noise: f64,
    /// What the inverter is trained on.
    #[arg(long, value_enum, default_value = "both")]
    inverter_data: InverterData,
    /// Hidden neurons of the inverter.
    #[arg(long, default_value_t = 10)]
    hidden: usize,
    /// Training seed.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Tower signal the model uses as an output (`deflection`, `acceleration`, `moment`;
    /// repeatable). Default: chosen by cross-record validation among those every record
    /// holds (deflection with one record).
    #[arg(long = "measurement", value_name = "SIGNAL")]
    measurement: Vec<crate::model::TowerSignal>,
    /// Largest mean wind lag [s] of a candidate chosen by cross-record wind RMSE.
    #[arg(long, default_value_t = 0.3)]
    lag_limit: f64,
    /// A record not used for calibration, to estimate on whole (after `--skip-start`)
    /// and report the errors of; repeat for several.
    #[arg(long = "validate", value_name = "FILE")]
    validate: Vec<PathBuf>,
    /// The yardstick of accuracy: this many simulator records of the turbine, made on
    /// the fly across 4-24 m/s (IEC classes and shears in turn, seeded), that no stage
    /// of the calibration sees; the shipped calibration is scored on them. 0: off.
    #[arg(long = "unseen", value_name = "N", default_value_t = pipeline::options::DEFAULT_UNSEEN_RECORDS)]
    unseen: usize,
    /// Length of each unseen record, after a 30 s simulated start-up [s].
    #[arg(long, default_value_t = pipeline::options::DEFAULT_UNSEEN_DURATION_S)]
    unseen_duration: f64,
    /// Seed of the first unseen record (the next ones count up).
    #[arg(long, default_value_t = pipeline::options::DEFAULT_UNSEEN_SEED)]
    unseen_seed: u64,
    /// Mix this many simulator records of the turbine (across 4-24 m/s, seeded) into
    /// the fits; they are never scored on. 0: none.
    #[arg(long = "augment", value_name = "N", default_value_t = 0)]
    augment: usize,
    /// Weight of the augmenting records: their total length over the records' given
    /// (each made `weight × total / N` long, 60 to 1200 s).
    #[arg(long, default_value_t = 1.0)]
    augment_weight: f64,
    /// Which fits the augmenting records enter: the inverter only, or also the tower
    /// model's identification (the fused estimator uses no inverter: with it, only
    /// `all` changes the calibration).
    #[arg(long, value_enum, default_value = "all")]
    augment_fits: pipeline::AugmentFits,
    /// Seed of the first augmenting record.
    #[arg(long, default_value_t = pipeline::options::DEFAULT_AUGMENT_SEED)]
    augment_seed: u64,
}

/// Print a progress line.
pub fn step(msg: &str) {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    let t = START
        .get_or_init(std::time::Instant::now)
        .elapsed()
        .as_secs_f64();
    eprintln!("  - [{t:6.1} s] {msg}");
}

/// Run `calibrate`.
pub fn run_calibrate(a: CalibrateArgs) -> Result<(), super::CliError> {
    let turbine = super::load_turbine(&a.turbine)?;
    let records = a.data.read()?;
    let opts = CalibrateOptions {
        skip_start_s: a.data.skip_start,
        validation_fraction: a.data.validation_fraction,
        sysid: a.data.sysid(),
        method: match a.thrust_estimator.as_str() {
            "auto" => pipeline::default_method(&records),
            m => m.parse::<ThrustMethod>()?,
        },
        thrust_process_noise_n2_per_s: a.thrust_process_noise,
        forgetting_factor: a.forgetting_factor,
        deflection_noise_std_m: a.deflection_noise,
        inverter_data: a.inverter_data,
        hidden: a.hidden,
        seed: a.seed,
        min_rotor_speed_rad_s: None,
        measurements: a.measurement.clone(),
        lag_limit_s: a.lag_limit,
        unseen_records: a.unseen,
        unseen_duration_s: a.unseen_duration,
        unseen_seed: a.unseen_seed,
        augment_records: a.augment,
        augment_weight: a.augment_weight,
        augment_seed: a.augment_seed,
        augment_fits: a.augment_fits,
    };
    let mut outcome = pipeline::calibrate(&turbine, &records, &opts, &step)?;
    if !a.validate.is_empty() {
        step("estimating on the records not used for calibration");
        let unseen = a.data.read_files(&a.validate)?;
        pipeline::evaluate_unseen(
            &mut outcome,
            &unseen,
            turbine.environment.air_density_kg_m3,
            a.seed,
        )?;
    }
    if let Some(dir) = a.out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    outcome.calibration.save(&a.out)?;
    let dir = a.report_dir.unwrap_or_else(|| default_report_dir(&a.out));
    crate::pipeline::report::write(&outcome, &dir)?;
    print_summary(&outcome);
    println!(
        "wrote {} and the report in {}",
        a.out.display(),
        dir.display()
    );
    Ok(())
}

fn default_report_dir(out: &Path) -> PathBuf {
    let stem = out
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "calibration".into());
    out.with_file_name(format!("{stem}-report"))
}

fn print_evaluation(v: &crate::pipeline::Evaluation) {
    println!("    thrust [kN]: {}", v.thrust.scaled(1e-3));
    println!("    wind [m/s]:  {}", v.wind);
    println!("    valid {:.1} % of samples", 100.0 * v.valid_fraction);
}

/// Print what a calibration found.
pub fn print_summary(o: &Outcome) {
    println!("{}", o.identification.report);
    let t = &o.calibration.thrust_estimator;
    println!(
        "thrust estimator {} (q = {:.3e} N²/s, γ = {}, deflection sensor noise {} m)",
        t.method.name(),
        t.thrust_process_noise_n2_per_s,
        t.forgetting_factor,
        t.deflection_noise_std_m
    );
    if let Some(f) = &o.calibration.fused {
        println!(
            "fused: q_v = {:.3e} m²/s³ ({}), q_b = {:.1e} N²/s, σ_ω = {} rad/s, q_ω = {:.0e} rad²/s³, J = {:.4e} kg·m², G = {}, thrust output {}",
            f.wind_process_noise_m2_per_s3,
            f.wind_time_constant_s
                .map_or("random walk".to_string(), |t| format!("τ_v = {t} s")),
            f.thrust_bias_process_noise_n2_per_s,
            f.rotor_speed_noise_std_rad_s,
            f.rotor_speed_process_noise_rad2_per_s3,
            f.drivetrain.inertia_kg_m2,
            f.drivetrain.gearbox_ratio,
            f.thrust_output.name()
        );
        println!(
            "fused: {}",
            crate::pipeline::fused::notch_label(&f.wind_notch)
        );
    }
    if let crate::inverter::Inverter::Mlp { network, .. } = &o.calibration.inverter {
        let t = &o.training;
        println!(
            "inverter: MLP with {} hidden tanh neurons, {} epochs ({:?}); λ RMS error train {:.4}, test {}",
            network.width(),
            t.epochs,
            t.stop,
            t.train.mse_tsr.sqrt(),
            t.test.map(|e| format!("{:.4}", e.mse_tsr.sqrt())).unwrap_or_else(|| "-".into())
        );
    }
    println!("inputs used: {}", o.calibration.inputs().join(", "));
    if let Some(c) = &o.cross_record {
        print_cross_record(c);
    } else {
        println!("validation (held-out tail of each record):");
        for v in &o.validation {
            println!("  {}:", v.record);
            print_evaluation(v);
        }
    }
    if !o.unseen.is_empty() {
        println!("records not used for calibration (whole, after the start-up skip):");
        for v in &o.unseen {
            println!("  {}:", v.record);
            print_evaluation(v);
        }
    }
    print_yardstick(&o.yardstick);
    println!("inverters fed the true thrust (validation parts):");
    for r in &o.inverters {
        println!(
            "  {:<20} MSE {:.4} m²/s², MAE {:.3} m/s, bias {:+.3} m/s",
            r.name, r.mse_m2_s2, r.mae_m_s, r.bias_m_s
        );
    }
}

/// Print the in-sample, cross-record and unseen figures side by side, and the thrust
/// per operating region beside the linear bound.
pub fn print_yardstick(y: &crate::pipeline::unseen::Yardstick) {
    use crate::pipeline::unseen::{MeanFigures, Region};
    let [ins, cross, unseen] = y.means();
    println!(
        "the shipped calibration three ways (means; accuracy = unseen: {} simulator records no stage saw):",
        y.unseen.len()
    );
    println!(
        "  {:<16} {:>8} {:>9} {:>9} {:>7} {:>7} {:>8}",
        "", "records", "V RMSE", "V bias", "V corr", "V lag", "T corr"
    );
    let line = |name: &str, m: &Option<MeanFigures>| match m {
        Some(m) => println!(
            "  {:<16} {:>8} {:>9.3} {:>+9.3} {:>7.3} {:>7.2} {:>8.3}",
            name,
            m.records,
            m.wind_rmse_m_s,
            m.wind_bias_m_s,
            m.wind_corr,
            m.wind_lag_s,
            m.thrust_corr
        ),
        None => println!("  {name:<16} {:>8}", 0),
    };
    line("in-sample", &ins);
    line("cross-record", &cross);
    line("unseen: accuracy", &unseen);
    for r in &y.unseen {
        let e = &r.estimator;
        println!(
            "    {:<44} {:<11} V RMSE {:.3}, V corr {:.3}, lag {:.2} s, T corr {:.3} (FIR {})",
            e.record,
            r.region.name(),
            e.wind.rmse,
            e.wind.correlation,
            e.wind.lag_s,
            e.thrust.correlation,
            r.fir_thrust
                .map_or("-".into(), |f| format!("{:.3}", f.correlation))
        );
    }
    let f3 = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
    println!(
        "  thrust corr per region (estimator / causal ridge FIR bound on {}):",
        y.fir_inputs.join(", ")
    );
    for r in Region::ALL {
        let [c, u] = y.region_means(r);
        println!(
            "    {:<12} cross-record {} / {} ({} records), unseen {} / {} ({} records)",
            r.name(),
            f3(c.map(|m| m.thrust_corr)),
            f3(c.and_then(|m| m.fir_thrust_corr)),
            c.map_or(0, |m| m.records),
            f3(u.map(|m| m.thrust_corr)),
            f3(u.and_then(|m| m.fir_thrust_corr)),
            u.map_or(0, |m| m.records)
        );
    }
}

/// Print the leave-one-record-out table.
pub fn print_cross_record(c: &crate::pipeline::CrossRecord) {
    println!(
        "cross-record validation (each record scored by a calibration fitted on the others); chosen: {}, q = {:.3e} N²/s, γ = {} (lowest wind RMSE with |lag| <= {} s among {} candidates)",
        c.structure.label(),
        c.q_n2_per_s,
        c.gamma,
        c.lag_limit_s,
        c.candidates.len()
    );
    println!(
        "  {:<22} {:>8} {:>9} {:>9} {:>7} {:>7} {:>10} {:>9} {:>10}",
        "record",
        "T corr",
        "V RMSE",
        "V bias",
        "V corr",
        "V lag",
        "inv. bias",
        "FIR T corr",
        "FIR V RMSE"
    );
    for r in &c.rows {
        let e = &r.estimator;
        println!(
            "  {:<22} {:>8.3} {:>9.3} {:>+9.3} {:>7.3} {:>7.2} {:>+10.3} {:>9.3} {:>10.3}",
            e.record,
            e.thrust.correlation,
            e.wind.rmse,
            e.wind.bias,
            e.wind.correlation,
            e.wind.lag_s,
            r.inverter_bias_m_s,
            r.fir_thrust.correlation,
            r.fir_wind.rmse
        );
    }
    let m = c.mean();
    let n = c.rows.len().max(1) as f64;
    let fir_v = c.rows.iter().map(|r| r.fir_wind.rmse).sum::<f64>() / n;
    let inv_b = c.rows.iter().map(|r| r.inverter_bias_m_s).sum::<f64>() / n;
    println!(
        "  {:<22} {:>8.3} {:>9.3} {:>+9.3} {:>7.3} {:>7.2} {:>+10.3} {:>9.3} {:>10.3}",
        "mean",
        m[0],
        m[1],
        m[2],
        m[3],
        m[4],
        inv_b,
        c.fir_thrust_corr(),
        fir_v
    );
    let fir_t = c
        .rows
        .iter()
        .map(|r| r.fir_tower_thrust.correlation)
        .sum::<f64>()
        / n;
    println!(
        "  linear bound: causal ridge FIR over the last {} s of {} (penalty {:.0e}); on the tower signals alone its mean thrust corr. is {:.3}",
        crate::pipeline::fir::WINDOW_S,
        c.fir_inputs.join(", "),
        c.fir_penalty,
        fir_t
    );
    if !c.refused.is_empty() {
        println!(
            "  {} candidate structures refused (failed on some fold or on all records, e.g. unstable; listed in the report)",
            c.refused.len()
        );
    }
    if let Some(cmp) = &c.comparison {
        println!("estimators side by side (cross-record, mean over the left-out records):");
        println!(
            "  {:<18} {:>9} {:>9} {:>7} {:>7}  settings",
            "estimator", "V RMSE", "V bias", "V corr", "V lag"
        );
        for e in &cmp.estimators {
            let m = e.mean();
            println!(
                "  {:<18} {:>9.3} {:>+9.3} {:>7.3} {:>7.2}  {} ({} records)",
                e.name,
                m[0],
                m[1],
                m[2],
                m[3],
                e.detail,
                e.records.len()
            );
        }
    }
    if let Some(f) = &c.fused {
        println!(
            "fused estimator, cross-record on the same fold models ({}; chosen by the same yardstick among {} settings):",
            f.noise.label(),
            f.candidates.len()
        );
        println!(
            "  {:<22} {:>8} {:>9} {:>9} {:>7} {:>7}",
            "record", "T corr", "V RMSE", "V bias", "V corr", "V lag"
        );
        for e in &f.rows {
            println!(
                "  {:<22} {:>8.3} {:>9.3} {:>+9.3} {:>7.3} {:>7.2}",
                e.record,
                e.thrust.correlation,
                e.wind.rmse,
                e.wind.bias,
                e.wind.correlation,
                e.wind.lag_s
            );
        }
        let m = f.mean();
        println!(
            "  {:<22} {:>8.3} {:>9.3} {:>+9.3} {:>7.3} {:>7.2}",
            "mean", m[0], m[1], m[2], m[3], m[4]
        );
        println!(
            "  thrust output: {} (mean thrust corr: the filter's own {:.3}, the akf beside it {:.3})",
            f.thrust_output.name(),
            f.thrust_output_corr[0],
            f.thrust_output_corr[1]
        );
        println!("  wind notch (mean over the left-out records with this setting):");
        for n in &f.notch_candidates {
            println!(
                "    {:<48} V RMSE {:.3}, V corr {:.3}, V lag {:.2} s",
                n.label(),
                n.score.wind_rmse_m_s,
                n.score.wind_corr,
                n.score.wind_lag_s
            );
        }
    }
}

/// Arguments of `identify`.
#[derive(Debug, clap::Args)]
pub struct IdentifyArgs {
    #[command(flatten)]
    data: DataArgs,
    /// Output tower model (JSON, the calibration's `tower_model` section).
    #[arg(long, default_value = "tower-model.json")]
    out: PathBuf,
}

/// Run `identify`.
pub fn run_identify(a: IdentifyArgs) -> Result<(), super::CliError> {
    let records = a.data.read()?;
    let (id, val): (Vec<Signals>, Vec<Signals>) = records
        .iter()
        .map(|s| s.split_tail(a.data.validation_fraction))
        .unzip();

    step("identifying the tower model (N4SID)");
    let ident = sysid::identify_with_validation(
        &pipeline::id_data(&id),
        &pipeline::id_data(&val),
        &a.data.sysid(),
    )?;
    std::fs::write(&a.out, serde_json::to_string_pretty(&ident.model)?)?;
    let report = a.out.with_extension("report.txt");
    std::fs::write(&report, ident.report.to_string())?;
    println!("{}", ident.report);
    println!("wrote {} and {}", a.out.display(), report.display());
    Ok(())
}

/// Arguments of `rotor-table`.
#[derive(Debug, clap::Args)]
pub struct RotorTableArgs {
    /// Built-in turbine name or a turbine file.
    #[arg(long, default_value = "windpact-1.5mw")]
    turbine: String,
    /// Output: `.csv` for CSV, anything else ROSCO's `Cp_Ct_Cq` text format.
    #[arg(long, default_value = "Cp_Ct_Cq.txt")]
    out: PathBuf,
    /// BEM settings: `aerodyn` (AeroDyn-like: uniform inflow, linear polars, tip-radius
    /// normalisation; what the calibration uses) or `rosco` (the ROSCO toolbox's CCBlade
    /// settings, which reproduce ROSCO's published tables).
    #[arg(long, value_enum, default_value = "aerodyn")]
    settings: BemSettings,
    /// A published rotor table (ROSCO `Cp_Ct_Cq` text format, e.g. the deck's own) to
    /// check against: ours is computed on its grid instead, and the peak Cp and the
    /// relative RMS of Ct (λ 4-12, pitch 0-20°, published Cp > 0.1) are printed.
    #[arg(long)]
    compare: Option<PathBuf>,
}

/// `rotor-table --settings`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum BemSettings {
    /// [`crate::aero::bem::BemOptions::default`].
    Aerodyn,
    /// [`crate::aero::bem::BemOptions::rosco_ccblade`].
    Rosco,
}

impl BemSettings {
    /// The BEM options for `turbine`.
    pub fn options(self, turbine: &Turbine) -> crate::aero::bem::BemOptions {
        match self {
            BemSettings::Aerodyn => crate::aero::bem::BemOptions::default(),
            BemSettings::Rosco => crate::aero::bem::BemOptions::rosco_ccblade(turbine),
        }
    }
}

/// Run `rotor-table`.
pub fn run_rotor_table(a: RotorTableArgs) -> Result<(), super::CliError> {
    let turbine = super::load_turbine(&a.turbine)?;
    step("computing the BEM rotor table");
    let published = match &a.compare {
        Some(p) => Some(crate::aero::rosco_format::read_rosco(p)?.table),
        None => None,
    };
    let table = match &published {
        Some(p) => crate::aero::rotor::RotorModel::try_new(&turbine, a.settings.options(&turbine))?
            .table(&p.tsr, &p.pitch_rad)?,
        None => pipeline::rotor_table_with(&turbine, a.settings.options(&turbine))?,
    };
    if a.out.extension().is_some_and(|e| e == "csv") {
        crate::aero::rosco_format::write_csv(&table, &a.out)?;
    } else {
        crate::aero::rosco_format::write_rosco(&table, &turbine.name, 10.0, &a.out)?;
    }
    let (i, cp) = table
        .cp
        .iter()
        .copied()
        .enumerate()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, f64::NAN));
    let (ip, it) = (i / table.tsr.len(), i % table.tsr.len());
    println!(
        "{} ({:?} settings): peak Cp {cp:.4} at λ = {} and β = {:.1}°; wrote {}",
        turbine.name,
        a.settings,
        table.tsr[it],
        table.pitch_rad[ip].to_degrees(),
        a.out.display()
    );
    if let (Some(p), Some(path)) = (&published, &a.compare) {
        let m = crate::aero::rotor_table::TableAgreement::of(&table, p)
            .ok_or("the compared tables are not on the same grid")?;
        println!(
            "against {}: peak Cp {:.4} published, {:.4} ours ({:+.2} %); Ct relative RMS \
             {:.2} % over {} points (λ 4-12, pitch 0-20°, published Cp > 0.1)",
            path.display(),
            m.peak_cp_published,
            m.peak_cp,
            100.0 * m.peak_cp_difference(),
            100.0 * m.ct_relative_rms,
            m.points
        );
    }
    Ok(())
}
