//! `towerwse discon-update`: a copy of a ROSCO `DISCON.IN` that the installed ROSCO runs
//! (see [`crate::sim::discon_update`]); and the hidden `discon-probe` it runs, one process
//! per initialisation of the library.

use crate::sim::discon::{Discon, DisconInputs, DisconParameters};
use crate::sim::discon_update::{fill, parse_probe, value_of};
use std::path::{Path, PathBuf};

/// Arguments of `discon-update`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The DISCON.IN written for an older ROSCO 2.x.
    input: PathBuf,
    /// The updated copy (its `PerfFileName` made absolute).
    #[arg(long)]
    out: PathBuf,
    /// The installed controller library (ROSCO's libdiscon.so), which says what it requires.
    #[arg(long)]
    controller: PathBuf,
}

/// Arguments of the hidden `discon-probe`.
#[derive(Debug, clap::Args)]
pub struct ProbeArgs {
    /// The controller library.
    #[arg(long)]
    controller: PathBuf,
    /// The DISCON.IN to initialise it with.
    #[arg(long)]
    input: PathBuf,
}

/// Initialise the library once with the input; print what it said (ROSCO prints its own
/// warnings on standard output; its failure message follows on one line).
pub fn run_probe(a: ProbeArgs) -> Result<(), super::CliError> {
    // ROSCO may write its logs under the root name: a scratch folder for this process.
    let dir = std::env::temp_dir().join(format!("towerwse-discon-probe-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let params = DisconParameters {
        dt_s: 0.01,
        blades: 3,
        fine_pitch_rad: 0.0,
        min_pitch_rad: 0.0,
        max_pitch_rad: 1.57,
        max_pitch_rate_rad_s: 0.1,
        rated_power_w: 1e6,
        optimal_gain_n_m_s2: 1.0,
        rated_generator_speed_rad_s: 100.0,
        rated_generator_torque_n_m: 1e4,
        air_density_kg_m3: 1.225,
    };
    let mut d = Discon::load(&a.controller, &a.input, &dir.join("probe"), params)?;
    let u = DisconInputs {
        generator_speed_rad_s: 50.0,
        rotor_speed_rad_s: 5.0,
        hub_wind_m_s: 8.0,
        ..Default::default()
    };
    let said = match d.step(&u) {
        Ok(_) => "initialised".to_string(),
        Err(e) => e.to_string(),
    };
    println!("\ndiscon-probe: {said}");
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

/// One probe in a child process: its standard output.
fn probe(lib: &Path, input: &Path) -> Result<String, super::CliError> {
    let out = std::process::Command::new(std::env::current_exe()?)
        .args(["discon-probe", "--controller"])
        .arg(lib)
        .arg("--input")
        .arg(input)
        .output()?;
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    if !out.status.success() {
        return Err(format!(
            "discon-probe of {} failed: {}{}",
            input.display(),
            text,
            String::from_utf8_lossy(&out.stderr)
        )
        .into());
    }
    Ok(text)
}

/// Run `discon-update`.
pub fn run(a: Args) -> Result<(), super::CliError> {
    let display = a.input.display().to_string();
    let text = std::fs::read_to_string(&a.input).map_err(|e| format!("{display}: {e}"))?;
    let we = value_of(&text, "WE_Mode")
        .and_then(|v| v.parse::<u32>().ok())
        .ok_or_else(|| format!("{display}: no WE_Mode entry: not a ROSCO DISCON.IN"))?;
    let out_dir = match a.out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = a
        .out
        .file_name()
        .ok_or_else(|| format!("--out {}: not a file name", a.out.display()))?
        .to_string_lossy()
        .into_owned();
    // The copy, with PerfFileName absolute (ROSCO reads it relative to the input).
    let out =
        crate::study::discon_input_with(&a.input, &out_dir, &name, &[("WE_Mode", we.to_string())])?;
    let mut filled = Vec::new();
    let mut last = None;
    for _ in 0..32 {
        let said = probe(&a.controller, &out)?;
        let p = parse_probe(&said);
        let current = std::fs::read_to_string(&out)?;
        match fill(&current, &p, &display)? {
            Some((new, f)) => {
                std::fs::write(&out, new)?;
                println!(
                    "ROSCO {}: {} = {} ({})",
                    p.version.as_deref().unwrap_or("?"),
                    f.key,
                    f.value,
                    f.source
                );
                filled.push(f);
            }
            None => {
                if !said.contains("discon-probe: initialised") {
                    let why = p.failure.clone().unwrap_or_else(|| {
                        said.lines()
                            .find(|l| l.starts_with("discon-probe:"))
                            .unwrap_or("no answer")
                            .to_string()
                    });
                    return Err(format!("{display}: ROSCO still fails: {why}").into());
                }
                last = Some(p);
                break;
            }
        }
    }
    let p = last.ok_or("discon-update: more than 32 entries required; stopped")?;
    for (k, v) in &p.defaulted {
        println!(
            "ROSCO {} uses its default for {k} ({v}): not required, left out",
            p.version.as_deref().unwrap_or("?")
        );
    }
    println!(
        "wrote {}: {} entries added for ROSCO {}; ROSCO initialises with it",
        out.display(),
        filled.len(),
        p.version.as_deref().unwrap_or("(version not printed)")
    );
    Ok(())
}
